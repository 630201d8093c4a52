"""P(GO) of a design over a national peat raster, on a Dask cluster (issue 31).

    python examples/national_map.py PROBLEM DESIGN OUT.tif \\
        --raster mat_stiffness_kn_m3=mm.tif --raster mat_stiffness_kn_m3_sd=mm_sd.tif \\
        [--scheduler tcp://scheduler:8786] [--samples 256] [--seed 1]
    python examples/national_map.py --demo DIR     # small generated inputs, then the map

Opens each mean and SD GeoTIFF with rioxarray in chunks of 2048 x 2048, computes P(GO) with
``trackopt.dask.p_go`` on a ``dask.distributed.Client`` (the scheduler given, else a LocalCluster
on this machine), and writes a tiled, DEFLATE-compressed Float32 Cloud Optimized GeoTIFF (GDAL's
COG driver; a tiled GeoTIFF where the COG driver is missing), nodata -9999. The Dask dashboard
(printed) is the progress view.

Needs ``pip install 'trackopt[dask]'`` (dask, distributed, xarray, rioxarray).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def open_fields(specs, chunks=2048):
    """The dataset of the ``FIELD=FILE.tif`` rasters, dask-backed, nodata as NaN."""
    import rioxarray
    import xarray as xr

    fields = {}
    for spec in specs:
        name, sep, path = spec.partition("=")
        if not sep or not name or not path:
            raise SystemExit(f"--raster {spec!r}: expected FIELD=FILE.tif")
        a = rioxarray.open_rasterio(path, chunks=chunks, masked=True).squeeze("band", drop=True)
        fields[name] = a.astype("float64")
    return xr.Dataset(fields)


def write_map(p, out):
    """Writes P(GO) as a tiled, DEFLATE-compressed Float32 COG (a tiled GeoTIFF if GDAL has no
    COG driver, GDAL < 3.1). Returns the driver used."""
    import rasterio

    a = p.astype("float32").fillna(-9999.0).rio.write_nodata(-9999.0)
    if tuple(int(x) for x in rasterio.__gdal_version__.split(".")[:2]) >= (3, 1):
        a.rio.to_raster(out, driver="COG", compress="DEFLATE", blocksize=512)
        return "COG"
    a.rio.to_raster(out, tiled=True, compress="DEFLATE", blockxsize=512, blockysize=512)
    return "GTiff"


def demo_inputs(folder):
    """Small mean and SD rasters of m_m and k_p in UTM 47N, with a nodata road."""
    import numpy as np
    import rasterio
    from rasterio.transform import from_origin

    folder.mkdir(parents=True, exist_ok=True)
    h, w = 60, 80
    rows, cols = np.mgrid[0:h, 0:w]
    grids = {
        "mat_stiffness_kn_m3": (5.0 + 0.4 * cols + 0.1 * rows).astype("float32"),
        "mat_stiffness_kn_m3_sd": np.full((h, w), 8.0, dtype="float32"),
        "peat_stiffness_kn_m3": (150.0 + 1.5 * rows).astype("float32"),
    }
    grids["mat_stiffness_kn_m3"][20, :] = np.nan
    specs = []
    for name, data in grids.items():
        path = folder / f"{name}.tif"
        with rasterio.open(
            path, "w", driver="GTiff", height=h, width=w, count=1, dtype="float32", crs="EPSG:32647",
            transform=from_origin(730_000.0, 310_000.0, 30.0, 30.0), nodata=np.nan,
        ) as dst:
            dst.write(data, 1)
        specs.append(f"{name}={path}")
    return specs


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problem", nargs="?", default=str(REPO / "problems" / "sepang-buildable.json"))
    ap.add_argument("design", nargs="?", default=str(REPO / "results" / "sepang-buildable" / "result.json"))
    ap.add_argument("out", nargs="?")
    ap.add_argument("--raster", action="append", default=[], metavar="FIELD=FILE.tif")
    ap.add_argument("--scheduler", default=None, help="a scheduler address (tcp://host:8786); none: a LocalCluster")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: Dask's)")
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--chunks", type=int, default=2048)
    ap.add_argument("--demo", metavar="DIR", help="write small input rasters in DIR and map them to DIR/p_go.tif")
    args = ap.parse_args(argv)
    if args.demo:
        args.raster = demo_inputs(Path(args.demo))
        args.out = args.out or str(Path(args.demo) / "p_go.tif")
    if not args.raster or not args.out:
        ap.error("give OUT.tif and at least one --raster FIELD=FILE.tif (or --demo DIR)")

    from dask.distributed import Client, LocalCluster

    import trackopt.dask

    if args.scheduler:
        client = Client(args.scheduler)
    else:
        client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True))
    with client:
        print(f"dashboard: {client.dashboard_link}", file=sys.stderr)
        ds = open_fields(args.raster, chunks=args.chunks)
        p = trackopt.dask.p_go(args.problem, args.design, ds, samples=args.samples, seed=args.seed)
        # The blocks run on the workers; the map (4 bytes a cell) is gathered here and written.
        kind = write_map(p.compute(), args.out)
    print(f"wrote {args.out} ({kind}, {p.shape[0]} x {p.shape[1]} cells, {args.samples} draws each)")


if __name__ == "__main__":
    main()
