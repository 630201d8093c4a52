"""trackopt.dask on a LocalCluster of 2 worker processes: the same P(GO) as numpy and the CLI
raster for any chunking, the problem shipped once, a killed worker changing nothing, and cells
against an independent Monte Carlo; examples/national_map.py run end to end.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, run_cli

dask = pytest.importorskip("dask")
xr = pytest.importorskip("xarray")
distributed = pytest.importorskip("distributed")
rasterio = pytest.importorskip("rasterio")
from rasterio.transform import from_origin  # noqa: E402

import trackopt  # noqa: E402
import trackopt.dask  # noqa: E402

PROBLEM = REPO / "problems" / "sepang-buildable.json"
DESIGN = REPO / "results" / "sepang-buildable" / "result.json"
H, W = 18, 23


def fields(h=H, w=W):
    rows, cols = np.mgrid[0:h, 0:w]
    mm = 4.0 + 1.5 * cols + 0.3 * rows
    mm[3, 4] = np.nan
    kp = 140.0 + 8.0 * rows
    kp[h - 7, w - 3] = np.nan
    sd = np.full((h, w), 9.0)
    return {"mat_stiffness_kn_m3": mm, "peat_stiffness_kn_m3": kp, "mat_stiffness_kn_m3_sd": sd}


def dataset(f, chunks):
    return xr.Dataset({k: (("y", "x"), v) for k, v in f.items()}).chunk({"y": chunks[0], "x": chunks[1]})


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def same(a, b):
    """Equal to the bit, NaN where the other is NaN."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    u = f"u{a.dtype.itemsize}"
    np.testing.assert_array_equal(np.where(np.isnan(a), 0, a).view(u), np.where(np.isnan(b), 0, b).view(u))


def write_tif(path, data):
    with rasterio.open(
        path, "w", driver="GTiff", height=data.shape[0], width=data.shape[1], count=1, dtype="float64",
        crs="EPSG:32647", transform=from_origin(730_000.0, 310_000.0, 30.0, 30.0), nodata=np.nan,
    ) as dst:
        dst.write(data, 1)
    return path


def test_numpy_two_chunkings_and_the_cli_raster_agree(client, tmp_path):
    f = fields()
    ref = trackopt.p_go(PROBLEM, DESIGN, f, samples=64, seed=3)
    assert np.isnan(ref[3, 4]) and np.isnan(ref[11, 20]) and np.isnan(ref).sum() == 2
    assert 0.05 < np.nanmean(ref) < 0.95
    for chunks in [(5, 7), (18, 4)]:
        lazy = trackopt.dask.p_go(PROBLEM, DESIGN, dataset(f, chunks), samples=64, seed=3)
        assert lazy.dims == ("y", "x") and lazy.data.chunks == dataset(f, chunks)["mat_stiffness_kn_m3"].data.chunks
        same(client.compute(lazy).result().values, ref)
    out = tmp_path / "p.tif"
    args = []
    for k, v in f.items():
        args += ["--raster", f"{k}={write_tif(tmp_path / (k + '.tif'), v)}"]
    p = run_cli("map", PROBLEM, "--design", DESIGN, *args, "--out", out, "--samples", "64", "--seed", "3")
    assert p.returncode == 0, p.stderr
    with rasterio.open(out) as src:
        cli = src.read(1, masked=True)
    same(cli.filled(np.nan).astype(np.float32), ref.astype(np.float32))


def test_the_crs_is_kept_and_numpy_backed_data_is_one_block(client):
    rioxarray = pytest.importorskip("rioxarray")  # noqa: F841
    f = fields(8, 5)
    ds = xr.Dataset({k: (("y", "x"), v) for k, v in f.items()},
                    coords={"y": 310_000.0 - 30.0 * np.arange(8), "x": 730_000.0 + 30.0 * np.arange(5)})
    ds = ds.rio.write_crs("EPSG:32647")
    lazy = trackopt.dask.p_go(PROBLEM, DESIGN, ds, samples=32)
    assert lazy.rio.crs.to_epsg() == 32647
    np.testing.assert_array_equal(lazy.x.values, ds.x.values)
    same(lazy.compute().values, trackopt.p_go(PROBLEM, DESIGN, f, samples=32))


def test_two_datasets_in_one_graph_keep_their_own_values(client):
    f = fields(6, 7)
    g = dict(f, mat_stiffness_kn_m3=f["mat_stiffness_kn_m3"] + 6.0)
    a = trackopt.dask.p_go(PROBLEM, DESIGN, dataset(f, (3, 7)), samples=32)
    b = trackopt.dask.p_go(PROBLEM, DESIGN, dataset(g, (3, 7)), samples=32)
    assert a.data.name != b.data.name
    x, y = client.gather(client.compute([a, b]))
    same(x.values, trackopt.p_go(PROBLEM, DESIGN, f, samples=32))
    same(y.values, trackopt.p_go(PROBLEM, DESIGN, g, samples=32))


