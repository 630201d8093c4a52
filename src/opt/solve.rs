//! The design optimiser (MODEL.md section 5): an integer layer over (road wheels, sprocket
//! teeth), and for each pair a particle swarm (argmin), Nelder–Mead (argmin) and a trust-region
//! SQP polish whose QPs clarabel solves ([`super::sqp`]). The SQP's multipliers are the shadow
//! prices of the active constraints; each is checked by re-solving with the limit moved.
//!
//! Determinism: each branch's swarm is seeded from the solver seed and the branch, branches run
//! in parallel (rayon) but are collected in a fixed order, and everything after the swarm is
//! deterministic; so the same problem and seed give the same result whatever the thread count.
//!
//! # References
//! - J. Kennedy, R. Eberhart, "Particle swarm optimization", Proc. ICNN 1995.
//! - J.A. Nelder, R. Mead, "A simplex method for function minimization", Comput. J. 7 (1965).
//! - J. Nocedal, S.J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006, ch. 17–18.

use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use super::spec::{OptSpec, Sense};
use super::sqp::{self, NlpProblem, SqpConfig, SqpStatus};
use crate::model::{metric, sprocket_diameter_from_teeth, Design, MetricInfo, Performance};
use crate::tol::{row_scale, within_limits, FEASIBILITY_TOL};

/// Penalty weight on the scaled constraint violation in the swarm and simplex phases (an exact
/// penalty: larger than any scaled multiplier of these problems).
const PENALTY: f64 = 100.0;
/// Cost of a point the model refuses (lift-off, buried wheel, pitch ≥ sprocket).
const REFUSED_COST: f64 = 1.0e6;
/// Scaled multiplier above which an (equality-tight) constraint counts as active.
const ACTIVE_MULTIPLIER: f64 = 1e-7;

/// One scaled constraint row g(x) ≤ 0.
#[derive(Clone, Copy, Debug)]
struct Row {
    /// Index into `OptSpec::constraints`, or `None` for the implicit no-lift-off rows.
    constraint: Option<usize>,
    upper: bool,
    limit: f64,
    scale: f64,
    metric: &'static MetricInfo,
}

impl Row {
    fn value(&self, p: &Performance) -> f64 {
        let v = (self.metric.get)(p);
        if self.upper {
            (v - self.limit) / self.scale
        } else {
            (self.limit - v) / self.scale
        }
    }
}

