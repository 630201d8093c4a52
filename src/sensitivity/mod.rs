//! Sensitivity around a chosen design (docs/MODEL.md §5): local derivatives and elasticities,
//! one-at-a-time perturbations and the tornado drawn from them ([`tornado`]), and the terrain
//! distributions that the global analysis ([`crate::gsa`]) samples.

pub mod analyse;
pub mod tornado;

use serde::Serialize;

use crate::fd;
use crate::model::{Design, MetricInfo, Range, Terrain, TerrainField, Variant};
pub use crate::problem::schema::{DistSpec, SensitivitySpec};
use crate::sweep::SlipPoint;
pub use crate::uncertainty::{default_distributions, distributions, inputs, TerrainDist, PHYSICAL};
pub use analyse::{
    analyse, analyse_with_progress, DesignChoice, MorrisRow, ReliabilityRow, Sensitivity, Settings, SobolRow,
};
pub use tornado::{tornado_at_optimum, tornado_of_problem, Tornado, TornadoEnd, TornadoRow};

/// What is evaluated: a design on a terrain at a slip point, read out as a list of metrics.
#[derive(Clone, Debug)]
pub struct Target {
    pub design: Design,
    pub terrain: Terrain,
    pub variant: Variant,
    pub slip: SlipPoint,
    /// The metrics to differentiate; the first is the objective.
    pub metrics: Vec<&'static MetricInfo>,
}

impl Target {
    /// Metric values of a design on a terrain, or `None` where the model refuses it.
    pub fn eval(&self, d: &Design, t: &Terrain) -> Option<Vec<f64>> {
        // (A sprocket given by its teeth follows the track pitch: `check` and the model resolve it.)
        d.check().ok()?;
        t.check().ok()?;
        let (p, _) = self.slip.evaluate(d, t, self.variant).ok()?;
        Some(self.metrics.iter().map(|m| (m.get)(&p)).collect())
    }
}

/// A parameter that sensitivity perturbs.
#[derive(Clone, Copy, Debug)]
pub enum Param {
    /// A design field, with the optimiser's bounds when it is a variable.
    Design { field: &'static crate::model::design::DesignField, bounds: Option<(f64, f64)> },
    /// A numeric terrain field.
    Terrain { field: TerrainField },
}

impl Param {
    pub fn name(&self) -> &'static str {
        match self {
            Param::Design { field, .. } => field.name,
            Param::Terrain { field } => field.name(),
        }
    }
    pub fn kind(&self) -> &'static str {
        match self {
            Param::Design { .. } => "design",
            Param::Terrain { .. } => "terrain",
        }
    }
    fn get(&self, d: &Design, t: &Terrain) -> f64 {
        match self {
            Param::Design { field, .. } => (field.get)(d),
            Param::Terrain { field } => t.get(*field),
        }
    }
    fn set(&self, d: &mut Design, t: &mut Terrain, v: f64) {
        match self {
            Param::Design { field, .. } => (field.set)(d, v),
            Param::Terrain { field } => *t.get_mut(*field) = v,
        }
    }
    fn domain(&self) -> Range {
        match self {
            Param::Design { field, .. } => field.range,
            Param::Terrain { field } => field.range(),
        }
    }
    /// A typical size for step scaling: the box width of a variable, else |value| (or 1e-3).
    fn typical(&self, value: f64) -> f64 {
        match self {
            Param::Design { bounds: Some((lo, hi)), .. } => (hi - lo).max(value.abs()),
            _ => value.abs().max(1e-3),
        }
    }
}

/// Derivative of every metric with respect to one parameter.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct LocalRow {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub kind: crate::version::Name,
    pub value: f64,
    /// `central`, or `forward`/`backward` (one-sided, second order) at a bound of the box or of
    /// the model's domain: the honest derivative there.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub difference: crate::version::Name,
    /// Step used, in the parameter's unit.
    pub step: f64,
    /// ∂metric/∂parameter, one per metric (`None` where the model refuses the perturbed point).
    pub derivative: Vec<Option<f64>>,
    /// (x/f)·∂f/∂x, one per metric (`None` where f = 0).
    pub elasticity: Vec<Option<f64>>,
    /// Largest relative disagreement between steps h and 10h over the metrics.
    pub step_disagreement: f64,
}

