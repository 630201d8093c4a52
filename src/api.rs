//! The library's front door: read a [`Problem`], then [`evaluate`], [`solve`] (or a [`Solver`]),
//! [`sensitivity`], [`sweep`], [`calibrate`], [`validate`] or [`map`] it; [`p_go_of_cells`] and
//! [`map_frame`] give P(GO) of cells and units handed over as arrays; [`metrics`] lists what a
//! problem can name and [`reproduce`] checks the paper's numbers. Each takes an options struct
//! with a `Default` (or none), returns a result type that is [`Serialize`] and `Deserialize` (its
//! JSON, with `schema_version`, is what the command's `--format json` prints), and fails with the
//! same typed [`Error`] the command line prints, naming the call's own parameters.
//!
//! ```
//! use trackopt::{Problem, SolveOptions, Quiet};
//!
//! let problem = Problem::from_path("problems/sepang-max-te.json")?;
//! let solution = trackopt::solve(&problem, &SolveOptions::default(), &Quiet)?;
//! // 10 of its 48 integer branches are skipped by the heuristic relaxation bound: not a proof.
//! assert_eq!(solution.status(), trackopt::Status::HeuristicOptimal);
//! assert!(solution.objective() > 0.79); // η at 10 % slip, against 0.7511 for Table 6
//! let json = serde_json::to_value(&solution).unwrap(); // = `trackopt solve --format json`
//! assert_eq!(json["design"]["road_wheels"], 4);
//! let at_optimum = problem.clone().with_design_of(solution.design());
//! let eval = trackopt::evaluate(&at_optimum, &trackopt::EvalOptions::default())?;
//! assert_eq!(eval.performance.tractive_efficiency, solution.objective());
//! # Ok::<(), trackopt::Error>(())
//! ```

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize, Serializer};

use crate::calibrate::{calibrate_with_progress, Calibration};
use crate::error::{Error, Result};
use crate::model::{evaluate as evaluate_model, Design, Metric, Performance, Terrain};
use crate::opt::given::{check_limits, given, Broken, Given};
use crate::opt::optimise as solve_spec;
use crate::opt::round::{round, GridPoint, Rounded};
use crate::opt::solve::{BranchReport, ConstraintReport, Optimum, SolverStats, VariableReport};
use crate::opt::spec::Quantity;
use crate::opt::spec::{problem_limits, Objective, OptSpec, Sense};
use crate::opt::warnings::{design_warnings, integers_at_bound, warnings, IntegerAtBound};
use crate::problem::{DesignSpec, Problem};
use crate::progress::Progress;
use crate::sensitivity::{
    analyse_with_progress, local_at_optimum, tornado_at_optimum, DesignChoice, LocalRow, Sensitivity, Settings, Tornado,
};
use crate::sweep::{peak_efficiency, peak_index, slip_grid, sweep as sweep_model};
use crate::tol::within_limits;

// The result types that the front door's results hold, and the map's and the coverage front's
// results as their JSON reads back.
pub use crate::map::MapResult;
pub use crate::opt::given::LimitCheck;
pub use crate::opt::solve::{Status, StatusReason};
pub use crate::opt::warnings::Warning;
pub use crate::place::CoverageFront;

mod solver;

pub use solver::Solver;

pub(crate) mod bundled;
pub use bundled::{bundled_problems, write_bundled, BundledProblem};
mod cells;
pub use cells::{p_go_of_cells, CellOptions, CellPGo};
mod columns;
mod formulation;
mod frame;
pub use frame::{
    check_confidence, frame_columns, map_frame, Cell, Cells, Crs, Frame, FrameColumn, FrameMap, FrameOptions,
    FrameShapes, UnitResult, DEFAULT_SEED, MAX_SAMPLES, P_GO_LEVEL,
};
mod inputs;
mod mapping;
mod metrics;
pub use metrics::{metrics, MetricEntry, Metrics, PlaceMetricEntry};
mod reproduce;
pub use columns::{
    column_field, column_fields, evaluate_columns, metric_by_name, row_scale, unknown_field_message, ColumnEvaluation,
    ColumnField, ColumnOptions, LimitColumn, SlipColumn, FEASIBILITY_TOL, MAX_COLUMN_ROWS,
};
pub use formulation::{optimisation, FreeVariable, Goal, Limit, ObjectiveSummary, Optimisation};
pub use inputs::{
    design_from_json, excerpt, parse_json_text, problem_file_schema, read_design, tidy, validate, DesignFile,
    StopReason, Validation, VALUE_NAME,
};
pub use mapping::{map, AxisSpec, MapDesign, MapField, MapOptions, DEFAULT_CONFIDENCE, DEFAULT_SAMPLES};
pub use reproduce::{reproduce, CheckNumbers, PaperCheck, Reproduction, ReproductionSection};