def test_the_problem_is_one_key_and_built_once_per_worker(client):
    f = fields()
    lazy = trackopt.dask.p_go(PROBLEM, DESIGN, dataset(f, (5, 7)), samples=16, seed=9)
    graph = dict(lazy.data.__dask_graph__())
    text = trackopt.dask.payload(PROBLEM, DESIGN).encode()
    holding = [k for k, v in graph.items() if text in pickle.dumps(v)]
    assert len(holding) == 1, holding
    blocks = [k for k in graph if isinstance(k, tuple) and k[0] == lazy.data.name]
    assert len(blocks) == 4 * 4
    deps = dict(lazy.data.dask.get_all_dependencies())
    assert all(holding[0] in deps[b] for b in blocks)
    client.compute(lazy).result()
    before = client.run(lambda: __import__("trackopt.dask").dask.builds)
    assert sorted(before.values()) == [1, 1], before  # both workers ran blocks, each parsed once
    client.compute(trackopt.dask.p_go(PROBLEM, DESIGN, dataset(f, (3, 3)), samples=16, seed=10)).result()
    assert client.run(lambda: __import__("trackopt.dask").dask.builds) == before


def test_a_bad_design_is_refused_on_the_client():
    bad = json.loads(DESIGN.read_text())
    bad["design"]["track_width_m"] = -1.0
    with pytest.raises(trackopt.ProblemError) as e:
        trackopt.dask.p_go(PROBLEM, bad, dataset(fields(), (9, 9)))
    assert "track_width_m" in str(e.value)
    with pytest.raises(trackopt.ProblemError):
        trackopt.dask.p_go(PROBLEM, DESIGN, xr.Dataset({"no_such_field": (("y", "x"), np.ones((2, 2)))}))


# The bundled problems' terrain distributions (docs/MODEL.md §5): mean of the design terrain's
# preset, SD, and the physical truncation.
SD = {"bulk_density_kn_m3": 0.59, "cohesion_kpa": 0.21, "friction_angle_deg": 4.56,
      "shear_modulus_m": 0.00647, "mat_stiffness_kn_m3": 13.47, "peat_stiffness_kn_m3": 52.84}
BOUNDS = {"bulk_density_kn_m3": (1e-6, 30.0), "cohesion_kpa": (1e-6, 200.0), "friction_angle_deg": (1e-6, 60 - 1e-6),
          "shear_modulus_m": (1e-6, 2.0), "mat_stiffness_kn_m3": (1e-6, 1e5), "peat_stiffness_kn_m3": (1e-6, 1e6)}


def verdict_by_hand(problem_dict, design, terrain):
    """GO read independently: the model accepts the design, max sinkage <= 0.1 m (the problem's one
    terrain-dependent limit, with the solver's 1e-7 relative tolerance), drawbar pull > 0."""
    d = dict(problem_dict)
    d["terrain"] = {"preset": "sepang-undrained-design", **terrain}
    try:
        perf = trackopt.evaluate(trackopt.Problem(d), design)["performance"]
    except trackopt.ProblemError:
        return False
    return perf["max_sinkage_m"] <= 0.1 * (1 + 1e-7) and perf["drawbar_pull_kn"] > 0.0


