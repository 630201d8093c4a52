//! Design for a place: the running gear (or the payload) that goes on most of a plantation, a
//! problem file's `place` section (docs/MODEL.md §5, "Design for a place").
//!
//! # Meaning
//!
//! A place is a units file as `trackopt map --units` reads it. Each unit has its own terrain
//! distribution ([`crate::map::unit_terrains`]), and a design is GO on a draw when `map` calls it
//! GO ([`crate::map::GoRule`]): the problem's terrain-dependent limits hold, the drawbar pull is
//! not negative, and the model does not refuse the design. The limits that do not depend on the
//! terrain (pressures, geometry, wheel fit, δ) are held as in any solve, at the problem's design
//! point; the terrain-dependent ones are judged on the units instead of the problem's single
//! terrain.
//!
//! The metrics of a place (`constraints` and `objective` may name them):
//! - `go_area_share`: the area share of the units whose verified P(GO) has a lower bound (95 %
//!   Wilson interval, as `map` reports it) of at least `place.confidence`;
//! - `expected_go_share`: the area-weighted mean P(GO) (a limit on it is held by covering the
//!   shortest prefix of units whose verified design reaches it: a restriction, so at best
//!   `heuristic_optimal`);
//! - `min_unit_p_go`: the least P(GO) of any unit.
//!
//! # Method
//!
//! `go_area_share` is a step function of the design, so it is never handed to the SQP. A cover
//! set S of units is chosen, and the problem is solved with one chance constraint per covered
//! unit, P_j(GO) ≥ `confidence` on the unit's own draws (`place.samples` of them, the common
//! uniforms of `map` with `place.seed`: the same random numbers for every unit and design). The
//! chance constraints are solved as the `reliability` section's are
//! ([`crate::opt::reliability`]): each unit's row is the smoothed quantile of its joint
//! violation, at a level two standard errors above the target, replaced by its deterministic
//! surrogate at the current design until the two agree (sequential optimisation and reliability
//! assessment). The rows of the covered units are held jointly (the row is their largest).
//!
//! The cover set: the units are ordered by their difficulty at the problem's deterministic
//! optimum (the quantile of each unit's violation there), and S is the shortest prefix of that
//! order whose area reaches the required share. When the units' difficulty is in the same order
//! for every design (as when they differ by stiffness alone), a design that covers a unit also
//! covers every easier one, and this prefix is the cheapest cover; otherwise it is a heuristic
//! choice, and the status says so (`heuristic_optimal`, reason `place_cover_order`).
//!
//! # Verification
//!
//! The reported design is judged on a fresh Monte Carlo per unit (`place.verify_samples`
//! draws, seed `place.seed + 1`), exactly as `map` computes P(GO). A unit counts only when its
//! verified lower bound is at least `confidence`. If a covered unit falls short, the level is
//! raised by the shortfall plus two standard errors and the cover set solved again (at most
//! [`MAX_ROUNDS`] times); a design whose verified share still falls short of the limit is never
//! reported as meeting it: the status is `infeasible` with reason `place_unverified` (exit 3).

use std::sync::Arc;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::gis::UnitsLayer;
use crate::map::{self, GoRule, MapDesign, UnitTerrain};
use crate::model::Design;
use crate::opt::chance::{Chance, ChanceModel};
use crate::opt::solve::{solve_once, Optimum, Status, StatusReason};
use crate::opt::spec::{OptSpec, Sense, SlipPoint};
use crate::problem::{place_metric, PlaceSettings, Problem, ReliabilitySettings};

mod coverage;
mod outcome;
pub use coverage::{CoverageFront, CoveragePoint};
pub use outcome::*;

/// Re-solves of a cover set after a verification that falls short.
pub const MAX_ROUNDS: usize = 3;

/// Most deterministic solves of the surrogate loop for one cover set and level.
pub const MAX_SURROGATE_SOLVES: usize = 8;