/// Options of [`evaluate`]: what overrides the problem (the design itself is replaced on the
/// problem, with [`Problem::with_design_of`]).
#[derive(Clone, Debug, Default)]
pub struct EvalOptions {
    /// The slip, fraction in (0, 1); `None`: the problem's `operating.slip`.
    pub slip: Option<f64>,
}

/// One design at one slip: the JSON of `trackopt eval --format json`.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Evaluation {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    /// The model variant's name.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: crate::version::Name,
    pub design: Design,
    pub terrain: Terrain,
    pub performance: Performance,
    /// The problem's `constraints` judged at this design and slip (empty without them).
    pub limits: Vec<LimitCheck>,
    /// Design warnings, as `solve` gives them for the given design.
    pub warnings: Vec<Warning>,
}

/// The problem with a slip override applied and checked (`--slip`).
#[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
pub fn with_slip(mut problem: Problem, slip: Option<f64>) -> Result<Problem> {
    if let Some(s) = slip {
        problem.operating.slip = s;
        problem.operating.check().map_err(|e| Error::parameter("slip", s, e.to_string()))?;
    }
    Ok(problem)
}

/// Evaluates the problem's design on its terrain at its slip (or `opts.slip`): every
/// intermediate quantity of the model (docs/MODEL.md §3).
pub fn evaluate(problem: &Problem, opts: &EvalOptions) -> Result<Evaluation> {
    let problem = with_slip(problem.clone(), opts.slip)?;
    let constraints = problem_limits(&problem)?;
    let performance = evaluate_model(&problem.design, &problem.terrain, &problem.operating, problem.variant)
        .map_err(|e| Error::model(&problem.file, e))?;
    Ok(Evaluation {
        schema_version: crate::version::SchemaVersion::CURRENT,
        limits: check_limits(&constraints, &performance),
        warnings: design_warnings(&constraints, &performance),
        name: problem.name,
        model: problem.variant.name(),
        design: problem.design,
        terrain: problem.terrain,
        performance,
    })
}

/// Options of [`solve`]: what overrides the problem's `solver` section.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// The seed of the search; `None`: `solver.seed` (or its default).
    pub seed: Option<u64>,
    /// The time limit in seconds; `None`: `solver.time_limit_s` (or none).
    pub time_limit_s: Option<f64>,
}

impl SolveOptions {
    /// The problem with these overrides written into its `solver` section, so that what is
    /// written back out (`problem.json`) carries them.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn apply(&self, mut problem: Problem) -> Problem {
        if let Some(seed) = self.seed {
            problem.raw.solver.get_or_insert_with(Default::default).seed = Some(seed);
        }
        if let Some(t) = self.time_limit_s {
            problem.raw.solver.get_or_insert_with(Default::default).time_limit_s = Some(t);
        }
        problem
    }
}

/// The constrained optimum of a problem, with the problem file's own design evaluated beside it
/// and the local sensitivity and the tornado at the optimum. Its JSON is `trackopt solve --format json`.
#[derive(Clone, Debug)]
pub struct Solution {
    spec: OptSpec,
    optimum: Optimum,
    given: Given,
    local: Vec<LocalRow>,
    tornado: Option<Tornado>,
    reachable: Vec<Reach>,
    rounded: Option<Rounded>,
    build: Option<crate::opt::build::Build>,
    wall: Duration,
    place: Option<crate::place::PlaceOutcome>,
}

