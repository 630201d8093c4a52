"""trackopt.map_units and trackopt.dask.map_units (issue 31, item 2): P(GO) per terrain unit of a
pandas DataFrame or a geopandas GeoDataFrame, bit for bit what `trackopt map --units FILE` writes
for the same file; the command's checks and messages for bad rows; geopandas never imported for
a plain DataFrame; Ctrl-C; and Dask partitions that change nothing.

Runs the command line of this checkout (conftest.py: TRACKOPT_BIN, else target/release/trackopt).
"""

from __future__ import annotations

import io
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import REPO, run_cli

import trackopt

ESTATE = REPO / "data" / "sepang-plantation.geojson"
UNITS_CSV = REPO / "data" / "sepang-units.csv"
PROBLEM = REPO / "problems" / "sepang-buildable.json"
OPTIMUM = REPO / "results" / "sepang-buildable" / "result.json"
NUMBERS = ["p_go", "p_go_low", "p_go_high", "most_broken_share", "area_ha"]
SAMPLES = 512
SEED = 7


def cli_geojson(units: Path, *extra: str) -> list:
    """The features of `trackopt map --units FILE --format geojson`, as the command writes them."""
    p = run_cli("map", PROBLEM, "--design", OPTIMUM, "--units", units, "--samples", str(SAMPLES),
                "--seed", str(SEED), "--format", "geojson", *extra)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)["features"]


def cli_csv(units: Path, *extra: str) -> pd.DataFrame:
    """`trackopt map --units FILE --format csv`, read back exactly (shortest round-trip numbers)."""
    p = run_cli("map", PROBLEM, "--design", OPTIMUM, "--units", units, "--samples", str(SAMPLES),
                "--seed", str(SEED), "--format", "csv", *extra)
    assert p.returncode == 0, p.stderr
    text = pd.read_csv(io.StringIO(p.stdout), dtype=str, keep_default_na=False)
    for col in NUMBERS:
        text[col] = [float(v) if v else math.nan for v in text[col]]  # Python's exact float parse
    text["go_at_mean"] = text["go_at_mean"] == "true"
    return text


def ours(units: pd.DataFrame, **kw) -> pd.DataFrame:
    return trackopt.map_units(PROBLEM, OPTIMUM, units, samples=SAMPLES, seed=SEED, **kw)


def same_as_features(got: pd.DataFrame, features: list) -> None:
    """Every added column of `got` equals the command's GeoJSON properties, to the bit."""
    assert len(got) == len(features)
    for i, f in enumerate(features):
        props = f["properties"]
        row = got.iloc[i]
        for col in NUMBERS:
            assert row[col] == props[col], (i, col, row[col], props[col])
        assert bool(row["go_at_mean"]) is props["go_at_mean"], i
        assert row["most_broken"] == props["most_broken"], i
        assert row["area_source"] == props["area_source"], i


def test_a_geodataframe_is_the_cli_geojson_bit_for_bit() -> None:
    gpd = pytest.importorskip("geopandas")
    src = gpd.read_file(ESTATE, engine="pyogrio")
    got = ours(src, unit_field="block")
    same_as_features(got, cli_geojson(ESTATE, "--unit-field", "block"))
    # The same frame back: kind, index, rows, geometry, CRS and every column it had.
    assert isinstance(got, gpd.GeoDataFrame)
    assert got.crs == src.crs and got.geometry.name == src.geometry.name
    assert got.index.equals(src.index)
    assert got.geometry.geom_equals_exact(src.geometry, tolerance=0).all()
    pd.testing.assert_frame_equal(pd.DataFrame(got[src.columns.drop("geometry")]),
                                  pd.DataFrame(src.drop(columns="geometry")))
    assert list(got.columns) == list(src.columns) + list(trackopt.MAP_UNITS_COLUMNS)
    assert (got.area_source == "planar EPSG:32647").all()
    assert got.p_go.dtype == np.float64 and got.go_at_mean.dtype == bool
    # The input is not changed.
    assert "p_go" not in src.columns


def test_a_lon_lat_geodataframe_gets_the_cli_geodesic_areas(tmp_path: Path) -> None:
    gpd = pytest.importorskip("geopandas")
    lonlat = tmp_path / "estate-4326.geojson"
    gpd.read_file(ESTATE, engine="pyogrio").to_crs(4326).to_file(lonlat, driver="GeoJSON", engine="pyogrio")
    src = gpd.read_file(lonlat, engine="pyogrio")
    got = ours(src, unit_field="block")
    assert (got.area_source == "geodesic WGS84").all()
    same_as_features(got, cli_geojson(lonlat, "--unit-field", "block"))


