"""The adapters with the real pymoo and OpenMDAO."""

from __future__ import annotations

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.optimize import minimize

import trackopt
from conftest import REPO
from trackopt.openmdao import TrackComponent
from trackopt.pymoo import DesignProblem, IntegerRounding

BUILDABLE = REPO / "problems" / "sepang-buildable.json"


def within(v, lo, hi):
    """trackopt's feasibility test (tol::within_limits)."""
    scale = lambda x: abs(x) if abs(x) > 1e-12 else 1e-2  # noqa: E731
    return (lo is None or v >= lo - 1e-7 * scale(lo)) and (hi is None or v <= hi + 1e-7 * scale(hi))


def test_pymoo_ga_reaches_the_solve_within_half_a_percent():
    p = trackopt.Problem(BUILDABLE)
    best = trackopt.solve(p)["objective"]["value"]
    problem = DesignProblem(p)
    assert problem.names[-2:] == ["road_wheels", "sprocket_teeth"] and problem.integer.tolist()[-2:] == [True, True]
    result = minimize(problem, GA(pop_size=100, repair=IntegerRounding()), ("n_gen", 200), seed=1, verbose=False)
    assert result.X is not None, "the GA found no feasible design"
    design = problem.design(result.X)
    assert all(float(design[k]).is_integer() for k in ("road_wheels", "sprocket_teeth"))
    full = {**trackopt.evaluate(p)["design"], **design}
    full.pop("sprocket_pitch_diameter_m")
    perf = trackopt.evaluate(p, design=full, slip=0.1)["performance"]
    # Feasible by trackopt's own test, and F is the negated objective of that design.
    for c in p.optimisation()["constraints"]:
        assert within(perf[c["metric"]], c["min"], c["max"]), c
    assert -result.F[0] == perf["tractive_efficiency"]
    assert perf["tractive_efficiency"] >= best * (1 - 0.005), (perf["tractive_efficiency"], best)
    assert perf["tractive_efficiency"] <= best * (1 + 1e-9)


def test_pymoo_g_rows_are_the_limits():
    p = trackopt.Problem(BUILDABLE)
    problem = DesignProblem(p)
    x = np.array([[0.19, 2.2, 0.06, 0.6, 0.26, 0.135, 0.4, 5, 13], [0.0, 1.8, 0.05, 0.5, 0.2, 0.1, 0.3, 6, 12]])
    out = problem.evaluate(x, return_as_dictionary=True)
    assert out["G"].shape == (2, 9) and out["F"].shape == (2, 1)
    for i in range(2):
        perf = trackopt.evaluate(p, design={**trackopt.evaluate(p)["design"], **problem.design(x[i]),
                                            "sprocket_pitch_diameter_m": None})["performance"]
        feasible = all(within(perf[c["metric"]], c["min"], c["max"]) for c in p.optimisation()["constraints"])
        assert (out["G"][i] <= 0).all() == feasible
        assert out["F"][i, 0] == -perf["tractive_efficiency"]


def openmdao_model(inputs=None, outputs=None):
    prob = om.Problem(reports=False)
    comp = TrackComponent(problem=BUILDABLE, inputs=inputs, outputs=outputs)
    prob.model.add_subsystem("track", comp, promotes=["*"])
    prob.setup()
    return prob


def test_openmdao_outputs_equal_evaluate():
    prob = openmdao_model()
    prob.set_val("track_width_m", 0.35)
    prob.set_val("contact_length_m", 2.1)
    prob.set_val("road_wheels", 6)
    prob.set_val("sprocket_teeth", 13)
    prob.run_model()
    p = trackopt.Problem(BUILDABLE)
    design = {**trackopt.evaluate(p)["design"], "track_width_m": 0.35, "contact_length_m": 2.1, "road_wheels": 6,
              "sprocket_teeth": 13, "sprocket_pitch_diameter_m": None}
    perf = trackopt.evaluate(p, design=design)["performance"]
    for c in ["tractive_efficiency"] + [c["metric"] for c in p.optimisation()["constraints"]]:
        assert prob.get_val(c)[0] == perf[c], c
    # Units from the metric table and the field names: OpenMDAO converts them.
    assert prob.get_val("max_sinkage_m", units="mm")[0] == pytest.approx(1000 * perf["max_sinkage_m"], rel=1e-14)
    prob.set_val("track_width_m", 35.0, units="cm")
    assert prob.get_val("track_width_m")[0] == pytest.approx(0.35, rel=1e-15)


def test_openmdao_check_partials_passes():
    prob = openmdao_model(
        inputs=["track_width_m", "contact_length_m", "grouser_height_m", "cg_offset_m", "weight_kn"],
        outputs=["tractive_efficiency", "max_sinkage_m", "drawbar_pull_kn", "sprocket_torque_knm"],
    )
    prob.run_model()
    data = prob.check_partials(method="fd", form="central", out_stream=None)
    assert_check_partials(data, atol=1e-6, rtol=1e-5)


def test_openmdao_refused_design_is_an_analysis_error():
    prob = openmdao_model(inputs=["sprocket_pitch_diameter_m"], outputs=["tractive_efficiency"])
    prob.set_val("sprocket_pitch_diameter_m", 0.12)
    with pytest.raises(om.AnalysisError, match="sprocket is buried"):
        prob.run_model()
