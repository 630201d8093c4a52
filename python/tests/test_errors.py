"""Errors: ProblemError (a ValueError) with the command line's exact message."""

from __future__ import annotations

import json

import pytest

import trackopt
from conftest import REPO, cli_error

TABLE6 = json.loads((REPO / "problems" / "sepang-table6.json").read_text())


def variants():
    """Bad problem files, each refused by the command line with exit code 2."""
    typo = json.loads(json.dumps(TABLE6))
    typo["design"]["cg_hieght_m"] = typo["design"].pop("cg_height_m")
    negative = json.loads(json.dumps(TABLE6))
    negative["design"]["weight_kn"] = -19.62
    preset = dict(TABLE6, terrain="clay")
    slip = dict(TABLE6, operating={"slip": 1.5})
    buried = json.loads(json.dumps(TABLE6))
    buried["design"]["sprocket_pitch_diameter_m"] = 0.12
    return {
        "typo": json.dumps(typo, indent=2),
        "negative": json.dumps(negative, indent=2),
        "preset": json.dumps(preset, indent=2),
        "slip": json.dumps(slip, indent=2),
        "malformed": '{\n  "terrain": "x",,\n}',
        "buried": json.dumps(buried, indent=2),
    }


@pytest.mark.parametrize("case", sorted(variants()))
def test_the_message_is_the_command_lines(tmp_path, case):
    f = tmp_path / "p.json"
    f.write_text(variants()[case])
    message, code = cli_error("eval", f)
    assert code == 2
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate(trackopt.Problem(f))
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)
    assert e.value.exit_code == 2


def test_the_field_is_named():
    bad = json.loads(json.dumps(TABLE6))
    bad["design"]["weight_kn"] = -1
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.Problem(bad)
    assert e.value.field == "design.weight_kn"
    assert str(e.value) == "<value>: design.weight_kn = -1 is outside the allowed range [0.01, 500]"


def test_a_refused_design_file_is_the_command_lines(tmp_path):
    f = tmp_path / "design.json"
    design = trackopt.evaluate(REPO / "problems" / "sepang-table6.json")["design"]
    f.write_text(json.dumps({**design, "track_pitch_m": 0.5}))
    message, code = cli_error("eval", REPO / "problems" / "sepang-table6.json", "--design", f)
    assert code == 2
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate(REPO / "problems" / "sepang-table6.json", design=f)
    assert str(e.value) == message


def test_solve_of_a_problem_without_objective_is_the_command_lines():
    path = REPO / "problems" / "sepang-table6.json"
    message, code = cli_error("solve", path, "--quiet")
    assert code == 2
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.solve(path)
    assert str(e.value) == message


def test_a_missing_file_is_the_command_lines(tmp_path):
    missing = tmp_path / "missing.json"
    message, code = cli_error("eval", missing)
    assert code == 2
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.Problem(missing)
    assert str(e.value) == message


def test_wrong_types_are_type_errors():
    with pytest.raises(TypeError):
        trackopt.Problem(42)
    with pytest.raises(TypeError):
        trackopt.evaluate(REPO / "problems" / "sepang-table6.json", design=3.5)


def test_the_adapters_refuse_what_they_cannot_do():
    from trackopt.pymoo import DesignProblem

    with pytest.raises(trackopt.ProblemError) as e:
        DesignProblem(REPO / "problems" / "sepang-robust.json")
    assert e.value.field == "reliability"
    with pytest.raises(trackopt.ProblemError):
        DesignProblem(REPO / "problems" / "sepang-table6.json")
