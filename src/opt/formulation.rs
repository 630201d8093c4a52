//! The parts of an optimisation problem: variables with bounds, integer ranges, constraints and
//! an objective on named metrics, solver settings ([`Formulation`]). [`super::spec`] checks them
//! from a problem file and adds the chance constraint.

use crate::model::design::DesignField;
use crate::model::{Design, MetricInfo, Performance};
use crate::problem::Problem;

/// A continuous design variable.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    pub field: &'static DesignField,
    pub lower: f64,
    pub upper: f64,
    /// The grid of orderable parts (its own `step`, else `solver.round`), in the field's unit.
    pub step: Option<f64>,
}

/// An inclusive range of whole numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntRange {
    pub lower: u32,
    pub upper: u32,
}

impl IntRange {
    pub fn values(&self) -> impl Iterator<Item = u32> {
        self.lower..=self.upper
    }
}

/// A limit on a metric.
#[derive(Clone, Copy, Debug)]
pub struct Constraint {
    pub metric: &'static MetricInfo,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

/// Maximise or minimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    Maximize,
    Minimize,
}

impl Sense {
    /// The factor that turns the objective into a value to minimise: −1 to maximise, +1 to
    /// minimise. The one place that knows the objective's sign.
    pub fn to_minimise(self) -> f64 {
        match self {
            Sense::Maximize => -1.0,
            Sense::Minimize => 1.0,
        }
    }

    /// Its word in problem files and reports.
    pub fn word(self) -> &'static str {
        match self {
            Sense::Maximize => "maximize",
            Sense::Minimize => "minimize",
        }
    }
}

pub use crate::sweep::SlipPoint;

/// What an objective optimises: a metric of the model, or a design field that is a variable
/// (`{"maximize": "weight_kn"}`: the payload).
#[derive(Clone, Copy, Debug)]
pub enum Quantity {
    Metric(&'static MetricInfo),
    Field(&'static DesignField),
}

impl Quantity {
    /// Its name in problem files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Metric(m) => m.name,
            Quantity::Field(f) => f.name,
        }
    }

    /// Its unit: the metric's, or the one a design field's name ends in.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Metric(m) => m.unit,
            Quantity::Field(f) => field_unit(f.name),
        }
    }

    /// Its value at a design and the design's performance.
    pub fn value(self, d: &Design, p: &Performance) -> f64 {
        match self {
            Quantity::Metric(m) => (m.get)(p),
            Quantity::Field(f) => (f.get)(d),
        }
    }

    /// The metric, when it is one.
    pub fn metric(self) -> Option<&'static MetricInfo> {
        match self {
            Quantity::Metric(m) => Some(m),
            Quantity::Field(_) => None,
        }
    }

    /// Whether it is this metric.
    pub fn is(self, id: crate::model::Metric) -> bool {
        self.metric().is_some_and(|m| m.id == id)
    }
}

/// The unit a design field's name ends in (`weight_kn`: kN).
pub fn field_unit(name: &str) -> &'static str {
    const UNITS: [(&str, &str); 6] =
        [("_kn", "kN"), ("_m", "m"), ("_kmh", "km/h"), ("_kpa", "kPa"), ("_deg", "deg"), ("_kw", "kW")];
    UNITS.iter().find(|(s, _)| name.ends_with(s)).map_or("-", |(_, u)| u)
}

/// The objective.
#[derive(Clone, Copy, Debug)]
pub struct Objective {
    pub quantity: Quantity,
    pub sense: Sense,
    pub slip: SlipPoint,
}

/// The most model evaluations a solve may plan ([`Formulation::work`]): 5·10⁷, at most about 100 s
/// at the 0.5 million evaluations per second measured for a large solve on the shared two-core
/// machine (the default settings plan about 7.8·10⁵ for sepang-max-te: 48 branches × 16 170; a
/// solve spends about 4·10⁴, since most branches are pruned or bounded and the SQP converges in a
/// few iterations). Beyond it the problem file is refused, naming the limit.
pub const MAX_SOLVER_WORK: f64 = 5e7;

/// Solver settings, with defaults filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub seed: u64,
    pub particles: usize,
    pub swarm_iterations: u64,
    pub simplex_iterations: u64,
    pub sqp_iterations: usize,
    pub kkt_tolerance: f64,
    /// Check every shadow price by re-solving with its limit moved (two SQP runs each).
    pub verify_shadow_prices: bool,
    /// Search every integer branch a proof does not rule out (no heuristic relaxation bound).
    pub exhaustive: bool,
    /// Wall-time limit of a solve, in seconds (`solver.time_limit_s`).
    pub time_limit_s: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            seed: 1,
            particles: 24,
            swarm_iterations: 30,
            simplex_iterations: 150,
            sqp_iterations: 60,
            kkt_tolerance: 1e-8,
            verify_shadow_prices: true,
            exhaustive: false,
            time_limit_s: None,
        }
    }
}

/// A checked optimisation problem without its chance constraint: what the chance constraint is
/// built from ([`super::chance::chance`]), and what [`super::spec::OptSpec`] dereferences to.
#[derive(Clone, Debug)]
pub struct Formulation {
    pub problem: Problem,
    /// Free continuous variables (a variable with min = max is fixed and not listed).
    pub variables: Vec<Variable>,
    /// The base design with fixed variables applied.
    pub base: Design,
    pub road_wheels: IntRange,
    /// `Some` when the sprocket is given by its teeth (fixed or enumerated).
    pub sprocket_teeth: Option<IntRange>,
    pub constraints: Vec<Constraint>,
    pub objective: Objective,
    pub settings: Settings,
    /// The stop request of the run the spec is solved in ([`crate::control`]): checked by every
    /// search loop. A fresh spec's is never set.
    pub stop: crate::control::Stop,
}

/// One scaled limit row g ≤ 0 on a metric: (v − limit)/scale for an upper limit, (limit − v)/scale
/// for a lower one, so that g is O(1) and 0 on the limit. The NLP's rows
/// ([`super::nlp::Evaluator`]) and the chance constraint's ([`super::chance::ChanceRow`]) are both
/// of this kind.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// Index into [`Formulation::constraints`], or `None` for the implicit no-lift-off rows.
    pub constraint: Option<usize>,
    pub metric: &'static MetricInfo,
    pub upper: bool,
    pub limit: f64,
    pub scale: f64,
}

impl Row {
    /// The row of one limit of constraint `k` on `metric`, scaled by [`crate::tol::row_scale`].
    pub fn of_limit(k: usize, metric: &'static MetricInfo, upper: bool, limit: f64) -> Row {
        Row { constraint: Some(k), metric, upper, limit, scale: crate::tol::row_scale(limit) }
    }

    /// g at a value of the metric.
    pub fn scaled(&self, v: f64) -> f64 {
        if self.upper {
            (v - self.limit) / self.scale
        } else {
            (self.limit - v) / self.scale
        }
    }

    /// g at a performance.
    pub fn value(&self, p: &Performance) -> f64 {
        self.scaled((self.metric.get)(p))
    }
}