/// A covered unit enters the solve while its scaled row is above −this (within 5 % of its limit
/// of binding, for a sinkage limit: 5 mm of 100 mm at the unit's quantile).
pub const ACTIVE_MARGIN: f64 = 0.05;

/// What the place asks of a design (the `constraints` on the place's metrics).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Requirement {
    /// `go_area_share` ≥ this.
    AreaShare(f64),
    /// `min_unit_p_go` ≥ this: every unit covered at this P(GO).
    MinUnit(f64),
    /// `expected_go_share` ≥ this: held by covering units at `confidence`, the shortest prefix
    /// of the difficulty order whose verified design reaches it (a restriction: a design may
    /// reach the mean without covering any unit at `confidence`).
    Expected(f64),
}

/// What the solve optimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// The problem's objective (a metric or a design field), under the place's requirement.
    Objective,
    /// `{"maximize": "go_area_share"}`: the largest verified share, the problem's other limits
    /// held; among designs that reach it, the one with the best tractive efficiency.
    MaxAreaShare,
}

/// A checked problem with a place: the optimisation problem with the place's metrics taken out,
/// the units, their draws and the GO rule.
#[derive(Clone)]
pub struct PlaceProblem {
    /// The problem as its file gives it (the place's metrics in its `constraints`).
    pub problem: Problem,
    pub spec: OptSpec,
    /// The spec without its terrain-dependent limits: the problem of covering no unit.
    free: OptSpec,
    pub settings: PlaceSettings,
    pub requirement: Requirement,
    pub goal: Goal,
    pub layer: UnitsLayer,
    pub units: Vec<UnitTerrain>,
    pub rule: GoRule,
    /// The working slip GO is judged at.
    pub slip: f64,
    /// Each unit's area weight (its `area_ha`, else 1).
    pub weights: Vec<f64>,
    models: Vec<Arc<ChanceModel>>,
    verify_u: Vec<[f64; 6]>,
    /// The target P(GO) of a covered unit: `confidence`, or a `min_unit_p_go` limit.
    target: f64,
}

impl std::fmt::Debug for PlaceProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PlaceProblem {{ units: {}, requirement: {:?}, goal: {:?} }}",
            self.units.len(),
            self.requirement,
            self.goal
        )
    }
}

