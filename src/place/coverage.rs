//! The payload-coverage front (`trackopt plot coverage`): one verified solve per prefix of the
//! units' difficulty order.

use serde::Serialize;

use super::{Goal, PlaceProblem, Requirement, Run, Work};
use crate::error::Result;
use crate::opt::solve::Status;

/// One point of the payload-coverage front: the shortest prefix of the difficulty order that
/// covers a share of the place, solved and verified.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct CoveragePoint {
    /// Units covered (the first `units` of the difficulty order).
    pub units: usize,
    /// The area share they cover: the `go_area_share` the solve was asked for.
    pub required_share: f64,
    /// The verified optimum's objective (`None`: no verified design covers them).
    pub objective: Option<f64>,
    /// Its verified `go_area_share` (it may cover more than it was asked).
    pub go_area_share: Option<f64>,
    pub status: Option<Status>,
    pub design: Option<crate::problem::DesignSpec>,
}

/// The payload-coverage front (`trackopt plot coverage`): the objective against the required
/// `go_area_share` from 0 to 1, each point a verified solve, with the given design and the
/// deterministic optimum on the same place.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct CoverageFront {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub objective: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub unit: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub sense: crate::version::Name,
    pub confidence: f64,
    /// The units in the difficulty order the points follow.
    pub order: Vec<String>,
    pub points: Vec<CoveragePoint>,
    /// The problem's own requirement (`go_area_share` ≥ this), if it limits one.
    pub requirement: Option<f64>,
    /// (verified go_area_share, objective) of the given design and of the deterministic optimum.
    pub given: Option<(f64, f64)>,
    pub deterministic: Option<(f64, f64)>,
    pub work: Work,
}

impl PlaceProblem {
    /// The payload-coverage front: every prefix of the difficulty order at the deterministic
    /// optimum, solved and verified, each from the last one's design.
    pub fn coverage(&self, tick: &(dyn Fn() + Sync)) -> Result<CoverageFront> {
        let mut run = Run { work: Work::default(), tick };
        let det = self.deterministic(&mut run)?.filter(|d| d.status != Status::Infeasible);
        let (given, given_obj) = self.given();
        let mut from = det.as_ref().map_or(given, |d| d.design);
        let order = self.difficulty_order(&from);
        let mut points = Vec::with_capacity(order.len() + 1);
        for k in 0..=order.len() {
            self.spec.stop.check("the coverage front")?;
            let c = self.cover(&order[..k], &from, &mut run)?.filter(|c| c.covered);
            if let Some(c) = &c {
                from = c.optimum.design;
            }
            points.push(CoveragePoint {
                units: k,
                required_share: self.area_share(&order[..k]),
                objective: c.as_ref().map(|c| c.optimum.objective),
                go_area_share: c.as_ref().map(|c| c.verified.go_area_share),
                status: c.as_ref().map(|c| c.optimum.status),
                design: c.as_ref().map(|c| crate::problem::DesignSpec::from(&c.optimum.design)),
            });
        }
        let given_point = given_obj.map(|f| (self.verify("given design", &given).go_area_share, f));
        Ok(CoverageFront {
            schema_version: crate::version::SchemaVersion::CURRENT,
            name: self.problem.name.clone(),
            objective: self.spec.objective.quantity.name(),
            unit: self.spec.objective.quantity.unit(),
            sense: self.spec.objective.sense.word(),
            confidence: self.settings.confidence,
            order: order.iter().map(|&j| self.units[j].unit.clone()).collect(),
            points,
            requirement: match self.requirement {
                Requirement::AreaShare(s) if self.goal == Goal::Objective => Some(s),
                _ => None,
            },
            given: given_point,
            deterministic: det.map(|d| (self.verify("deterministic optimum", &d.design).go_area_share, d.objective)),
            work: run.work,
        })
    }
}
