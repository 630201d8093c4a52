"""Shared helpers: the repository's folders and the command line to compare against.

The command line is `target/release/trackopt` of this checkout (`cargo build --release`), or the
binary named by the environment variable TRACKOPT_BIN. Without it the tests that compare against
it fail: they are never skipped.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PROBLEMS = sorted((REPO / "problems").glob("*.json"))


def cli_path() -> Path:
    path = Path(os.environ.get("TRACKOPT_BIN", REPO / "target" / "release" / "trackopt"))
    if not path.is_file():
        pytest.fail(f"no trackopt binary at {path}: run `cargo build --release` or set TRACKOPT_BIN")
    return path


def run_cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    """Runs the command line; returns the finished process (stdout, stderr, returncode)."""
    return subprocess.run(
        [str(cli_path()), *map(str, args)], cwd=cwd, capture_output=True, text=True, check=False
    )


def cli_json(*args: str) -> object:
    """The command line's `--format json` output, parsed; fails on a non-zero exit."""
    p = run_cli(*args, "--format", "json")
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def cli_error(*args: str) -> tuple:
    """The command line's error message (stderr without `error: `) and exit code."""
    p = run_cli(*args)
    assert p.returncode != 0, p.stdout
    assert p.stderr.startswith("error: "), p.stderr
    return p.stderr[len("error: ") :].rstrip("\n"), p.returncode
