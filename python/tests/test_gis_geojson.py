"""GDAL reads what `trackopt map --out FILE.geojson` writes (issue 30): geopandas with its pyogrio
engine opens the output of the bundled estate with the same geometry (shapely equality), the same
properties, the CRS (EPSG:32647) and a numeric p_go that QGIS can colour by. The areas trackopt
computes agree with GDAL's planar ones in UTM, and a lon/lat copy written by GDAL itself gets
geodesic areas within the UTM scale error (about 0.2 % near Sepang, /work/shared/GIS-NOTES.md).

Runs the command line of this checkout (conftest.py: TRACKOPT_BIN, else target/release/trackopt).
"""

from __future__ import annotations

from pathlib import Path

import geopandas as gpd
import numpy as np
import pandas as pd
import pytest

from conftest import REPO, run_cli

ESTATE = REPO / "data" / "sepang-plantation.geojson"
PROBLEM = REPO / "problems" / "sepang-buildable.json"
OPTIMUM = REPO / "results" / "sepang-buildable" / "result.json"
ADDED = ["p_go", "p_go_low", "p_go_high", "go_at_mean", "most_broken", "most_broken_share", "area_ha", "area_source"]


def run_map(units: Path, out: Path, *extra: str) -> None:
    p = run_cli("map", PROBLEM, "--design", OPTIMUM, "--units", units, "--unit-field", "block",
                "--samples", "512", "--out", out, *extra)
    assert p.returncode == 0, p.stderr


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[gpd.GeoDataFrame, gpd.GeoDataFrame]:
    out = tmp_path_factory.mktemp("gis") / "estate-p-go.geojson"
    run_map(ESTATE, out)
    return gpd.read_file(ESTATE, engine="pyogrio"), gpd.read_file(out, engine="pyogrio")


def test_gdal_reads_the_same_geometry_properties_and_crs(written: tuple[gpd.GeoDataFrame, gpd.GeoDataFrame]) -> None:
    src, out = written
    assert out.crs is not None and out.crs.to_epsg() == 32647
    assert len(out) == len(src) == 16
    assert out.geometry.geom_equals_exact(src.geometry, tolerance=0).all()
    assert set(out.geom_type) == {"Polygon", "MultiPolygon"}
    polys = out.geometry[out.geom_type == "Polygon"]
    assert (polys.interiors.map(len) > 0).sum() == 1, "the block with a hole keeps it"
    for col in src.columns.drop("geometry"):
        pd.testing.assert_series_equal(out[col], src[col], check_names=False, obj=col)
    for col in ADDED:
        assert col in out.columns, col


def test_p_go_is_numeric_for_qgis(written: tuple[gpd.GeoDataFrame, gpd.GeoDataFrame]) -> None:
    _, out = written
    for col in ["p_go", "p_go_low", "p_go_high", "most_broken_share", "area_ha"]:
        assert out[col].dtype == np.float64, (col, out[col].dtype)
    assert out["go_at_mean"].dtype == bool
    assert ((out.p_go_low <= out.p_go) & (out.p_go <= out.p_go_high)).all()
    assert ((out.p_go_low < out.p_go_high)).all(), "never a zero-width interval"
    assert (out.area_source == "planar EPSG:32647").all()


def test_areas_agree_with_gdal(written: tuple[gpd.GeoDataFrame, gpd.GeoDataFrame], tmp_path: Path) -> None:
    src, out = written
    planar_ha = src.geometry.area / 1e4
    np.testing.assert_allclose(out.area_ha, planar_ha, rtol=1e-9)
    # The estate in lon/lat, written by GDAL: trackopt's geodesic areas within UTM's scale error.
    lonlat = tmp_path / "estate-4326.geojson"
    src.to_crs(4326).to_file(lonlat, driver="GeoJSON", engine="pyogrio")
    back = tmp_path / "back.geojson"
    run_map(lonlat, back)
    geo = gpd.read_file(back, engine="pyogrio")
    assert (geo.area_source == "geodesic WGS84").all()
    assert geo.crs.to_epsg() == 4326
    rel = (geo.area_ha - planar_ha) / planar_ha
    assert rel.abs().max() < 3e-3, rel.abs().max()


def test_two_designs_read_back_with_suffixes(tmp_path: Path) -> None:
    out = tmp_path / "two.geojson"
    run_map(ESTATE, out, "--design", REPO / "problems" / "sepang-table6.json")
    df = gpd.read_file(out, engine="pyogrio")
    for col in ["p_go_1", "p_go_2", "p_go_low_2", "p_go_high_1", "most_broken_2"]:
        assert col in df.columns, col
    assert df.p_go_1.dtype == np.float64
    assert (df.p_go_1 >= df.p_go_2).mean() > 0.5, "the optimum goes where the paper's design goes, mostly"
