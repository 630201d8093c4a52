"""A trackopt optimisation problem as a pymoo ``Problem`` (pymoo is imported with this module).

::

    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.optimize import minimize
    from trackopt.pymoo import DesignProblem, IntegerRounding

    problem = DesignProblem("problems/sepang-buildable.json")
    result = minimize(problem, GA(pop_size=100, repair=IntegerRounding()), ("n_gen", 200), seed=1)
    problem.design(result.X)        # the design fields of the best point, integers as int

The variables are the problem file's free ``variables`` (continuous ones, then ``road_wheels`` and
``sprocket_teeth`` when they range over more than one value, as integers: :attr:`DesignProblem.integer`
marks their columns, and :class:`IntegerRounding` keeps them whole in the population). Each
evaluation of a population is one call of :func:`trackopt.evaluate_many` at the objective's slip.

- ``F``: the objective, negated for ``maximize`` (pymoo minimises).
- ``G ≤ 0``: one row per limit, ``(v − max)/s − tol`` and ``(min − v)/s − tol`` with ``s`` the
  limit's scale (``|limit|``, or 0.01 for a zero limit) and ``tol`` trackopt's feasibility
  tolerance (1e-7): a row is ≤ 0 exactly when ``trackopt solve`` counts the limit as kept.
- A design the model refuses (a buried sprocket, …) gets :data:`REFUSED` in ``F`` and in every
  row of ``G``, worse than any design the model evaluates.
"""

from __future__ import annotations

from typing import Any, Dict

import numpy as np

try:
    from pymoo.core.problem import Problem as _PymooProblem
    from pymoo.core.repair import Repair as _PymooRepair
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("trackopt.pymoo needs pymoo: pip install pymoo") from e

import trackopt

#: Scaled violation below which a limit counts as kept (trackopt's ``tol::FEASIBILITY_TOL``).
FEASIBILITY_TOL = 1e-7
#: ``F`` and every ``G`` row of a design the model refuses.
REFUSED = 1e9


def _scale(limit: float) -> float:
    """A limit's scale, as trackopt scales constraint rows (``tol::row_scale``)."""
    return abs(limit) if abs(limit) > 1e-12 else 1e-2


class DesignProblem(_PymooProblem):
    """A trackopt optimisation problem as a single-objective pymoo ``Problem``.

    Args:
        problem: a :class:`trackopt.Problem`, or a path or dict to read one from. It needs
            ``variables`` and an ``objective`` at a fixed slip; a ``reliability`` section or an
            objective at ``peak_over_slip`` is refused (:class:`trackopt.ProblemError`).
    """

    def __init__(self, problem: Any, **kwargs: Any) -> None:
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
        #: Names of the variables, in the order of the columns of X.
        self.names = [v["name"] for v in spec["variables"]]
        #: True for the integer columns (road_wheels, sprocket_teeth).
        self.integer = np.array([v["integer"] for v in spec["variables"]], dtype=bool)
        self.sign = -1.0 if spec["objective"]["sense"] == "maximize" else 1.0
        self._rows = []
        for c in spec["constraints"]:
            if c["max"] is not None:
                self._rows.append((c["metric"], 1.0, c["max"]))
            if c["min"] is not None:
                self._rows.append((c["metric"], -1.0, c["min"]))
        xl = np.array([v["min"] for v in spec["variables"]], dtype=float)
        xu = np.array([v["max"] for v in spec["variables"]], dtype=float)
        vtype = [int if i else float for i in self.integer]
        super().__init__(
            n_var=len(self.names),
            n_obj=1,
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
        """One point's design fields as a dict (integers as int), for :func:`trackopt.evaluate`
        after ``{**trackopt.evaluate(p)["design"], **problem.design(x)}``."""
        cols = self.columns(np.asarray(x, dtype=float).reshape(1, -1))
        return {k: (int(v[0]) if k in ("road_wheels", "sprocket_teeth") else float(v[0])) for k, v in cols.items()}

    def _evaluate(self, X: np.ndarray, out: Dict[str, Any], *args: Any, **kwargs: Any) -> None:
        r = trackopt.evaluate_many(self.trackopt_problem, self.columns(X), slip=self.spec["objective"]["slip"])
        ok = r["ok"]
        F = self.sign * r[self.spec["objective"]["metric"]]
        G = np.empty((len(ok), len(self._rows)))
        for j, (metric, direction, limit) in enumerate(self._rows):
            G[:, j] = direction * (r[metric] - limit) / _scale(limit) - FEASIBILITY_TOL
        F = np.where(ok, F, REFUSED)
        G[~ok, :] = REFUSED
        out["F"] = F.reshape(-1, 1)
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