/// What a problem's place metrics ask: the requirement and the goal, checked. (The optimiser's
/// problem leaves them out: `OptSpec::from_problem` strips them.)
fn requirement_and_goal(problem: &Problem, settings: &PlaceSettings) -> Result<(Requirement, Goal)> {
    let file = &problem.file;
    let mut requirement = None;
    if let Some(cons) = problem.raw.constraints.as_ref() {
        for (name, b) in cons.iter().filter(|(k, _)| place_metric(k)) {
            let path = format!("constraints.{name}");
            let (lo, hi) = crate::opt::spec::check_bound(file, &path, b, false)?;
            if hi.is_some() {
                return Err(Error::input(
                    file,
                    format!("{path}.max"),
                    format!(
                        "`{name}` takes a lower limit (`min`) only: a place asks a design to go on at least a share"
                    ),
                ));
            }
            let lo = lo.ok_or_else(|| Error::input(file, &path, "give `min`"))?;
            let r = match name.as_str() {
                "go_area_share" => {
                    if !(0.0..=1.0).contains(&lo) {
                        return Err(Error::input(
                            file,
                            format!("{path}.min"),
                            format!("{path}.min = {lo} is outside the allowed range [0, 1]"),
                        ));
                    }
                    Requirement::AreaShare(lo)
                }
                "min_unit_p_go" => {
                    if !(lo > 0.0 && lo < 1.0) {
                        return Err(Error::input(
                            file,
                            format!("{path}.min"),
                            format!("{path}.min = {lo} is outside the allowed range (0, 1)"),
                        ));
                    }
                    Requirement::MinUnit(lo)
                }
                _ => {
                    if !(0.0..=1.0).contains(&lo) {
                        return Err(Error::input(
                            file,
                            format!("{path}.min"),
                            format!("{path}.min = {lo} is outside the allowed range [0, 1]"),
                        ));
                    }
                    Requirement::Expected(lo)
                }
            };
            if requirement.replace(r).is_some() {
                return Err(Error::input(
                    file,
                    &path,
                    "limit one of `go_area_share`, `min_unit_p_go` and `expected_go_share`, not both",
                ));
            }
        }
    }
    let mut goal = Goal::Objective;
    if let Some(obj) = problem.raw.objective.as_ref() {
        let named = obj.maximize.as_deref().or(obj.minimize.as_deref()).unwrap_or_default().to_string();
        if place_metric(&named) {
            let key = if obj.maximize.is_some() { "objective.maximize" } else { "objective.minimize" };
            if named != "go_area_share" || obj.maximize.is_none() {
                return Err(Error::input(
                    file,
                    key,
                    format!("`{named}`: of a place's metrics, the solver maximises `go_area_share` only"),
                ));
            }
            if requirement.is_some() {
                return Err(Error::input(file, key, "maximise `go_area_share` or limit it, not both"));
            }
            goal = Goal::MaxAreaShare;
        }
    }
    let requirement = match (requirement, goal) {
        (Some(r), _) => r,
        (None, Goal::MaxAreaShare) => Requirement::AreaShare(1.0),
        (None, Goal::Objective) => {
            return Err(Error::input(
                file,
                "place",
                format!(
                    "a place needs a limit on `go_area_share` or `min_unit_p_go` under `constraints` (or \
                     {{\"maximize\": \"go_area_share\"}}); units: {}",
                    settings.units.display()
                ),
            ))
        }
    };
    Ok((requirement, goal))
}

impl PlaceProblem {
    /// Checks a problem with a `place` section (`None` without one): reads its units and draws
    /// their terrains. Every error names its field (or the units file's row or feature).
    pub fn of(problem: &Problem) -> Result<Option<PlaceProblem>> {
        let file = &problem.file;
        let Some(settings) = crate::problem::place_settings(&problem.raw, file)? else { return Ok(None) };
        let (requirement, goal) = requirement_and_goal(problem, &settings)?;
        if problem.raw.variables.iter().flatten().any(|(_, b)| b.step.is_some())
            || problem.raw.solver.as_ref().is_some_and(|s| s.round.is_some())
        {
            return Err(Error::input(
                file,
                "place",
                "a place's optimum is verified on its units as found; rounding it to a parts grid (`step`, \
                 `solver.round`) is not verified on the units yet: remove the steps",
            ));
        }
        // Its place metrics left out (`{"maximize": "go_area_share"}` becomes the efficiency that
        // breaks ties).
        let spec = OptSpec::from_problem(problem.clone())?.with_chance(None);
        let slip = match spec.objective.slip {
            SlipPoint::Fixed(s) => s,
            _ => {
                return Err(Error::input(
                    file,
                    "objective.peak_over_slip",
                    "a place judges GO at one working slip: give `objective.slip` instead",
                ))
            }
        };
        let csv_field = settings.unit_field.is_some() && !crate::gis::is_geojson(&settings.units);
        if csv_field {
            return Err(Error::input(
                file,
                "place.unit_field",
                "is for a GeoJSON; a units CSV names units in its `unit` column",
            ));
        }
        if !settings.units.exists() {
            return Err(Error::input(
                file,
                "place.units",
                format!("{} does not exist (the path is relative to the problem file)", settings.units.display()),
            ));
        }
        let layer = crate::gis::read_units_layer(&settings.units, settings.unit_field.as_deref(), None)?;
        if layer.specs.is_empty() {
            return Err(Error::input(file, "place.units", format!("{} has no units", settings.units.display())));
        }
        crate::gis::check_units(&layer.specs, &settings.units)?;
        let dists = crate::uncertainty::distributions(problem)?;
        let units = crate::gis::layer_terrains(&layer, problem, &dists)?;
        let dependent = crate::opt::reliability::terrain_dependence(&spec);
        let rule = GoRule::of_spec(&spec, &dependent);
        let target = match requirement {
            Requirement::MinUnit(p) => p,
            Requirement::AreaShare(_) | Requirement::Expected(_) => settings.confidence,
        };
        let rel = ReliabilitySettings {
            target,
            samples: settings.samples,
            seed: settings.seed,
            verify_samples: settings.verify_samples,
            confidence: map::P_GO_LEVEL,
        };
        let u = map::common_uniforms(settings.samples, settings.seed)?;
        let models = units
            .iter()
            .map(|ut| {
                Arc::new(ChanceModel::of_unit(
                    &spec,
                    &dependent,
                    map::unit_draws(ut, &u),
                    rel,
                    map::DEFAULT_MAX_SINKAGE_M,
                ))
            })
            .collect();
        let verify_u = map::common_uniforms(settings.verify_samples, settings.verify_seed())?;
        let weights = units.iter().map(|u| u.area_ha.unwrap_or(1.0)).collect();
        let mut free = spec.clone();
        free.constraints = spec.constraints.iter().zip(&dependent).filter(|(_, &d)| !d).map(|(c, _)| *c).collect();
        Ok(Some(PlaceProblem {
            problem: problem.clone(),
            spec,
            free,
            settings,
            requirement,
            goal,
            layer,
            units,
            rule,
            slip,
            weights,
            models,
            verify_u,
            target,
        }))
    }

