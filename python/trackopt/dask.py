"""P(GO) maps on Dask: a lazy xarray Dataset in, a lazy xarray DataArray out; a dask DataFrame
of terrain units in, the same frame with P(GO) out (issue 31).

Importing this module imports Dask and xarray; ``import trackopt`` alone does not. rioxarray is
used only when it is installed and the dataset carries a CRS.

:func:`p_go` maps :func:`trackopt.p_go` over the blocks of a dask-backed :class:`xarray.Dataset`
of terrain fields. Each block passes the global row-major index of its cells (from the block's
place in the whole array), so every cell gets the draws of ``(seed, index)`` alone: the result
does not depend on the chunking, on the number of workers, or on which worker computed a block,
and it is what ``trackopt map --raster ... --out FILE.tif`` writes for the same grid (there as
float32). A task has no side effect, so a task lost with a dying worker is recomputed by Dask to
the same values.

The problem and the design travel to the workers once: their JSON text is one key of the task
graph (a ``dask.delayed`` of it), a dependency of every block, and each worker process parses it
into a :class:`trackopt.Problem` once (a small cache keyed by the text's hash).

:func:`map_units` maps :func:`trackopt.map_units` over the partitions of a dask DataFrame (or a
dask-geopandas GeoDataFrame, when dask_geopandas is installed). Every unit's draws are the
common uniforms of ``(samples, seed)``, so a unit's result does not depend on the partition it
is in: the result is :func:`trackopt.map_units` on the computed frame.

Progress: the Dask dashboard (``client.dashboard_link``) shows the blocks as they finish.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
from typing import Any, Dict, Optional, Tuple

import dask
import dask.array as da
import numpy as np
import xarray as xr

import trackopt

__all__ = ["map_units", "p_go"]

_CACHE: Dict[str, Tuple[Any, Any]] = {}
_CACHE_LOCK = threading.Lock()
#: How many times this process has parsed a payload into a Problem (read by the tests through
#: ``client.run``).
builds = 0


def _design_value(design: Any) -> Any:
    """The design argument as JSON-ready data: None, or the dict of a design or result file."""
    if design is None:
        return None
    if isinstance(design, (str, os.PathLike)):
        with open(design, encoding="utf-8") as f:
            return json.load(f)
    if hasattr(design, "items"):
        return dict(design)
    raise TypeError(f"design= takes None, a path (str or os.PathLike) or a dict, not {type(design).__name__}")


def payload(problem: Any, design: Any) -> str:
    """The problem and design as one JSON text: what is shipped to the workers.

    """
    p = trackopt._problem(problem)
    d = _design_value(design)
    return json.dumps({"problem": p.to_dict(), "design": d}, sort_keys=True)


def _built(text: str) -> Tuple[Any, Any]:
    """This process's (Problem, design) of a payload, parsed once per process and payload."""
    global builds
    key = hashlib.sha256(text.encode()).hexdigest()
    with _CACHE_LOCK:
        hit = _CACHE.get(key)
        if hit is None:
            d = json.loads(text)
            hit = (trackopt.Problem(d["problem"]), d["design"])
            builds += 1
            _CACHE.clear()  # one problem at a time per process
            _CACHE[key] = hit
    return hit


def _block(*arrays: np.ndarray, text: str, names: Tuple[str, ...], shape: Tuple[int, ...],
           samples: int, seed: int, block_info: Optional[dict] = None) -> np.ndarray:
    """P(GO) of one block: its cells' global row-major indices from its place in the array."""
    problem, design = _built(text)
    loc = block_info[None]["array-location"]
    ranges = [np.arange(a, b, dtype=np.uint64) for a, b in loc]
    index = np.zeros(arrays[0].shape, dtype=np.uint64)
    stride = 1
    for axis in range(len(shape) - 1, -1, -1):
        view = [1] * len(shape)
        view[axis] = -1
        index = index + ranges[axis].reshape(view) * np.uint64(stride)
        stride *= shape[axis]
    return trackopt.p_go(problem, design, dict(zip(names, arrays)), samples=samples, seed=seed, index=index)