/// The model seen by the optimisers for one integer branch: continuous x ↦ (objective, rows).
#[derive(Clone)]
pub struct Evaluator<'a> {
    spec: &'a OptSpec,
    road_wheels: u32,
    teeth: Option<u32>,
    rows: Vec<Row>,
    /// Objective scale: minimised value is sign·objective/scale.
    fscale: f64,
    sign: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    counter: &'a AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// The evaluator of branch (n, z).
    pub fn new(spec: &'a OptSpec, road_wheels: u32, teeth: Option<u32>, counter: &'a AtomicUsize) -> Evaluator<'a> {
        let mut e = Evaluator {
            spec,
            road_wheels,
            teeth,
            rows: Vec::new(),
            fscale: 1.0,
            sign: if spec.objective.sense == Sense::Maximize { -1.0 } else { 1.0 },
            lower: spec.variables.iter().map(|v| v.lower).collect(),
            upper: spec.variables.iter().map(|v| v.upper).collect(),
            counter,
        };
        // Scales from the centre of the box (or the base design), so that rows and the objective
        // are O(1).
        let centre: Vec<f64> = e.lower.iter().zip(&e.upper).map(|(l, u)| 0.5 * (l + u)).collect();
        let reference = e.performance(&centre).or_else(|| e.performance_of(&spec.base).map(|(p, _)| p));
        for (k, c) in spec.constraints.iter().enumerate() {
            for (upper, limit) in [(false, c.lower), (true, c.upper)] {
                if let Some(limit) = limit {
                    e.rows.push(Row { constraint: Some(k), upper, limit, scale: row_scale(limit), metric: c.metric });
                }
            }
        }
        let ratio = metric("cg_offset_ratio").expect("metric exists");
        e.rows.push(Row { constraint: None, upper: true, limit: 1.0, scale: 1.0, metric: ratio });
        e.rows.push(Row { constraint: None, upper: false, limit: -1.0, scale: 1.0, metric: ratio });
        if let Some(p) = reference {
            e.fscale = (spec.objective.metric.get)(&p).abs().max(1e-3);
        }
        e
    }

    /// The design at continuous point x.
    pub fn design(&self, x: &[f64]) -> Design {
        let mut d = self.spec.base;
        for (v, &xi) in self.spec.variables.iter().zip(x) {
            (v.field.set)(&mut d, xi);
        }
        d.road_wheels = self.road_wheels;
        if self.teeth.is_some() {
            d.sprocket_teeth = self.teeth;
        }
        d.with_sprocket_resolved()
    }

    /// The performance at x, at the objective's working slip; `None` if the model refuses x.
    pub fn performance(&self, x: &[f64]) -> Option<Performance> {
        self.performance_of(&self.design(x)).map(|(p, _)| p)
    }

    fn performance_of(&self, d: &Design) -> Option<(Performance, f64)> {
        self.counter.fetch_add(1, Ordering::Relaxed);
        d.check().ok()?;
        let pr = &self.spec.problem;
        self.spec.objective.slip.evaluate(d, &pr.terrain, pr.variant).ok()
    }

    /// Objective value (in its own units) of a performance.
    pub fn objective(&self, p: &Performance) -> f64 {
        (self.spec.objective.metric.get)(p)
    }

    /// Largest scaled violation of a performance (0 when feasible).
    fn violation(&self, p: &Performance) -> f64 {
        self.rows.iter().map(|r| r.value(p)).fold(0.0, f64::max)
    }

    /// Exact-penalty cost on the unit cube (for the swarm and the simplex).
    fn penalty(&self, u: &[f64]) -> f64 {
        let mut outside = 0.0;
        let x: Vec<f64> = u
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&ui, (l, h))| {
                let c = ui.clamp(0.0, 1.0);
                outside += (ui - c).abs();
                l + c * (h - l)
            })
            .collect();
        match self.performance(&x) {
            None => REFUSED_COST + outside,
            Some(p) => {
                let viol: f64 = self.rows.iter().map(|r| r.value(&p).max(0.0)).sum();
                self.sign * self.objective(&p) / self.fscale + PENALTY * (viol + outside)
            }
        }
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(self.lower.iter().zip(&self.upper)).map(|(&ui, (l, h))| l + ui.clamp(0.0, 1.0) * (h - l)).collect()
    }

    /// The SQP's multiplier λ of row j as a shadow price: the change of the optimal objective per
    /// unit increase of that row's limit (objective units per metric unit).
    fn shadow_price(&self, j: usize, lambda: f64) -> f64 {
        let r = &self.rows[j];
        let per_b = if r.upper { -lambda / r.scale } else { lambda / r.scale };
        self.sign * self.fscale * per_b
    }
}

impl NlpProblem for Evaluator<'_> {
    fn dim(&self) -> usize {
        self.spec.variables.len()
    }
    fn num_constraints(&self) -> usize {
        self.rows.len()
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        let p = self.performance(x)?;
        for (gi, r) in g.iter_mut().zip(&self.rows) {
            *gi = r.value(&p);
        }
        Some(self.sign * self.objective(&p) / self.fscale)
    }
}

struct PenaltyCost<'e, 'a>(&'e Evaluator<'a>);

impl CostFunction for PenaltyCost<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, u: &DVector<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.0.penalty(u.as_slice()))
    }
}

/// What became of an integer branch.
#[derive(Clone, Debug, Serialize, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum BranchStatus {
    /// Decided without a search.
    Pruned,
    /// The search found no point that keeps every limit.
    Infeasible,
    /// A feasible optimum.
    Feasible,
}

/// The outcome of one integer branch.
#[derive(Clone, Debug)]
pub struct BranchOutcome {
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
    pub status: BranchStatus,
    pub reason: String,
    /// Best continuous point (empty when pruned).
    pub x: Vec<f64>,
    pub objective: Option<f64>,
    pub violation: f64,
    pub sqp: Option<sqp::SqpResult>,
    /// The chosen point is the SQP's (else the simplex point won, and the SQP's multipliers and
    /// KKT residual do not describe it).
    pub polished: bool,
    pub evaluations: usize,
}

