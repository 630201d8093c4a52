//! What a solve returns: the optimum ([`Optimum`]), its status, the constraint and variable
//! reports with their multipliers, the integer branches and the solver's statistics.

use crate::model::{Bound, Design, Metric, Performance};
use serde::Serialize;

use super::sqp::SqpStatus;

/// What became of an integer branch.
#[derive(Clone, Debug, Serialize, PartialEq, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BranchStatus {
    /// Skipped by a proof: no design of the branch can keep the limits (see `reason`).
    Pruned,
    /// Skipped by a heuristic bound: the continuous-teeth relaxation holding the branch, solved by
    /// local multistart, found nothing better than the optimum (see `reason`). Not a proof;
    /// `solver.exhaustive: true` searches these branches too.
    Bounded,
    /// The search found no point that keeps every limit.
    Infeasible,
    /// A feasible optimum.
    Feasible,
    /// Not searched: the run stopped first (the time limit, see `reason`).
    NotSearched,
}

/// A constraint at the optimum.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct ConstraintReport {
    pub name: Metric,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// Distance to the nearer limit (negative when violated), in metric units.
    pub margin: f64,
    pub active: bool,
    /// Shadow price from clarabel's duals: change of the optimal objective per unit increase of
    /// the binding limit (0 when inactive).
    pub multiplier: f64,
    /// The same by re-solving with the limit moved ± `resolve_step` (central difference).
    pub resolve_multiplier: Option<f64>,
    pub resolve_step: Option<f64>,
}

/// A continuous variable at the optimum.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct VariableReport {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    pub value: f64,
    pub lower: f64,
    pub upper: f64,
    /// The bound the optimum sits on, if any (`lower`, `upper` in JSON).
    pub at_bound: Option<Bound>,
    /// Change of the optimal objective per unit increase of that bound (0 when not at a bound).
    pub multiplier: f64,
}

/// One integer branch in the report.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct BranchReport {
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
    pub objective: Option<f64>,
    pub feasible: bool,
    pub status: BranchStatus,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub reason: String,
    /// SQP starts run in the branch, and how many reached its best point (feasible, within
    /// 1e-7 relative).
    pub starts: usize,
    pub starts_agreeing: usize,
    pub evaluations: usize,
}

/// What a phase of a solve cost: model evaluations and QP solves (clarabel).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Work {
    pub evaluations: usize,
    pub qp_solves: usize,
}

impl std::ops::AddAssign for Work {
    fn add_assign(&mut self, other: Work) {
        self.evaluations += other.evaluations;
        self.qp_solves += other.qp_solves;
    }
}

impl std::iter::Sum for Work {
    fn sum<I: Iterator<Item = Work>>(iter: I) -> Work {
        iter.fold(Work::default(), |mut a, b| {
            a += b;
            a
        })
    }
}

fn sqp_word<S: serde::Serializer>(status: &Option<SqpStatus>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(status.as_ref().map_or("not_run", SqpStatus::word))
}

fn sqp_of_word<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<SqpStatus>, D::Error> {
    let word = <String as serde::Deserialize>::deserialize(d)?;
    if word == "not_run" {
        return Ok(None);
    }
    SqpStatus::of_word(&word).map(Some).ok_or_else(|| {
        serde::de::Error::custom(format!(
            "unknown sqp_status `{}`; expected not_run or one of: {}",
            crate::error::excerpt(&word),
            SqpStatus::WORDS.join(", ")
        ))
    })
}

fn sqp_word_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let words: Vec<&str> = std::iter::once("not_run").chain(SqpStatus::WORDS).collect();
    schemars::json_schema!({ "type": "string", "enum": words })
}