def test_ten_cells_agree_with_an_independent_monte_carlo(client):
    problem = trackopt.Problem(PROBLEM)
    pd_ = problem.to_dict()
    design = json.loads(DESIGN.read_text())
    base = trackopt.evaluate(problem, design)["terrain"]
    # The terrain-dependent limits, found here by moving the terrain: only max_sinkage_m moves.
    soft = dict(pd_, terrain={"preset": "sepang-undrained-design", "mat_stiffness_kn_m3": 12.0, "peat_stiffness_kn_m3": 150.0})
    a = trackopt.evaluate(problem, design)["performance"]
    b = trackopt.evaluate(trackopt.Problem(soft), design)["performance"]
    assert [m for m in pd_["constraints"] if a[m] != b[m]] == ["max_sinkage_m"]
    mm = np.array([8.0, 14.0, 20.0, 26.0, 30.0, 12.0, 40.0, 18.0, 22.0, 35.0])
    kp = np.array([150.0, 180.0, 200.0, 220.0, 260.0, 300.0, 120.0, 240.0, 170.0, 210.0])
    mm_sd = np.array([8.0, 10.0, 12.0, 13.5, 6.0, 9.0, 14.0, 11.0, 4.0, 13.0])
    cells = {"mat_stiffness_kn_m3": mm, "peat_stiffness_kn_m3": kp, "mat_stiffness_kn_m3_sd": mm_sd}
    ds = xr.Dataset({k: (("y", "x"), v.reshape(2, 5)) for k, v in cells.items()}).chunk({"y": 1, "x": 5})
    n_map = 4096
    p = client.compute(trackopt.dask.p_go(PROBLEM, DESIGN, ds, samples=n_map, seed=11)).result().values.ravel()
    rng = np.random.default_rng(424_242)
    n = 4000
    names = list(SD)
    inside = 0
    for i in range(10):
        mean = {k: base[k] for k in names}
        sd = dict(SD)
        mean["mat_stiffness_kn_m3"], mean["peat_stiffness_kn_m3"] = mm[i], kp[i]
        sd["mat_stiffness_kn_m3"] = mm_sd[i]
        draws = {}
        for k in names:  # truncated normals by rejection, numpy's own generator
            lo, hi = BOUNDS[k]
            v = mean[k] + sd[k] * rng.standard_normal(n)
            bad = (v < lo) | (v > hi)
            while bad.any():
                v[bad] = mean[k] + sd[k] * rng.standard_normal(bad.sum())
                bad = (v < lo) | (v > hi)
            draws[k] = v
        # Each drawn terrain's verdict: trackopt.p_go of a cell at that terrain with every SD 0
        # (exactly 0 or 1), and for the first 15 draws also by hand through trackopt.evaluate.
        fixed = dict(draws, **{k + "_sd": np.zeros(n) for k in names})
        v = trackopt.p_go(problem, design, fixed, samples=1)
        assert set(np.unique(v)) <= {0.0, 1.0}
        for j in range(15):
            assert bool(v[j]) == verdict_by_hand(pd_, design, {k: float(draws[k][j]) for k in names}), (i, j)
        q = v.mean()
        se = np.sqrt(q * (1 - q) / n + p[i] * (1 - p[i]) / n_map)
        assert abs(p[i] - q) <= 4 * se + 1e-12, f"cell {i}: dask {p[i]} independent {q} (SE {se})"
        inside += 0.02 < p[i] < 0.98
    assert inside >= 6, p


def test_a_killed_worker_changes_nothing(client):
    from distributed.comm.core import CommClosedError

    f = fields(30, 40)
    ref = trackopt.p_go(PROBLEM, DESIGN, f, samples=1024, seed=5)
    lazy = trackopt.dask.p_go(PROBLEM, DESIGN, dataset(f, (6, 8)), samples=1024, seed=5)
    before = set(client.scheduler_info()["workers"])
    future = client.compute(lazy)
    victim = None
    deadline = time.monotonic() + 60
    while victim is None and time.monotonic() < deadline:
        busy = [w for w, tasks in client.processing().items() if tasks]
        if busy and not future.done():
            victim = busy[0]
        else:
            time.sleep(0.02)
    assert victim is not None and not future.done()
    try:
        client.run(lambda: os._exit(1), workers=[victim])
    except (CommClosedError, OSError):
        pass  # the worker died while answering: expected
    got = future.result(timeout=300)
    same(got.values, ref)
    client.wait_for_workers(2, timeout=60)
    assert victim not in set(client.scheduler_info()["workers"]) and victim in before


def test_the_national_map_example_writes_a_cog(tmp_path):
    p = subprocess.run(
        [sys.executable, str(REPO / "examples" / "national_map.py"), "--demo", str(tmp_path), "--workers", "2",
         "--samples", "32", "--chunks", "32"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )
    assert p.returncode == 0, p.stderr
    with rasterio.open(tmp_path / "p_go.tif") as src:
        assert src.crs.to_epsg() == 32647 and src.dtypes[0] == "float32" and src.nodata == -9999.0
        assert src.profile["tiled"] and src.profile["compress"] == "deflate"
        assert src.tags(ns="IMAGE_STRUCTURE").get("LAYOUT") == "COG"
        got = src.read(1, masked=True).filled(np.nan)
    ins = {}
    for name in ("mat_stiffness_kn_m3", "mat_stiffness_kn_m3_sd", "peat_stiffness_kn_m3"):
        with rasterio.open(tmp_path / f"{name}.tif") as src:
            ins[name] = src.read(1).astype(np.float64)
    same(got, trackopt.p_go(PROBLEM, DESIGN, ins, samples=32).astype(np.float32))
