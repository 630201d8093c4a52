//! The optimisation problem of a problem file, as an outside optimiser (pymoo, OpenMDAO, your own
//! loop) needs it: the free variables and their bounds, the fixed ones, the limits and the
//! objective, checked as `trackopt solve` checks them.
//!
//! ```
//! let problem = trackopt::Problem::from_path("problems/sepang-buildable.json")?;
//! let f = trackopt::optimisation(&problem)?;
//! assert!(f.variables.iter().any(|v| v.name == "track_width_m" && !v.integer));
//! assert_eq!(f.objective.metric, "tractive_efficiency");
//! assert_eq!(f.objective.sense, trackopt::Goal::Maximize);
//! # Ok::<(), trackopt::Error>(())
//! ```

use serde::Serialize;

use crate::error::Result;
use crate::model::Design;
use crate::opt::spec::{OptSpec, SlipPoint};
use crate::problem::Problem;

use crate::opt::spec::Sense;

/// Whether the objective is maximised or minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Goal {
    Maximize,
    Minimize,
}

/// A free variable of the optimisation, with its bounds.
#[derive(Clone, Debug, Serialize)]
pub struct FreeVariable {
    /// The design field, as in a problem file's `design`.
    pub name: &'static str,
    pub min: f64,
    pub max: f64,
    /// Whole numbers only (`road_wheels`, `sprocket_teeth`).
    pub integer: bool,
}

/// A limit of the problem's `constraints`.
#[derive(Clone, Debug, Serialize)]
pub struct Limit {
    pub metric: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The metric's unit (the metric table's).
    pub unit: &'static str,
}

/// The objective.
#[derive(Clone, Debug, Serialize)]
pub struct ObjectiveSummary {
    /// The metric (or design field) optimised.
    pub metric: &'static str,
    pub unit: &'static str,
    pub sense: Goal,
    /// The slip it is evaluated at; `None` for an objective at its peak over a slip range.
    pub slip: Option<f64>,
    /// The slip range of a peak objective (`peak_over_slip`).
    pub peak_over_slip: Option<(f64, f64)>,
}

/// The optimisation problem of a problem file ([`optimisation`]).
#[derive(Clone, Debug, Serialize)]
pub struct Optimisation {
    /// The free variables: continuous ones first, then the integers that range over more than
    /// one value.
    pub variables: Vec<FreeVariable>,
    /// Variables the problem file names with one value (min = max), and that value.
    pub fixed: Vec<(&'static str, f64)>,
    /// The deterministic limits (a place's metrics are judged on its units, not here).
    pub constraints: Vec<Limit>,
    pub objective: ObjectiveSummary,
    /// Whether a `reliability` section sets a chance constraint.
    pub reliability: bool,
    /// The design the variables start from (the problem's, with the fixed values in place).
    pub base: Design,
}

/// The optimisation problem of `problem`, checked as `trackopt solve` checks it (an error for a
/// problem without `variables` or `objective`, naming the field).
pub fn optimisation(problem: &Problem) -> Result<Optimisation> {
    let spec = OptSpec::from_problem(problem.clone())?;
    let mut variables: Vec<FreeVariable> = spec
        .variables
        .iter()
        .map(|v| FreeVariable { name: v.field.name, min: v.lower, max: v.upper, integer: false })
        .collect();
    let mut fixed: Vec<(&'static str, f64)> = Vec::new();
    for name in problem.raw.variables.clone().unwrap_or_default().keys() {
        if let Some(f) = Design::field(name) {
            if !spec.variables.iter().any(|v| v.field.name == f.name) {
                fixed.push((f.name, (f.get)(&spec.base)));
            }
        }
    }
    let mut ints = vec![("road_wheels", spec.road_wheels)];
    if let Some(t) = spec.sprocket_teeth {
        ints.push(("sprocket_teeth", t));
    }
    for (name, r) in ints {
        if r.lower < r.upper {
            variables.push(FreeVariable { name, min: f64::from(r.lower), max: f64::from(r.upper), integer: true });
        } else {
            fixed.push((name, f64::from(r.lower)));
        }
    }
    let constraints = spec
        .constraints
        .iter()
        .map(|c| Limit { metric: c.metric.name, min: c.lower, max: c.upper, unit: c.metric.unit })
        .collect();
    let (slip, peak_over_slip) = match spec.objective.slip {
        SlipPoint::Fixed(s) => (Some(s), None),
        SlipPoint::PeakOver(lo, hi) => (None, Some((lo, hi))),
    };
    let objective = ObjectiveSummary {
        metric: spec.objective.quantity.name(),
        unit: spec.objective.quantity.unit(),
        sense: if spec.objective.sense == Sense::Maximize { Goal::Maximize } else { Goal::Minimize },
        slip,
        peak_over_slip,
    };
    Ok(Optimisation { variables, fixed, constraints, objective, reliability: spec.chance.is_some(), base: spec.base })
}