/// For an infeasible problem, one limit the least-violation design breaks: what it asks, what
/// that design reaches, and the best any design reaches while keeping the other limits (an
/// optimisation of that metric alone).
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Reach {
    pub name: Metric,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// Its value at the least-violation design.
    pub value: f64,
    /// The best value of the metric over the designs that keep every other limit (`None` when no
    /// design keeps them: then the other limits conflict among themselves too).
    pub best: Option<f64>,
    /// Whether `best` meets this limit: then the limit can be met alone, and conflicts only with
    /// the others jointly.
    pub met_alone: bool,
}

/// The broken limits of a least-violation design, each with the best value it can reach under
/// the other limits.
fn reachable(spec: &OptSpec, optimum: &Optimum) -> Vec<Reach> {
    let p = &optimum.performance;
    let broken =
        spec.constraints.iter().enumerate().filter(|(_, c)| !within_limits(c.metric.id.of(p), c.lower, c.upper));
    broken
        .map(|(k, c)| {
            let value = c.metric.id.of(p);
            // Relax toward the side the design misses: up for a lower limit, down for an upper one.
            let sense = if c.lower.is_some_and(|l| value < l) { Sense::Maximize } else { Sense::Minimize };
            let mut alone = spec.with_chance(None);
            alone.constraints.remove(k);
            alone.objective = Objective { quantity: Quantity::Metric(c.metric), sense, slip: spec.objective.slip };
            let best = solve_spec(&alone, &|| {}).ok().filter(|o| o.status != Status::Infeasible).map(|o| o.objective);
            let met_alone = best.is_some_and(|b| within_limits(b, c.lower, c.upper));
            Reach { name: c.metric.id, lower: c.lower, upper: c.upper, value, best, met_alone }
        })
        .collect()
}

impl Solution {
    /// `optimal`, `heuristic_optimal`, `feasible`, `time_limit` or `infeasible` (see [`Status`]);
    /// [`Solution::reason`] says why, [`Solution::status_reason`] in a sentence, and
    /// `Solution::certificate` holds the evidence.
    pub fn status(&self) -> Status {
        self.optimum.status
    }
    /// Why the status is what it is, as a stable word.
    pub fn reason(&self) -> StatusReason {
        self.optimum.reason
    }
    /// Why the status is what it is, in a sentence.
    pub fn status_reason(&self) -> &str {
        &self.optimum.status_reason
    }
    /// The evidence behind the status: KKT, agreeing starts, how each branch was decided.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn certificate(&self) -> &crate::opt::solve::Certificate {
        &self.optimum.certificate
    }
    /// The objective's value at the optimum.
    pub fn objective(&self) -> f64 {
        self.optimum.objective
    }
    /// The optimum design, its sprocket resolved.
    pub fn design(&self) -> &Design {
        &self.optimum.design
    }
    /// Every quantity of the model at the optimum, at the objective's slip.
    pub fn performance(&self) -> &Performance {
        &self.optimum.performance
    }
    /// The whole outcome of the search: constraints with their multipliers, variables, branches,
    /// solver statistics, and the chance constraint's verification.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn optimum(&self) -> &Optimum {
        &self.optimum
    }
    /// The optimisation problem as checked (variables, limits, objective, settings).
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn spec(&self) -> &OptSpec {
        &self.spec
    }
    /// The problem file's own design, evaluated against the same limits.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn given(&self) -> &Given {
        &self.given
    }
    /// The local sensitivity of the objective and each constrained metric at the optimum.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn local_sensitivity(&self) -> &[LocalRow] {
        &self.local
    }
    /// The tornado at the optimum: the objective with each free variable (integers held) and
    /// each terrain field moved ±10 % alone (`sensitivity.tornado` in the JSON, `tornado.svg`);
    /// `None` for a design-field objective, which no terrain moves.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn tornado(&self) -> Option<&Tornado> {
        self.tornado.as_ref()
    }
    /// For an infeasible problem: each limit the least-violation design breaks, with the best
    /// value any design reaches under the other limits.
    pub fn reachable(&self) -> &[Reach] {
        &self.reachable
    }
    /// The optimum rounded to the parts grid of the variables' `step` (or `solver.round`), when
    /// any variable has one.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn rounded(&self) -> Option<&Rounded> {
        self.rounded.as_ref()
    }
    /// What to build: the design (rounded when the problem sets a parts grid) in orderable units,
    /// with its verified reliability on the problem's terrain distribution; `None` when the
    /// problem is infeasible.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn build(&self) -> Option<&crate::opt::build::Build> {
        self.build.as_ref()
    }
    /// Design for a place: the units, their verified P(GO) and what the place's metrics reach.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn place(&self) -> Option<&crate::place::PlaceOutcome> {
        self.place.as_ref()
    }
    /// The wall time of the search (not in the JSON, which is deterministic).
    pub fn wall_time(&self) -> Duration {
        self.wall
    }
    /// For an infeasible problem, the diagnosis the command line ends with (exit code 3): the
    /// limits that conflict at the least-violation design.
    pub fn infeasibility(&self) -> Option<Error> {
        (self.status() == Status::Infeasible).then(|| {
            if let Some(pl) = self.place.as_ref().filter(|p| !p.meets_requirement) {
                return Error::Infeasible(format!(
                    "no design meets the place's requirement on its verification draws; the largest {} a verified \
                     design reaches is {}",
                    pl.limited,
                    pl.largest_share.map_or("0 (no cover set could be verified)".to_string(), |s| format!("{s:.4}"))
                ));
            }
            let names: Vec<&str> = self.optimum.conflicts.iter().map(|(n, _)| n.as_str()).collect();
            Error::Infeasible(if names.is_empty() {
                "no design keeps every limit; the report shows the least-violation design".into()
            } else {
                format!(
                    "no design keeps every limit (conflicting: {}); the report shows the least-violation design",
                    names.join(", ")
                )
            })
        })
    }
}

