"""`trackopt.go_map`: the go/no-go map of `trackopt map`, through the library's `trackopt::map`."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import trackopt
from conftest import REPO, cli_json

TABLE6 = str(REPO / "problems" / "sepang-table6.json")
ESTATE = str(REPO / "data" / "sepang-plantation.geojson")


def test_the_grid_is_the_cli_json() -> None:
    got = trackopt.go_map(TABLE6, "weight_kn=10:30:5", "cohesion_kpa=0.5:3:4")
    want = cli_json("map", TABLE6, "--x", "weight_kn=10:30:5", "--y", "cohesion_kpa=0.5:3:4")
    assert got == want
    assert re.fullmatch(r"1\.\d+", got["schema_version"]), got["schema_version"]
    assert len(got["cells"]) == 5 * 4
    assert [a["field"] for a in (got["x"], got["y"])] == ["weight_kn", "cohesion_kpa"]


def test_units_get_p_go_on_seeded_draws_as_the_cli_does() -> None:
    got = trackopt.go_map(TABLE6, units=Path(ESTATE), samples=256, seed=3)
    want = cli_json("map", TABLE6, "--units", ESTATE, "--samples", "256", "--seed", "3")
    assert got == want
    assert len(got["units"]) == 16
    assert all(0.0 <= u["p_go"] <= 1.0 for u in got["units"])
    assert got["samples"] == 256 and got["seed"] == 3


def test_a_design_given_is_the_design_mapped() -> None:
    design = {k: v for k, v in trackopt.evaluate(TABLE6)["design"].items()}
    design["track_width_m"] = 0.5
    wide = trackopt.go_map(TABLE6, "weight_kn=10:30:3", "cohesion_kpa=0.5:3:3", design=design)
    narrow = trackopt.go_map(TABLE6, "weight_kn=10:30:3", "cohesion_kpa=0.5:3:3")
    assert wide["design"]["track_width_m"] == 0.5
    # A wider track sinks less: at least as many GO cells.
    assert sum(c["go"] for c in wide["cells"]) >= sum(c["go"] for c in narrow["cells"])


@pytest.mark.parametrize(
    "kwargs, field, needle",
    [
        ({"x": "moisture=0:1:3"}, "x", "unknown field `moisture`"),
        ({"y": "cohesion_kpa=3:1:5"}, "y", "MIN = 3 must be below MAX = 1"),
        ({"x": "cohesion_kpa", "y": "cohesion_kpa"}, "y", "is the field of `x` too"),
        ({"units": ESTATE, "samples": 0}, "samples", "samples = 0: is outside the allowed range [1, 1048576]"),
        ({"confidence": 1.5}, "confidence", "confidence = 1.5: is outside the allowed range (0, 1]"),
        ({"unit_field": "block"}, "unit_field", "describes a `units` file; give one"),
    ],
)
def test_bad_arguments_are_named_in_python_s_terms(kwargs: dict, field: str, needle: str) -> None:
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.go_map(TABLE6, **kwargs)
    assert needle in str(e.value), str(e.value)
    assert e.value.field == field
    assert "--" not in str(e.value), "no command-line flag is named to a Python caller"
