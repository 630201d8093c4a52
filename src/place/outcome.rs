//! What a place solve reports: each design judged on the verification draws, the cover sets,
//! the next unit, the compared designs and the outcome in the JSON.

use serde::Serialize;

use super::{Goal, Requirement};
use crate::gis::UnitsLayer;
use crate::map::{GoRule, MapDesign, UnitResult};
use crate::opt::solve::Optimum;

/// The model evaluations and QP solves of a place solve.
#[derive(Clone, Copy, Debug, Default, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Work {
    pub pipeline_runs: usize,
    pub evaluations: usize,
    pub qp_solves: usize,
}

impl Work {
    pub(super) fn add(&mut self, o: &Optimum) {
        self.pipeline_runs += 1;
        self.evaluations += o.stats.evaluations;
        self.qp_solves += o.stats.qp_solves;
    }
}

/// One design judged on the place's verification draws.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Verified {
    /// Per unit, in file order (empty when the design cannot be built).
    pub units: Vec<UnitResult>,
    /// Whether each unit counts: its P(GO)'s lower bound is at least the target.
    pub counted: Vec<bool>,
    /// Area share of the counted units.
    pub go_area_share: f64,
    /// Area-weighted mean P(GO).
    pub expected_go_share: f64,
    /// The least P(GO) of a unit.
    pub min_unit_p_go: f64,
}

impl Verified {
    pub(super) fn of(units: Vec<UnitResult>, weights: &[f64], confidence: f64, target: f64) -> Verified {
        if units.is_empty() {
            return Verified {
                units,
                counted: vec![false; weights.len()],
                go_area_share: 0.0,
                expected_go_share: 0.0,
                min_unit_p_go: 0.0,
            };
        }
        let total: f64 = weights.iter().sum();
        let counted: Vec<bool> = units.iter().map(|u| u.p_go_low >= confidence.max(target)).collect();
        // `+ 0.0`: an empty sum is −0.0.
        let go = units.iter().zip(weights).zip(&counted).filter(|(_, &c)| c).map(|((_, w), _)| w).sum::<f64>() + 0.0;
        let mean = units.iter().zip(weights).map(|(u, w)| u.p_go * w).sum::<f64>() + 0.0;
        let min = units.iter().map(|u| u.p_go).fold(1.0, f64::min);
        Verified { units, counted, go_area_share: go / total, expected_go_share: mean / total, min_unit_p_go: min }
    }
}

/// A cover set solved and verified.
#[derive(Clone, Debug)]
pub struct Cover {
    /// The covered units (indices in file order).
    pub set: Vec<usize>,
    pub optimum: Optimum,
    pub verified: Verified,
    /// Every covered unit's verified lower bound meets the target.
    pub covered: bool,
    /// The SAA level of the last solve.
    pub level: f64,
    pub rounds: usize,
}

/// What covering one more unit would cost: the next unit in the difficulty order, re-solved.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct NextUnit {
    pub unit: String,
    pub area_ha: Option<f64>,
    /// The re-solved objective (`None`: the larger cover set has no verified design).
    pub objective: Option<f64>,
    /// Its change from the reported optimum, in the objective's unit.
    pub cost: Option<f64>,
    pub go_area_share: Option<f64>,
}

/// A design beside the optimum on the same place.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Compared {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub label: crate::version::Name,
    pub design: crate::problem::DesignSpec,
    pub objective: Option<f64>,
    pub go_area_share: f64,
    pub expected_go_share: f64,
    pub min_unit_p_go: f64,
}

/// One unit of the report.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct UnitOut {
    pub unit: String,
    pub area_ha: Option<f64>,
    pub p_go: f64,
    pub p_go_low: f64,
    pub p_go_high: f64,
    pub counted: bool,
    /// In the cover set the solver held.
    pub covered: bool,
    pub go_at_mean: bool,
    #[serde(default, deserialize_with = "crate::version::de::opt_static_str")]
    pub most_broken: Option<crate::version::Name>,
    pub most_broken_share: f64,
}

/// What a place solve reports (`place` in the JSON), with what its report draws besides
/// ([`PlaceOutcome`] is this and the units as read). Its fields read through [`PlaceOutcome`]'s
/// `Deref`.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct PlaceResult {
    /// The units file as the problem file names it (relative to the problem file).
    pub units_file: String,
    pub confidence: f64,
    pub requirement: Requirement,
    pub goal: Goal,
    pub samples: usize,
    pub seed: u64,
    pub verify_samples: usize,
    pub verify_seed: u64,
    /// The GO rule, in words.
    pub go_rule: String,
    pub units: Vec<UnitOut>,
    /// As verified at the reported design.
    pub go_area_share: f64,
    pub expected_go_share: f64,
    pub min_unit_p_go: f64,
    /// The requirement holds on the verification draws.
    pub meets_requirement: bool,
    /// The share the solver set out to cover (the cover set's area).
    pub cover_share: f64,
    /// For an unreachable requirement: the largest verified share any cover set reached.
    pub largest_share: Option<f64>,
    /// The metric the requirement limits (`go_area_share`, `min_unit_p_go`, `expected_go_share`):
    /// what `largest_share` is of.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub limited: crate::version::Name,
    pub saa_level: f64,
    pub rounds: usize,
    pub next_unit: Option<NextUnit>,
    pub compared: Vec<Compared>,
    pub work: Work,
}

/// What a place solve gives: its result ([`PlaceResult`], the JSON) and, for the report's map,
/// the units as read, the GO rule and each compared design's P(GO) per unit.
#[derive(Clone, Debug)]
pub struct PlaceOutcome {
    pub result: PlaceResult,
    pub layer: UnitsLayer,
    pub rule: GoRule,
    pub maps: Vec<PlaceMap>,
}

impl std::ops::Deref for PlaceOutcome {
    type Target = PlaceResult;
    fn deref(&self) -> &PlaceResult {
        &self.result
    }
}

impl Serialize for PlaceOutcome {
    /// The result alone (`place` in the JSON).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.result.serialize(s)
    }
}

/// One compared design on the place's map: the design and its units' results.
#[derive(Clone, Debug)]
pub struct PlaceMap {
    pub design: MapDesign,
    pub units: Vec<UnitResult>,
}

/// The result of a place solve: the reported optimum and what the place says of it.
#[derive(Clone, Debug)]
pub struct PlaceSolve {
    pub optimum: Optimum,
    pub outcome: PlaceOutcome,
}
