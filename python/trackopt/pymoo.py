"""A trackopt optimisation problem as a pymoo ``Problem`` (pymoo is imported with this module).

::

    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.optimize import minimize
    import trackopt
    from trackopt.pymoo import DesignProblem, IntegerRounding

    p = trackopt.Problem(trackopt.init("study")["sepang-buildable"])
    problem = DesignProblem(p)
    result = minimize(problem, GA(pop_size=40, repair=IntegerRounding()), ("n_gen", 20), seed=1)
    design = problem.design(result.X)   # the design fields of the best point, integers as int
    trackopt.evaluate(p, design=problem.full_design(result.X))["performance"]["tractive_efficiency"]

Several objectives (NSGA-II on the tractive efficiency against the footprint)::

    from pymoo.algorithms.moo.nsga2 import NSGA2
    front = DesignProblem(p, objectives={"tractive_efficiency": "maximize", "footprint_m2": "minimize"})
    result = minimize(front, NSGA2(pop_size=40, repair=IntegerRounding()), ("n_gen", 20), seed=1)
    result.F[:, 0] * -1, result.F[:, 1]  # eta (pymoo minimises: negated) and the footprint, m²

The variables are the problem file's free ``variables`` (continuous ones, then ``road_wheels`` and
``sprocket_teeth`` when they range over more than one value, as integers: :attr:`DesignProblem.integer`
marks their columns, and :class:`IntegerRounding` keeps them whole in the population). Each
evaluation of a population is one call of :func:`trackopt.evaluate_many` at the objective's slip,
computing only the objectives and the limited metrics.

- ``F``: one column per objective, negated for ``maximize`` (pymoo minimises).
- ``G ≤ 0``: one row per limit, ``(v − max)/s − tol`` and ``(min − v)/s − tol`` with ``s`` the
  limit's scale and ``tol`` trackopt's feasibility tolerance, both read from the library
  (:data:`FEASIBILITY_TOL`, ``trackopt._native.row_scale``): a row is ≤ 0 exactly when
  ``trackopt solve`` counts the limit as kept.
- A design the model refuses (a buried sprocket, …) gets :data:`REFUSED` in ``F`` and in every
  row of ``G``, worse than any design the model evaluates.
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

try:
    from pymoo.core.problem import Problem as _PymooProblem
    from pymoo.core.repair import Repair as _PymooRepair
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("trackopt.pymoo needs pymoo: pip install pymoo") from e

import trackopt
from trackopt import _native

#: Scaled violation below which a limit counts as kept: the library's own (``tol::FEASIBILITY_TOL``).
FEASIBILITY_TOL: float = _native.feasibility_tolerance()
#: ``F`` and every ``G`` row of a design the model refuses.
REFUSED = 1e9

Objectives = Union[None, Mapping[str, str], Sequence[Tuple[str, str]]]


def _objectives(problem: trackopt.Problem, spec: Dict[str, Any], objectives: Objectives) -> List[Tuple[str, str]]:
    """The objectives as (metric, sense) pairs, checked: the problem file's without ``objectives``."""
    if objectives is None:
        return [(spec["objective"]["metric"], spec["objective"]["sense"])]
    pairs = list(objectives.items()) if isinstance(objectives, Mapping) else [tuple(o) for o in objectives]
    if not pairs:
        raise trackopt._refuse("objectives: give at least one (metric, 'maximize' or 'minimize')", "objectives")
    out = []
    for metric, sense in pairs:
        if sense not in ("maximize", "minimize"):
            raise trackopt._refuse(
                f"objectives.{metric}: sense {sense!r} is not 'maximize' or 'minimize'", f"objectives.{metric}"
            )
        out.append((str(metric), str(sense)))
    try:
        trackopt.evaluate_many(problem, {}, metrics=[m for m, _ in out], margins=False)
    except trackopt.ProblemError as e:
        raise trackopt._refuse(str(e).replace("metrics: ", "objectives: ", 1), "objectives") from None
    return out


