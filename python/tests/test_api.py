"""The Python API against the command line's `--format json` on every bundled problem."""

from __future__ import annotations

import json
import re

import pytest

import trackopt
from conftest import PROBLEMS, REPO, cli_json

NAMES = [p.stem for p in PROBLEMS]


def raw(path):
    return json.loads(path.read_text())


OPTIMISATION = [p for p in PROBLEMS if "objective" in raw(p)]
CALIBRATION = [p for p in PROBLEMS if "calibrate" in raw(p)]
VALIDATION = [p for p in PROBLEMS if "validation" in raw(p)]


def test_every_kind_of_bundled_problem_is_covered():
    assert len(PROBLEMS) >= 9
    assert {p.stem for p in OPTIMISATION} >= {"sepang-buildable", "sepang-max-te", "sepang-robust"}
    assert CALIBRATION and VALIDATION


@pytest.mark.parametrize("path", PROBLEMS, ids=NAMES)
def test_evaluate_is_eval_json(path):
    assert trackopt.evaluate(str(path)) == cli_json("eval", path)


@pytest.mark.parametrize("path", PROBLEMS, ids=NAMES)
def test_evaluate_at_a_slip_is_eval_json(path):
    p = trackopt.Problem(path)
    assert trackopt.evaluate(p, slip=0.23) == cli_json("eval", path, "--slip", "0.23")


@pytest.mark.parametrize("path", PROBLEMS, ids=NAMES)
def test_sweep_is_sweep_json(path):
    got = trackopt.sweep(trackopt.Problem(path), start=0.02, stop=0.40, step=0.02)
    assert got == cli_json("sweep", path, "--from", "0.02", "--to", "0.40", "--step", "0.02")


@pytest.mark.parametrize("path", OPTIMISATION, ids=[p.stem for p in OPTIMISATION])
def test_solve_is_solve_json(path):
    assert trackopt.solve(trackopt.Problem(path)) == cli_json("solve", path, "--quiet")


def test_solve_with_a_seed_is_solve_json():
    path = REPO / "problems" / "sepang-max-te.json"
    assert trackopt.solve(path, seed=7) == cli_json("solve", path, "--seed", "7", "--quiet")


def test_the_done_when_command_prints_the_command_line_objective():
    # The check: trackopt.solve(...)['objective'] is the command line's.
    path = REPO / "problems" / "sepang-buildable.json"
    assert trackopt.solve(str(path))["objective"] == cli_json("solve", path, "--quiet")["objective"]


def test_evaluate_of_a_solve_result_reproduces_its_objective(tmp_path):
    p = trackopt.Problem(REPO / "problems" / "sepang-buildable.json")
    result = trackopt.solve(p)
    # The dict carries its objective's slip, as result.json does for `eval --design`.
    e = trackopt.evaluate(p, design=result)
    assert e["performance"]["tractive_efficiency"] == result["objective"]["value"]
    f = tmp_path / "result.json"
    f.write_text(json.dumps(result))
    assert trackopt.evaluate(p, design=f) == cli_json("eval", REPO / "problems" / "sepang-buildable.json", "--design", f)


@pytest.mark.parametrize("path", CALIBRATION, ids=[p.stem for p in CALIBRATION])
def test_calibrate_is_calibrate_json(path):
    assert trackopt.calibrate(trackopt.Problem(path)) == cli_json("calibrate", path, "--quiet")


@pytest.mark.parametrize("path", VALIDATION, ids=[p.stem for p in VALIDATION])
def test_validate_is_validate_json(path):
    assert trackopt.validate(trackopt.Problem(path)) == cli_json("validate", path)


def test_sensitivity_is_sensitivity_json():
    path = REPO / "problems" / "sepang-max-te.json"
    got = trackopt.sensitivity(trackopt.Problem(path), samples=64, seed=3)
    assert got == cli_json("sensitivity", path, "--samples", "64", "--seed", "3", "--quiet")


def test_sensitivity_of_a_result_is_sensitivity_json(tmp_path):
    path = REPO / "problems" / "sepang-buildable.json"
    f = tmp_path / "result.json"
    f.write_text(json.dumps(trackopt.solve(path)))
    got = trackopt.sensitivity(path, design=f, samples=64)
    assert got == cli_json("sensitivity", path, "--design", f, "--samples", "64", "--quiet")


def test_presets_and_schema_are_the_commands():
    assert trackopt.presets() == cli_json("presets")
    from conftest import run_cli

    out = run_cli("schema")
    assert out.returncode == 0
    assert trackopt.schema() == json.loads(out.stdout)


def test_metrics_are_the_performance_keys():
    names = [m["name"] for m in trackopt.metrics()]
    perf = trackopt.evaluate(REPO / "problems" / "sepang-table6.json")["performance"]
    # The optional metrics appear only when computed: steerability_margin with a tread, and
    # slip_resistance_kn with the `slip_resistance = linear` variant.
    optional = {"steerability_margin", "slip_resistance_kn"}
    assert [n for n in names if n not in optional] == list(perf)
    assert all(m["unit"] and m["equation"] and m["description"] for m in trackopt.metrics())


def test_version_is_the_crates():
    cargo = (REPO / "Cargo.toml").read_text()
    version = re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)
    assert trackopt.__version__ == version
    binding = (REPO / "python" / "Cargo.toml").read_text()
    assert re.search(r'^version = "([^"]+)"', binding, re.M).group(1) == version


def test_problem_from_a_dict_is_the_same_problem():
    path = REPO / "problems" / "sepang-max-te.json"
    from_dict = trackopt.Problem(raw(path))
    assert from_dict.name == "sepang-max-te" and from_dict.path is None
    assert trackopt.evaluate(from_dict) == trackopt.evaluate(path)
    assert trackopt.Problem(path).to_dict()["objective"] == raw(path)["objective"]


def test_every_function_has_a_docstring():
    for name in trackopt.__all__:
        obj = getattr(trackopt, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__) > 40, name