/// Why a branch is decided without a search, if it is.
fn prune(spec: &OptSpec, n: u32, z: Option<u32>) -> Option<String> {
    let range = |name: &str| -> (f64, f64) {
        spec.variables.iter().find(|v| v.field.name == name).map(|v| (v.lower, v.upper)).unwrap_or_else(|| {
            let f = Design::field(name).expect("known field");
            let b = (f.get)(&spec.base);
            (b, b)
        })
    };
    for c in &spec.constraints {
        match c.metric.name {
            "speed_fluctuation" => {
                // δ depends on the teeth alone: 1 − cos(π/z).
                if let Some(z) = z {
                    let d = 1.0 - (std::f64::consts::PI / f64::from(z)).cos();
                    let bad = !within_limits(d, c.lower, c.upper);
                    if bad {
                        return Some(format!(
                            "δ = 1 − cos(π/{z}) = {:.4} outside [{}, {}] (Eq. 34)",
                            d,
                            c.lower.map_or("–".into(), |v| v.to_string()),
                            c.upper.map_or("–".into(), |v| v.to_string())
                        ));
                    }
                }
            }
            "road_wheel_fit_m" => {
                if let Some(l) = c.lower {
                    let (_, l_max) = range("contact_length_m");
                    let (dfi_min, _) = range("idler_diameter_m");
                    let (dr_min, _) = range("road_wheel_diameter_m");
                    let (g_min, _) = range("road_wheel_gap_m");
                    let drs_min = match z {
                        Some(z) => sprocket_diameter_from_teeth(range("track_pitch_m").0, z),
                        None => range("sprocket_pitch_diameter_m").0,
                    };
                    let best = l_max - (drs_min + dfi_min) / 2.0 - f64::from(n) * (dr_min + g_min);
                    if !within_limits(best, Some(l), None) {
                        return Some(format!(
                            "{n} road wheels cannot fit even at the most favourable bounds: slack {best:.4} m < {l} m (Eq. 35–36)"
                        ));
                    }
                }
            }
            _ => {}
        }
    }
    None
}

/// The SQP configuration of a spec.
pub fn sqp_config(spec: &OptSpec) -> SqpConfig {
    SqpConfig {
        max_iterations: spec.settings.sqp_iterations,
        kkt_tolerance: spec.settings.kkt_tolerance,
        ..SqpConfig::default()
    }
}

