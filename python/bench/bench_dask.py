"""Benchmark (by hand; not a test): trackopt.dask.p_go on a LocalCluster of 2 worker processes
against one process (trackopt.p_go on the whole array). Prints a Markdown table for
results/bench.md.

    python python/bench/bench_dask.py [--cells 4000000] [--samples 64] [--chunk 500] [--repeats 2]

The raster is square (side sqrt(cells)), m_m's mean across it from 5 to 45 kN/m^3 and its SD 9,
k_p from 150 to 300 kPa/m; sepang-buildable's design. The two runs alternate (one process, then
Dask, repeated) so a change of the machine's load falls on both. Each worker process has one Dask
thread and RAYON_NUM_THREADS=1 (one native thread); the one process uses all cores through rayon.
The cluster is started (and the problem shipped once) before the timing; the Dask time is
``client.compute(...).result()``: graph, scheduling, the blocks, and the result gathered back.
CPU seconds are the process's (one process) or the workers' plus this client's (Dask).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
PROBLEM = REPO / "problems" / "sepang-buildable.json"
DESIGN = REPO / "results" / "sepang-buildable" / "result.json"


def fields(side: int) -> dict:
    rows, cols = np.mgrid[0:side, 0:side]
    return {
        "mat_stiffness_kn_m3": 5.0 + 40.0 * cols / side,
        "mat_stiffness_kn_m3_sd": np.full((side, side), 9.0),
        "peat_stiffness_kn_m3": 150.0 + 150.0 * rows / side,
    }


def _cpu() -> float:
    t = os.times()
    return t.user + t.system


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=4_000_000)
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--chunk", type=int, default=500)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()

    import xarray as xr
    from distributed import Client, LocalCluster

    import trackopt
    import trackopt.dask

    side = int(round(args.cells**0.5))
    f = fields(side)
    ds = xr.Dataset({k: (("y", "x"), v) for k, v in f.items()}).chunk({"y": args.chunk, "x": args.chunk})
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           env={"RAYON_NUM_THREADS": "1"})
    client = Client(cluster)
    # Warm: ship the problem and build it on both workers; import everything.
    client.compute(trackopt.dask.p_go(PROBLEM, DESIGN, ds.isel(x=slice(0, 4), y=slice(0, 4)), samples=1)).result()
    client.run(lambda: __import__("trackopt.dask"))
    one, dsk, one_cpu, dsk_cpu = [], [], [], []
    for _ in range(args.repeats):
        c0, t0 = _cpu(), time.perf_counter()
        ref = trackopt.p_go(PROBLEM, DESIGN, f, samples=args.samples)
        one.append(time.perf_counter() - t0)
        one_cpu.append(_cpu() - c0)
        w0 = sum(client.run(_cpu).values())
        c0, t0 = _cpu(), time.perf_counter()
        got = client.compute(trackopt.dask.p_go(PROBLEM, DESIGN, ds, samples=args.samples)).result().values
        dsk.append(time.perf_counter() - t0)
        dsk_cpu.append(sum(client.run(_cpu).values()) - w0 + _cpu() - c0)
        assert np.array_equal(np.nan_to_num(got, nan=-1.0), np.nan_to_num(ref, nan=-1.0)), "results differ"
    client.close()
    cluster.close()
    blocks = (-(-side // args.chunk)) ** 2
    n = side * side * args.samples
    print(f"{side} x {side} = {side * side} cells x {args.samples} draws ({n:.3g} cell-draws), "
          f"{blocks} blocks of {args.chunk} x {args.chunk}; load average {os.getloadavg()[0]:.1f} "
          f"on {os.cpu_count()} cores")
    print()
    print("| run | wall s (each) | CPU s (each) | CPU ns per cell-draw (best) |")
    print("|---|---|---|---|")
    for name, w, c in (("one process (trackopt.p_go)", one, one_cpu), ("Dask, LocalCluster 2 processes", dsk, dsk_cpu)):
        print(f"| {name} | {', '.join(f'{x:.1f}' for x in w)} | {', '.join(f'{x:.1f}' for x in c)} "
              f"| {min(c) / n * 1e9:.0f} |")
    print()
    print(f"Dask overhead: wall {min(dsk) / min(one) - 1:+.1%} (best against best), "
          f"CPU {min(dsk_cpu) / min(one_cpu) - 1:+.1%}")


if __name__ == "__main__":
    main()