/// The relative precision of [`heaviest_carried`]'s bisection over the weight: 0.5 %.
#[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
pub const CARRY_TOLERANCE: f64 = 0.005;

/// The heaviest weight a design carries: for a problem in which no design in the variables' box
/// can be evaluated (every integer branch buried, lifted off or ruled out), the largest
/// `weight_kn` between the model's lowest and the problem's own at which the solve finds a
/// design that keeps every limit (the chance constraint of a `reliability` section left out),
/// found by bisection to [`CARRY_TOLERANCE`] over solves of the problem at a fixed weight.
/// `None` when the weight is itself a variable, or when not even the lightest weight has such a
/// design (the limits then conflict at any weight).
#[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
pub fn heaviest_carried(problem: &Problem) -> Result<Option<f64>> {
    let spec = OptSpec::from_problem(problem.clone())?.with_chance(None);
    if spec.variables.iter().any(|v| v.field.name == "weight_kn") {
        return Ok(None);
    }
    let carries = |w: f64| {
        let mut s = spec.clone();
        s.base.weight_kn = w;
        solve_spec(&s, &|| {}).is_ok_and(|o| o.status != Status::Infeasible)
    };
    let floor = Design::field("weight_kn").map_or(0.01, |f| f.range.lo);
    let (mut lo, mut hi) = (floor, spec.base.weight_kn);
    if hi <= lo || !carries(lo) {
        return Ok(None);
    }
    while hi - lo > CARRY_TOLERANCE * lo {
        let mid = 0.5 * (lo + hi);
        if carries(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(Some(lo))
}

/// Solves the problem's optimisation (`objective`, `variables`, `constraints`, `solver`, and a
/// chance constraint for a `reliability` section), reporting each decided integer branch to
/// `progress`. An infeasible problem is a solution with status `infeasible` (the least-violation
/// design); when no design can be evaluated at all, the error is [`Error::Infeasible`].
///
/// The run stops when `progress` asks (`crate::control`): [`Error::Interrupted`]; at the time
/// limit (`opts.time_limit_s`, `solver.time_limit_s`) it returns the best design found so far
/// with [`Status::TimeLimit`].
pub fn solve(problem: &Problem, opts: &SolveOptions, progress: &dyn Progress) -> Result<Solution> {
    if let Some(place) = crate::place::PlaceProblem::of(&opts.apply(problem.clone()))? {
        return solve_place(place, progress);
    }
    let mut spec = OptSpec::from_problem(opts.apply(problem.clone()))?;
    let limit = spec.settings.time_limit_s.map(Duration::from_secs_f64);
    crate::control::watched(progress, limit, |stop| {
        spec.stop = stop.clone();
        let started = Instant::now();
        let optimum = crate::opt::optimise_reporting(&spec, progress)?;
        let wall = started.elapsed();
        let given = given(&spec);
        let local = local_at_optimum(&spec, &optimum);
        let tornado = tornado_at_optimum(&spec, &optimum);
        // The limits' best values are each a solve of their own: not after the time limit.
        let reachable = if optimum.status == Status::Infeasible && !stop.stopped() {
            reachable(&spec, &optimum)
        } else {
            Vec::new()
        };
        let mut rounded = if optimum.status == Status::Infeasible { None } else { round(&spec, &optimum) };
        if let Some(r) = rounded.as_mut().filter(|_| !stop.stopped()) {
            r.reliability = crate::opt::round::verify_rounded(&spec, r)?;
        }
        if stop.reason() == Some(crate::control::StopReason::Interrupted) {
            stop.check("the solve")?;
        }
        let build = match optimum.status {
            Status::Infeasible => None,
            _ => Some(crate::opt::build::build(&spec, &optimum, rounded.as_ref())?),
        };
        Ok(Solution { spec, optimum, given, local, tornado, reachable, rounded, build, wall, place: None })
    })
}

/// [`solve`] of a problem with a `place` section ([`crate::place`]): the place's optimum,
/// verified on its units.
fn solve_place(mut place: crate::place::PlaceProblem, progress: &dyn Progress) -> Result<Solution> {
    let limit = place.spec.settings.time_limit_s.map(Duration::from_secs_f64);
    crate::control::watched(progress, limit, |stop| {
        place.set_stop(stop);
        let started = Instant::now();
        progress.begin("place: integer branches of the cover-set solves", None);
        let solved = place.solve(&|| progress.step())?;
        let wall = started.elapsed();
        if stop.reason() == Some(crate::control::StopReason::Interrupted) {
            stop.check("the solve")?;
        }
        // The problem as its file gives it: problem.json and the report's embedded problem
        // keep the place's metrics.
        let mut spec = place.spec.clone();
        spec.problem = place.problem.clone();
        let given = given(&spec);
        let local = local_at_optimum(&spec, &solved.optimum);
        let tornado = tornado_at_optimum(&spec, &solved.optimum);
        Ok(Solution {
            spec,
            optimum: solved.optimum,
            given,
            local,
            tornado,
            reachable: Vec::new(),
            rounded: None,
            build: None,
            wall,
            place: Some(solved.outcome),
        })
    })
}

/// The objective of a [`SolveResult`]: what is optimised, which way, its value and its slip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SolveObjective {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    /// `maximize` or `minimize`.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub sense: crate::version::Name,
    pub value: f64,
    pub slip: f64,
}

/// The problem file's own design, evaluated beside the optimum (`given_design` in the JSON).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GivenDesign {
    pub design: DesignSpec,
    /// Its performance (`None` when the model refuses it: see `error`).
    pub performance: Option<Performance>,
    pub objective: Option<f64>,
    pub broken_limits: Vec<Broken>,
    /// Design warnings of the given design (see `warnings`).
    pub warnings: Vec<Warning>,
    pub error: Option<String>,
}