def test_area_ha_given_or_missing_per_row() -> None:
    gpd = pytest.importorskip("geopandas")
    src = gpd.read_file(ESTATE, engine="pyogrio")
    src["area_ha"] = np.nan
    src.loc[2, "area_ha"] = 12.5
    got = ours(src, unit_field="block")
    assert got.area_ha[2] == 12.5 and got.area_source[2] == "area_ha"
    planar = src.geometry.area / 1e4
    others = got.index != 2
    np.testing.assert_allclose(got.area_ha[others], planar[others], rtol=1e-12)
    assert (got.area_source[others] == "planar EPSG:32647").all()


def test_a_dataframe_read_from_the_csv_is_the_cli_csv_bit_for_bit() -> None:
    df = pd.read_csv(UNITS_CSV, comment="#")
    got = ours(df)
    want = cli_csv(UNITS_CSV)
    assert list(want.unit) == list(got.unit)
    for col in NUMBERS:
        np.testing.assert_array_equal(got[col].to_numpy(), want[col].to_numpy(), err_msg=col)
    assert list(got.go_at_mean) == list(want.go_at_mean) and want.go_at_mean.any() and not want.go_at_mean.all()
    assert [m or "" for m in got.most_broken] == list(want.most_broken)
    assert list(got.area_source) == list(want.area_source)
    # The summary is the command's.
    summary = json.loads(run_cli("map", PROBLEM, "--design", OPTIMUM, "--units", UNITS_CSV, "--samples",
                                 str(SAMPLES), "--seed", str(SEED), "--format", "json").stdout)["summary"]
    attrs = got.attrs["trackopt"]
    for k in ["area_go_share", "area_go_share_low", "area_mean_p_go", "confidence"]:
        assert attrs[k] == summary[k], k
    assert (attrs["samples"], attrs["seed"]) == (SAMPLES, SEED)


def test_a_wkt_column_with_crs_is_the_cli_with_crs(tmp_path: Path) -> None:
    gpd = pytest.importorskip("geopandas")
    src = gpd.read_file(ESTATE, engine="pyogrio")
    table = pd.DataFrame({"unit": src.block, "WKT": src.geometry.to_wkt(),
                          "mat_stiffness_kn_m3": src.mat_stiffness_kn_m3})
    path = tmp_path / "units.csv"
    table.to_csv(path, index=False)
    read = pd.read_csv(path)
    got = ours(read, crs="EPSG:32647")
    want = cli_csv(path, "--crs", "EPSG:32647")
    for col in NUMBERS:
        np.testing.assert_array_equal(got[col].to_numpy(), want[col].to_numpy(), err_msg=col)
    assert (got.area_source == "planar EPSG:32647").all()
    # Without crs=: the polygons are checked, no area from them (the CSV without --crs).
    plain = ours(read)
    assert plain.area_ha.isna().all() and (plain.area_source == "none").all()
    np.testing.assert_array_equal(plain.p_go, got.p_go)


def test_nan_takes_the_problems_value_as_an_empty_cell_does() -> None:
    terrain = trackopt.evaluate(PROBLEM)["terrain"]
    df = pd.DataFrame({"unit": ["given", "nan", "absent"],
                       "mat_stiffness_kn_m3": [terrain["mat_stiffness_kn_m3"], np.nan, np.nan],
                       "cohesion_kpa": [2.0, 2.0, 2.0]})
    got = ours(df)
    assert got.p_go[0] == got.p_go[1] == got.p_go[2]
    assert got.p_go_low[0] == got.p_go_low[1]
    # An object column with None and numeric text reads as the CSV's cells do.
    obj = pd.DataFrame({"unit": ["a", "b"], "cohesion_kpa": pd.Series(["2.0", None], dtype=object)})
    r = ours(obj)
    assert r.p_go[0] == got.p_go[0]
    # pandas' nullable dtypes: NA is not given, as NaN is.
    nullable = df.astype({"mat_stiffness_kn_m3": "Float64", "unit": "string"})
    nullable.loc[1, "mat_stiffness_kn_m3"] = pd.NA
    np.testing.assert_array_equal(ours(nullable).p_go, got.p_go)


