"""Issue 34, item 4: evaluate_many in NumPy's terms (the (n, k) form, metrics=, broadcasting,
base=, feasible and margins, the refusals), the bundled problems, the errors in Python's terms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import trackopt
from conftest import REPO

BUILDABLE = REPO / "problems" / "sepang-buildable.json"


@pytest.fixture(scope="module")
def p():
    return trackopt.Problem(BUILDABLE)


def within(v, lo, hi):
    """trackopt's feasibility test (tol::within_limits), written out independently."""
    scale = lambda x: abs(x) if abs(x) > 1e-12 else 1e-2  # noqa: E731
    return (lo is None or v >= lo - 1e-7 * scale(lo)) and (hi is None or v <= hi + 1e-7 * scale(hi))


def test_an_n_by_k_array_with_names_is_the_mapping_form(p):
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(0.15, 0.45, 50), rng.uniform(1.5, 2.5, 50), rng.integers(4, 8, 50)])
    names = ["track_width_m", "contact_length_m", "road_wheels"]
    a = trackopt.evaluate_many(p, X, names=names)
    b = trackopt.evaluate_many(p, {n: X[:, k] for k, n in enumerate(names)})
    assert a.keys() == b.keys() and a.shape == (50,)
    for k in a:
        assert np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f"), k
    # (a, b, k): an (a, b) result.
    c = trackopt.evaluate_many(p, X.reshape(5, 10, 3), names=names, metrics=["thrust_kn"])
    assert c.shape == (5, 10) and np.array_equal(c["thrust_kn"].ravel(), a["thrust_kn"], equal_nan=True)


def test_only_the_metrics_asked_for_are_filled(p):
    r = trackopt.evaluate_many(p, {"track_width_m": [0.3, 0.35]}, metrics=["tractive_efficiency", "max_sinkage_m"])
    metric_names = {m["name"] for m in trackopt.metrics()}
    assert [k for k in r if k in metric_names] == ["tractive_efficiency", "max_sinkage_m"]
    full = trackopt.evaluate_many(p, {"track_width_m": [0.3, 0.35]})
    assert np.array_equal(r["tractive_efficiency"], full["tractive_efficiency"])
    one = trackopt.evaluate_many(p, {"track_width_m": [0.3]}, metrics="thrust_kn", margins=False)
    assert set(one) == {"thrust_kn", "ok", "reason", "feasible"}


def test_a_meshgrid_broadcasts_and_the_result_has_its_shape(p):
    B, L = np.meshgrid(np.linspace(0.2, 0.4, 7), np.linspace(1.6, 2.4, 5))
    r = trackopt.evaluate_many(p, {"track_width_m": B, "contact_length_m": L}, metrics=["tractive_efficiency"])
    assert r.shape == (5, 7) and r["tractive_efficiency"].shape == (5, 7) and r.reason.shape == (5, 7)
    # Broadcasting without the meshgrid: a row against a column, and a scalar for all.
    s = trackopt.evaluate_many(
        p, {"track_width_m": B[0], "contact_length_m": L[:, :1], "grouser_height_m": 0.06},
        metrics=["tractive_efficiency"],
    )
    t = trackopt.evaluate_many(
        p, {"track_width_m": B, "contact_length_m": L, "grouser_height_m": np.full(B.shape, 0.06)},
        metrics=["tractive_efficiency"],
    )
    assert np.array_equal(s["tractive_efficiency"], t["tractive_efficiency"], equal_nan=True)
    # A slip grid against designs: (slips, designs).
    u = trackopt.evaluate_many(p, {"track_width_m": [0.3, 0.4]}, slip=np.array([[0.05], [0.1], [0.2]]),
                               metrics=["slip"])
    assert u.shape == (3, 2) and u["slip"][:, 0].tolist() == [0.05, 0.1, 0.2]
    for i, w in enumerate([0.3, 0.4]):
        for j, sl in enumerate([0.05, 0.1, 0.2]):
            one = trackopt.evaluate_many(p, {"track_width_m": [w]}, slip=sl, metrics=["slip"])
            assert one["slip"][0] == u["slip"][j, i]


def test_feasible_and_margins_are_the_limits_as_solve_judges_them(p):
    rng = np.random.default_rng(11)
    cols = {"track_width_m": rng.uniform(0.1, 0.5, 300), "contact_length_m": rng.uniform(1.2, 2.8, 300),
            "weight_kn": rng.uniform(15, 30, 300)}
    r = trackopt.evaluate_many(p, cols)
    cons = p.optimisation()["constraints"]
    assert set(r.margins) == {c["metric"] for c in cons}
    assert 0 < r.feasible.sum() < r.ok.sum(), "both kinds are exercised"
    for i in range(300):
        if not r.ok[i]:
            assert not r.feasible[i] and all(math.isnan(r.margins[c["metric"]][i]) for c in cons)
            continue
        keeps = all(within(r[c["metric"]][i], c["min"], c["max"]) for c in cons)
        assert bool(r.feasible[i]) == keeps, i
        for c in cons:
            v = r[c["metric"]][i]
            want = min(c["max"] - v if c["max"] is not None else math.inf, v - c["min"] if c["min"] is not None else math.inf)
            assert r.margins[c["metric"]][i] == want
    # feasible without the margins, and without the limited metrics asked for.
    q = trackopt.evaluate_many(p, cols, metrics=["thrust_kn"], margins=False)
    assert np.array_equal(q.feasible, r.feasible) and not q.margins


