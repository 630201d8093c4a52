"""A design study of sepang-buildable with the Python package (`pip install .` first).

Solves the problem, maps the tractive efficiency eta over track width x contact length with
evaluate_many (every other variable at the optimum), marks where the problem's limits hold, and
draws the map with the optimum when matplotlib is installed:

    python examples/python/design_study.py [--out design_study.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import trackopt

PROBLEM = Path(__file__).resolve().parents[2] / "problems" / "sepang-buildable.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="design_study.png", help="the figure (needs matplotlib)")
    args = parser.parse_args()

    p = trackopt.Problem(PROBLEM)
    spec = p.optimisation()
    s = trackopt.solve(p)
    d = s["design"]
    print(f"solve: {s['status']}, eta {s['objective']['value']:.4f} at B = {d['track_width_m']:.3f} m, "
          f"L = {d['contact_length_m']:.3f} m, {d['road_wheels']} road wheels, {d.get('sprocket_teeth')} teeth")

    # The map: B x L over their bounds, every other variable at the optimum.
    bounds = {v["name"]: (v["min"], v["max"]) for v in spec["variables"]}
    widths = np.linspace(*bounds["track_width_m"], 81)
    lengths = np.linspace(*bounds["contact_length_m"], 91)
    B, L = np.meshgrid(widths, lengths)
    # The meshgrid as it is (evaluate_many broadcasts), every other field from the optimum and
    # at its slip (base=s), only the metrics drawn; `feasible` is the solver's own test of the limits.
    r = trackopt.evaluate_many(p, {"track_width_m": B, "contact_length_m": L},
                               metrics=["tractive_efficiency", "max_sinkage_m"], base=s)
    eta = r["tractive_efficiency"]
    keeps = r.feasible
    print(f"map: {B.size} designs (B x L, the rest at the optimum), {int((~r['ok']).sum())} refused by the model, "
          f"{int(keeps.sum())} keep every limit")
    if keeps.any():
        k = np.unravel_index(np.where(keeps, eta, -np.inf).argmax(), eta.shape)
        print(f"best on the grid within the limits: eta {eta[k]:.4f} at B = {B[k]:.3f} m, L = {L[k]:.3f} m")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    cs = ax.contourf(B, L, eta, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="tractive efficiency η")
    if keeps.any() and not keeps.all():
        ax.contour(B, L, keeps.astype(float), levels=[0.5], colors="white", linewidths=1.5)
    sinkage = r["max_sinkage_m"]
    limit = next((c["max"] for c in spec["constraints"] if c["metric"] == "max_sinkage_m"), None)
    if limit is not None:
        cl = ax.contour(B, L, sinkage, levels=[limit], colors="red", linestyles="dashed")
        ax.clabel(cl, fmt={limit: f"max sinkage {limit} m"})
    ax.plot(d["track_width_m"], d["contact_length_m"], "r*", markersize=16, clip_on=False, zorder=5, label="optimum")
    ax.set_xlabel("track width B, m")
    ax.set_ylabel("contact length L, m")
    ax.set_title(f"{p.name}: η at slip {spec['objective']['slip']}, other variables at the optimum")
    ax.legend(loc="lower right")
    fig.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