def test_the_index_and_a_number_as_the_unit_are_kept() -> None:
    df = pd.read_csv(UNITS_CSV, comment="#")
    shuffled = df.iloc[::-1].set_index(pd.Index([f"r{k}" for k in range(len(df))]))
    got = ours(shuffled)
    base = ours(df)
    assert got.index.equals(shuffled.index)
    np.testing.assert_array_equal(got.p_go.to_numpy()[::-1], base.p_go.to_numpy())
    numbered = df.assign(unit=np.arange(100, 100 + len(df)))
    np.testing.assert_array_equal(ours(numbered).p_go, base.p_go)


def test_an_empty_frame_gets_the_columns() -> None:
    df = pd.read_csv(UNITS_CSV, comment="#").iloc[:0]
    got = ours(df)
    assert len(got) == 0 and all(c in got.columns for c in trackopt.MAP_UNITS_COLUMNS)
    assert got.attrs["trackopt"]["area_go_share"] is None


BAD = [
    # (columns, the message's part, the column named)
    ({"name": ["A"], "cohesion_kpa": [1.0]}, "column unit: missing column `unit` (the name of each terrain unit)",
     "unit"),
    ({"unit": ["A", "B"], "cohesion_kpa": pd.Series([1.0, "x"], dtype=object)},
     "row 1 (index 1), column cohesion_kpa: `x` is not a finite number", "cohesion_kpa"),
    ({"unit": ["A", "B"], "cohesion_kpa": [1.0, math.inf]},
     "row 1 (index 1), column cohesion_kpa: `inf` is not a finite number", "cohesion_kpa"),
    ({"unit": ["A", None], "cohesion_kpa": [1.0, 2.0]}, "row 1 (index 1), column unit: empty cell: every unit needs "
     "a name", "unit"),
    ({"unit": ["A", "A"], "cohesion_kpa": [1.0, 2.0]}, "row 1 (index 1), column unit: unit `A` is also on row 0",
     "unit"),
    ({"unit": ["A"], "friction_angle_deg": [60.0]}, "row 0 (index 0), column friction_angle_deg: friction_angle_deg "
     "= 60 is outside the allowed range [0, 60)", "friction_angle_deg"),
    ({"unit": ["A"], "cohesion_kpa_sd": [-1.0]}, "cohesion_kpa_sd = -1 must not be negative", "cohesion_kpa_sd"),
    ({"unit": ["A"], "area_ha": [np.nan]}, "row 0 (index 0), column area_ha: empty cell: give every unit an area",
     "area_ha"),
    ({"unit": ["A"], "area_ha": [0.0]}, "area_ha = 0 must be above 0", "area_ha"),
    ({"unit": ["A"], "cohesoin_kpa": [1.0]}, "unknown column `cohesoin_kpa`: did you mean `cohesion_kpa`?",
     "cohesoin_kpa"),
    ({"unit": ["A"], "cohesion_kpa": [True]}, "must be a number, not a boolean", "cohesion_kpa"),
    ({"unit": ["A"], "WKT": ["POINT (1 2)"]}, "column WKT: a POINT geometry: only POLYGON and MULTIPOLYGON", "WKT"),
]


@pytest.mark.parametrize("columns, needle, field", BAD, ids=[b[1][:40] for b in BAD])
def test_bad_rows_are_refused_naming_row_and_column(columns: dict, needle: str, field: str) -> None:
    with pytest.raises(trackopt.ProblemError) as e:
        ours(pd.DataFrame(columns))
    assert needle in str(e.value), str(e.value)
    assert str(e.value).startswith("units: "), str(e.value)
    assert e.value.field == field
    assert e.value.exit_code == 2


def test_the_messages_are_the_cli_s_for_the_same_csv(tmp_path: Path) -> None:
    cases = [
        "unit,cohesion_kpa\nA,1\nB,x\n",
        "unit,friction_angle_deg\nA,60\n",
        "unit,cohesoin_kpa\nA,1\n",
        "unit,mat_stiffness_kn_m3_sd\nA,1e6\n",
    ]
    for k, text in enumerate(cases):
        path = tmp_path / f"bad{k}.csv"
        path.write_text(text)
        p = run_cli("map", PROBLEM, "--units", path)
        assert p.returncode == 2, p.stderr
        cli = p.stderr.strip().split(": ", 2)[-1]  # after "error: FILE:row R, column C: "
        with pytest.raises(trackopt.ProblemError) as e:
            ours(pd.read_csv(path, dtype={"cohesion_kpa": object} if "x" in text else None))
        assert str(e.value).endswith(cli), (str(e.value), cli)