def test_base_gives_the_fields_not_named(p):
    best = trackopt.solve(p)
    at = trackopt.evaluate_many(p, {}, base=best)
    assert at["tractive_efficiency"] == best["objective"]["value"]  # its slip comes with it
    assert bool(at.feasible)
    grid = trackopt.evaluate_many(p, {"track_width_m": [0.3, best["design"]["track_width_m"]]}, base=best,
                                  metrics=["tractive_efficiency"])
    assert grid["tractive_efficiency"][1] == best["objective"]["value"]
    # A dict and a Problem work as base too; a given slip wins over the result's.
    d = {**best["design"], "weight_kn": 25.0}
    a = trackopt.evaluate_many(p, {}, base=d, slip=0.2, metrics=["tractive_efficiency"])
    e = trackopt.evaluate(p, design=d, slip=0.2)["performance"]["tractive_efficiency"]
    assert a["tractive_efficiency"] == e
    table6 = trackopt.Problem(REPO / "problems" / "sepang-table6.json")
    b = trackopt.evaluate_many(p, {}, base=table6, metrics=["tractive_efficiency"])
    assert b["tractive_efficiency"] == trackopt.evaluate(p, design=table6.to_dict())["performance"]["tractive_efficiency"]


@pytest.mark.parametrize(
    "call, field, needles",
    [
        (lambda p: trackopt.evaluate_many(p, np.ones((3, 2))), "names",
         ["shape (3, 2) needs names=", "2 columns"]),
        (lambda p: trackopt.evaluate_many(p, np.ones((3, 2)), names=["track_width_m"]), "names",
         ["1 names for an array of shape (3, 2)"]),
        (lambda p: trackopt.evaluate_many(p, np.ones((3, 2)), names=["track_width_m", "contact_lenght_m"]), "names",
         ["unknown design field `contact_lenght_m`; did you mean `contact_length_m`?"]),
        (lambda p: trackopt.evaluate_many(p, {"track_widht_m": [0.3]}), "designs.track_widht_m",
         ["did you mean `track_width_m`?"]),
        (lambda p: trackopt.evaluate_many(p, {"track_width_m": [0.3]}, metrics=["tractive_eficiency"]), "metrics",
         ["unknown metric `tractive_eficiency`; did you mean `tractive_efficiency`?"]),
        (lambda p: trackopt.evaluate_many(p, {0.3: [1.0]}), "designs", ["keys are design field names (str)"]),
        (lambda p: trackopt.evaluate_many(p, {"track_width_m": [0.3]}, names=["x"]), "names", ["not with a mapping"]),
        (lambda p: trackopt.evaluate_many(p, np.ones((2, 2)), names=["track_width_m", "track_width_m"]), "designs",
         ["`track_width_m` is given twice"]),
    ],
)
def test_refusals_name_the_argument(p, call, field, needles):
    with pytest.raises(ValueError) as e:
        call(p)
    assert isinstance(e.value, trackopt.ProblemError) and e.value.field == field and e.value.exit_code == 2
    for n in needles:
        assert n in str(e.value), str(e.value)


def test_a_dict_of_floats_from_a_2d_array_is_refused_not_garbage(p):
    # dict(X) of a 2-D array was the old trap ({0.0: 1.0, ...}); an array is never read as a mapping.
    X = np.array([[0.3, 2.0], [0.35, 2.1]])
    with pytest.raises(ValueError, match="needs names="):
        trackopt.evaluate_many(p, X)


def test_the_bundled_problems_from_any_folder(tmp_path, monkeypatch):
    names = trackopt.problems()
    assert sorted(names) == sorted(q.stem for q in (REPO / "problems").glob("*.json"))
    monkeypatch.chdir(tmp_path)
    paths = trackopt.init("here")
    assert set(paths) == set(names)
    for name, path in paths.items():
        assert path.read_text() == (REPO / "problems" / f"{name}.json").read_text()
    # The relative data paths resolve: a problem reading a CSV works from the written copy.
    v = trackopt.validate(trackopt.Problem(paths["kubota-rc20p"]))
    assert v == trackopt.validate(trackopt.Problem(REPO / "problems" / "kubota-rc20p.json"))
    # Again: the same files are left as they are; a changed one is refused unless overwrite.
    trackopt.init("here")
    paths["sepang-table6"].write_text("{}")
    with pytest.raises(trackopt.ProblemError, match="sepang-table6.json exists and differs"):
        trackopt.init("here")
    trackopt.init("here", overwrite=True)
    assert trackopt.Problem(paths["sepang-table6"]).name == "sepang-table6"


@pytest.mark.parametrize(
    "kwargs, field, message",
    [
        ({"start": 0.3, "stop": 0.1}, "stop", "stop = 0.1: must not be below `start` = 0.3"),
        ({"start": 0.0}, "start", "start = 0: a slip must be in (0, 1)"),
        ({"stop": 1.5}, "stop", "stop = 1.5: a slip must be in (0, 1)"),
        ({"step": -0.01}, "step", "step = -0.01: must be positive"),
        ({"step": 1e-9}, "step", "gives more than 100000 points from `start` = 0.01 to `stop` = 0.5"),
    ],
)
def test_sweep_errors_name_pythons_parameters(p, kwargs, field, message):
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.sweep(p, **kwargs)
    text = str(e.value)
    assert message in text and e.value.field == field
    for flag in ("--from", "--to", "--step"):
        assert flag not in text, text


def test_no_cli_flag_reaches_a_python_caller(p):
    """The arguments Python names: every refusal of a bad one names it as Python does."""
    calls = [
        lambda: trackopt.evaluate(p, slip=1.5),
        lambda: trackopt.evaluate_many(p, {"track_width_m": [0.3]}, slip=1.5),
        lambda: trackopt.sweep(p, start=0.6, stop=0.5),
        lambda: trackopt.solve(p, seed=-1),
        lambda: trackopt.sensitivity(p, samples=-1),
    ]
    for call in calls:
        with pytest.raises(ValueError) as e:
            call()
        assert "--" not in str(e.value), str(e.value)