class DesignProblem(_PymooProblem):
    """A trackopt optimisation problem as a pymoo ``Problem``, with one objective or several.

    Args:
        problem: a :class:`trackopt.Problem`, or a path or dict to read one from. It needs
            ``variables`` and an ``objective`` at a fixed slip; a ``reliability`` section or an
            objective at ``peak_over_slip`` is refused (:class:`trackopt.ProblemError`).
        objectives: None (the problem file's objective), or several, as a mapping (or a list of
            pairs) from metric name to ``"maximize"`` or ``"minimize"``, for NSGA-II and other
            multi-objective algorithms. All are evaluated at the problem objective's slip.
    """

    def __init__(self, problem: Any, objectives: Objectives = None, **kwargs: Any) -> None:
        self.trackopt_problem = trackopt._problem(problem)
        spec = self.trackopt_problem.optimisation()
        if spec["reliability"]:
            raise trackopt._refuse(
                "reliability: the pymoo adapter has no chance constraint; use trackopt.solve", "reliability"
            )
        if spec["objective"]["slip"] is None:
            raise trackopt._refuse(
                "objective.peak_over_slip: the pymoo adapter evaluates at a fixed slip; give objective.slip",
                "objective.peak_over_slip",
            )
        if not spec["variables"]:
            raise trackopt._refuse("variables: the problem has no free variable", "variables")
        self.spec = spec
        #: The objectives, as (metric, sense) pairs: the columns of F.
        self.objectives = _objectives(self.trackopt_problem, spec, objectives)
        #: Names of the variables, in the order of the columns of X.
        self.names = [v["name"] for v in spec["variables"]]
        #: True for the integer columns (road_wheels, sprocket_teeth).
        self.integer = np.array([v["integer"] for v in spec["variables"]], dtype=bool)
        self.signs = np.array([-1.0 if s == "maximize" else 1.0 for _, s in self.objectives])
        self._rows: List[Tuple[str, float, float, float]] = []
        for c in spec["constraints"]:
            for direction, limit in ((1.0, c["max"]), (-1.0, c["min"])):
                if limit is not None:
                    self._rows.append((c["metric"], direction, limit, _native.row_scale(limit)))
        self._metrics = list(dict.fromkeys([m for m, _ in self.objectives] + [c["metric"] for c in spec["constraints"]]))
        xl = np.array([v["min"] for v in spec["variables"]], dtype=float)
        xu = np.array([v["max"] for v in spec["variables"]], dtype=float)
        vtype = [int if i else float for i in self.integer]
        super().__init__(
            n_var=len(self.names),
            n_obj=len(self.objectives),
            n_ieq_constr=len(self._rows),
            xl=xl,
            xu=xu,
            vtype=vtype,
            **kwargs,
        )

    def columns(self, X: np.ndarray) -> Dict[str, np.ndarray]:
        """The design columns of a population X (one row per design): the variables, integers
        rounded to the nearest whole number, and the fixed variables."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        cols = {}
        for k, name in enumerate(self.names):
            cols[name] = np.rint(X[:, k]) if self.integer[k] else X[:, k]
        for name, value in self.spec["fixed"].items():
            cols[name] = np.full(len(X), float(value))
        return cols

    def design(self, x: np.ndarray) -> Dict[str, Any]:
        """One point's variables (and fixed variables) as a dict, integers as int."""
        cols = self.columns(np.asarray(x, dtype=float).reshape(1, -1))
        return {k: (int(v[0]) if k in ("road_wheels", "sprocket_teeth") else float(v[0])) for k, v in cols.items()}

    def full_design(self, x: np.ndarray) -> Dict[str, Any]:
        """One point's whole design, for :func:`trackopt.evaluate`'s ``design``: the problem's
        design with the point's fields in place (a sprocket given by its teeth drops its
        diameter)."""
        d = {**trackopt.evaluate(self.trackopt_problem)["design"], **self.design(x)}
        if "sprocket_teeth" in self.design(x):
            d.pop("sprocket_pitch_diameter_m", None)
        return d

    def _evaluate(self, X: np.ndarray, out: Dict[str, Any], *args: Any, **kwargs: Any) -> None:
        r = trackopt.evaluate_many(
            self.trackopt_problem, self.columns(X), metrics=self._metrics,
            slip=self.spec["objective"]["slip"], margins=False,
        )
        ok = r["ok"]
        F = np.column_stack([sign * r[m] for sign, (m, _) in zip(self.signs, self.objectives)])
        G = np.empty((len(ok), len(self._rows)))
        for j, (metric, direction, limit, scale) in enumerate(self._rows):
            G[:, j] = direction * (r[metric] - limit) / scale - FEASIBILITY_TOL
        F[~ok, :] = REFUSED
        G[~ok, :] = REFUSED
        out["F"] = F
        out["G"] = G


class IntegerRounding(_PymooRepair):
    """A pymoo repair that rounds the integer columns of a :class:`DesignProblem` to whole
    numbers, so that the population holds the designs that are evaluated."""

    def _do(self, problem: Any, X: np.ndarray, **kwargs: Any) -> np.ndarray:
        X = np.array(X, dtype=float, copy=True)
        mask = getattr(problem, "integer", None)
        if mask is not None and mask.any():
            X[:, mask] = np.rint(X[:, mask])
        return X
