"""Hardening round 4 (issue 35), the Python points: a row cap on evaluate_many, NumPy scalars in
a problem dict, NaN named by its field, seeds out of range, the field of an unknown design field,
and 2-D slip arrays."""

from __future__ import annotations

import json

import numpy as np
import pytest

import trackopt
from conftest import REPO

TABLE6 = json.loads((REPO / "problems" / "sepang-table6.json").read_text())
MAX_TE = REPO / "problems" / "sepang-max-te.json"


def copy(v):
    return json.loads(json.dumps(v))


# (2) More rows than one call takes: a clear ProblemError (a ValueError), before any allocation.
def test_evaluate_many_caps_the_rows():
    n = 2_000_001
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate_many(TABLE6, {"weight_kn": np.full(n, 19.62)})
    assert isinstance(e.value, ValueError)
    assert e.value.field == "designs"
    assert str(e.value) == (
        "designs: 2000001 designs is more than the 2000000 one call takes; "
        "evaluate them in chunks of at most 2000000"
    )
    # At the cap's edge a small call still works as before.
    r = trackopt.evaluate_many(TABLE6, {"weight_kn": np.array([19.62, 20.0])})
    assert r["ok"].tolist() == [True, True]


# (9) NumPy scalars and arrays in a problem dict are the numbers they hold.
def test_numpy_scalars_in_a_problem_dict():
    plain = trackopt.evaluate(TABLE6)
    v = copy(TABLE6)
    v["design"]["road_wheels"] = np.int64(v["design"]["road_wheels"])
    v["design"]["weight_kn"] = np.float64(v["design"]["weight_kn"])
    v["design"]["track_width_m"] = np.array(v["design"]["track_width_m"])
    v["operating"]["slip"] = np.float64(v["operating"]["slip"])
    assert trackopt.evaluate(trackopt.Problem(v)) == plain
    # An object JSON cannot hold is a TypeError naming its type.
    v["design"]["weight_kn"] = object()
    with pytest.raises(TypeError, match="an object of type object cannot be part of a problem"):
        trackopt.Problem(v)


# (9) NaN (a float or a NumPy float) names its field, not "expected value".
@pytest.mark.parametrize("nan", [float("nan"), np.float64("nan"), float("inf")])
def test_nan_names_the_field(nan):
    v = copy(TABLE6)
    v["design"]["weight_kn"] = nan
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.Problem(v)
    assert e.value.field == "design.weight_kn"
    shown = "NaN" if np.isnan(nan) else "inf"
    assert str(e.value) == (
        f"<value>: design.weight_kn = {shown} is not a finite number; give a number (JSON has no NaN or infinity)"
    )
    # Inside a list too, and in a design dict.
    d = trackopt.evaluate(TABLE6)["design"]
    d["tread_m"] = float("nan")
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate(TABLE6, design=d)
    assert e.value.field == "tread_m"
    assert str(e.value).startswith("<design>: tread_m = NaN is not a finite number")


# (9) seed=-1 (or past 2**64 - 1) is a ValueError naming seed and the range; numpy ints work.
@pytest.mark.parametrize("seed", [-1, 2**64, 2**200])
def test_seeds_out_of_range(seed):
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.solve(MAX_TE, seed=seed)
    assert isinstance(e.value, ValueError)
    assert e.value.field == "seed"
    shown = {-1: "-1", 2**64: "1.8446744073709552e19"}.get(seed, "1.6069380442589903e60")
    assert str(e.value) == f"seed = {shown} is outside the allowed range [0, 2^64 - 1]"
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.sensitivity(MAX_TE, samples=64, seed=seed)
    assert e.value.field == "seed"
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.sensitivity(MAX_TE, samples=-64)
    assert e.value.field == "samples"


def test_numpy_seeds_and_wrong_types():
    assert trackopt.solve(MAX_TE, seed=np.int64(3)) == trackopt.solve(MAX_TE, seed=3)
    for bad in [1.5, "3", True]:
        with pytest.raises(TypeError, match="seed= takes a whole number"):
            trackopt.solve(MAX_TE, seed=bad)


# (9) An unknown design field carries its field.
def test_unknown_design_fields_carry_their_field():
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.evaluate_many(TABLE6, {"wieght_kn": [19.62]})
    assert e.value.field == "designs.wieght_kn"
    v = copy(TABLE6)
    v["design"]["wieght_kn"] = 19.62
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.Problem(v)
    assert e.value.field is not None and e.value.field.startswith("design")
    assert "wieght_kn" in str(e.value)


# (9) A 2-D slip array broadcasts against the designs as NumPy does (issue 34), never flattened;
# shapes that do not broadcast are refused naming slip.
def test_a_2d_slip_array_broadcasts():
    r = trackopt.evaluate_many(TABLE6, {"weight_kn": [19.62, 20.0]}, slip=np.array([[0.1], [0.2]]))
    assert r["ok"].shape == (2, 2) and r["slip"].tolist() == [[0.1, 0.1], [0.2, 0.2]]
    with pytest.raises(ValueError) as e:
        trackopt.evaluate_many(TABLE6, {"weight_kn": [19.62, 20.0]}, slip=np.array([0.1, 0.2, 0.3]))
    assert e.value.field == "slip"
    assert "do not broadcast" in str(e.value)
    ok = trackopt.evaluate_many(TABLE6, {"weight_kn": [19.62, 20.0]}, slip=np.array([0.1, 0.2]))
    assert ok["ok"].tolist() == [True, True]
