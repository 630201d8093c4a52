"""Benchmark (by hand; not a test): trackopt.evaluate_many over 10^6 designs against the same
designs through trackopt.evaluate in a Python loop. Prints a Markdown table for results/bench.md.

    python python/bench/bench_evaluate_many.py [--designs 1000000] [--loop 1000000] [--repeats 5]

The designs are drawn uniformly over sepang-buildable's variables (seed 1), integers included, at
the objective's slip; the model refuses some of them (they count: each gets its NaNs and its
reason). evaluate_many's time is the whole call: the dict of columns in, NumPy arrays out.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

import trackopt

PROBLEM = Path(__file__).resolve().parents[2] / "problems" / "sepang-buildable.json"


def designs(p: trackopt.Problem, n: int) -> dict:
    rng = np.random.default_rng(1)
    cols = {}
    for v in p.optimisation()["variables"]:
        if v["integer"]:
            cols[v["name"]] = rng.integers(v["min"], v["max"] + 1, n).astype(float)
        else:
            cols[v["name"]] = rng.uniform(v["min"], v["max"], n)
    return cols


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=1_000_000)
    ap.add_argument("--loop", type=int, default=1_000_000, help="designs through the Python loop")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    p = trackopt.Problem(PROBLEM)
    slip = p.optimisation()["objective"]["slip"]
    cols = designs(p, args.designs)
    times = []
    cpu = []
    for _ in range(args.repeats):
        c = time.process_time()
        t = time.perf_counter()
        r = trackopt.evaluate_many(p, cols, slip=slip)
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
        del r  # freed outside the timed call, as a caller's next assignment would
    r = trackopt.evaluate_many(p, cols, slip=slip)
    refused = int((~r["ok"]).sum())

    base = trackopt.evaluate(p)["design"]
    base.pop("sprocket_pitch_diameter_m")
    n_loop = max(min(args.loop, args.designs), 0)
    rows = [
        {**base, **{k: (int(v[i]) if k in ("road_wheels", "sprocket_teeth") else float(v[i])) for k, v in cols.items()}}
        for i in range(n_loop)
    ]
    t = time.perf_counter()
    loop_refused = 0
    for d in rows:
        try:
            trackopt.evaluate(p, design=d, slip=slip)
        except trackopt.ProblemError:
            loop_refused += 1
    loop = max(time.perf_counter() - t, 1e-12)

    best, median = min(times), statistics.median(times)
    load = os.getloadavg()
    print(f"load average at the end: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; cores: {os.cpu_count()}")
    print()
    print("| measurement | designs | time | designs per second |")
    print("|---|---:|---:|---:|")
    print(f"| `evaluate_many`, best of {args.repeats} | {args.designs:,} ({refused:,} refused) | {best:.3f} s "
          f"| {args.designs / best:,.0f} |")
    print(f"| `evaluate_many`, median of {args.repeats} | {args.designs:,} | {median:.3f} s "
          f"| {args.designs / median:,.0f} |")
    c = statistics.median(cpu)
    print(f"| `evaluate_many`, CPU time of all threads, median of {args.repeats} | {args.designs:,} | {c:.3f} s "
          f"| {args.designs / c:,.0f} per CPU-second |")
    if n_loop:
        print(f"| `evaluate` in a Python loop | {n_loop:,} ({loop_refused:,} refused) | {loop:.2f} s "
              f"| {n_loop / loop:,.0f} |")
        print()
        print(f"evaluate_many (median) is {(args.designs / median) / (n_loop / loop):,.0f}x the loop per design.")


if __name__ == "__main__":
    main()
