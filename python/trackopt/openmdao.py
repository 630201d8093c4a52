"""The trackopt model as an OpenMDAO ``ExplicitComponent`` (OpenMDAO is imported with this
module).

::

    import openmdao.api as om
    from trackopt.openmdao import TrackComponent

    prob = om.Problem()
    prob.model.add_subsystem("track", TrackComponent(problem="problems/sepang-buildable.json",
                             inputs=["track_width_m", "contact_length_m"],
                             outputs=["tractive_efficiency", "max_sinkage_m"]), promotes=["*"])
    prob.setup()
    prob.set_val("track_width_m", 35.0, units="cm")
    prob.run_model()

or the whole optimisation of a problem file, its design variables, bounds, limits and objective
declared (:func:`problem`)::

    from trackopt.openmdao import problem
    prob = problem("problems/sepang-buildable.json")
    prob.run_driver()
    prob.get_val("tractive_efficiency")

Inputs are design fields (:func:`trackopt.design_fields`); outputs are metrics
(:func:`trackopt.metrics`). Units come from the field names (``_m``, ``_kn``, ``_kpa``, ``_deg``,
``_kmh``) and from the metric table; dimensionless ones have none. ``road_wheels``,
``sprocket_teeth`` and ``support_rollers`` are discrete inputs. Every input starts at the
problem's design; fields that are not inputs stay at the problem's design.

Partials of the outputs with respect to the continuous inputs are central differences, all of
them from one call of :func:`trackopt.evaluate_many` (2 designs per input). A design the model
refuses raises ``openmdao.api.AnalysisError`` with the model's message.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Sequence

import numpy as np

try:
    import openmdao.api as om
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("trackopt.openmdao needs OpenMDAO: pip install openmdao") from e

import trackopt
from trackopt import _native

#: Relative step of the central differences (scaled by max(|x|, 0.01)).
RELATIVE_STEP = 1e-6

_DISCRETE = ("road_wheels", "sprocket_teeth", "support_rollers")

_SUFFIX_UNITS = (("_kn_m3", "kN/m**3"), ("_kmh", "km/h"), ("_kpa", "kPa"), ("_kn", "kN"), ("_deg", "deg"), ("_m", "m"))

_METRIC_UNITS = {"-": None, "kN·m": "kN*m", "m²": "m**2"}


def field_units(name: str) -> Optional[str]:
    """OpenMDAO units of a design field, from its name's suffix (None: dimensionless)."""
    for suffix, units in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return units
    return None


def metric_units(unit: str) -> Optional[str]:
    """OpenMDAO units of a metric's unit in trackopt's metric table."""
    return _METRIC_UNITS.get(unit, unit)