/// Seed of one branch's swarm: the solver seed mixed with the branch (SplitMix64 finaliser).
fn branch_seed(seed: u64, n: u32, z: Option<u32>) -> u64 {
    let mut h = seed ^ (u64::from(n) << 32) ^ u64::from(z.unwrap_or(0)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^ (h >> 31)
}

/// Searches one integer branch: swarm, simplex, SQP.
pub fn solve_branch(spec: &OptSpec, n: u32, z: Option<u32>) -> BranchOutcome {
    let counter = AtomicUsize::new(0);
    let mut out = BranchOutcome {
        road_wheels: n,
        sprocket_teeth: z,
        status: BranchStatus::Pruned,
        reason: String::new(),
        x: Vec::new(),
        objective: None,
        violation: f64::INFINITY,
        sqp: None,
        polished: false,
        evaluations: 0,
    };
    if let Some(why) = prune(spec, n, z) {
        out.reason = why;
        return out;
    }
    let ev = Evaluator::new(spec, n, z, &counter);
    let k = spec.variables.len();
    let mut candidates: Vec<Vec<f64>> = Vec::new();
    if k == 0 {
        candidates.push(Vec::new());
    } else {
        // 1. Particle swarm over the unit cube.
        let lo = DVector::zeros(k);
        let hi = DVector::from_element(k, 1.0);
        let swarm = ParticleSwarm::new((lo, hi), spec.settings.particles)
            .with_rng_generator(StdRng::seed_from_u64(branch_seed(spec.settings.seed, n, z)));
        let mut best_u = vec![0.5; k];
        if let Ok(res) =
            Executor::new(PenaltyCost(&ev), swarm).configure(|s| s.max_iters(spec.settings.swarm_iterations)).run()
        {
            if let Some(p) = res.state().get_best_param() {
                best_u = p.position.as_slice().to_vec();
            }
        }
        // 2. Nelder–Mead from the best particle, on the same penalty.
        let start = DVector::from_vec(best_u.clone());
        let mut vertices = vec![start.clone()];
        for i in 0..k {
            let mut v = start.clone();
            v[i] = if v[i] + 0.05 <= 1.0 { v[i] + 0.05 } else { v[i] - 0.05 };
            vertices.push(v);
        }
        let mut simplex_u = best_u.clone();
        if let Ok(nm) = NelderMead::new(vertices).with_sd_tolerance(1e-14) {
            if let Ok(res) =
                Executor::new(PenaltyCost(&ev), nm).configure(|s| s.max_iters(spec.settings.simplex_iterations)).run()
            {
                if let Some(p) = res.state().get_best_param() {
                    simplex_u = p.as_slice().to_vec();
                }
            }
        }
        let x_nm = ev.to_x(&simplex_u);
        // 3. SQP polish from the simplex point.
        let r = sqp::minimize(&ev, &x_nm, &ev.lower, &ev.upper, &sqp_config(spec));
        candidates.push(r.x.clone());
        candidates.push(x_nm);
        out.sqp = Some(r);
    }
    // The best candidate: feasible first, then by objective; else least violation.
    let mut best: Option<(Vec<f64>, f64, f64)> = None;
    for x in candidates {
        if let Some(p) = ev.performance(&x) {
            let (f, v) = (ev.sign * ev.objective(&p), ev.violation(&p));
            let better = match &best {
                None => true,
                Some((_, bf, bv)) => {
                    let (feas, bfeas) = (v <= FEASIBILITY_TOL, *bv <= FEASIBILITY_TOL);
                    if feas != bfeas {
                        feas
                    } else if feas {
                        f < *bf
                    } else {
                        v < *bv
                    }
                }
            };
            if better {
                best = Some((x, f, v));
            }
        }
    }
    match best {
        None => {
            out.status = BranchStatus::Infeasible;
            out.reason = "the model refuses every point the search tried (lift-off, buried wheel or pitch)".into();
        }
        Some((x, f, v)) => {
            out.objective = Some(ev.sign * f);
            out.violation = v;
            out.status = if v <= FEASIBILITY_TOL { BranchStatus::Feasible } else { BranchStatus::Infeasible };
            if out.status == BranchStatus::Infeasible {
                out.reason = format!("least scaled violation {v:.3e}");
            }
            // The SQP's multipliers and KKT residual belong to its own point only.
            out.polished = out.sqp.as_ref().is_some_and(|r| r.x == x);
            out.x = x;
        }
    }
    out.evaluations = counter.load(Ordering::Relaxed);
    out
}

/// A constraint at the optimum.
#[derive(Clone, Debug, Serialize)]
pub struct ConstraintReport {
    pub name: String,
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
#[derive(Clone, Debug, Serialize)]
pub struct VariableReport {
    pub name: &'static str,
    pub value: f64,
    pub lower: f64,
    pub upper: f64,
    /// `lower` or `upper` when the optimum sits on that bound.
    pub at_bound: Option<&'static str>,
    /// Change of the optimal objective per unit increase of that bound (0 when not at a bound).
    pub multiplier: f64,
}

/// One integer branch in the report.
#[derive(Clone, Debug, Serialize)]
pub struct BranchReport {
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
    pub objective: Option<f64>,
    pub feasible: bool,
    pub status: BranchStatus,
    #[serde(skip_serializing_if = "String::is_empty")]
    pub reason: String,
    pub evaluations: usize,
}

/// Solver statistics.
#[derive(Clone, Debug, Serialize)]
pub struct SolverStats {
    pub evaluations: usize,
    pub qp_solves: usize,
    pub kkt_residual: Option<f64>,
    pub seed: u64,
    pub sqp_status: String,
    pub sqp_iterations: usize,
    pub branches_searched: usize,
}

/// Overall status.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Feasible, and the SQP met its KKT tolerance.
    Optimal,
    /// Feasible, but the SQP stopped before its KKT tolerance (see `solver.sqp_status`).
    Feasible,
    /// No design keeps every limit; the least-violation design is reported.
    Infeasible,
}

/// The outcome of `solve`.
#[derive(Clone, Debug)]
pub struct Solution {
    pub status: Status,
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
}

/// Runs the whole pipeline. `progress` is called once per finished branch.
pub fn solve(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Solution, String> {
    let branches = spec.branches();
    let outcomes: Vec<BranchOutcome> = branches
        .par_iter()
        .map(|&(n, z)| {
            let o = solve_branch(spec, n, z);
            progress();
            o
        })
        .collect();
    let searched = outcomes.iter().filter(|o| o.status != BranchStatus::Pruned).count();
    let mut evaluations: usize = outcomes.iter().map(|o| o.evaluations).sum();
    let mut qp_solves: usize = outcomes.iter().filter_map(|o| o.sqp.as_ref()).map(|r| r.qp_solves).sum();

    // Best feasible branch (first on ties, by objective); else least violation.
    let pick = outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| o.objective.is_some())
        .fold(None, |best: Option<usize>, (i, o)| {
            let Some(b) = best else { return Some(i) };
            let ob = &outcomes[b];
            let (feas, bfeas) = (o.status == BranchStatus::Feasible, ob.status == BranchStatus::Feasible);
            let better = if feas != bfeas {
                feas
            } else if feas {
                let s = if spec.objective.sense == Sense::Maximize { 1.0 } else { -1.0 };
                s * o.objective.unwrap_or(f64::NAN) > s * ob.objective.unwrap_or(f64::NAN)
            } else {
                o.violation < ob.violation
            };
            Some(if better { i } else { b })
        })
        .ok_or_else(|| {
            let reasons: Vec<String> = outcomes
                .iter()
                .map(|o| format!("n = {}, z = {:?}: {}", o.road_wheels, o.sprocket_teeth, o.reason))
                .collect();
            format!("no integer branch could be evaluated: {}", reasons.join("; "))
        })?;
    let best = &outcomes[pick];
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, best.road_wheels, best.sprocket_teeth, &counter);
    let design = ev.design(&best.x);
    let (performance, slip) = ev.performance_of(&design).ok_or("the chosen design cannot be evaluated")?;
    let feasible = best.status == BranchStatus::Feasible;
    let sqp = best.sqp.as_ref().filter(|_| best.polished);
    // Optimal needs the SQP's KKT check at the chosen point; with no continuous variable the
    // enumeration alone is exact.
    let converged =
        if spec.variables.is_empty() { true } else { sqp.is_some_and(|r| r.status == SqpStatus::Converged) };

    // Constraint reports with shadow prices, each checked by a re-solve.
    let mut constraints = Vec::new();
    for (k, c) in spec.constraints.iter().enumerate() {
        let value = (c.metric.get)(&performance);
        let margin = [c.lower.map(|l| value - l), c.upper.map(|u| u - value)]
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        let mut rep = ConstraintReport {
            name: c.metric.name.to_string(),
            value,
            lower: c.lower,
            upper: c.upper,
            margin,
            active: false,
            multiplier: 0.0,
            resolve_multiplier: None,
            resolve_step: None,
        };
        if let (Some(r), true) = (sqp, feasible) {
            for (j, row) in ev.rows.iter().enumerate() {
                if row.constraint != Some(k) {
                    continue;
                }
                let lam = r.multipliers[j];
                let tight = row.value(&performance).abs() <= 1e-6;
                if lam > ACTIVE_MULTIPLIER && tight {
                    rep.active = true;
                    rep.multiplier = ev.shadow_price(j, lam);
                    if !spec.settings.verify_shadow_prices {
                        continue;
                    }
                    let step = 1e-3 * row.scale;
                    let (fp, fm, e, q) = resolve_moved(spec, &ev, &best.x, j, step);
                    evaluations += e;
                    qp_solves += q;
                    if let (Some(fp), Some(fm)) = (fp, fm) {
                        rep.resolve_multiplier = Some((fp - fm) / (2.0 * step));
                        rep.resolve_step = Some(step);
                    }
                }
            }
        }
        constraints.push(rep);
    }
    evaluations += counter.load(Ordering::Relaxed);

    let variables = spec
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let x = best.x[i];
            // The SQP's own test for a variable on its bound (scaled by the box width).
            let tol = sqp_config(spec).active_tolerance * (v.upper - v.lower);
            let at_bound = if x - v.lower <= tol {
                Some("lower")
            } else if v.upper - x <= tol {
                Some("upper")
            } else {
                None
            };
            // ∂f_min*/∂lower = +μ_l, ∂f_min*/∂upper = −μ_u; objective = sign·fscale·f_min.
            let multiplier = match (sqp.filter(|_| feasible), at_bound) {
                (Some(r), Some("lower")) => ev.sign * ev.fscale * r.lower_bound_multipliers[i],
                (Some(r), Some("upper")) => -ev.sign * ev.fscale * r.upper_bound_multipliers[i],
                _ => 0.0,
            };
            VariableReport { name: v.field.name, value: x, lower: v.lower, upper: v.upper, at_bound, multiplier }
        })
        .collect();

    let conflicts = if feasible {
        Vec::new()
    } else {
        ev.rows
            .iter()
            .filter(|r| r.value(&performance) > FEASIBILITY_TOL)
            .map(|r| {
                let v = (r.metric.get)(&performance);
                let side = if r.upper { "max" } else { "min" };
                let name = match r.constraint {
                    Some(_) => r.metric.name.to_string(),
                    None => "no lift-off |6e/L| ≤ 1".to_string(),
                };
                (format!("{name} ({side} {})", r.limit), (v - r.limit).abs())
            })
            .collect()
    };

    let branches = outcomes
        .iter()
        .map(|o| BranchReport {
            road_wheels: o.road_wheels,
            sprocket_teeth: o.sprocket_teeth,
            objective: o.objective.filter(|_| o.status == BranchStatus::Feasible),
            feasible: o.status == BranchStatus::Feasible,
            status: o.status.clone(),
            reason: o.reason.clone(),
            evaluations: o.evaluations,
        })
        .collect();
    Ok(Solution {
        status: if !feasible {
            Status::Infeasible
        } else if converged {
            Status::Optimal
        } else {
            Status::Feasible
        },
        objective: ev.objective(&performance),
        design,
        performance,
        slip,
        constraints,
        variables,
        conflicts,
        branches,
        stats: SolverStats {
            evaluations,
            qp_solves,
            kkt_residual: sqp.map(|r| r.kkt_residual),
            seed: spec.settings.seed,
            sqp_status: match (&best.sqp, best.polished) {
                (None, _) => "not run (no continuous variables)".into(),
                (Some(r), true) => format!("{:?}", r.status),
                (Some(r), false) => format!("{:?}, but the simplex point was better (no KKT check there)", r.status),
            },
            sqp_iterations: sqp.map_or(0, |r| r.iterations),
            branches_searched: searched,
        },
    })
}

/// Re-solves the branch with row j's limit moved by ±step (SQP from the optimum); returns the
/// optimal objectives (+, −), evaluations and QP solves.
fn resolve_moved(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    j: usize,
    step: f64,
) -> (Option<f64>, Option<f64>, usize, usize) {
    let mut res = [None, None];
    let (mut e, mut q) = (0, 0);
    for (slot, s) in res.iter_mut().zip([step, -step]) {
        let counter = AtomicUsize::new(0);
        let mut moved = ev.clone();
        moved.counter = &counter;
        moved.rows[j].limit += s;
        let r = sqp::minimize(&moved, x, &moved.lower, &moved.upper, &sqp_config(spec));
        q += r.qp_solves;
        let feasible = r.g.iter().all(|&g| g <= FEASIBILITY_TOL);
        if r.status == SqpStatus::Converged && feasible {
            *slot = moved.performance(&r.x).map(|p| moved.objective(&p));
        }
        e += counter.load(Ordering::Relaxed);
    }
    (res[0], res[1], e, q)
}
