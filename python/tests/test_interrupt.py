"""Issue 33: Ctrl-C stops a long run from Python with KeyboardInterrupt, and progress goes to
``sys.stderr``.

Each long run is started in a child Python, which is sent SIGINT once the run has begun; the
child must end with a KeyboardInterrupt traceback soon after the signal (the uninterrupted runs
take many seconds).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from conftest import REPO

# Each script prints "started" to stdout just before the long call.
SCRIPTS = {
    "sensitivity": (
        "import trackopt, sys\n"
        "p = trackopt.Problem('problems/sepang-max-te.json')\n"
        "print('started', flush=True)\n"
        "trackopt.sensitivity(p, samples=65536)\n"
    ),
    "solve": (
        "import trackopt, json\n"
        "d = json.load(open('problems/sepang-max-te-wide.json'))\n"
        "d.setdefault('solver', {})['exhaustive'] = True\n"
        "p = trackopt.Problem(d)\n"
        "print('started', flush=True)\n"
        "for _ in range(1000):\n"
        "    trackopt.solve(p)\n"
    ),
}


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_sigint_raises_keyboard_interrupt_within_a_second_or_two(name: str) -> None:
    child = subprocess.Popen(
        [sys.executable, "-c", SCRIPTS[name]],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.0)
    assert child.poll() is None, "the run ended before the signal"
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=30)
    after = time.monotonic() - sent
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err, err
    # Not a speed assertion: the uninterrupted run takes far longer.
    assert after < 3.0, after


def test_progress_goes_through_sys_stderr() -> None:
    script = (
        "import io, sys, trackopt\n"
        "buf = io.StringIO()\n"
        "sys.stderr = buf\n"
        "trackopt.solve(trackopt.Problem('problems/sepang-max-te.json'), progress=True)\n"
        "sys.stderr = sys.__stderr__\n"
        "print(repr(buf.getvalue()))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True)
    captured = out.stdout.strip()
    assert "integer branches" in captured, captured
    # Nothing bypasses sys.stderr.
    assert "integer branches" not in out.stderr, out.stderr


def test_a_time_limit_returns_a_time_limit_status() -> None:
    import json

    import trackopt

    d = json.load(open(REPO / "problems" / "sepang-max-te-wide.json"))
    d.setdefault("solver", {})["exhaustive"] = True
    r = trackopt.solve(trackopt.Problem(d), time_limit_s=0.05)
    assert r["status"] == "time_limit"
    assert r["certificate"]["stopped"] == "time_limit"
    assert r["certificate"]["branches_not_searched"] > 0