/// Solver statistics.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SolverStats {
    pub evaluations: usize,
    pub qp_solves: usize,
    pub kkt_residual: Option<f64>,
    pub seed: u64,
    /// How the SQP ended at the winning branch's best point: a stable word
    /// ([`SqpStatus::word`]), or `not_run` without continuous variables.
    #[serde(serialize_with = "sqp_word", deserialize_with = "sqp_of_word")]
    #[schemars(schema_with = "sqp_word_schema")]
    pub sqp_status: Option<SqpStatus>,
    /// Whether the reported point is the SQP's end point (false: the simplex point was better,
    /// and no KKT test was made there).
    pub sqp_polished: bool,
    pub sqp_iterations: usize,
    /// Integer branches searched (not pruned, not bounded).
    pub branches_searched: usize,
    /// Integer branches ruled out by a proof.
    pub branches_pruned: usize,
    /// Integer branches skipped by the heuristic relaxation bound.
    pub branches_bounded: usize,
    /// Continuous-teeth relaxations solved by the integer search.
    pub relaxations: usize,
    /// `solver.exhaustive`: no heuristic bound was used.
    pub exhaustive: bool,
    /// SQP starts in the winning branch, and how many reached the optimum (feasible, within
    /// 1e-7 relative).
    pub starts: usize,
    pub starts_at_optimum: usize,
}

/// Overall status of a solve (`status` in the JSON report; `status_reason` says why, and
/// `certificate` holds the evidence). Exit code 0 for every status but `infeasible` (3).
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq, schemars::JsonSchema, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// Every integer branch was searched or ruled out by a proof, and at the winning branch all
    /// three hold: the design keeps every limit, the SQP met its KKT tolerance there, and at
    /// least two independent SQP starts reached the same optimum (within 1e-7 relative). With no
    /// continuous variables: every integer branch evaluated. Under a chance constraint, also: the
    /// lower confidence bound of the verified probability is at least the target.
    Optimal,
    /// As `optimal` in every branch searched, but some branches were skipped by the heuristic
    /// relaxation bound (the continuous-teeth relaxation, solved by local multistart, found
    /// nothing better): not a proof. `solver.exhaustive: true` searches them.
    HeuristicOptimal,
    /// The design keeps every limit, but the evidence for `optimal` is incomplete: the SQP
    /// stopped before its KKT tolerance, or fewer than two starts agree (see `status_reason`).
    Feasible,
    /// The time limit was reached: the best design found so far (feasible unless
    /// `certificate.feasible` says otherwise), and the branches not searched.
    TimeLimit,
    /// No design the search found keeps every limit; the least-violation design is reported.
    Infeasible,
}

impl Status {
    /// The status as its JSON word.
    pub fn word(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::HeuristicOptimal => "heuristic_optimal",
            Status::Feasible => "feasible",
            Status::TimeLimit => "time_limit",
            Status::Infeasible => "infeasible",
        }
    }
}

/// Why the status is what it is: `status_reason` in the JSON, a stable word (`status_detail` is
/// the sentence).
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq, schemars::JsonSchema, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StatusReason {
    /// `optimal`: KKT met at the winner, two starts agree, every branch searched or pruned by a proof.
    KktAndMultistart,
    /// `optimal` without continuous variables: every integer branch evaluated.
    Enumeration,
    /// `heuristic_optimal`: the evidence of `kkt_and_multistart`, but branches bounded heuristically.
    HeuristicBounding,
    /// `feasible`: the SQP stopped before its KKT tolerance at the winner.
    KktNotMet,
    /// `feasible`: the simplex point beat every SQP end point, so no KKT test holds there.
    SimplexPoint,
    /// `feasible`: fewer than two SQP starts in the winning branch agree on its optimum.
    StartsDisagree,
    /// `time_limit`: the run stopped at its time limit.
    TimeLimit,
    /// `infeasible`: no point found keeps every limit.
    NoFeasiblePoint,
    /// `infeasible`: the design keeps the deterministic limits, but the lower confidence bound of
    /// its verified probability is below the chance constraint's target.
    ChanceUnverified,
    /// `infeasible`: the design keeps the other limits, but on the place's verification draws
    /// it does not meet the place's requirement (`go_area_share`, `min_unit_p_go`).
    PlaceUnverified,
    /// `heuristic_optimal`: optimal for a place's cover set chosen by the units' difficulty
    /// order; other cover sets of the same area were not searched.
    PlaceCoverOrder,
}

