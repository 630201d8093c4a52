"""The stubs are precise enough for `mypy --strict`: the example script checks clean and runs, and
a script that misuses a result is caught (the types are not Any)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from conftest import REPO

EXAMPLE = REPO / "examples" / "python" / "typed_study.py"


def mypy(tmp_path, *files):
    """mypy --strict on `files`, its cache in a temporary folder; returns (exit code, output)."""
    p = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / "cache"),
         "--python-executable", sys.executable, *map(str, files)],
        capture_output=True, text=True, cwd=tmp_path, check=False,
    )
    return p.returncode, p.stdout + p.stderr


def test_the_example_script_is_mypy_strict_clean_and_runs(tmp_path):
    code, out = mypy(tmp_path, EXAMPLE)
    assert code == 0, out
    run = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path / "study")], capture_output=True,
                         text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert "feasible" in run.stdout


@pytest.mark.parametrize(
    "line, error",
    [
        ("x: str = trackopt.evaluate_many(p, {}).shape", "Incompatible types in assignment"),
        ("x = p.optimisation()['objective']['sens']", "TypedDict \"Objective\" has no key \"sens\""),
        ("x: int = trackopt.evaluate_many(p, {}).margins", "Incompatible types in assignment"),
        ("x = trackopt.evaluate_many(p, {}, metrics=3)", "Argument \"metrics\""),
        ("x: int = trackopt.problems()", "Incompatible types in assignment"),
    ],
)
def test_a_misuse_is_caught(tmp_path, line, error):
    script = tmp_path / "bad.py"
    script.write_text(f"import trackopt\np = trackopt.Problem('x.json')\n{line}\n")
    code, out = mypy(tmp_path, script)
    assert code != 0 and error in out, out


def test_mypy_is_installed():
    # scripts/test installs mypy; without it the tests above would fail, never skip.
    assert shutil.which("mypy") or subprocess.run([sys.executable, "-m", "mypy", "--version"],
                                                  capture_output=True, check=False).returncode == 0