class TrackComponent(om.ExplicitComponent):
    """trackopt's model as an OpenMDAO component.

    Options (``TrackComponent(problem=..., inputs=[...])``, or ``comp.options[...]`` before setup):

    - ``problem``: a :class:`trackopt.Problem`, or a path or dict to read one from.
    - ``inputs``: design fields to expose as inputs (None: the problem's free ``variables``, or
      none for a problem without them).
    - ``outputs``: metrics to expose as outputs (None: an optimisation problem's objective and
      constrained metrics, else ``tractive_efficiency``).
    - ``slip``: the slip to evaluate at (None: the objective's slip, else ``operating.slip``).

    An unknown input or output raises :class:`trackopt.ProblemError` at setup, with "did you mean".
    """

    def initialize(self) -> None:
        self.options.declare(
            "problem", types=(trackopt.Problem, str, os.PathLike, Mapping), recordable=False,
            desc="a trackopt.Problem, or a path or dict to read one from",
        )
        self.options.declare(
            "inputs", default=None, types=(list, tuple), allow_none=True,
            desc="design fields exposed as inputs (None: the problem's free variables)",
        )
        self.options.declare(
            "outputs", default=None, types=(list, tuple), allow_none=True,
            desc="metrics exposed as outputs (None: the objective and the constrained metrics)",
        )
        self.options.declare(
            "slip", default=None, types=float, allow_none=True,
            desc="the slip evaluated at (None: the objective's slip, else operating.slip)",
        )

    def _configure_trackopt(self) -> None:
        self.trackopt_problem = trackopt._problem(self.options["problem"])
        raw = self.trackopt_problem.to_dict()
        spec = self.trackopt_problem.optimisation() if raw.get("objective") else None
        inputs = self.options["inputs"]
        outputs = self.options["outputs"]
        slip = self.options["slip"]
        if inputs is None:
            inputs = [v["name"] for v in spec["variables"]] if spec else []
        if outputs is None:
            outputs = (
                [spec["objective"]["metric"]] + [c["metric"] for c in spec["constraints"]]
                if spec
                else ["tractive_efficiency"]
            )
        if slip is None and spec is not None:
            slip = spec["objective"]["slip"]
        fields = {f["name"] for f in trackopt.design_fields()}
        units = {m["name"]: m["unit"] for m in trackopt.metrics()}
        for name in inputs:
            if name not in fields:
                raise trackopt._refuse(f"inputs: {_native.unknown_field_message(name)}", "inputs")
        # Unknown metrics are refused by the library, with "did you mean".
        try:
            trackopt.evaluate_many(self.trackopt_problem, {}, metrics=list(outputs), margins=False)
        except trackopt.ProblemError as e:
            raise trackopt._refuse(str(e).replace("metrics: ", "outputs: ", 1), "outputs") from None
        self._to_given = trackopt.evaluate(self.trackopt_problem, slip=slip)
        self._to_inputs = list(dict.fromkeys(inputs))
        self._to_outputs = list(dict.fromkeys(outputs))
        self._to_continuous = [n for n in self._to_inputs if n not in _DISCRETE]
        self._to_units = units
        self._to_slip = self._to_given["performance"]["slip"]

    def _start(self, name: str) -> float:
        design = self._to_given["design"]
        if name in design:
            return design[name]
        if name == "sprocket_teeth":
            # The whole number of teeth nearest the design's sprocket: D = T_p / sin(pi/z).
            pitch, diameter = design["track_pitch_m"], design["sprocket_pitch_diameter_m"]
            return int(round(np.pi / np.arcsin(pitch / diameter)))
        return {"tread_m": float("nan"), "support_rollers": 0, "support_roller_diameter_m": 0.0}.get(name, 0)

    def setup(self) -> None:
        self._configure_trackopt()
        for name in self._to_inputs:
            if name in _DISCRETE:
                self.add_discrete_input(name, val=int(self._start(name)))
            else:
                self.add_input(name, val=float(self._start(name)), units=field_units(name))
        for name in self._to_outputs:
            value = self._to_given["performance"].get(name)
            self.add_output(
                name, val=float("nan") if value is None else value, units=metric_units(self._to_units[name])
            )

    def setup_partials(self) -> None:
        if self._to_continuous:
            self.declare_partials(self._to_outputs, self._to_continuous)

    def _columns(self, inputs: Any, discrete_inputs: Any, rows: int) -> Dict[str, np.ndarray]:
        cols = {n: np.full(rows, float(inputs[n][0])) for n in self._to_continuous}
        for n in self._to_inputs:
            if n in _DISCRETE:
                cols[n] = np.full(rows, float(discrete_inputs[n]))
        return cols

    def compute(self, inputs: Any, outputs: Any, discrete_inputs: Any = None, discrete_outputs: Any = None) -> None:
        r = trackopt.evaluate_many(
            self.trackopt_problem, self._columns(inputs, discrete_inputs, 1), metrics=self._to_outputs,
            slip=self._to_slip, margins=False,
        )
        if not r["ok"][0]:
            raise om.AnalysisError(str(r["reason"][0]))
        for name in self._to_outputs:
            outputs[name] = r[name][0]

    def compute_partials(self, inputs: Any, partials: Any, discrete_inputs: Any = None) -> None:
        k = len(self._to_continuous)
        if k == 0:
            return
        cols = self._columns(inputs, discrete_inputs, 2 * k + 1)
        steps = []
        for j, name in enumerate(self._to_continuous):
            x = cols[name][0]
            h = RELATIVE_STEP * max(abs(x), 1e-2)
            cols[name][2 * j] = x + h
            cols[name][2 * j + 1] = x - h
            steps.append(h)
        r = trackopt.evaluate_many(
            self.trackopt_problem, cols, metrics=self._to_outputs, slip=self._to_slip, margins=False
        )
        ok = r["ok"]
        if not ok[-1]:
            raise om.AnalysisError(str(r["reason"][-1]))
        for j, name in enumerate(self._to_continuous):
            h = steps[j]
            up, down, mid = 2 * j, 2 * j + 1, -1
            for out in self._to_outputs:
                v = r[out]
                if ok[up] and ok[down]:
                    d = (v[up] - v[down]) / (2 * h)
                elif ok[up]:
                    d = (v[up] - v[mid]) / h
                elif ok[down]:
                    d = (v[mid] - v[down]) / h
                else:
                    raise om.AnalysisError(f"{name}: the model refuses both steps ({r['reason'][up]})")
                partials[out, name] = d