/// The local sensitivity and the tornado at the optimum (`sensitivity` in the JSON).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LocalSensitivity {
    /// The metrics differentiated: the objective first, then each constrained metric.
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub metrics: Vec<crate::version::Name>,
    pub local: Vec<LocalRow>,
    /// The objective with each free variable (integers held) and each terrain field moved ±10 %
    /// alone: the numbers `tornado.svg` draws. Absent for a design-field objective (the
    /// payload), which no terrain moves, and in results written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tornado: Option<Tornado>,
}

/// A limit the least-violation design of an infeasible problem breaks, and by how much.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Conflict {
    pub name: String,
    pub violation: f64,
}

/// The optimum rounded to the parts grid (`rounded` in the JSON).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RoundedDesign {
    /// Valid problem input, like `design`.
    pub design: DesignSpec,
    pub performance: Performance,
    pub objective: f64,
    /// The objective given up by rounding (≥ 0 when it costs), in the objective's unit.
    pub cost: f64,
    pub grid_point: GridPoint,
    pub broken_limits: Vec<Broken>,
    pub evaluated: usize,
    /// Under a chance constraint: the rounded design's verified probability.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<crate::opt::round::RoundedReliability>,
}

/// What a solve gives, exactly as its JSON holds it (`trackopt solve --format json`,
/// `result.json`; README, "Versioned results"): [`Solution::result`] makes it, [`Solution`]'s `Serialize`
/// writes it, and [`SolveResult::read`] reads a stored one back. `trackopt schema result` prints
/// its JSON Schema.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SolveResult {
    /// The version of this JSON (`crate::version`); a result written before versioning has none.
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    pub status: Status,
    /// Why, as a stable word; `status_detail` says it in a sentence.
    pub status_reason: crate::opt::solve::StatusReason,
    pub status_detail: String,
    pub certificate: crate::opt::solve::Certificate,
    pub objective: SolveObjective,
    /// Valid problem input as it is (one sprocket field): `--design result.json` reads it back.
    pub design: DesignSpec,
    pub performance: Performance,
    pub constraints: Vec<ConstraintReport>,
    pub variables: Vec<VariableReport>,
    /// Integer variables (road wheels, sprocket teeth) at a bound of their range.
    pub integers_at_bound: Vec<IntegerAtBound>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conflicts: Vec<Conflict>,
    /// For an infeasible problem: the best value each broken limit can reach.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reachable: Vec<Reach>,
    /// The optimum rounded to the parts grid (variables with a `step`, or `solver.round`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounded: Option<RoundedDesign>,
    /// Design warnings of the optimum: what an engineer wants to know even when the problem does
    /// not constrain it (more than one empty wheel slot, peak pressure over a mean-pressure
    /// limit, the CG within 10 % of lift-off).
    pub warnings: Vec<Warning>,
    pub integer_branches: Vec<BranchReport>,
    pub given_design: GivenDesign,
    pub sensitivity: LocalSensitivity,
    pub solver: SolverStats,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<crate::opt::chance::Outcome>,
    /// What to build (the rounded design when there is one) in millimetres and whole parts, and
    /// its verified reliability on the terrain distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub build: Option<crate::opt::build::Build>,
    /// Design for a place: the units covered and not, as verified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<crate::place::PlaceResult>,
}

