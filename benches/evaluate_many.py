"""Benchmark (by hand; not a test): trackopt.evaluate_many over 10^6 designs, 2 metrics against
all 56, time and peak memory, each case in a fresh Python process (issue 34).

    python benches/evaluate_many.py [--designs 1000000] [--repeats 3]

Each case runs in its own subprocess: it builds the same random designs over the problem's
variables (`--spread 0.2`: 20 % past their bounds, so that many are refused; `--spread 0`:
within them), calls evaluate_many `--repeats` times, and reports the best and median wall time of the call and the process's peak resident
memory (`resource.getrusage(RUSAGE_SELF).ru_maxrss`). The `inputs only` case builds the designs
and calls nothing: the other cases' peak minus its peak is the memory of the call's results.
Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

PROBLEM = Path(__file__).resolve().parents[1] / "problems" / "sepang-buildable.json"

CASES = {
    "inputs only": None,
    "2 metrics (`metrics=[\"tractive_efficiency\", \"max_sinkage_m\"]`, `margins=False`)":
        {"metrics": ["tractive_efficiency", "max_sinkage_m"], "margins": False},
    "2 metrics, with `feasible` and the margins of its 7 limits (default `margins=True`)":
        {"metrics": ["tractive_efficiency", "max_sinkage_m"]},
    "all 56 metrics (`metrics=None`, `margins=False`: the call as it was)": {"metrics": None, "margins": False},
}


def child(case: str, designs: int, repeats: int, spread: float) -> None:
    import resource

    import numpy as np

    import trackopt

    p = trackopt.Problem(PROBLEM)
    spec = p.optimisation()
    rng = np.random.default_rng(7)
    cols = {}
    for v in spec["variables"]:
        lo, hi = v["min"], v["max"]
        w = hi - lo
        if v["integer"]:
            past = 1 if spread > 0 else 0
            cols[v["name"]] = rng.integers(max(int(lo) - past, 1), int(hi) + 1 + past, designs).astype(float)
        else:
            cols[v["name"]] = rng.uniform(lo - spread * w, hi + spread * w, designs)
    kwargs = CASES[case]
    times = []
    filled = 0
    refused = 0
    if kwargs is not None:
        for _ in range(repeats):
            t = time.perf_counter()
            r = trackopt.evaluate_many(p, cols, slip=spec["objective"]["slip"], **kwargs)
            times.append(time.perf_counter() - t)
            filled = sum(1 for k, a in r.items() if a.dtype == np.float64)
            refused = int((~r.ok).sum())
            del r
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(json.dumps({"times": times, "peak_kib": peak_kib, "filled": filled, "refused": refused}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--spread", type=float, default=0.2, help="how far past the bounds, a fraction of each range")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        child(args.case, args.designs, args.repeats, args.spread)
        return
    rows = []
    for case in CASES:
        out = subprocess.run(
            [sys.executable, __file__, "--case", case, "--designs", str(args.designs), "--repeats", str(args.repeats),
             "--spread", str(args.spread)],
            capture_output=True, text=True, check=True,
        )
        rows.append((case, json.loads(out.stdout)))
    base = rows[0][1]["peak_kib"]
    print(f"| case ({args.designs:,} designs) | float64 arrays | best | median | peak RSS | peak − inputs only |")
    print("|---|---:|---:|---:|---:|---:|")
    for case, r in rows:
        t = r["times"]
        best = f"{min(t):.3f} s" if t else "–"
        median = f"{statistics.median(t):.3f} s" if t else "–"
        mib = r["peak_kib"] / 1024
        extra = f"{(r['peak_kib'] - base) / 1024:.0f} MiB" if t else "–"
        print(f"| {case} | {r['filled']} | {best} | {median} | {mib:.0f} MiB | {extra} |")
    refused = rows[1][1]["refused"]
    print(f"\n{refused:,} of the {args.designs:,} designs are refused by the model (NaN in every metric).")


if __name__ == "__main__":
    main()