def p_go(problem: Any, design: Any, dataset: "xr.Dataset", *, samples: int = 4096, seed: int = 1) -> "xr.DataArray":
    """P(GO) of a design on each cell of a dask-backed Dataset of terrain fields, lazily.

    Args:
        problem: a :class:`trackopt.Problem`, or a path or dict to read one from.
        design: None (the problem's design), a path to a design or result file, or a dict.
        dataset: an :class:`xarray.Dataset` whose data variables are terrain fields
            (``mat_stiffness_kn_m3``…) and ``FIELD_sd``, all of the same dims and shape; numpy-
            or dask-backed (a numpy-backed one is taken as one block). A field not given takes
            the problem's value and distribution SD.
        samples: draws per cell.
        seed: the seed of the draws.

    Returns:
        A lazy float64 :class:`xarray.DataArray` named ``p_go`` with the dataset's dims, coords
        and chunks, and its rio CRS when it has one (NaN where any input is NaN). ``.compute()``
        it on a ``dask.distributed.Client`` to run on the cluster.

    Raises:
        ProblemError: the problem or design is refused (on the client, before any task runs).
        ValueError: the dataset has no data variable, or its variables differ in dims or chunks.
    """
    names = tuple(str(n) for n in dataset.data_vars)
    if not names:
        raise ValueError("dataset: no data variable; give terrain fields such as mat_stiffness_kn_m3")
    first = dataset[names[0]]
    for n in names[1:]:
        if dataset[n].dims != first.dims or dataset[n].shape != first.shape:
            raise ValueError(
                f"dataset.{n}: dims {dataset[n].dims} shape {dataset[n].shape} differ from "
                f"{names[0]}'s {first.dims} {first.shape}"
            )
    text = payload(problem, design)
    # The design, the field names and the samples are checked here, on the client, on no cells:
    # a bad one raises the ProblemError naming it before any task runs.
    built = json.loads(text)
    trackopt.p_go(trackopt._problem(problem), built["design"], {n: np.zeros(0) for n in names},
                  samples=samples, seed=seed)
    if first.chunks is None:
        base = da.from_array(np.asarray(first.values, dtype=np.float64), chunks=-1)
        chunks = base.chunks
    else:
        chunks = first.data.chunks
    arrays = []
    for n in names:
        v = dataset[n].data
        a = v.rechunk(chunks) if isinstance(v, da.Array) else da.from_array(np.asarray(v), chunks=chunks)
        arrays.append(a.astype(np.float64))
    token = dask.base.tokenize(text, names, samples, seed, *[a.name for a in arrays])
    shipped = dask.delayed(text, pure=True, name=f"trackopt-payload-{hashlib.sha256(text.encode()).hexdigest()[:16]}")
    out = da.map_blocks(
        _block,
        *arrays,
        text=shipped,
        names=names,
        shape=tuple(first.shape),
        samples=int(samples),
        seed=int(seed),
        dtype=np.float64,
        name=f"trackopt-p-go-{token}",
        meta=np.empty((0,) * len(first.shape), dtype=np.float64),
    )
    result = xr.DataArray(out, dims=first.dims, coords=first.coords, name="p_go",
                          attrs={"long_name": "P(GO)", "trackopt_samples": int(samples), "trackopt_seed": int(seed)})
    crs = _crs(dataset, first)
    if crs is not None:
        result = result.rio.write_crs(crs)
    return result


def _crs(dataset: "xr.Dataset", first: "xr.DataArray") -> Any:
    """The dataset's rio CRS, when rioxarray is installed and there is one."""
    try:
        import rioxarray  # noqa: F401  (registers the .rio accessor)
    except ImportError:
        return None
    for obj in (dataset, first):
        try:
            crs = obj.rio.crs
        except Exception:  # noqa: BLE001  (no CRS information of a kind rioxarray reads)
            crs = None
        if crs is not None:
            return crs
    return None


def _units_partition(part: Any, text: str, samples: int, seed: int, confidence: float,
                     unit_field: Optional[str], crs: Optional[str]) -> Any:
    """:func:`trackopt.map_units` of one partition (its summary dropped: it is of the partition)."""
    problem, design = _built(text)
    out = trackopt.map_units(problem, design, part, samples=samples, seed=seed, confidence=confidence,
                             unit_field=unit_field, crs=crs)
    out.attrs.clear()
    return out


def map_units(problem: Any, design: Any, frame: Any, *, samples: int = 4096, seed: int = 1,
              confidence: float = 0.95, unit_field: Optional[str] = None, crs: Optional[str] = None) -> Any:
    """P(GO) of a design on each terrain unit of a dask DataFrame, lazily, partition by partition.

    Args:
        problem: a :class:`trackopt.Problem`, or a path or dict to read one from.
        design: None (the problem's design), a path to a design or result file, or a dict.
        frame: a ``dask.dataframe.DataFrame`` of units in the columns :func:`trackopt.map_units`
            reads, or a ``dask_geopandas.GeoDataFrame`` (when dask_geopandas is installed).
        samples, seed, confidence, unit_field, crs: as for :func:`trackopt.map_units`.

    Returns:
        A lazy frame of the same kind with :data:`trackopt.MAP_UNITS_COLUMNS` added (without
        ``attrs["trackopt"]``: a summary needs every unit; compute it from the result). Computed,
        it equals :func:`trackopt.map_units` on the computed frame, whatever the partitions.

    Raises:
        ProblemError: on the client, before any task runs, for a problem, design, argument or
            column that :func:`trackopt.map_units` refuses (checked on the frame's empty meta).
            A bad row raises when its partition is computed, naming its index label; a unit
            name is checked once per partition, not across partitions.
    """
    if not hasattr(frame, "map_partitions") or not hasattr(frame, "_meta"):
        raise TypeError(f"frame= takes a dask DataFrame (dd.from_pandas(units, npartitions=…)), not "
                        f"{type(frame).__name__}; trackopt.map_units takes a pandas one")
    text = payload(problem, design)
    built = json.loads(text)
    kwargs = dict(samples=samples, seed=seed, confidence=float(confidence), unit_field=unit_field, crs=crs)
    # The meta: map_units of the empty meta frame, which checks everything but the rows here.
    meta = trackopt.map_units(trackopt._problem(problem), built["design"], frame._meta, **kwargs)
    meta.attrs.clear()
    shipped = dask.delayed(text, pure=True, name=f"trackopt-payload-{hashlib.sha256(text.encode()).hexdigest()[:16]}")
    token = dask.base.tokenize(text, kwargs)
    return frame.map_partitions(_units_partition, shipped, kwargs["samples"], kwargs["seed"], kwargs["confidence"],
                                unit_field, crs, meta=meta, token=f"trackopt-map-units-{token}")