    /// The share of the place's area the units `set` cover.
    pub fn area_share(&self, set: &[usize]) -> f64 {
        let total: f64 = self.weights.iter().sum();
        (set.iter().map(|&j| self.weights[j]).sum::<f64>() + 0.0) / total
    }

    /// P(GO) of every unit for a design, on the verification draws (as `map` computes it).
    pub fn verify(&self, label: &str, d: &Design) -> Verified {
        let md = MapDesign { label: label.to_string(), slip: self.slip, design: *d };
        let units = if d.check().is_ok() {
            map::units(&self.rule, &md, self.spec.problem.variant, &self.units, &self.verify_u)
        } else {
            Vec::new()
        };
        Verified::of(units, &self.weights, self.settings.confidence, self.target)
    }

    /// The SAA level a covered unit's chance constraint enforces first.
    fn first_level(&self) -> f64 {
        self.models.first().map_or(self.target, |m| m.settings.saa_level())
    }

    /// The units in order of difficulty at a design: the quantile of each unit's joint violation
    /// at the first level, least first (ties in file order).
    pub fn difficulty_order(&self, d: &Design) -> Vec<usize> {
        let level = self.first_level();
        let q: Vec<f64> = self.models.iter().map(|m| m.quantile(d, level)).collect();
        let mut order: Vec<usize> = (0..self.units.len()).collect();
        order.sort_by(|&a, &b| q[a].total_cmp(&q[b]).then(a.cmp(&b)));
        order
    }

    /// The shortest prefix of `order` whose area share reaches `share`.
    pub fn prefix_for(&self, order: &[usize], share: f64) -> usize {
        let total: f64 = self.weights.iter().sum();
        let mut acc = 0.0;
        for (k, &j) in order.iter().enumerate() {
            if acc / total >= share - 1e-12 {
                return k;
            }
            acc += self.weights[j];
        }
        order.len()
    }