/// Local sensitivity of a target at its design.
pub fn local(target: &Target, params: &[Param]) -> Vec<LocalRow> {
    let base = target.eval(&target.design, &target.terrain);
    params
        .iter()
        .map(|p| {
            let x = p.get(&target.design, &target.terrain);
            let h = fd::scaled_step(1e-5, p.typical(x));
            let (lo, hi) = match p {
                Param::Design { bounds: Some(b), .. } => *b,
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            };
            let dom = p.domain();
            let inside = |v: f64| v >= lo && v <= hi && dom.contains(v);
            let at = |v: f64| {
                let (mut d, mut t) = (target.design, target.terrain);
                p.set(&mut d, &mut t, v);
                target.eval(&d, &t)
            };
            // Central where both sides lie in the box and the model's domain, else one-sided of
            // second order on the side that does (no first-order fallback: then no derivative).
            let deriv = |h: f64| -> (&'static str, Option<Vec<f64>>) {
                let probe = |step: f64| inside(x + step).then(|| at(x + step)).flatten();
                let point = |step: f64| probe(step).map(|values| fd::Point { offset: step, values });
                match fd::stencil(h, |_| true, point) {
                    Some(s) => {
                        let d = match (s.side, &base) {
                            (fd::Side::Central, _) => s.derivative(&[], h, fd::Formula::Differences),
                            (_, Some(f0)) => s.derivative(f0, h, fd::Formula::Differences),
                            (_, None) => None,
                        };
                        (s.side.name(), d)
                    }
                    None => (
                        if inside(x - h) && inside(x + h) {
                            "central"
                        } else if inside(x + 2.0 * h) {
                            "forward"
                        } else {
                            "backward"
                        },
                        None,
                    ),
                }
            };
            let (kind, d1) = deriv(h);
            let (_, d2) = deriv(10.0 * h);
            let n = target.metrics.len();
            let derivative: Vec<Option<f64>> = (0..n).map(|k| d1.as_ref().map(|d| d[k])).collect();
            let elasticity = (0..n)
                .map(|k| {
                    let f = base.as_ref()?[k];
                    let d = derivative[k]?;
                    (f.abs() > 1e-12).then(|| x / f * d)
                })
                .collect();
            // Relative to the derivative, floored at the metric's own scale per unit x.
            let floors: Vec<f64> =
                base.as_deref().unwrap_or(&[]).iter().map(|f| 1e-6 * f.abs().max(1e-9) / p.typical(x)).collect();
            let step_disagreement = fd::two_step_disagreement(d1.as_deref(), d2.as_deref(), &floors);
            LocalRow {
                parameter: p.name(),
                kind: p.kind(),
                value: x,
                difference: kind,
                step: h,
                derivative,
                elasticity,
                step_disagreement,
            }
        })
        .collect()
}

/// One perturbation of the one-at-a-time table.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct OatCell {
    /// Relative change of the parameter (−0.10, −0.05, +0.05, +0.10).
    pub change: f64,
    pub value: f64,
    /// Metric values (objective first), `None` where the model refuses the point.
    pub metrics: Option<Vec<f64>>,
    /// Every limit still holds.
    pub limits_hold: Option<bool>,
    /// The perturbed value leaves the optimiser's box for this variable.
    pub outside_bounds: bool,
}

/// One parameter's row of the one-at-a-time table.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct OatRow {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub kind: crate::version::Name,
    pub value: f64,
    pub cells: Vec<OatCell>,
    /// Largest |change of the objective| over the cells (the tornado order).
    pub effect: f64,
}

/// The relative changes of the one-at-a-time table.
pub const OAT_CHANGES: [f64; 4] = [-0.10, -0.05, 0.05, 0.10];

/// One-at-a-time table: each parameter at −10, −5, +5, +10 % (of its value; of its box width
/// when the value is 0), ranked by effect on the objective. `limits[k]` are the (min, max) of
/// metric k (the objective's entry is ignored).
pub fn one_at_a_time(target: &Target, params: &[Param], limits: &[(Option<f64>, Option<f64>)]) -> Vec<OatRow> {
    let base = target.eval(&target.design, &target.terrain);
    let f0 = base.as_ref().map(|b| b[0]);
    let mut rows: Vec<OatRow> = params
        .iter()
        .map(|p| {
            let x = p.get(&target.design, &target.terrain);
            let unit = if x.abs() > 1e-12 { x.abs() } else { p.typical(x) };
            let cells: Vec<OatCell> = OAT_CHANGES
                .iter()
                .map(|&c| {
                    let v = x + c * unit;
                    let (mut d, mut t) = (target.design, target.terrain);
                    p.set(&mut d, &mut t, v);
                    let metrics = target.eval(&d, &t);
                    let limits_hold = metrics.as_ref().map(|m| {
                        m.iter()
                            .zip(limits)
                            .skip(1)
                            .all(|(v, (lo, hi))| lo.is_none_or(|l| *v >= l) && hi.is_none_or(|h| *v <= h))
                    });
                    let outside_bounds =
                        matches!(p, Param::Design { bounds: Some((lo, hi)), .. } if v < *lo || v > *hi);
                    OatCell { change: c, value: v, metrics, limits_hold, outside_bounds }
                })
                .collect();
            let effect = cells.iter().filter_map(|c| Some((c.metrics.as_ref()?[0] - f0?).abs())).fold(0.0, f64::max);
            OatRow { parameter: p.name(), kind: p.kind(), value: x, cells, effect }
        })
        .collect();
    // Stable sort: ties keep the parameter order.
    rows.sort_by(|a, b| b.effect.partial_cmp(&a.effect).unwrap_or(std::cmp::Ordering::Equal));
    rows
}