def problem(
    p: Any,
    driver: Optional[Any] = None,
    integers: Optional[Mapping[str, int]] = None,
    reports: bool = False,
) -> Any:
    """A whole OpenMDAO ``Problem`` for a trackopt optimisation problem, set up and ready for
    ``run_driver()``: one :class:`TrackComponent` (promoted, named ``track``) with the problem
    file's continuous variables as design variables (their bounds), each limit of its
    ``constraints`` as a constraint (``lower``/``upper``), and its objective (``maximize`` as a
    negative ``scaler``), evaluated at the objective's slip.

    Args:
        p: a :class:`trackopt.Problem`, or a path or dict to read one from (an optimisation
            problem: ``variables`` and ``objective``; an objective at ``peak_over_slip`` or a
            ``reliability`` section is refused: :func:`trackopt.solve` handles those).
        driver: the driver (default ``ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9)``).
        integers: values of the integer variables (``road_wheels``, ``sprocket_teeth``), which a
            gradient driver cannot move: they are discrete inputs held at these values (default:
            the problem's design, e.g. pass ``trackopt.solve(p)["design"]``'s to polish an
            optimum).
        reports: OpenMDAO's report files (off by default).
    """
    tp = trackopt._problem(p)
    spec = tp.optimisation()
    if spec["reliability"]:
        raise trackopt._refuse("reliability: the OpenMDAO problem has no chance constraint; use trackopt.solve",
                               "reliability")
    if spec["objective"]["slip"] is None:
        raise trackopt._refuse("objective.peak_over_slip: the OpenMDAO problem evaluates at a fixed slip; "
                               "give objective.slip", "objective.peak_over_slip")
    variables = spec["variables"]
    continuous = [v for v in variables if not v["integer"]]
    whole = [v["name"] for v in variables if v["integer"]]
    given = dict(integers or {})
    for name in given:
        if name not in whole:
            raise trackopt._refuse(f"integers: `{name}` is not an integer variable of the problem "
                                   f"(those are: {', '.join(whole) or 'none'})", "integers")
    objective = spec["objective"]["metric"]
    if objective not in {m["name"] for m in trackopt.metrics()}:
        raise trackopt._refuse(f"objective: `{objective}` is a design field; the OpenMDAO problem optimises a metric",
                               "objective")
    outputs = list(dict.fromkeys([objective] + [c["metric"] for c in spec["constraints"]]))
    prob = om.Problem(reports=reports)
    comp = TrackComponent(problem=tp, inputs=[v["name"] for v in variables], outputs=outputs,
                          slip=float(spec["objective"]["slip"]))
    prob.model.add_subsystem("track", comp, promotes=["*"])
    for v in continuous:
        prob.model.add_design_var(v["name"], lower=v["min"], upper=v["max"])
    for c in spec["constraints"]:
        prob.model.add_constraint(c["metric"], lower=c["min"], upper=c["max"])
    scaler = -1.0 if spec["objective"]["sense"] == "maximize" else 1.0
    prob.model.add_objective(objective, scaler=scaler)
    prob.driver = driver if driver is not None else om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9, disp=False)
    prob.setup()
    for name, value in given.items():
        prob.set_val(name, int(value))
    return prob
