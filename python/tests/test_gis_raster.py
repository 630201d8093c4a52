"""`trackopt map --raster … --out P.tif` read back by GDAL (rasterio): the output keeps the
inputs' grid, CRS and nodata, is Float32 and holds probabilities.

Inputs are written here by rasterio in the forms GDAL users have: Int16 with a nodata value,
Float32 tiled and Deflate-compressed, Float64 in UTM 47N (EPSG:32647) and in lon/lat.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, run_cli

rasterio = pytest.importorskip("rasterio")
from rasterio.transform import from_origin  # noqa: E402

PROBLEM = REPO / "problems" / "sepang-buildable.json"
DESIGN = REPO / "results" / "sepang-buildable" / "result.json"
H, W = 12, 17


def write(path: Path, data: np.ndarray, *, crs="EPSG:32647", nodata=None, **extra) -> Path:
    profile = dict(
        driver="GTiff",
        height=data.shape[0],
        width=data.shape[1],
        count=1 if data.ndim == 2 else data.shape[0],
        dtype=data.dtype,
        crs=crs,
        transform=from_origin(730_000.0, 310_000.0, 30.0, 30.0),
        nodata=nodata,
        **extra,
    )
    with rasterio.open(path, "w", **profile) as dst:
        if data.ndim == 2:
            dst.write(data, 1)
        else:
            dst.write(data)
    return path


def inputs(tmp: Path) -> tuple:
    rows, cols = np.mgrid[0:H, 0:W]
    # m_m from soft to firm across the estate, as Int16 with a nodata cell (a road).
    mm = (1 + 4 * cols + rows).astype(np.int16)
    mm[3, 4] = -32768
    kp = (40.0 + 25.0 * rows).astype(np.float32)
    kp[7, 9] = np.nan
    sd = np.full((H, W), 6.0, dtype=np.float64)
    a = write(tmp / "mm.tif", mm, nodata=-32768)
    b = write(tmp / "kp.tif", kp, nodata=np.nan, tiled=True, blockxsize=16, blockysize=16, compress="deflate")
    c = write(tmp / "mm_sd.tif", sd)
    return a, b, c


def test_the_output_keeps_grid_crs_and_nodata(tmp_path: Path) -> None:
    a, b, c = inputs(tmp_path)
    out = tmp_path / "p_go.tif"
    p = run_cli(
        "map", PROBLEM, "--design", DESIGN,
        "--raster", f"mat_stiffness_kn_m3={a}", "--raster", f"peat_stiffness_kn_m3={b}",
        "--raster", f"mat_stiffness_kn_m3_sd={c}", "--out", out, "--samples", "64", "--format", "json",
    )
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["nodata_cells"] == 2 and summary["cells"] == H * W
    with rasterio.open(a) as src, rasterio.open(out) as dst:
        assert dst.crs == src.crs and dst.crs.to_epsg() == 32647
        assert dst.transform == src.transform
        assert (dst.height, dst.width, dst.count) == (H, W, 1)
        assert dst.dtypes[0] == "float32"
        assert dst.nodata == -9999.0
        assert dst.descriptions[0] == "p_go"
        assert dst.tags()["TRACKOPT_SAMPLES"] == "64"
        v = dst.read(1, masked=True)
    assert v.mask[3, 4] and v.mask[7, 9] and v.mask.sum() == 2
    data = v.compressed()
    assert ((data >= 0) & (data <= 1)).all()
    # The softest corner is NO-GO, the firmest GO: the map is not flat.
    assert data.min() <= 0.05 and data.max() >= 0.95
    assert float(v.mean()) == pytest.approx(summary["mean_p_go"], rel=1e-6)


def test_lon_lat_and_a_band_of_a_stack(tmp_path: Path) -> None:
    stack = np.stack([np.full((H, W), 10.0), np.full((H, W), 60.0)]).astype(np.float32)
    s = write(tmp_path / "stack.tif", stack, crs="EPSG:4326")
    out = tmp_path / "ll.tif"
    p = run_cli("map", PROBLEM, "--raster", f"mat_stiffness_kn_m3={s}", "--band", "2", "--out", out, "--samples", "16")
    assert p.returncode == 0, p.stderr
    with rasterio.open(out) as dst, rasterio.open(s) as src:
        assert dst.crs.to_epsg() == 4326 and dst.transform == src.transform
    # Without --band the stack is refused, naming the file.
    p = run_cli("map", PROBLEM, "--raster", f"mat_stiffness_kn_m3={s}", "--out", tmp_path / "x.tif")
    assert p.returncode == 2 and str(s) in p.stderr and "--band" in p.stderr
    assert not (tmp_path / "x.tif").exists()


def test_a_grid_mismatch_names_the_file(tmp_path: Path) -> None:
    a, _, _ = inputs(tmp_path)
    other = write(tmp_path / "other.tif", np.full((H, W), 200.0, dtype=np.float32), crs="EPSG:32648")
    out = tmp_path / "p.tif"
    p = run_cli(
        "map", PROBLEM, "--raster", f"mat_stiffness_kn_m3={a}", "--raster", f"peat_stiffness_kn_m3={other}",
        "--out", out,
    )
    assert p.returncode == 2, p.stderr
    assert str(other) in p.stderr and "EPSG:32648" in p.stderr
    assert not out.exists()


def test_p_go_from_numpy_is_the_cli_raster_bit_for_bit(tmp_path: Path) -> None:
    trackopt = pytest.importorskip("trackopt")
    a, b, c = inputs(tmp_path)
    out = tmp_path / "p_go.tif"
    p = run_cli(
        "map", PROBLEM, "--design", DESIGN,
        "--raster", f"mat_stiffness_kn_m3={a}", "--raster", f"peat_stiffness_kn_m3={b}",
        "--raster", f"mat_stiffness_kn_m3_sd={c}", "--out", out, "--samples", "64", "--seed", "3",
    )
    assert p.returncode == 0, p.stderr
    fields = {}
    for name, path in [("mat_stiffness_kn_m3", a), ("peat_stiffness_kn_m3", b), ("mat_stiffness_kn_m3_sd", c)]:
        with rasterio.open(path) as src:
            fields[name] = src.read(1, masked=True).astype(np.float64).filled(np.nan)
    whole = trackopt.p_go(PROBLEM, DESIGN, fields, samples=64, seed=3)
    assert whole.shape == (H, W) and whole.dtype == np.float64
    with rasterio.open(out) as dst:
        cli = dst.read(1)
    nodata = np.isnan(whole)
    assert (nodata == (cli == -9999.0)).all() and nodata.sum() == 2
    assert (whole[~nodata].astype(np.float32) == cli[~nodata]).all()
    # A tile, by its global indices, gives the whole raster's values to the bit.
    rows, cols = slice(2, 9), slice(5, 14)
    tile = {k: v[rows, cols] for k, v in fields.items()}
    r, q = np.mgrid[rows, cols]
    part, low = trackopt.p_go(PROBLEM, DESIGN, tile, samples=64, seed=3, index=r * W + q, confidence=0.95)
    assert np.array_equal(part, whole[rows, cols], equal_nan=True)
    ok = ~np.isnan(part)
    assert (low[ok] <= part[ok]).all() and (low[ok] >= 0).all()
    with pytest.raises(trackopt.ProblemError, match="unknown field `wetness`"):
        trackopt.p_go(PROBLEM, DESIGN, {"wetness": np.zeros(3)})


def test_ctrl_c_stops_p_go() -> None:
    import os
    import signal
    import threading

    trackopt = pytest.importorskip("trackopt")
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        # About 10^8 cell-draws: minutes of work, stopped at the next block of 64 cells.
        with pytest.raises(KeyboardInterrupt):
            trackopt.p_go(PROBLEM, None, {"mat_stiffness_kn_m3": np.full(400_000, 20.0)}, samples=256)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