/// Local sensitivity of the objective and every constrained metric at the optimum, over the
/// free design variables (integers fixed) and the terrain parameters.
pub fn local_at_optimum(spec: &crate::opt::spec::OptSpec, sol: &crate::opt::solve::Optimum) -> Vec<LocalRow> {
    let target = Target {
        design: sol.design,
        terrain: spec.problem.terrain,
        variant: spec.problem.variant,
        slip: spec.objective.slip,
        // A design-field objective has no sensitivity to differentiate: the constraints only.
        metrics: spec
            .objective
            .quantity
            .metric()
            .into_iter()
            .chain(spec.constraints.iter().map(|c| c.metric))
            .collect(),
    };
    local(&target, &parameters(&spec.variables))
}

/// The one-at-a-time table of the objective at the optimum, over the free design variables
/// (integers held) and the terrain parameters.
pub fn oat_at_optimum(spec: &crate::opt::spec::OptSpec, sol: &crate::opt::solve::Optimum) -> Vec<OatRow> {
    let target = Target {
        design: sol.design,
        terrain: spec.problem.terrain,
        variant: spec.problem.variant,
        slip: spec.objective.slip,
        metrics: spec.objective.quantity.metric().into_iter().collect(),
    };
    one_at_a_time(&target, &parameters(&spec.variables), &[(None, None)])
}

/// The parameters of a local or one-at-a-time analysis: the free design variables, then the six
/// terrain fields.
pub fn parameters(spec_vars: &[crate::opt::spec::Variable]) -> Vec<Param> {
    spec_vars
        .iter()
        .map(|v| Param::Design { field: v.field, bounds: Some((v.lower, v.upper)) })
        .chain(TerrainField::ALL.map(|field| Param::Terrain { field }))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{metric, preset};

    fn target(metrics: &[&str]) -> Target {
        Target {
            design: Design::table6(),
            terrain: preset("sepang-undrained-design").unwrap().terrain,
            variant: Variant::Default,
            slip: SlipPoint::Fixed(0.1),
            metrics: metrics.iter().map(|m| metric(m).unwrap()).collect(),
        }
    }

    #[test]
    fn ground_pressure_derivatives_are_analytic() {
        // σ = W/(2BL): ∂σ/∂B = −W/(2B²L) = −19.62/(2·0.09·2) = −54.5 kPa/m; elasticity −1.
        let t = target(&["ground_pressure_kpa"]);
        let b = Param::Design { field: Design::field("track_width_m").unwrap(), bounds: Some((0.2, 0.4)) };
        let l = Param::Design { field: Design::field("contact_length_m").unwrap(), bounds: Some((1.3, 2.2)) };
        let rows = local(&t, &[b, l]);
        assert!((rows[0].derivative[0].unwrap() + 19.62 / (2.0 * 0.09 * 2.0)).abs() < 1e-5);
        assert!((rows[0].elasticity[0].unwrap() + 1.0).abs() < 1e-8);
        assert!((rows[1].derivative[0].unwrap() + 19.62 / (2.0 * 0.3 * 4.0)).abs() < 1e-5);
        assert_eq!(rows[0].difference, "central");
        assert!(rows[0].step_disagreement < 1e-6, "{}", rows[0].step_disagreement);
    }

    #[test]
    fn internal_resistance_does_not_depend_on_terrain() {
        let t = target(&["internal_kn", "sinkage_rear_m"]);
        let rows = local(&t, &parameters(&[]));
        for r in &rows {
            assert_eq!(r.derivative[0], Some(0.0), "{}", r.parameter);
        }
        // Stiffer peat sinks less.
        let kp = rows.iter().find(|r| r.parameter == "peat_stiffness_kn_m3").unwrap();
        assert!(kp.derivative[1].unwrap() < 0.0);
    }

    #[test]
    fn bound_variables_get_one_sided_derivatives() {
        let t = target(&["ground_pressure_kpa"]);
        let b = Param::Design { field: Design::field("track_width_m").unwrap(), bounds: Some((0.2, 0.3)) };
        let r = &local(&t, &[b])[0];
        assert_eq!(r.difference, "backward");
        assert!((r.derivative[0].unwrap() + 19.62 / (2.0 * 0.09 * 2.0)).abs() < 1e-3);
    }

    #[test]
    fn one_at_a_time_ranks_by_effect() {
        let t = target(&["tractive_efficiency", "max_sinkage_m"]);
        let rows = one_at_a_time(&t, &parameters(&[]), &[(None, None), (None, Some(0.1))]);
        assert_eq!(rows.len(), 6);
        assert!(rows.windows(2).all(|w| w[0].effect >= w[1].effect));
        // Table 6 breaks the sinkage limit, so no perturbation of ±10 % repairs it.
        assert!(rows.iter().all(|r| r.cells.iter().all(|c| c.limits_hold == Some(false))));
    }
}