impl SolveResult {
    /// Reads a stored `result.json`. A newer major `schema_version` is refused by name (exit 2);
    /// a result written before versioning reads as [`crate::version::SchemaVersion::UNVERSIONED`].
    pub fn read(path: &std::path::Path) -> Result<SolveResult> {
        read_result(path)
    }
}

/// Reads a stored result of any kind ([`SolveResult`], [`Evaluation`], [`Sweep`],
/// [`Sensitivity`], [`crate::Calibration`], …): its `schema_version` is checked first, so that
/// a result of a newer major is refused by name rather than by a field it does not know; then
/// every field, named by its path on error.
pub fn read_result<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = crate::io::read_text(path)?;
    parse_result(&text, path)
}

/// [`read_result`] of text already read; `file` names it in errors.
pub fn parse_result<T: serde::de::DeserializeOwned>(text: &str, file: &std::path::Path) -> Result<T> {
    let value: serde_json::Value = crate::io::parse_json(text, file)?;
    crate::version::SchemaVersion::check_value(&value).map_err(|e| Error::input(file, "schema_version", e))?;
    crate::io::parse_json(text, file)
}

/// The metrics of the local sensitivity: the objective first, then each constrained metric.
#[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
pub fn sensitivity_metrics(spec: &OptSpec) -> Vec<&'static str> {
    spec.objective
        .quantity
        .metric()
        .map(|m| m.name)
        .into_iter()
        .chain(spec.constraints.iter().map(|c| c.metric.name))
        .collect()
}

