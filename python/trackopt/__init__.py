"""trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
their running gear, from Python.

Every function returns what the matching command of the ``trackopt`` binary prints with
``--format json``, as Python dicts and lists (the same keys, the same numbers)::

    import trackopt
    p = trackopt.Problem("problems/sepang-buildable.json")
    trackopt.evaluate(p)["performance"]["tractive_efficiency"]
    trackopt.solve(p)["objective"]["value"]

``evaluate_many`` evaluates many designs at once into NumPy arrays (in parallel, with the GIL
released). A problem, design or argument trackopt refuses raises :class:`ProblemError` (a
``ValueError``) with the command line's message. The adapters :mod:`trackopt.pymoo` and
:mod:`trackopt.openmdao` import their framework only when used.
"""

from __future__ import annotations

import os
from typing import Any, Mapping, Optional, Union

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


def evaluate_many(
    problem: ProblemLike,
    designs: Mapping[str, Any],
    slip: Any = None,
) -> dict:
    """Many designs at once: one NumPy array per metric, plus ``ok`` and ``reason``.

    Args:
        problem: a :class:`Problem`, or a path or dict to read one from.
        designs: a mapping from design field names (see :func:`design_fields`) to equal-length
            1-D arrays (anything ``numpy.asarray`` takes; a pandas DataFrame works too). Row ``i`` is
            the problem's design with each field's ``i``-th value in its place; fields not given
            come from the problem's design. ``sprocket_pitch_diameter_m`` replaces a sprocket given
            by its teeth; ``sprocket_teeth`` gives it by its teeth (D = T_p / sin(pi/z)); the two
            cannot both be given. ``road_wheels``, ``sprocket_teeth`` and ``support_rollers`` take
            whole numbers; ``tread_m`` may be NaN for "not given".
        slip: None (the problem's ``operating.slip``), one slip for every design, or a 1-D array
            of one slip per design (a 2-D array is refused, never flattened).

    Returns:
        A dict from every metric name (:func:`metrics`) to a float64 array; ``ok``, a bool array,
        False where the model refuses the design; ``reason``, an object array of str, the model's
        message for a refused design and ``""`` for an accepted one. A refused design has NaN in
        every metric and raises nothing. Row ``i`` holds the same numbers, bit for bit, as
        ``evaluate(problem, design_i, slip_i)["performance"]``.

    The designs are evaluated in parallel (rayon) with the GIL released.

    Raises:
        ProblemError: an unknown field, arrays of different lengths or of more than one
            dimension, both sprocket fields, a single slip outside (0, 1), or more than 2,000,000
            designs in one call (evaluate them in chunks).
        MemoryError: the results cannot be allocated.
    """
    p = _problem(problem)
    items = designs.items() if hasattr(designs, "items") else dict(designs).items()
    names = []
    columns = []
    for name, values in items:
        a = _c_aligned(np.asarray(values, dtype=np.float64))
        if a.ndim != 1:
            raise _refuse(f"designs.{name}: expected a 1-D array, got {a.ndim} dimensions", f"designs.{name}")
        names.append(str(name))
        columns.append(a)
    lengths = {len(c) for c in columns}
    if len(lengths) > 1:
        shown = ", ".join(f"{n}: {len(c)}" for n, c in zip(names, columns))
        raise _refuse(f"designs: every field needs one value per design; lengths {shown}", "designs")
    slips = None
    one_slip = None
    if slip is not None:
        s = np.asarray(slip, dtype=np.float64)
        if s.ndim == 0:
            one_slip = float(s)
        elif s.ndim == 1:
            slips = _c_aligned(s)
        else:
            raise _refuse(
                f"slip: expected one slip or a 1-D array of one slip per design, got {s.ndim} dimensions "
                f"(shape {s.shape})",
                "slip",
            )
    if lengths:
        n = lengths.pop()
    elif slips is not None:
        n = len(slips)
    else:
        n = 1
    return _native.evaluate_many_columns(p, names, columns, n, one_slip, slips)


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


# One docstring for each, the native function's (`problem` may also be a path or a dict here).
for _f in (sensitivity, sweep, calibrate, validate):
    _f.__doc__ = getattr(_native, _f.__name__).__doc__
del _f
