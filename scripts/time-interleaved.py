#!/usr/bin/env python3
"""Whole-process timing of several binaries on the same arguments, interleaved run by run
(A, B, A, B, …), so that a drift of the machine's speed hits each alike (results/bench.md):
    python3 scripts/time-interleaved.py N ARGS... -- BIN_A BIN_B ...
For each binary: the median wall time (fork to exit), the lower quartile, and the median CPU time
(user + system of the process and its threads, from wait4), over N runs. Output and errors of the
commands are discarded; a non-zero exit (other than 3, `infeasible`) stops the run."""
import os
import statistics
import subprocess
import sys
import time


def main():
    if "--" not in sys.argv[2:]:
        sys.exit(__doc__)
    n = int(sys.argv[1])
    cut = sys.argv.index("--")
    args, bins = sys.argv[2:cut], sys.argv[cut + 1 :]
    wall = {b: [] for b in bins}
    cpu = {b: [] for b in bins}
    for _ in range(n):
        for b in bins:
            t = time.perf_counter()
            p = subprocess.Popen([b] + args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            _, status, usage = os.wait4(p.pid, 0)
            wall[b].append(time.perf_counter() - t)
            cpu[b].append(usage.ru_utime + usage.ru_stime)
            code = os.waitstatus_to_exitcode(status)
            if code not in (0, 3):
                sys.exit(f"{b} {' '.join(args)}: exit {code}")
    for b in bins:
        w = sorted(wall[b])
        print(
            f"wall median {statistics.median(w) * 1e3:.1f} ms, lower quartile {w[len(w) // 4] * 1e3:.1f} ms, "
            f"CPU median {statistics.median(cpu[b]) * 1e3:.1f} ms, n = {n}: {b} {' '.join(args)}"
        )


if __name__ == "__main__":
    main()
