"""evaluate_many against evaluate, design by design, bit for bit; its refusals and errors."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest

import trackopt
from conftest import REPO

BUILDABLE = REPO / "problems" / "sepang-buildable.json"


def random_designs(p, n, seed):
    """n designs over the problem's variables, 20 % past their bounds (so that some are refused)."""
    rng = np.random.default_rng(seed)
    cols = {}
    for v in p.optimisation()["variables"]:
        lo, hi = v["min"], v["max"]
        width = hi - lo
        if v["integer"]:
            cols[v["name"]] = rng.integers(max(int(lo) - 2, 1), int(hi) + 3, n).astype(float)
        else:
            cols[v["name"]] = rng.uniform(lo - 0.2 * width, hi + 0.2 * width, n)
    cols["weight_kn"] = rng.uniform(10.0, 40.0, n)
    return cols


def same(a, b):
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


def test_a_thousand_random_designs_bit_for_bit():
    p = trackopt.Problem(BUILDABLE)
    n = 1000
    cols = random_designs(p, n, seed=21)
    slips = np.random.default_rng(5).uniform(0.02, 0.6, n)
    r = trackopt.evaluate_many(p, cols, slip=slips)
    base = trackopt.evaluate(p)["design"]
    names = [m["name"] for m in trackopt.metrics()]
    limits = [c["metric"] for c in p.optimisation()["constraints"]]
    assert set(r) == set(names) | {"ok", "reason", "feasible"} | {f"margin_{m}" for m in limits}
    assert r["ok"].dtype == bool and all(r[m].dtype == np.float64 and r[m].shape == (n,) for m in names)
    refused = 0
    for i in range(n):
        design = dict(base)
        for k, v in cols.items():
            design[k] = int(v[i]) if k in ("road_wheels", "sprocket_teeth") else float(v[i])
        design.pop("sprocket_pitch_diameter_m")  # given by its teeth here
        if r["ok"][i]:
            perf = trackopt.evaluate(p, design=design, slip=float(slips[i]))["performance"]
            # An optional metric that evaluate leaves out is, in evaluate_many, what the metric
            # table gives for it: NaN for steerability_margin without a tread, 0 for
            # slip_resistance_kn without the `linear` variant.
            absent = {"steerability_margin": float("nan"), "slip_resistance_kn": 0.0}
            for m in names:
                # Bit for bit: the same f64.
                assert same(float(r[m][i]), perf[m] if m in perf else absent[m]), (i, m)
            assert r["reason"][i] == ""
        else:
            refused += 1
            with pytest.raises(trackopt.ProblemError) as e:
                trackopt.evaluate(p, design=design, slip=float(slips[i]))
            assert r["reason"][i] and r["reason"][i] in str(e.value), i
            assert all(math.isnan(r[m][i]) for m in names)
    # Both kinds are exercised.
    assert 50 < refused < 950, refused


def test_fields_not_given_come_from_the_problem_and_one_slip_for_all():
    p = trackopt.Problem(BUILDABLE)
    one = trackopt.evaluate(p, slip=0.2)["performance"]
    r = trackopt.evaluate_many(p, {"track_width_m": [0.3, 0.3]}, slip=0.2)
    assert r["ok"].all()
    assert all(r[m][1] == v for m, v in one.items())
    # No field: the one design of the base, a 0-d result (NumPy's broadcast of nothing).
    r = trackopt.evaluate_many(p, {})
    assert r.shape == () and r["tractive_efficiency"].tolist() == trackopt.evaluate(p)["performance"]["tractive_efficiency"]


def test_a_mapping_like_a_dataframe_works():
    class Frame(Mapping):
        """The part of a pandas DataFrame evaluate_many uses: columns by name, `items()`."""

        def __init__(self, data):
            self._data = data

        def __getitem__(self, k):
            return self._data[k]

        def __iter__(self):
            return iter(self._data)

        def __len__(self):
            return len(self._data)

    p = trackopt.Problem(BUILDABLE)
    data = {"track_width_m": np.array([0.25, 0.35]), "road_wheels": [5, 6]}
    a = trackopt.evaluate_many(p, Frame(data))
    b = trackopt.evaluate_many(p, data)
    assert all(np.array_equal(a[m], b[m]) for m in ("tractive_efficiency", "max_sinkage_m"))


def test_a_refused_design_is_not_an_exception():
    p = trackopt.Problem(BUILDABLE)
    r = trackopt.evaluate_many(
        p, {"sprocket_pitch_diameter_m": [0.4, 0.12, 0.4, 0.4], "road_wheels": [7, 7, 4.5, 0]}
    )
    assert r["ok"].tolist() == [True, False, False, False]
    assert "sprocket is buried" in r["reason"][1]
    assert r["reason"][2] == "design.road_wheels = 4.5 is not a whole number in the allowed range [1, 50]"
    assert r["reason"][3] == "design.road_wheels = 0 is outside the allowed range [1, 50]"
    assert math.isnan(r["thrust_kn"][1]) and r["thrust_kn"][0] > 0


@pytest.mark.parametrize(
    "designs, slip, needle",
    [
        ({"track_widht_m": [0.3]}, None, "unknown design field `track_widht_m`; did you mean `track_width_m`? valid fields: weight_kn"),
        ({"track_width_m": [0.3, 0.4, 0.5], "road_wheels": [5, 6]}, None, "do not broadcast"),
        ({"sprocket_teeth": [12], "sprocket_pitch_diameter_m": [0.4]}, None, "not both"),
        ({"track_width_m": [0.3]}, 1.5, "slip: operating.slip = 1.5 is outside the allowed range (0, 1)"),
        ({"track_width_m": [0.3, 0.4]}, [0.1, 0.2, 0.3], "slip: the shapes of the designs and the slip do not broadcast"),
    ],
)
def test_bad_arguments_raise_problem_error(designs, slip, needle):
    p = trackopt.Problem(BUILDABLE)
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate_many(p, designs, slip=slip)
    assert needle in str(e.value)
    assert isinstance(e.value, ValueError) and e.value.exit_code == 2


def test_a_bad_slip_in_an_array_refuses_that_design_only():
    p = trackopt.Problem(BUILDABLE)
    r = trackopt.evaluate_many(p, {"track_width_m": [0.3, 0.3]}, slip=[0.1, 1.0])
    assert r["ok"].tolist() == [True, False]
    assert r["reason"][1] == "operating.slip = 1 is outside the allowed range (0, 1)"