def test_the_index_label_is_named(tmp_path: Path) -> None:
    df = pd.DataFrame({"unit": ["A", "B"], "cohesion_kpa": [1.0, -3.0]}, index=["north", "south"])
    with pytest.raises(trackopt.ProblemError, match=r"units: row 1 \(index 'south'\), column cohesion_kpa: "
                                                    r"cohesion_kpa = -3 is outside the allowed range"):
        ours(df)


def square(x0: float, y0: float, d: float):
    from shapely.geometry import Polygon

    return Polygon([(x0, y0), (x0 + d, y0), (x0 + d, y0 + d), (x0, y0 + d), (x0, y0)])


def test_bad_geometry_is_refused_naming_the_row() -> None:
    gpd = pytest.importorskip("geopandas")
    from shapely.geometry import Point, Polygon

    ok = square(800000.0, 300000.0, 100.0)
    bow = Polygon([(0, 0), (10, 10), (10, 0), (0, 10), (0, 0)])
    for geom, needle in [
        (bow, "row 1 (index 1), column geometry: "),
        (Point(1, 2), "row 1 (index 1), column geometry: a Point: a terrain unit is a Polygon or MultiPolygon"),
        (None, "row 1 (index 1), column geometry: no geometry"),
        (Polygon(), "row 1 (index 1), column geometry: a polygon without a ring"),
    ]:
        g = gpd.GeoDataFrame({"unit": ["A", "B"]}, geometry=[ok, geom], crs="EPSG:32647")
        with pytest.raises(trackopt.ProblemError) as e:
            ours(g)
        assert needle in str(e.value), str(e.value)
        assert e.value.field == "geometry"
    bad = gpd.GeoDataFrame({"unit": ["A"]}, geometry=[bow], crs="EPSG:32647")
    with pytest.raises(trackopt.ProblemError, match="self-intersection"):
        ours(bad)
    # Lon/lat out of range, and no CRS without an area: named as the command names them.
    far = gpd.GeoDataFrame({"unit": ["A"]}, geometry=[square(200.0, 0.0, 1.0)], crs="EPSG:4326")
    with pytest.raises(trackopt.ProblemError, match="outside lon −180…180"):
        ours(far)
    bare = gpd.GeoDataFrame({"unit": ["A"]}, geometry=[ok])
    with pytest.raises(trackopt.ProblemError, match="column area_ha: no area_ha, and the frame has no CRS"):
        ours(bare)
    np.testing.assert_array_equal(ours(bare.assign(area_ha=1.0)).area_ha, [1.0])
    with pytest.raises(trackopt.ProblemError, match="crs= is for a plain DataFrame"):
        ours(bare, crs="EPSG:32647")


def test_arguments_are_checked() -> None:
    df = pd.read_csv(UNITS_CSV, comment="#")
    for kw, needle in [
        ({"samples": 0}, "samples = 0 is outside the allowed range [1, 1048576]"),
        ({"samples": 2**21}, "samples = 2097152 is outside the allowed range [1, 1048576]"),
        ({"samples": -1}, "samples = -1 is outside the allowed range [1, 1048576]"),
        ({"confidence": 0.0}, "confidence = 0 is outside the allowed range (0, 1]"),
        ({"crs": "utm47"}, "crs `utm47`: give an EPSG code"),
        ({"crs": "EPSG:32647"}, "crs= names the CRS of a `WKT` column; the frame has none"),
        ({"unit_field": "block"}, "missing column `block`"),
    ]:
        with pytest.raises(trackopt.ProblemError) as e:
            trackopt.map_units(PROBLEM, OPTIMUM, df, **{"samples": 64, **kw})
        assert needle in str(e.value), (kw, str(e.value))
    with pytest.raises(TypeError, match="pandas DataFrame"):
        trackopt.map_units(PROBLEM, OPTIMUM, {"unit": ["A"]})