    /// Solves the problem with the units of `set` covered at `level`, from the surrogates at
    /// `from` (sequential optimisation and reliability assessment, as `reliability` does).
    ///
    /// Only the covered units whose row is within [`ACTIVE_MARGIN`] of binding at the current
    /// design enter the solve (an active set); after each solve every covered unit's exact row
    /// is checked, and a unit that the design breaks joins the active set for the next solve.
    fn solve_set(&self, set: &[usize], level: f64, from: &Design, run: &mut Run<'_>) -> Result<Optimum> {
        if set.is_empty() {
            let sol = solve_once(&self.free, run.tick)?;
            run.add(&sol);
            return Ok(sol);
        }
        let chances: Vec<Chance> = set.iter().map(|&j| self.models[j].at(level)).collect();
        let rows = |d: &Design| -> Vec<f64> {
            use rayon::prelude::*;
            chances.par_iter().map(|c| c.value(d)).collect()
        };
        let at_from = rows(from);
        let top = at_from.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut active: Vec<bool> = at_from.iter().map(|&q| q > -ACTIVE_MARGIN || q >= top).collect();
        let joint = |active: &[bool]| {
            Chance::all_of(chances.iter().zip(active).filter(|(_, &a)| a).map(|(c, _)| c.clone()).collect())
                .expect("at least one active unit")
        };
        let mut sur = joint(&active).surrogate_at(from);
        let mut here = 0;
        loop {
            let sol = solve_once(&self.spec.with_chance(Some(sur.clone())), run.tick)?;
            run.add(&sol);
            here += 1;
            if self.spec.stop.stopped() || sol.status == Status::Infeasible || here >= MAX_SURROGATE_SOLVES {
                return Ok(sol);
            }
            let exact = rows(&sol.design);
            let mut grew = false;
            for (a, &q) in active.iter_mut().zip(&exact) {
                if !*a && q > -ACTIVE_MARGIN {
                    *a = true;
                    grew = true;
                }
            }
            let q_active =
                exact.iter().zip(&active).filter(|(_, &a)| a).map(|(q, _)| *q).fold(f64::NEG_INFINITY, f64::max);
            let agree = (q_active - sur.value(&sol.design)).abs() <= crate::opt::reliability::SURROGATE_AGREEMENT;
            if agree && !grew {
                return Ok(sol);
            }
            sur = joint(&active).surrogate_at(&sol.design);
        }
    }

    /// Solves a cover set and verifies the design, raising the level while a covered unit's
    /// verified lower bound falls short (at most [`MAX_ROUNDS`] solves). `None` when no design
    /// in the box can be evaluated under the covered units' rows.
    fn cover(&self, set: &[usize], from: &Design, run: &mut Run<'_>) -> Result<Option<Cover>> {
        let mut level = self.first_level();
        let max_level = self.models.first().map_or(1.0, |m| m.settings.max_level());
        let mut rounds = 0;
        loop {
            let sol = match self.solve_set(set, level, from, run) {
                Err(Error::Infeasible(_)) => return Ok(None),
                r => r?,
            };
            rounds += 1;
            let feasible = sol.status != Status::Infeasible;
            let verified = self.verify("place optimum", &sol.design);
            let short = set
                .iter()
                .filter(|&&j| verified.units.get(j).is_none_or(|u| u.p_go_low < self.target))
                .map(|&j| verified.units.get(j).map_or(self.target, |u| self.target - u.p_go_low))
                .fold(0.0, f64::max);
            let covered = feasible && short <= 0.0;
            if covered || !feasible || rounds >= MAX_ROUNDS || level >= max_level || self.spec.stop.stopped() {
                return Ok(Some(Cover { set: set.to_vec(), optimum: sol, verified, covered, level, rounds }));
            }
            let se = (level * (1.0 - level) / self.settings.verify_samples as f64).sqrt();
            level = (level + short + 2.0 * se).min(max_level);
        }
    }
}

/// A place solve's work so far, and its progress callback.
pub struct Run<'a> {
    work: Work,
    tick: &'a (dyn Fn() + Sync),
}

impl Run<'_> {
    fn add(&mut self, o: &Optimum) {
        self.work.add(o);
    }
}