/// The evidence behind a status: `certificate` in the JSON.
#[derive(Clone, Debug, Serialize, PartialEq, serde::Deserialize, schemars::JsonSchema)]
pub struct Certificate {
    /// The reported design keeps every limit (the chance constraint aside: see `chance`).
    pub feasible: bool,
    /// The SQP met its KKT tolerance at the reported point (always true without continuous
    /// variables, where there is nothing to test), with the residual and the tolerance.
    pub kkt_met: bool,
    pub kkt_residual: Option<f64>,
    pub kkt_tolerance: f64,
    /// SQP starts in the winning branch, and how many reached its optimum (within 1e-7 relative).
    pub starts: usize,
    pub starts_agreeing: usize,
    /// Integer branches in all, and how each was decided.
    pub branches: usize,
    pub branches_solved: usize,
    pub branches_pruned_by_proof: usize,
    pub branches_bounded_heuristically: usize,
    pub branches_not_searched: usize,
    /// Why the run stopped early, if it did (`time_limit`).
    pub stopped: Option<crate::control::StopReason>,
    /// The chance constraint's verification, under a `reliability` section.
    pub chance: Option<ChanceCertificate>,
}

/// The chance constraint's part of a [`Certificate`].
#[derive(Clone, Copy, Debug, Serialize, PartialEq, serde::Deserialize, schemars::JsonSchema)]
pub struct ChanceCertificate {
    pub target: f64,
    /// Confidence level of the Wilson interval (`reliability.confidence`).
    pub confidence: f64,
    /// The lower bound of the verified probability's interval, and whether it is ≥ target.
    pub lower_bound: f64,
    pub meets_target: bool,
}

/// The outcome of `solve`.
#[derive(Clone, Debug)]
pub struct Optimum {
    pub status: Status,
    /// Why the status is what it is, as a stable word, and as a sentence (the evidence, or what
    /// is missing).
    pub reason: StatusReason,
    pub status_reason: String,
    /// The evidence behind the status.
    pub certificate: Certificate,
    pub design: Design,
    pub performance: Performance,
    pub slip: f64,
    pub objective: f64,
    pub constraints: Vec<ConstraintReport>,
    pub variables: Vec<VariableReport>,
    /// For an infeasible problem: the violated constraints at the least-violation design.
    pub conflicts: Vec<(String, f64)>,
    pub branches: Vec<BranchReport>,
    pub stats: SolverStats,
    /// The verified chance constraint of a `reliability` section.
    pub reliability: Option<crate::opt::chance::Outcome>,
}

/// Why a proof rules an integer branch out.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum PruneReason {
    /// δ = 1 − cos(π/z) (Eq. 34) is outside the `speed_fluctuation` limits for these teeth.
    SpeedFluctuation { teeth: u32, fluctuation: f64, lower: Option<f64>, upper: Option<f64> },
    /// n road wheels do not fit between idler and sprocket even at the most favourable bounds
    /// (`road_wheel_fit_m`, Eq. 35–36).
    WheelsDoNotFit { road_wheels: u32, best_slack_m: f64, limit_m: f64 },
}

impl PruneReason {
    /// The proof, as the branch table gives it.
    pub fn text(&self) -> String {
        match self {
            PruneReason::SpeedFluctuation { teeth, fluctuation, lower, upper } => format!(
                "proof: δ = 1 − cos(π/{teeth}) = {fluctuation:.4} outside [{}, {}] (Eq. 34)",
                lower.map_or("–".into(), |v| v.to_string()),
                upper.map_or("–".into(), |v| v.to_string())
            ),
            PruneReason::WheelsDoNotFit { road_wheels, best_slack_m, limit_m } => format!(
                "proof: {road_wheels} road wheels cannot fit even at the most favourable bounds: slack {best_slack_m:.4} m < {limit_m} m (Eq. 35–36)"
            ),
        }
    }

    /// The kind of proof, for the diagnosis of a problem no branch can solve.
    pub fn kind(&self) -> &'static str {
        match self {
            PruneReason::SpeedFluctuation { .. } => {
                "speed fluctuation outside its limits for these teeth (speed_fluctuation, Eq. 34)"
            }
            PruneReason::WheelsDoNotFit { .. } => {
                "road wheels cannot fit between idler and sprocket (road_wheel_fit_m, Eq. 35–36)"
            }
        }
    }
}