impl Solution {
    /// The result as its JSON holds it (`trackopt solve --format json`). Deterministic: no wall time.
    pub fn result(&self) -> SolveResult {
        let (spec, sol, g) = (&self.spec, &self.optimum, &self.given);
        SolveResult {
            schema_version: crate::version::SchemaVersion::CURRENT,
            name: spec.problem.name.clone(),
            status: sol.status,
            status_reason: sol.reason,
            status_detail: sol.status_reason.clone(),
            certificate: sol.certificate.clone(),
            objective: SolveObjective {
                name: spec.objective.quantity.name(),
                sense: spec.objective.sense.word(),
                value: sol.objective,
                slip: sol.slip,
            },
            design: DesignSpec::from(&sol.design),
            performance: sol.performance,
            constraints: sol.constraints.clone(),
            variables: sol.variables.clone(),
            integers_at_bound: integers_at_bound(spec, &sol.design),
            conflicts: sol.conflicts.iter().map(|(n, v)| Conflict { name: n.clone(), violation: *v }).collect(),
            reachable: self.reachable.clone(),
            rounded: self.rounded.as_ref().map(|r| RoundedDesign {
                design: DesignSpec::from(&r.design),
                performance: r.performance,
                objective: r.objective,
                cost: r.cost,
                grid_point: r.grid_point,
                broken_limits: r.broken.clone(),
                evaluated: r.evaluated,
                reliability: r.reliability,
            }),
            warnings: warnings(spec, &sol.performance),
            integer_branches: sol.branches.clone(),
            given_design: GivenDesign {
                design: DesignSpec::from(&g.design),
                performance: g.performance.as_ref().ok().copied(),
                objective: g.performance.as_ref().ok().map(|p| spec.objective.quantity.value(&g.design, p)),
                broken_limits: g.broken.clone(),
                warnings: g.performance.as_ref().map_or(Vec::new(), |p| warnings(spec, p)),
                error: g.performance.as_ref().err().cloned(),
            },
            sensitivity: LocalSensitivity {
                metrics: sensitivity_metrics(spec),
                local: self.local.clone(),
                tornado: self.tornado.clone(),
            },
            solver: sol.stats.clone(),
            reliability: sol.reliability.clone(),
            build: self.build.clone(),
            place: self.place.as_ref().map(|p| p.result.clone()),
        }
    }
}

impl Serialize for Solution {
    /// `trackopt solve --format json`: [`Solution::result`].
    fn serialize<S: Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        self.result().serialize(serializer)
    }
}

/// Options of [`sensitivity`]: what overrides the problem's `sensitivity` section.
#[derive(Clone, Debug, Default)]
pub struct SensitivityOptions {
    /// The design analysed, with where it came from; `None`: the optimum of a `solve` of the
    /// problem (or the problem's design when it has no objective).
    pub design: Option<DesignChoice>,
    /// Saltelli base samples N (a power of two).
    pub samples: Option<usize>,
    /// Seed of all sampling.
    pub seed: Option<u64>,
}

impl SensitivityOptions {
    /// The analysis settings: the problem's `sensitivity` section over the defaults, then these.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn settings(&self, problem: &Problem) -> Settings {
        let mut s = Settings::from_problem(problem);
        s.samples = self.samples.unwrap_or(s.samples);
        s.seed = self.seed.unwrap_or(s.seed);
        s.design.clone_from(&self.design);
        s
    }
}

