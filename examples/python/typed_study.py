"""A typed study with the Python package, checked by `mypy --strict` (python/tests/test_stubs.py):
the bundled problems, a grid of designs through evaluate_many, its feasible region and margins,
and the best feasible grid point against the solve.

    python examples/python/typed_study.py [FOLDER]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import numpy.typing as npt

import trackopt
from trackopt import ManyResult


def grid(spec: trackopt._native.Optimisation, points: int) -> Dict[str, npt.NDArray[np.float64]]:
    """Track width × contact length over their bounds, as a meshgrid pair."""
    bounds = {v["name"]: (v["min"], v["max"]) for v in spec["variables"]}
    b_lo, b_hi = bounds["track_width_m"]
    l_lo, l_hi = bounds["contact_length_m"]
    B, L = np.meshgrid(np.linspace(b_lo, b_hi, points), np.linspace(l_lo, l_hi, points))
    return {"track_width_m": B, "contact_length_m": L}


def best_feasible(r: ManyResult, metric: str) -> Optional[float]:
    """The largest value of `metric` where every limit holds, or None when none does."""
    values: npt.NDArray[np.float64] = np.where(r.feasible, r[metric], np.nan)
    return None if not r.feasible.any() else float(np.nanmax(values))


def main(folder: Path) -> None:
    names: List[str] = trackopt.problems()
    paths: Dict[str, Path] = trackopt.init(folder)
    p = trackopt.Problem(paths["sepang-buildable"])
    spec = p.optimisation()
    objective: str = spec["objective"]["metric"]
    limits = [c["metric"] for c in spec["constraints"]]
    r = trackopt.evaluate_many(p, grid(spec, 21), metrics=[objective], slip=spec["objective"]["slip"])
    shape: tuple[int, ...] = r.shape
    worst: Dict[str, float] = {m: float(np.nanmin(a)) for m, a in r.margins.items()}
    refused: int = int((~r.ok).sum())
    best = trackopt.solve(p)
    print(f"{len(names)} bundled problems; grid {shape}, {refused} refused, {r.feasible.mean():.0%} feasible")
    print(f"limits {limits}; worst margins {worst}")
    print(f"best feasible grid point {best_feasible(r, objective)}, solve {best['objective']['value']}")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tmp))