/// Stops a place solve: the stop of both of its specs.
impl PlaceProblem {
    pub fn set_stop(&mut self, stop: &crate::control::Stop) {
        self.spec.stop = stop.clone();
        self.free.stop = stop.clone();
    }
}

impl PlaceProblem {
    fn meets(&self, v: &Verified) -> bool {
        match self.requirement {
            Requirement::AreaShare(s) => v.go_area_share >= s - 1e-12,
            Requirement::MinUnit(p) => v.units.iter().all(|u| u.p_go_low >= p) && !v.units.is_empty(),
            Requirement::Expected(e) => v.expected_go_share >= e - 1e-12 && !v.units.is_empty(),
        }
    }

    fn compared(&self, label: &'static str, d: &Design, objective: Option<f64>) -> (Compared, PlaceMap) {
        let v = self.verify(label, d);
        let c = Compared {
            label,
            design: crate::problem::DesignSpec::from(d),
            objective,
            go_area_share: v.go_area_share,
            expected_go_share: v.expected_go_share,
            min_unit_p_go: v.min_unit_p_go,
        };
        (c, PlaceMap { design: MapDesign { label: label.to_string(), slip: self.slip, design: *d }, units: v.units })
    }

    /// The largest prefix of `order` that a verified design covers, by bisection over its
    /// length (covering a prefix covers every shorter one), with that cover.
    fn largest_cover(&self, order: &[usize], from: &Design, run: &mut Run<'_>) -> Result<Option<Cover>> {
        let (mut lo, mut hi) = (0usize, order.len());
        let mut best: Option<Cover> = None;
        while lo <= hi {
            let mid = (lo + hi) / 2;
            match self.cover(&order[..mid], from, run)? {
                Some(c) if c.covered => {
                    lo = mid + 1;
                    best = Some(c);
                }
                _ if mid == 0 => break,
                _ => hi = mid - 1,
            }
            if self.spec.stop.stopped() {
                break;
            }
        }
        Ok(best)
    }

    /// The shortest prefix of `order` whose verified design meets the requirement, by bisection
    /// over its length (a longer prefix covers more units at `confidence`, and the verified
    /// shares rise with it), with that cover; `None` when not even the whole order meets it.
    fn shortest_meeting(&self, order: &[usize], from: &Design, run: &mut Run<'_>) -> Result<Option<Cover>> {
        let ok = |c: &Option<Cover>| c.as_ref().is_some_and(|c| c.covered && self.meets(&c.verified));
        let whole = self.cover(order, from, run)?;
        if !ok(&whole) {
            return Ok(whole);
        }
        let (mut lo, mut hi) = (0usize, order.len());
        let mut best = whole;
        while lo < hi && !self.spec.stop.stopped() {
            let mid = (lo + hi) / 2;
            let c = self.cover(&order[..mid], from, run)?;
            if ok(&c) {
                hi = mid;
                best = c;
            } else {
                lo = mid + 1;
            }
        }
        Ok(best)
    }

