"""The trackopt model as an OpenMDAO ``ExplicitComponent`` (OpenMDAO is imported with this
module).

::

    import openmdao.api as om
    from trackopt.openmdao import TrackComponent

    prob = om.Problem()
    prob.model.add_subsystem("track", TrackComponent("problems/sepang-buildable.json",
                             inputs=["track_width_m", "contact_length_m"],
                             outputs=["tractive_efficiency", "max_sinkage_m"]), promotes=["*"])
    prob.setup()
    prob.set_val("track_width_m", 35.0, units="cm")
    prob.run_model()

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

from typing import Any, Dict, Optional, Sequence

import numpy as np

try:
    import openmdao.api as om
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("trackopt.openmdao needs OpenMDAO: pip install openmdao") from e

import trackopt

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

    Args:
        problem: a :class:`trackopt.Problem`, or a path or dict to read one from.
        inputs: design fields to expose as inputs (default: the problem's free ``variables``, or
            none for a problem without them).
        outputs: metrics to expose as outputs (default: an optimisation problem's objective and
            constrained metrics, else ``tractive_efficiency``).
        slip: the slip to evaluate at (default: the objective's slip, else ``operating.slip``).
    """

    def __init__(
        self,
        problem: Any,
        inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None,
        slip: Optional[float] = None,
        **kwargs: Any,
    ) -> None:
        self.trackopt_problem = trackopt._problem(problem)
        raw = self.trackopt_problem.to_dict()
        spec = self.trackopt_problem.optimisation() if raw.get("objective") else None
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
        fields = {f["name"]: f for f in trackopt.design_fields()}
        units = {m["name"]: m["unit"] for m in trackopt.metrics()}
        for name in inputs:
            if name not in fields:
                raise trackopt._refuse(
                    f"inputs: unknown design field `{name}`; valid fields: {', '.join(fields)}", "inputs"
                )
        for name in outputs:
            if name not in units:
                raise trackopt._refuse(f"outputs: unknown metric `{name}`; valid names: {', '.join(units)}", "outputs")
        self._to_given = trackopt.evaluate(self.trackopt_problem, slip=slip)
        self._to_inputs = list(dict.fromkeys(inputs))
        self._to_outputs = list(dict.fromkeys(outputs))
        self._to_continuous = [n for n in self._to_inputs if n not in _DISCRETE]
        self._to_units = units
        self._to_slip = self._to_given["performance"]["slip"]
        super().__init__(**kwargs)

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
        r = trackopt.evaluate_many(self.trackopt_problem, self._columns(inputs, discrete_inputs, 1), slip=self._to_slip)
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
        r = trackopt.evaluate_many(self.trackopt_problem, cols, slip=self._to_slip)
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
