"""trackopt.openmdao: TrackComponent's declared options, and problem(p), the whole om.Problem of a
problem file (issue 34)."""

from __future__ import annotations

import openmdao.api as om
import pytest

import trackopt
from conftest import REPO
from trackopt.openmdao import TrackComponent, problem

BUILDABLE = REPO / "problems" / "sepang-buildable.json"


def test_the_options_are_declared():
    comp = TrackComponent()
    declared = comp.options._dict
    assert {"problem", "inputs", "outputs", "slip"} <= set(declared)
    assert declared["inputs"]["val"] is None and declared["slip"]["val"] is None
    with pytest.raises(TypeError):
        TrackComponent(problem=3)
    with pytest.raises(TypeError):
        TrackComponent(problem=BUILDABLE, slip="fast")


def test_options_set_after_construction_take_effect():
    comp = TrackComponent()
    comp.options["problem"] = str(BUILDABLE)
    comp.options["inputs"] = ["weight_kn"]
    comp.options["outputs"] = ["ground_pressure_kpa"]
    comp.options["slip"] = 0.2
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("t", comp, promotes=["*"])
    prob.setup()
    prob.set_val("weight_kn", 25.0)
    prob.run_model()
    p = trackopt.Problem(BUILDABLE)
    d = {**trackopt.evaluate(p)["design"], "weight_kn": 25.0}
    assert prob.get_val("ground_pressure_kpa")[0] == trackopt.evaluate(p, design=d, slip=0.2)["performance"][
        "ground_pressure_kpa"]


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"inputs": ["track_widht_m"]}, "inputs: unknown design field `track_widht_m`; did you mean `track_width_m`?"),
        ({"outputs": ["max_sinkage"]}, "outputs: unknown metric `max_sinkage`; did you mean `max_sinkage_m`?"),
    ],
)
def test_unknown_names_are_refused_at_setup(kwargs, needle):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("t", TrackComponent(problem=BUILDABLE, **kwargs))
    with pytest.raises(trackopt.ProblemError) as e:
        prob.setup()
    assert needle in str(e.value)


def test_problem_declares_the_problem_files_optimisation():
    p = trackopt.Problem(BUILDABLE)
    spec = p.optimisation()
    prob = problem(p)
    prob.final_setup()
    dvs = prob.model.get_design_vars()
    continuous = [v for v in spec["variables"] if not v["integer"]]
    assert sorted(dvs) == sorted(v["name"] for v in continuous)
    for v in continuous:
        assert dvs[v["name"]]["lower"] == v["min"] and dvs[v["name"]]["upper"] == v["max"]
    cons = prob.model.get_constraints()
    assert sorted(cons) == sorted(c["metric"] for c in spec["constraints"])
    for c in spec["constraints"]:
        # OpenMDAO marks a side without a bound as None or ∓1e30.
        lower, upper = cons[c["metric"]]["lower"], cons[c["metric"]]["upper"]
        assert lower == c["min"] if c["min"] is not None else lower in (None, -1e30)
        assert upper == c["max"] if c["max"] is not None else upper in (None, 1e30)
    objs = prob.model.get_objectives()
    assert list(objs) == ["tractive_efficiency"] and objs["tractive_efficiency"]["scaler"] == -1.0


def test_problem_runs_to_the_solve_at_its_integers():
    p = trackopt.Problem(BUILDABLE)
    best = trackopt.solve(p)
    d = best["design"]
    prob = problem(p, integers={"road_wheels": d["road_wheels"], "sprocket_teeth": d["sprocket_teeth"]})
    prob.run_driver()
    eta = float(prob.get_val("tractive_efficiency")[0])
    assert eta >= best["objective"]["value"] * (1 - 1e-3)
    # Its point keeps every limit as trackopt judges it.
    design = {**trackopt.evaluate(p)["design"], "road_wheels": d["road_wheels"], "sprocket_teeth": d["sprocket_teeth"]}
    design.pop("sprocket_pitch_diameter_m")
    for v in p.optimisation()["variables"]:
        if not v["integer"]:
            design[v["name"]] = float(prob.get_val(v["name"])[0])
    r = trackopt.evaluate_many(p, {}, base=design, slip=p.optimisation()["objective"]["slip"])
    assert bool(r.feasible) and r["tractive_efficiency"] == eta


def test_problem_refusals():
    with pytest.raises(trackopt.ProblemError, match="integers: `weight_kn` is not an integer variable"):
        problem(BUILDABLE, integers={"weight_kn": 3})
    with pytest.raises(trackopt.ProblemError, match="reliability"):
        problem(REPO / "problems" / "sepang-robust.json")