def test_a_plain_dataframe_does_not_import_geopandas() -> None:
    script = (
        "import sys, pandas as pd, trackopt\n"
        f"df = pd.read_csv({str(UNITS_CSV)!r}, comment='#')\n"
        f"r = trackopt.map_units({str(PROBLEM)!r}, None, df, samples=64)\n"
        "assert len(r) == len(df)\n"
        "print(sorted(m for m in ('geopandas', 'shapely', 'pyogrio') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_ctrl_c_stops_map_units() -> None:
    script = (
        "import pandas as pd, trackopt\n"
        "df = pd.DataFrame({'unit': [f'u{k}' for k in range(400)]})\n"
        "print('started', flush=True)\n"
        f"trackopt.map_units({str(PROBLEM)!r}, None, df, samples=2**20)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], cwd=REPO, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    assert child.stdout is not None
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.5)
    assert child.poll() is None, "the run ended before the signal"
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=60)
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err, err
    # Not a speed assertion: the uninterrupted run (4·10⁸ evaluations) takes minutes.
    assert time.monotonic() - sent < 5.0


# ---------------------------------------------------------------------------
# Dask


@pytest.fixture(scope="module")
def client():
    pytest.importorskip("dask.dataframe")
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.mark.parametrize("partitions", [1, 3])
def test_dask_partitions_change_nothing(client, partitions: int) -> None:
    import dask.dataframe as dd  # the client fixture skips without it

    import trackopt.dask

    df = pd.read_csv(UNITS_CSV, comment="#").set_index(pd.Index([f"r{k}" for k in range(12)]))
    frame = dd.from_pandas(df, npartitions=partitions)
    lazy = trackopt.dask.map_units(PROBLEM, OPTIMUM, frame, samples=SAMPLES, seed=SEED)
    assert lazy.npartitions == partitions
    # The problem and design are one key of the graph, built once per worker process.
    names = [k[0] if isinstance(k, tuple) else k for k in dict(lazy.__dask_graph__())]
    keys = [k for k in names if str(k).startswith("trackopt-payload")]
    assert len(keys) == 1, keys
    got = lazy.compute()
    builds = client.run(lambda: __import__("trackopt.dask").dask.builds)
    assert 1 <= sum(builds.values()) and all(b <= 1 for b in builds.values()), builds
    # The computed frame (Dask may store its text as pyarrow strings) through trackopt.map_units.
    want = trackopt.map_units(PROBLEM, OPTIMUM, frame.compute(), samples=SAMPLES, seed=SEED)
    want.attrs.clear()
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    # And so the command's numbers.
    cli = cli_csv(UNITS_CSV).set_index("unit")
    np.testing.assert_array_equal(got.set_index("unit").loc[cli.index, "p_go"].to_numpy(), cli.p_go.to_numpy())


def test_dask_refuses_a_bad_frame_on_the_client() -> None:
    dd = pytest.importorskip("dask.dataframe")  # needs pyarrow (scripts/test installs it)

    import trackopt.dask

    df = pd.DataFrame({"name": ["A"], "cohesion_kpa": [1.0]})
    with pytest.raises(TypeError, match="takes a dask DataFrame"):
        trackopt.dask.map_units(PROBLEM, OPTIMUM, df, samples=64)
    with pytest.raises(trackopt.ProblemError, match="missing column `unit`"):
        trackopt.dask.map_units(PROBLEM, OPTIMUM, dd.from_pandas(df, npartitions=1), samples=64)
    # A bad row raises when its partition runs, naming its index label.
    bad = pd.DataFrame({"unit": ["A", "B"], "cohesion_kpa": [1.0, -1.0]}, index=["x", "y"])
    lazy = trackopt.dask.map_units(PROBLEM, OPTIMUM, dd.from_pandas(bad, npartitions=2), samples=64)
    with pytest.raises(trackopt.ProblemError, match=r"index 'y'\), column cohesion_kpa"):
        lazy.compute(scheduler="sync")


def test_dask_geopandas(client) -> None:
    import dask_geopandas as dgpd  # scripts/test installs it
    gpd = pytest.importorskip("geopandas")
    import trackopt.dask

    src = gpd.read_file(ESTATE, engine="pyogrio")
    got = trackopt.dask.map_units(PROBLEM, OPTIMUM, dgpd.from_geopandas(src, npartitions=3), samples=SAMPLES,
                                  seed=SEED, unit_field="block").compute()
    same_as_features(got, cli_geojson(ESTATE, "--unit-field", "block"))
