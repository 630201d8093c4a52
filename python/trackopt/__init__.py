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
        a = np.ascontiguousarray(np.asarray(values, dtype=np.float64))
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
            slips = np.ascontiguousarray(s)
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