    /// The name of the metric the requirement limits.
    fn requirement_metric(&self) -> &'static str {
        match self.requirement {
            Requirement::AreaShare(_) => "go_area_share",
            Requirement::MinUnit(_) => "min_unit_p_go",
            Requirement::Expected(_) => "expected_go_share",
        }
    }

    /// What a verified design reaches of the requirement's metric.
    fn share_of(&self, v: &Verified) -> f64 {
        match self.requirement {
            Requirement::AreaShare(_) => v.go_area_share,
            Requirement::MinUnit(_) => v.min_unit_p_go,
            Requirement::Expected(_) => v.expected_go_share,
        }
    }

    /// The problem's deterministic optimum (the terrain-dependent limits at the problem's
    /// terrain): the first surrogates' design, and a design to compare. `None` when no design in
    /// the box can be evaluated there.
    fn deterministic(&self, run: &mut Run<'_>) -> Result<Option<Optimum>> {
        let det = match solve_once(&self.spec, run.tick) {
            Err(Error::Infeasible(_)) => None,
            r => Some(r?),
        };
        if let Some(d) = &det {
            run.add(d);
        }
        Ok(det)
    }

    /// The problem file's own design, and its objective where the model evaluates it.
    fn given(&self) -> (Design, Option<f64>) {
        let given = self.spec.problem.design.with_sprocket_resolved();
        let objective = crate::opt::given::given(&self.spec)
            .performance
            .ok()
            .map(|p| self.spec.objective.quantity.value(&given, &p));
        (given, objective)
    }

    /// The deterministic optimum as a cover of no unit.
    fn no_cover(&self, det: &Optimum) -> Cover {
        Cover {
            set: Vec::new(),
            optimum: det.clone(),
            verified: self.verify("deterministic optimum", &det.design),
            covered: true,
            level: self.first_level(),
            rounds: 0,
        }
    }

    /// Solves the place (module documentation), calling `tick` once per integer branch each
    /// pipeline run decides.
    pub fn solve(&self, tick: &(dyn Fn() + Sync)) -> Result<PlaceSolve> {
        let mut run = Run { work: Work::default(), tick };
        let det = self.deterministic(&mut run)?;
        let (given, given_obj) = self.given();
        let start = det.as_ref().filter(|d| d.status != Status::Infeasible).map_or(given, |d| d.design);
        let order = self.difficulty_order(&start);
        let first = match (self.goal, self.requirement) {
            (Goal::MaxAreaShare, _) | (_, Requirement::MinUnit(_)) => self.cover(&order, &start, &mut run)?,
            (_, Requirement::AreaShare(s)) => self.cover(&order[..self.prefix_for(&order, s)], &start, &mut run)?,
            (_, Requirement::Expected(_)) => self.shortest_meeting(&order, &start, &mut run)?,
        };
        let mut largest = None;
        let cover =
            match first {
                Some(c) if c.covered && (self.goal == Goal::MaxAreaShare || self.meets(&c.verified)) => c,
                first => {
                    // The requirement is not reached: the largest share a verified design reaches
                    // (for `maximize go_area_share`, the answer itself).
                    let best = self.largest_cover(&order, &start, &mut run)?;
                    largest = best.as_ref().map(|b| self.share_of(&b.verified));
                    // Reported: the design of the largest verified share, else the requirement's
                    // own (least-violation) attempt.
                    match (best, first) {
                        (Some(b), _) => b,
                        (None, Some(c)) => c,
                        (None, None) => match &det {
                            Some(det) => self.no_cover(det),
                            None => return Err(Error::Infeasible(
                                "no design in the box can be evaluated, on the problem's terrain or under any cover \
                                 set of the place's units"
                                    .into(),
                            )),
                        },
                    }
                }
            };
        let meets = cover.covered && (self.goal == Goal::MaxAreaShare || self.meets(&cover.verified));
        let mut optimum = cover.optimum.clone();
        self.set_status(&mut optimum, meets, &cover);
        let next_unit = if meets && cover.set.len() < order.len() && !self.spec.stop.stopped() {
            let j = order[cover.set.len()];
            let c = self.cover(&order[..=cover.set.len()], &optimum.design, &mut run)?.filter(|c| c.covered);
            Some(NextUnit {
                unit: self.units[j].unit.clone(),
                area_ha: self.units[j].area_ha,
                objective: c.as_ref().map(|c| c.optimum.objective),
                // The objective given up (≥ 0 when covering the unit costs).
                cost: c.as_ref().map(|c| {
                    let d = optimum.objective - c.optimum.objective;
                    if self.spec.objective.sense == Sense::Maximize {
                        d
                    } else {
                        -d
                    }
                }),
                go_area_share: c.as_ref().map(|c| c.verified.go_area_share),
            })
        } else {
            None
        };
        let det_feasible = det.as_ref().filter(|d| d.status != Status::Infeasible);
        let mut compared = vec![self.compared("place optimum", &optimum.design, Some(optimum.objective))];
        if let Some(d) = det_feasible {
            compared.push(self.compared("deterministic optimum", &d.design, Some(d.objective)));
        }
        compared.push(self.compared("given design", &given, given_obj));
        let (compared, maps): (Vec<Compared>, Vec<PlaceMap>) = compared.into_iter().unzip();
        let in_set: Vec<bool> = (0..self.units.len()).map(|j| cover.set.contains(&j)).collect();
        let units = cover
            .verified
            .units
            .iter()
            .zip(&cover.verified.counted)
            .zip(&in_set)
            .map(|((u, &counted), &covered)| UnitOut {
                unit: u.unit.clone(),
                area_ha: u.area_ha,
                p_go: u.p_go,
                p_go_low: u.p_go_low,
                p_go_high: u.p_go_high,
                counted,
                covered,
                go_at_mean: u.go_at_mean,
                most_broken: u.most_broken,
                most_broken_share: u.most_broken_share,
            })
            .collect();
        let s = &self.settings;
        let result = PlaceResult {
            units_file: self
                .problem
                .raw
                .place
                .as_ref()
                .map_or_else(|| s.units.display().to_string(), |p| p.units.clone()),
            confidence: s.confidence,
            requirement: self.requirement,
            goal: self.goal,
            samples: s.samples,
            seed: s.seed,
            verify_samples: s.verify_samples,
            verify_seed: s.verify_seed(),
            go_rule: self.rule.describe(),
            units,
            go_area_share: cover.verified.go_area_share,
            expected_go_share: cover.verified.expected_go_share,
            min_unit_p_go: cover.verified.min_unit_p_go,
            meets_requirement: meets,
            cover_share: self.area_share(&cover.set),
            largest_share: largest,
            limited: self.requirement_metric(),
            saa_level: cover.level,
            rounds: cover.rounds,
            next_unit,
            compared,
            work: run.work,
        };
        let outcome = PlaceOutcome { result, layer: self.layer.clone(), rule: self.rule.clone(), maps };
        Ok(PlaceSolve { optimum, outcome })
    }

    /// The status of the reported design: `infeasible` (`place_unverified`) when the
    /// verification does not meet the requirement; else at best `heuristic_optimal`
    /// (`place_cover_order`), unless every unit is covered (no choice of cover set was made).
    fn set_status(&self, o: &mut Optimum, meets: bool, cover: &Cover) {
        if o.status == Status::Infeasible || o.status == Status::TimeLimit {
            return;
        }
        if !meets {
            o.status = Status::Infeasible;
            o.reason = StatusReason::PlaceUnverified;
            o.status_reason = format!(
                "the design keeps the other limits, but on the place's verification draws its {} is {:.4} (units \
                 counted when the lower bound of P(GO) is at least {}), which does not meet the requirement",
                self.requirement_metric(),
                self.share_of(&cover.verified),
                self.target
            );
            return;
        }
        // Covering every unit is no choice, unless the requirement is the mean P(GO), which the
        // cover-set formulation only restricts.
        let all = cover.set.len() == self.units.len() && !matches!(self.requirement, Requirement::Expected(_));
        let restricted = if matches!(self.requirement, Requirement::Expected(_)) {
            "expected_go_share is held by covering units at P(GO) ≥ confidence, a restriction of it; "
        } else {
            ""
        };
        let why = format!(
            "{restricted}the cover set of {} of {} units was chosen by their difficulty at the deterministic optimum; \
             other cover sets of the same area were not searched",
            cover.set.len(),
            self.units.len()
        );
        match o.status {
            _ if all => {}
            Status::Optimal => {
                o.status = Status::HeuristicOptimal;
                o.reason = StatusReason::PlaceCoverOrder;
                o.status_reason = format!("optimal for its cover set, but {why}");
            }
            _ => o.status_reason = format!("{}; and {why}", o.status_reason),
        }
    }
}
