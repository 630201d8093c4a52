"""trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
their running gear, from Python.

Every function returns what the matching command of the ``trackopt`` binary prints with
``--format json``, as Python dicts and lists (the same keys, the same numbers)::

    import trackopt
    p = trackopt.Problem("problems/sepang-buildable.json")
    trackopt.evaluate(p)["performance"]["tractive_efficiency"]
    trackopt.solve(p)["objective"]["value"]

``evaluate_many`` evaluates many designs at once into NumPy arrays (in parallel, with the GIL
released); ``p_go`` and ``map_units`` are ``trackopt map`` on NumPy arrays and on (Geo)DataFrames. A problem, design or argument trackopt refuses raises :class:`ProblemError` (a
``ValueError``) with the command line's message. The adapters :mod:`trackopt.pymoo` and
:mod:`trackopt.openmdao` import their framework only when used.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import Problem, ProblemError, design_fields, metrics, presets, schema

__version__: str = _native.__version__

__all__ = [
    "Problem",
    "ProblemError",
    "__version__",
    "calibrate",
    "design_fields",
    "evaluate",
    "evaluate_many",
    "go_map",
    "init",
    "problems",
    "ManyResult",
    "MAP_UNITS_COLUMNS",
    "map_units",
    "metrics",
    "p_go",
    "presets",
    "schema",
    "sensitivity",
    "solve",
    "sweep",
    "validate",
]

ProblemLike = Union[Problem, str, "os.PathLike[str]", Mapping[str, Any]]
DesignArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]


def _refuse(message: str, field: Optional[str]) -> ProblemError:
    """A ProblemError raised on the Python side, with the attributes the native ones carry."""
    e = ProblemError(message)
    e.field = field
    e.exit_code = 2
    return e


def _c_aligned(a: np.ndarray) -> np.ndarray:
    """The array, C-contiguous and aligned (a copy only when it is not): arrays unpickled from
    out-of-band buffers, as Dask ships blocks, can be misaligned, which the native side refuses."""
    return np.require(a, requirements=["C", "A"])


def _problem(problem: ProblemLike) -> Problem:
    """A :class:`Problem` as it is, or one read from a path or a dict."""
    return problem if isinstance(problem, Problem) else Problem(problem)


def evaluate(problem: ProblemLike, design: Any = None, slip: Optional[float] = None) -> dict:
    """One design at one slip: the dict ``trackopt eval --format json`` prints.

    Keys: ``name``, ``model``, ``design``, ``terrain`` and ``performance`` (every metric of
    :func:`metrics`, by name).

    Args:
        problem: a :class:`Problem`, or a path or dict to read one from.
        design: None (the problem's design); a path (a solve's ``result.json``, a problem file or a
            bare design object, as ``eval --design FILE``); or the same JSON as a dict, so that the
            dict :func:`solve` returns can be passed as it is (its objective's slip comes with it).
        slip: the vehicle slip, a fraction in (0, 1), in place of the problem's (and a result's).

    Raises:
        ProblemError: the design or the slip is refused (the command line's message).
    """
    return _native.evaluate(_problem(problem), design, slip)


def solve(
    problem: ProblemLike, seed: Optional[int] = None, progress: bool = False, time_limit_s: Optional[float] = None
) -> dict:
    """The constrained optimum: the dict ``trackopt solve --format json`` prints.

    ``result["objective"]["value"]`` is the optimal objective, ``result["design"]`` the optimum (valid
    input to :func:`evaluate`'s ``design``), ``result["status"]`` one of ``optimal``,
    ``heuristic_optimal``, ``feasible``, ``time_limit`` and ``infeasible`` (``status_reason`` says
    why, ``certificate`` holds the evidence). An infeasible problem returns its dict (the
    least-violation design) and raises nothing. ``seed`` overrides ``solver.seed``,
    ``time_limit_s`` overrides ``solver.time_limit_s``; ``progress=True`` counts the integer
    branches on ``sys.stderr``. The GIL is released while it runs; Ctrl-C raises
    ``KeyboardInterrupt`` within a fraction of a second.

    Raises:
        ProblemError: the problem is not a valid optimisation problem.
    """
    return _native.solve(_problem(problem), seed, progress, time_limit_s)


class ManyResult(dict):  # type: ignore[type-arg]
    """The result of :func:`evaluate_many`: a dict of NumPy arrays, all of one shape (:attr:`shape`).

    Keys: every metric asked for (all of :func:`metrics` by default), by name, float64; ``ok``
    (bool: False where the model refuses the design); ``reason`` (object array of str: the model's
    message for a refused design, ``""`` for an accepted one); ``feasible`` (bool: accepted and
    keeping every limit of the problem's ``constraints`` within trackopt's feasibility tolerance, as
    ``trackopt solve`` judges it); and, for each limited metric ``M``, ``margin_M`` (float64: the
    distance to the nearer limit in the metric's unit, negative when broken, NaN when refused).
    A 1-D result goes straight into ``pandas.DataFrame(result)``.
    """

    @property
    def shape(self) -> Tuple[int, ...]:
        """The broadcast shape of the designs (and slips)."""
        return tuple(self["ok"].shape)

    @property
    def ok(self) -> np.ndarray:
        return self["ok"]

    @property
    def feasible(self) -> np.ndarray:
        return self["feasible"]

    @property
    def reason(self) -> np.ndarray:
        return self["reason"]

    @property
    def margins(self) -> Dict[str, np.ndarray]:
        """The margin of each limit, by metric name."""
        return {k[len("margin_"):]: v for k, v in self.items() if k.startswith("margin_")}


def _field_names() -> List[str]:
    return [f["name"] for f in design_fields()]


def _unknown_name(name: str, where: str) -> ProblemError:
    """The refusal of a name that is not a design field, with the library's "did you mean"."""
    return _refuse(f"{where.split('.')[0]}: {_native.unknown_field_message(name)}", where)


def _base_arg(base: Any) -> Any:
    """``base=`` as the native side takes it: None, a path or a dict (a :class:`Problem` as its dict)."""
    if isinstance(base, Problem):
        return base.to_dict()
    return base


def evaluate_many(
    problem: ProblemLike,
    designs: Any = None,
    names: Optional[Sequence[str]] = None,
    metrics: Union[None, str, Sequence[str]] = None,
    slip: Any = None,
    base: Any = None,
    *,
    margins: bool = True,
) -> ManyResult:
    """Many designs at once, in NumPy's terms: one array per metric asked for, plus ``ok``,
    ``reason``, ``feasible`` and the margin of each limit (:class:`ManyResult`).

    Args:
        problem: a :class:`Problem`, or a path or dict to read one from.
        designs: the designs, in one of two forms.

            - A mapping from design field names (:func:`design_fields`) to arrays (anything
              ``numpy.asarray`` takes; a pandas DataFrame works too). The arrays, and ``slip``,
              broadcast together as NumPy broadcasts them: a ``numpy.meshgrid`` pair gives a 2-D
              result, a scalar holds for every design.
            - A float array whose last axis holds the fields named by ``names`` (an ``(n, k)``
              array gives ``n`` designs; an ``(a, b, k)`` array an ``(a, b)`` result).

            A field not given comes from ``base``. ``sprocket_pitch_diameter_m`` replaces a
            sprocket given by its teeth; ``sprocket_teeth`` gives it by its teeth
            (D = T_p / sin(pi/z)); the two cannot both be given. ``road_wheels``,
            ``sprocket_teeth`` and ``support_rollers`` take whole numbers; ``tread_m`` may be NaN
            for "not given".
        names: the design field of each column of an array ``designs`` (required with an
            array; refused with a mapping).
        metrics: the metrics to compute (a name or a list of names; None: all of
            :func:`metrics`). Only these are filled: 2 asked, 2 arrays.
        slip: None (``base``'s slip when it is a solve result, else the problem's
            ``operating.slip``), or slips that broadcast with the designs.
        base: the design the fields not given come from: None (the problem's design), a solve
            result (its design, and its objective's slip when ``slip`` is None), a
            :class:`Problem`, a path or a dict, as :func:`evaluate`'s ``design``.
        margins: also the ``margin_M`` arrays (the limits are judged for ``feasible`` either way).

    Returns:
        A :class:`ManyResult`: arrays of the broadcast shape. A refused design has NaN in every
        metric and margin and raises nothing. Row ``i`` holds the same numbers, bit for bit, as
        ``evaluate(problem, design_i, slip_i)["performance"]``.

    The designs are evaluated in parallel (rayon) with the GIL released.

    Raises:
        ProblemError (a ``ValueError``): an array without ``names``, a name that is not a design
            field or an unknown metric (with "did you mean"), shapes that do not broadcast, both
            sprocket fields, a single slip outside (0, 1), or more than 2,000,000 designs in one
            call (evaluate them in chunks).
        MemoryError: the results cannot be allocated.
    """
    p = _problem(problem)
    pairs: List[Tuple[str, np.ndarray]] = []
    if designs is None:
        designs = {}
    if isinstance(designs, Mapping) or (hasattr(designs, "items") and hasattr(designs, "columns")):
        if names is not None:
            raise _refuse("names: give names= with an array of designs, not with a mapping of columns", "names")
        for key, values in designs.items():
            if not isinstance(key, str):
                raise _refuse(
                    f"designs: a mapping's keys are design field names (str), not {type(key).__name__} {key!r}; "
                    "for an array of designs give names=",
                    "designs",
                )
            pairs.append((key, np.asarray(values, dtype=np.float64)))
        lead: Tuple[int, ...] = ()
    else:
        try:
            X = np.asarray(designs, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise _refuse(f"designs: expected a mapping of columns or a float array ({e})", "designs") from None
        if names is None:
            raise _refuse(
                f"designs: an array of shape {X.shape} needs names=, the design field of each of its "
                f"{X.shape[-1] if X.ndim else 0} columns (e.g. names=['track_width_m', 'contact_length_m'])",
                "names",
            )
        names = [names] if isinstance(names, str) else list(names)
        if X.ndim == 0 or X.shape[-1] != len(names):
            raise _refuse(
                f"names: {len(names)} names for an array of shape {X.shape}: its last axis holds the fields, "
                "one name each",
                "names",
            )
        lead = X.shape[:-1]
        pairs = [(str(n), X[..., k]) for k, n in enumerate(names)]
    known = set(_field_names())
    seen = set()
    for n, _ in pairs:
        if n not in known:
            raise _unknown_name(n, "names" if lead or names is not None else f"designs.{n}")
        if n in seen:
            raise _refuse(f"designs: `{n}` is given twice", "designs")
        seen.add(n)
    if isinstance(metrics, str):
        metrics = [metrics]
    elif metrics is not None:
        metrics = [str(m) for m in metrics]
    s = None if slip is None else np.asarray(slip, dtype=np.float64)
    shapes = [a.shape for _, a in pairs] + ([s.shape] if s is not None else [])
    try:
        shape = np.broadcast_shapes(lead, *shapes) if shapes else lead
    except ValueError:
        shown = ", ".join([f"{n}: {a.shape}" for n, a in pairs] + ([f"slip: {s.shape}"] if s is not None else []))
        field = "slip" if s is not None and np.broadcast_shapes(*[a.shape for _, a in pairs] or [()]) else "designs"
        raise _refuse(f"{field}: the shapes of the designs and the slip do not broadcast ({shown})", field) from None
    columns = [_c_aligned(np.broadcast_to(a, shape).ravel()) for _, a in pairs]
    one_slip: Optional[float] = None
    slips = None
    if s is not None:
        if s.ndim == 0 and (columns or shape == ()):
            one_slip = float(s)
        else:
            slips = _c_aligned(np.broadcast_to(s, shape).ravel())
    if not columns and slips is None:
        # No field and one slip: one design, the base.
        shape = ()
    r = _native.evaluate_many_columns(
        p, [n for n, _ in pairs], columns, _base_arg(base), metrics, one_slip, slips, margins
    )
    return ManyResult({k: v.reshape(shape) for k, v in r.items()})


def p_go(
    problem: ProblemLike,
    design: DesignArg,
    fields: Mapping[str, Any],
    *,
    samples: int = 4096,
    seed: int = 1,
    index: Any = None,
    confidence: Optional[float] = None,
) -> Any:
    """P(GO) of a design on each cell of terrain arrays: ``trackopt map --raster`` from NumPy.

    Args:
        problem: a :class:`Problem`, or a path or dict to read one from (its GO rule, terrain and
            terrain distributions).
        design: None (the problem's design), a path or a dict, as for :func:`evaluate`.
        fields: a mapping from terrain field names (``mat_stiffness_kn_m3``…) and ``FIELD_sd`` to
            arrays of one shape (the cell's mean and SD). A field not given takes the problem's
            value and distribution SD.
        samples: draws per cell.
        seed: the seed of the draws.
        index: each cell's global index (an integer array of the same shape); default the flat
            row-major index, ``row * width + column`` for a 2-D array. A cell's draws depend only
            on ``(seed, index)``: the same cell gives the same value alone, in a tile or in the
            whole raster, and the value ``trackopt map --raster … --out FILE.tif`` writes (there
            as float32).
        confidence: also return the lower bound of the Wilson interval of P(GO) at this level.

    Returns:
        A float64 array of the fields' shape (NaN where any input is NaN), or with ``confidence``
        the pair (P(GO), its lower bound).

    The cells are computed in parallel with the GIL released; Ctrl-C stops the run.

    Raises:
        ProblemError: an unknown field, arrays of different shapes, a value outside its field's
            range, ``samples`` outside [1, 2^20].
    """
    p = _problem(problem)
    items = fields.items() if hasattr(fields, "items") else dict(fields).items()
    names = []
    columns = []
    shape = None
    for name, values in items:
        a = np.asarray(values, dtype=np.float64)
        if shape is None:
            shape = a.shape
        elif a.shape != shape:
            raise _refuse(f"fields.{name}: shape {a.shape} differs from {shape}", f"fields.{name}")
        names.append(str(name))
        columns.append(_c_aligned(a.ravel()))
    if shape is None:
        if index is None:
            raise _refuse("fields: give at least one terrain array, or index", "fields")
        shape = np.asarray(index).shape
    n = int(np.prod(shape, dtype=np.int64))
    if index is None:
        idx = np.arange(n, dtype=np.uint64)
    else:
        i = np.asarray(index)
        if i.shape != shape:
            raise _refuse(f"index: shape {i.shape} differs from the fields' {shape}", "index")
        if i.size and (not np.issubdtype(i.dtype, np.integer) or i.min() < 0):
            raise _refuse("index: expected non-negative integers", "index")
        idx = _c_aligned(i.astype(np.uint64).ravel())
    out, low = _native.p_go_columns(p, design, names, columns, idx, int(samples), int(seed), confidence)
    if confidence is None:
        return out.reshape(shape)
    return out.reshape(shape), low.reshape(shape)


#: The columns :func:`map_units` adds (or replaces), in order.
MAP_UNITS_COLUMNS = (
    "area_ha",
    "area_source",
    "p_go",
    "p_go_low",
    "p_go_high",
    "go_at_mean",
    "most_broken",
    "most_broken_share",
)


def _geo_frame(units: Any) -> bool:
    """Whether ``units`` is a GeoDataFrame, without importing geopandas (a GeoDataFrame's
    module is imported already)."""
    import sys

    gpd = sys.modules.get("geopandas")
    return gpd is not None and isinstance(units, gpd.GeoDataFrame)


def _crs_name(crs: Any) -> Optional[str]:
    """A GeoDataFrame's CRS as an authority string (``EPSG:32647``, ``OGC:CRS84``), else its
    name; None without one."""
    if crs is None:
        return None
    try:
        auth = crs.to_authority()
    except Exception:  # noqa: BLE001  (a CRS pyproj cannot match to an authority)
        auth = None
    if auth is not None:
        return f"{auth[0]}:{auth[1]}"
    return str(getattr(crs, "name", crs))


def map_units(
    problem: ProblemLike,
    design: DesignArg,
    units: Any,
    *,
    samples: int = 4096,
    seed: int = 1,
    confidence: float = 0.95,
    unit_field: Optional[str] = None,
    crs: Optional[str] = None,
) -> Any:
    """P(GO) of a design on each terrain unit of a pandas DataFrame or a geopandas GeoDataFrame:
    ``trackopt map --units`` on a frame.

    Args:
        problem: a :class:`Problem`, or a path or dict to read one from (its GO rule, terrain and
            terrain distributions).
        design: None (the problem's design), a path or a dict, as for :func:`evaluate`.
        units: the units, one a row, in the columns of a units CSV (a DataFrame) or the
            properties of a units GeoJSON (a GeoDataFrame): ``unit`` (the name, text or a
            number), ``area_ha``, any terrain field ``FIELD`` and its ``FIELD_sd``. NaN or None in
            a terrain column takes the problem's value (its distribution's SD), as an empty cell
            does. A GeoDataFrame's Polygon and MultiPolygon geometry is checked as a GeoJSON's and
            gives ``area_ha`` where it is missing: geodesic on WGS84 for lon/lat, planar for a CRS
            in metres, as the command computes it. A plain DataFrame's ``WKT`` column is read as a
            units CSV's. Every other column is kept as it is.
        samples: draws per unit.
        seed: the seed of the draws (every unit gets the same common uniforms of
            ``(samples, seed)``: a unit's result does not depend on the other rows).
        confidence: the P(GO) a unit needs to count as reliably GO, for the summary in
            ``result.attrs["trackopt"]`` (the command's ``--confidence``).
        unit_field: the column that names the units, in place of ``unit`` (``--unit-field``).
        crs: a plain DataFrame's CRS of its ``WKT`` column (``--crs EPSG:NNNN``); a GeoDataFrame
            has its own.

    Returns:
        A new frame of the same kind, index, rows, geometry and CRS, with the columns
        :data:`MAP_UNITS_COLUMNS` added (or replaced): ``area_ha`` (NaN without one) and
        ``area_source`` (``area_ha``, ``geodesic WGS84``, ``planar EPSG:…``, ``none``), ``p_go``,
        ``p_go_low`` and ``p_go_high`` (the 95 % Wilson interval), ``go_at_mean`` (bool),
        ``most_broken`` (the rule broken on most draws, None if none) and
        ``most_broken_share``. The numbers are bit for bit what ``trackopt map --units FILE
        --samples N --seed S`` writes for the same file. ``attrs["trackopt"]`` holds the
        summary: ``area_go_share``, ``area_go_share_low``, ``area_mean_p_go`` (area-weighted,
        units without an area weigh 1), ``confidence``, ``samples``, ``seed``, ``go_rule``.

    geopandas is never imported by this function. The units are computed in parallel with the
    GIL released; Ctrl-C stops the run.

    Raises:
        ProblemError: what ``trackopt map --units`` refuses, naming the row (its position, from
            0, and its index label) and the column: no ``unit`` column, a unit without a name or
            given twice, a non-numeric or infinite value, a value outside its field's range, a
            column one or two letters from a terrain field, a geometry that is not a valid
            Polygon or MultiPolygon, no area where the CRS's unit is unknown; ``samples``
            outside [1, 2^20], ``confidence`` outside (0, 1].
    """
    import pandas as pd

    if not isinstance(units, pd.DataFrame):
        raise TypeError(f"units= takes a pandas DataFrame or a geopandas GeoDataFrame, not {type(units).__name__}")
    p = _problem(problem)
    geo = _geo_frame(units)
    geometry = None
    geometry_column = None
    layer_crs = crs
    frame = units
    if geo:
        if crs is not None:
            raise _refuse("crs= is for a plain DataFrame's WKT column; a GeoDataFrame has its own CRS", "crs")
        try:
            geoseries = units.geometry
        except AttributeError as e:
            raise _refuse(f"units: the GeoDataFrame has no active geometry column ({e})", "geometry") from None
        geometry_column = str(geoseries.name)
        geometry = [None if g is None else bytes(g) for g in geoseries.to_wkb()]
        layer_crs = _crs_name(units.crs)
        frame = units.drop(columns=[geoseries.name])
    names = [str(c) for c in frame.columns]
    columns = []
    for k in range(frame.shape[1]):
        s = frame.iloc[:, k]
        if pd.api.types.is_numeric_dtype(s.dtype) and not pd.api.types.is_bool_dtype(s.dtype):
            columns.append(np.ascontiguousarray(s.to_numpy(dtype=np.float64, na_value=np.nan)))
        else:
            columns.append(s.to_numpy(dtype=object))
    field = None if unit_field is None else str(unit_field)
    if field is not None and field in names:
        # The names as text, whatever the column's dtype.
        columns[names.index(field)] = frame.iloc[:, names.index(field)].to_numpy(dtype=object)
    elif "unit" in names and field is None:
        columns[names.index("unit")] = frame.iloc[:, names.index("unit")].to_numpy(dtype=object)
    r = _native.map_units_columns(
        p, design, names, columns, units.index, len(units), field, geo, geometry, geometry_column,
        layer_crs, samples, seed, float(confidence),
    )
    summary = r.pop("summary")
    out = units.copy()
    for name in MAP_UNITS_COLUMNS:
        values = r[name]
        dtype = object if name in ("area_source", "most_broken") else None
        out[name] = pd.Series(values, index=units.index, dtype=dtype)
    out.attrs["trackopt"] = summary
    return out


def sensitivity(
    problem: ProblemLike,
    design: DesignArg = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: bool = False,
) -> dict:
    return _native.sensitivity(_problem(problem), design, samples, seed, progress)


def sweep(
    problem: ProblemLike, design: Any = None, start: float = 0.01, stop: float = 0.50, step: float = 0.01
) -> dict:
    return _native.sweep(_problem(problem), design, start, stop, step)


def calibrate(problem: ProblemLike, progress: bool = False) -> dict:
    return _native.calibrate(_problem(problem), progress)


def validate(problem: ProblemLike) -> dict:
    return _native.validate(_problem(problem))


def go_map(
    problem: ProblemLike,
    x: Optional[str] = None,
    y: Optional[str] = None,
    *,
    units: Union[None, str, "os.PathLike[str]"] = None,
    design: Any = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    confidence: Optional[float] = None,
    unit_field: Optional[str] = None,
    crs: Optional[str] = None,
    progress: bool = False,
) -> dict:
    """The go/no-go map of ``trackopt map``: the dict its ``--format json`` prints.

    ``x`` and ``y`` are the grid's axes, ``"FIELD"`` (its default range) or
    ``"FIELD=MIN:MAX:N"`` (default ``mat_stiffness_kn_m3`` against ``peat_stiffness_kn_m3``);
    ``units`` a GeoJSON or CSV file of terrain units, each then given P(GO) on ``samples``
    seeded draws; ``design`` the design mapped (None: the problem's; a path, a dict or a
    ``solve`` result's file, as for :func:`evaluate`). A bad argument raises ``ProblemError``
    naming it (``x``, ``samples``, ...)::

        m = trackopt.go_map("problems/sepang-table6.json", "weight_kn=10:30:5", "cohesion_kpa=0.5:3:4")
        go = [c for c in m["cells"] if c["go"]]
    """
    return _native.go_map(
        _problem(problem),
        x,
        y,
        None if units is None else os.fspath(units),
        design,
        samples,
        seed,
        confidence,
        unit_field,
        crs,
        progress,
    )


def problems() -> List[str]:
    """The names of the problem files bundled with trackopt (``sepang-buildable``, ...), for
    :func:`init`. They are built into the package: no checkout is needed."""
    return [b["name"] for b in _native.bundled_problems()]


def init(folder: Union[str, "os.PathLike[str]"] = ".", overwrite: bool = False) -> Dict[str, Path]:
    """Writes the bundled problem files and the data they read into ``folder`` (``problems/`` and
    ``data/``, as in a trackopt checkout, so that their relative paths resolve), and returns the
    path of each problem file by name::

        paths = trackopt.init("study")
        p = trackopt.Problem(paths["sepang-buildable"])

    A file that exists with other content is refused (:class:`ProblemError`, naming it) unless
    ``overwrite``; nothing is written then.
    """
    _native.write_bundled(os.fspath(folder), overwrite)
    root = Path(folder)
    return {b["name"]: root / b["file"] for b in _native.bundled_problems()}


# One docstring for each, the native function's (`problem` may also be a path or a dict here).
for _f in (sensitivity, sweep, calibrate, validate):
    _f.__doc__ = getattr(_native, _f.__name__).__doc__
del _f