/// Local, one-at-a-time and global sensitivity around the chosen design, with the probability
/// that each limit holds on the terrain distribution (the JSON of `trackopt sensitivity`).
pub fn sensitivity(problem: &Problem, opts: &SensitivityOptions, progress: &dyn Progress) -> Result<Sensitivity> {
    analyse_with_progress(problem, &opts.settings(problem), progress)
}

/// Options of [`sweep`]: the slip grid.
#[derive(Clone, Copy, Debug)]
pub struct SweepOptions {
    pub from: f64,
    pub to: f64,
    pub step: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions { from: 0.01, to: 0.50, step: 0.01 }
    }
}

/// The slip of the largest efficiency on the grid and refined between its ends.
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Peak {
    /// Grid slip of the largest η.
    pub grid_slip: f64,
    pub grid_tractive_efficiency: f64,
    /// Slip of the largest η refined by golden-section search inside the swept range.
    pub refined_slip: f64,
    pub refined_tractive_efficiency: f64,
}

/// One limit of the problem over a sweep: the slips of the grid where it is broken.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SweepLimit {
    pub name: Metric,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// Smallest and largest value over the grid.
    pub min_value: f64,
    pub max_value: f64,
    pub broken_at: Vec<f64>,
}

/// Slip curves of the problem's design: the JSON of `trackopt sweep --format json`.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Sweep {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    /// The model variant's name.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: crate::version::Name,
    pub peak: Peak,
    /// One evaluation per grid slip.
    pub rows: Vec<Performance>,
    /// The problem's `constraints` over the sweep (empty without them).
    pub limits: Vec<SweepLimit>,
    /// The index of the row with the largest η.
    #[serde(skip)]
    pub peak_row: usize,
}

/// Evaluates the problem's design over a slip grid and finds the slip of peak efficiency.
pub fn sweep(problem: &Problem, opts: &SweepOptions) -> Result<Sweep> {
    let slips = slip_grid(opts.from, opts.to, opts.step)?;
    let model_err = |e| Error::model(&problem.file, e);
    let rows = sweep_model(&problem.design, &problem.terrain, problem.variant, &slips).map_err(model_err)?;
    let k = peak_index(&rows).expect("a grid has at least one point");
    let (lo, hi) = (opts.from, opts.to);
    let (refined_slip, refined) = if hi > lo {
        peak_efficiency(&problem.design, &problem.terrain, problem.variant, lo, hi).map_err(model_err)?
    } else {
        (rows[k].slip, rows[k])
    };
    let peak = Peak {
        grid_slip: rows[k].slip,
        grid_tractive_efficiency: rows[k].tractive_efficiency,
        refined_slip,
        refined_tractive_efficiency: refined.tractive_efficiency,
    };
    let constraints = problem_limits(problem)?;
    let checks: Vec<Vec<LimitCheck>> = rows.iter().map(|p| check_limits(&constraints, p)).collect();
    let limits = constraints
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let values = checks.iter().map(|r| r[j].value);
            SweepLimit {
                name: c.metric.id,
                lower: c.lower,
                upper: c.upper,
                min_value: values.clone().fold(f64::INFINITY, f64::min),
                max_value: values.fold(f64::NEG_INFINITY, f64::max),
                broken_at: rows.iter().zip(&checks).filter(|(_, r)| !r[j].holds).map(|(p, _)| p.slip).collect(),
            }
        })
        .collect();
    Ok(Sweep {
        schema_version: crate::version::SchemaVersion::CURRENT,
        name: problem.name.clone(),
        model: problem.variant.name(),
        peak,
        rows,
        limits,
        peak_row: k,
    })
}

/// Options of [`calibrate`] (everything is in the problem's `calibrate` section today).
#[derive(Clone, Debug, Default)]
pub struct CalibrateOptions {}

/// Fits the problem's `calibrate.fit` parameters to its field data by bounded weighted least
/// squares, with standard errors, correlations and leave-one-out errors (the JSON of
/// `trackopt calibrate`).
pub fn calibrate(problem: &Problem, _opts: &CalibrateOptions, progress: &dyn Progress) -> Result<Calibration> {
    calibrate_with_progress(problem, progress)
}
