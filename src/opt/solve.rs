//! The design optimiser (docs/MODEL.md §6): an integer layer over (road wheels, sprocket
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
use crate::error::Error;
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
    /// A relaxation: the sprocket teeth are a continuous last coordinate of x over this range.
    relaxed_teeth: Option<(f64, f64)>,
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
        Evaluator::build(spec, road_wheels, teeth, None, counter)
    }

    /// The relaxation of the branches (n, z) with z in [z_lo, z_hi]: the teeth become a continuous
    /// variable ζ (the last coordinate of x), entering only through D_rs = T_p/sin(π/ζ) (Eq. 34).
    /// Every design of those branches is a point of this problem, so its optimum is at least as
    /// good as theirs.
    pub fn relaxed(
        spec: &'a OptSpec,
        road_wheels: u32,
        z_lo: u32,
        z_hi: u32,
        counter: &'a AtomicUsize,
    ) -> Evaluator<'a> {
        Evaluator::build(spec, road_wheels, None, Some((f64::from(z_lo), f64::from(z_hi))), counter)
    }

    fn build(
        spec: &'a OptSpec,
        road_wheels: u32,
        teeth: Option<u32>,
        relaxed_teeth: Option<(f64, f64)>,
        counter: &'a AtomicUsize,
    ) -> Evaluator<'a> {
        let mut lower: Vec<f64> = spec.variables.iter().map(|v| v.lower).collect();
        let mut upper: Vec<f64> = spec.variables.iter().map(|v| v.upper).collect();
        if let Some((lo, hi)) = relaxed_teeth {
            lower.push(lo);
            upper.push(hi);
        }
        let mut e = Evaluator {
            spec,
            road_wheels,
            teeth,
            relaxed_teeth,
            rows: Vec::new(),
            fscale: 1.0,
            sign: if spec.objective.sense == Sense::Maximize { -1.0 } else { 1.0 },
            lower,
            upper,
            counter,
        };
        // Scales from the centre of the box (or the base design), so that rows and the objective
        // are O(1).
        let centre: Vec<f64> = e.lower.iter().zip(&e.upper).map(|(l, u)| 0.5 * (l + u)).collect();
        let reference = e.performance(&centre).or_else(|| e.performance_of(&spec.base).map(|(p, _)| p));
        for (k, c) in spec.constraints.iter().enumerate() {
            // A terrain-dependent limit of a reliability problem is held in probability instead.
            if spec.chance.as_ref().is_some_and(|ch| ch.covers(k)) {
                continue;
            }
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
        if self.relaxed_teeth.is_some() {
            // Eq. 34 with a continuous number of teeth ζ: D_rs = T_p / sin(π/ζ).
            let zeta = x[self.spec.variables.len()];
            d.sprocket_teeth = None;
            d.sprocket_pitch_diameter_m = d.track_pitch_m / (std::f64::consts::PI / zeta).sin();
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

    /// Largest scaled violation of a performance at x (0 when feasible), the chance row included.
    fn violation(&self, x: &[f64], p: &Performance) -> f64 {
        self.rows.iter().map(|r| r.value(p)).fold(self.chance_row(x), f64::max).max(0.0)
    }

    /// The chance-constraint row at x (scaled, ≤ 0 holds; [`crate::opt::reliability`]), or −∞ without one.
    fn chance_row(&self, x: &[f64]) -> f64 {
        self.spec.chance.as_ref().map_or(f64::NEG_INFINITY, |c| c.value(&self.design(x)))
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
                let viol: f64 =
                    self.rows.iter().map(|r| r.value(&p).max(0.0)).sum::<f64>() + self.chance_row(&x).max(0.0);
                self.sign * self.objective(&p) / self.fscale + PENALTY * (viol + outside)
            }
        }
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(self.lower.iter().zip(&self.upper)).map(|(&ui, (l, h))| l + ui.clamp(0.0, 1.0) * (h - l)).collect()
    }

    /// The point x (model units) on the unit cube: the inverse of `to_x`.
    fn to_u(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(self.lower.iter().zip(&self.upper)).map(|(&xi, (l, h))| (xi - l) / (h - l)).collect()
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
        self.lower.len()
    }
    fn num_constraints(&self) -> usize {
        self.rows.len() + usize::from(self.spec.chance.is_some())
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        let p = self.performance(x)?;
        for (gi, r) in g.iter_mut().zip(&self.rows) {
            *gi = r.value(&p);
        }
        if self.spec.chance.is_some() {
            g[self.rows.len()] = self.chance_row(x);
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
}

/// The starts of a search: besides the simplex point of the swarm's best particle, distinct
/// swarm particles and points of a scrambled Sobol set, each moved by a short simplex run; the
/// SQP then polishes the best `polish` distinct end points.
#[derive(Clone, Copy, Debug)]
struct Starts {
    particles: usize,
    sobol: usize,
    probes: usize,
    probe_iterations: usize,
    polish: usize,
}

impl Starts {
    /// An integer branch.
    const BRANCH: Starts = Starts { particles: 2, sobol: 8, probes: 8, probe_iterations: 8, polish: 3 };
    /// A relaxation: it only bounds, but a bound solved short would skip a better branch, so it
    /// is searched almost as hard.
    const RELAXATION: Starts = Starts { particles: 2, sobol: 8, probes: 8, probe_iterations: 8, polish: 2 };
}

/// Points of the Sobol set tried for starts (refused points are skipped).
const SOBOL_POOL: u32 = 64;
/// Branches (the best by objective) that share their optima as starts with each other.
const CROSS_SEEDED: usize = 4;
/// Extra SQP starts in the winning branch when fewer than two starts agree on its optimum.
const CONFIRM_STARTS: usize = 6;
/// Two starts agree on an optimum when their objectives differ by at most this, relative.
pub const AGREEMENT_TOL: f64 = 1e-7;
/// Starts closer than this (∞-norm on the unit cube) are not distinct.
const DISTINCT: f64 = 0.05;
/// The points probed and polished by the SQP are at least this far apart (∞-norm on the unit
/// cube), so that they stand for different basins.
const DIVERSE: f64 = 0.3;
/// A relaxation prunes a range only if its optimum is worse than the incumbent by this relative
/// margin (a guard against a relaxation that the local multistart solved slightly short).
const BOUND_MARGIN: f64 = 1e-4;
/// A relaxation bound that would skip its range but lies within this relative distance of the
/// incumbent is re-examined from the far side of the box first ([`recheck_relaxation`]).
const NEAR_BOUND: f64 = 0.02;
/// A probe (or a relaxation's re-check start) whose SQP iterate comes this close (∞-norm on the
/// unit cube) to a point an earlier run converged to has joined that basin, and stops there: the
/// SQP with the Lagrangian's Hessian would end at the same point, and another QP buys nothing.
const JOINED: f64 = 1e-3;
/// A shadow-price re-solve that ends short of convergence still counts within this factor of the
/// KKT tolerance ([`settled`]).
const SETTLED_KKT: f64 = 100.0;
/// Nodes of the integer search solved in parallel per wave (best-first).
const WAVE: usize = 4;

/// The result of one multistart search of an evaluator (a branch or a relaxation).
#[derive(Clone, Debug)]
struct Search {
    x: Vec<f64>,
    /// sign × objective (minimised), in the objective's units.
    value: f64,
    violation: f64,
    /// The SQP run whose end point is `x`, if one is.
    sqp: Option<sqp::SqpResult>,
    /// (value, violation) at the end point of every SQP start.
    runs: Vec<(f64, f64)>,
    qp_solves: usize,
    /// Next unused index of the branch's Sobol sequence.
    next_sobol: u32,
    seed: u64,
}

/// Whether (value, violation) `a` beats `b`: feasible first, then by value; else less violation.
fn beats(a: (f64, f64), b: (f64, f64)) -> bool {
    let (fa, fb) = (a.1 <= FEASIBILITY_TOL, b.1 <= FEASIBILITY_TOL);
    if fa != fb {
        fa
    } else if fa {
        a.0 < b.0
    } else {
        a.1 < b.1
    }
}

impl Search {
    /// Starts whose end point is feasible and within [`AGREEMENT_TOL`] of the best.
    fn agreeing(&self) -> usize {
        if self.violation > FEASIBILITY_TOL {
            return 0;
        }
        let tol = AGREEMENT_TOL * self.value.abs().max(1e-12);
        self.runs.iter().filter(|&&(v, g)| g <= FEASIBILITY_TOL && (v - self.value).abs() <= tol).count()
    }

    /// Offers a point; keeps it if it beats the best.
    fn offer(&mut self, x: Vec<f64>, value: f64, violation: f64, sqp: Option<sqp::SqpResult>) {
        if beats((value, violation), (self.value, self.violation)) {
            self.x = x;
            self.value = value;
            self.violation = violation;
            self.sqp = sqp;
        }
    }

    /// One SQP start from x0 (in model units).
    fn polish(&mut self, ev: &Evaluator<'_>, spec: &OptSpec, x0: &[f64]) {
        let r = sqp::minimize(ev, x0, &ev.lower, &ev.upper, &sqp_config(spec));
        self.qp_solves += r.qp_solves;
        if r.status == SqpStatus::NotEvaluable || !r.f.is_finite() {
            return;
        }
        let value = r.f * ev.fscale;
        let violation = r.g.iter().copied().fold(0.0, f64::max);
        self.runs.push((value, violation));
        self.offer(r.x.clone(), value, violation, Some(r));
    }
}

/// The i-th point of the search's scrambled Sobol sequence on the unit cube.
fn sobol_point(i: u32, k: usize, seed: u64) -> Vec<f64> {
    (0..k).map(|d| f64::from(sobol_burley::sample(i, d as u32, (seed ^ (seed >> 32)) as u32))).collect()
}

fn distinct_from(u: &[f64], chosen: &[Vec<f64>]) -> bool {
    distinct_by(u, chosen, DISTINCT)
}

fn distinct_by(u: &[f64], chosen: &[Vec<f64>], d: f64) -> bool {
    chosen.iter().all(|c| c.iter().zip(u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) >= d)
}

/// Nelder–Mead on the penalty from u (unit cube), at most `iterations`; the best vertex.
fn simplex(ev: &Evaluator<'_>, u: &[f64], iterations: u64) -> Vec<f64> {
    simplex_step(ev, u, iterations, 0.05)
}

/// A simplex run with initial edge `step`, then restarts from its best vertex with edges of a
/// fifth (a fresh simplex gets Nelder–Mead off the kinks of the exact penalty).
fn simplex_restarted(ev: &Evaluator<'_>, u: &[f64], iterations: u64, restarts: usize) -> Vec<f64> {
    let mut u = simplex_step(ev, u, iterations, 0.05);
    let mut step = 0.05;
    for _ in 0..restarts {
        step *= 0.2;
        u = simplex_step(ev, &u, iterations, step);
    }
    u
}

fn simplex_step(ev: &Evaluator<'_>, u: &[f64], iterations: u64, step: f64) -> Vec<f64> {
    let start = DVector::from_vec(u.to_vec());
    let mut vertices = vec![start.clone()];
    for i in 0..u.len() {
        let mut v = start.clone();
        v[i] = if v[i] + step <= 1.0 { v[i] + step } else { v[i] - step };
        vertices.push(v);
    }
    if let Ok(nm) = NelderMead::new(vertices).with_sd_tolerance(1e-14) {
        if let Ok(res) = Executor::new(PenaltyCost(ev), nm).configure(|st| st.max_iters(iterations)).run() {
            if let Some(p) = res.state().get_best_param() {
                return p.as_slice().to_vec();
            }
        }
    }
    u.to_vec()
}

/// Multistart search of one evaluator: a particle swarm over the unit cube, Nelder–Mead from
/// its best particle, then the SQP from the simplex point, from the best distinct particles and
/// from the best distinct points of a scrambled Sobol pool. `None` if the model refuses every
/// point tried.
fn search(ev: &Evaluator<'_>, spec: &OptSpec, seed: u64, starts: Starts) -> Option<Search> {
    let k = ev.dim();
    let mut s = Search {
        x: Vec::new(),
        value: f64::INFINITY,
        violation: f64::INFINITY,
        sqp: None,
        runs: Vec::new(),
        qp_solves: 0,
        next_sobol: 0,
        seed,
    };
    if k == 0 {
        let p = ev.performance(&[])?;
        s.offer(Vec::new(), ev.sign * ev.objective(&p), ev.violation(&[], &p), None);
        return Some(s);
    }
    // 1. Particle swarm over the unit cube; keep its final population for further starts.
    let swarm = ParticleSwarm::new((DVector::zeros(k), DVector::from_element(k, 1.0)), spec.settings.particles)
        .with_rng_generator(StdRng::seed_from_u64(seed));
    let mut best_u = vec![0.5; k];
    let mut population: Vec<(f64, Vec<f64>)> = Vec::new();
    if let Ok(res) =
        Executor::new(PenaltyCost(ev), swarm).configure(|st| st.max_iters(spec.settings.swarm_iterations)).run()
    {
        if let Some(p) = res.state().get_best_param() {
            best_u = p.position.as_slice().to_vec();
        }
        if let Some(pop) = res.state().get_population() {
            population = pop.iter().map(|p| (p.cost, p.position.as_slice().to_vec())).collect();
        }
    }
    // 2. Nelder–Mead from the best particle, on the same penalty.
    let simplex_u = simplex(ev, &best_u, spec.settings.simplex_iterations);
    // 3. Local phase: a short simplex run from each start (model evaluations are cheap, QP
    //    solves are not): distinct particles and the first points of a scrambled Sobol set.
    let mut seeds = vec![simplex_u.clone()];
    population.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (cost, u) in &population {
        if seeds.len() > starts.particles {
            break;
        }
        if *cost < REFUSED_COST && distinct_from(u, &seeds) {
            seeds.push(u.clone());
        }
    }
    let mut index = 0;
    let mut sobol = 0;
    while sobol < starts.sobol && index < SOBOL_POOL {
        let u = sobol_point(index, k, seed);
        index += 1;
        if ev.penalty(&u) < REFUSED_COST {
            seeds.push(u);
            sobol += 1;
        }
    }
    s.next_sobol = index;
    let mut moved: Vec<(f64, Vec<f64>)> = seeds
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let it = spec.settings.simplex_iterations / 4;
            let u = if i == 0 { u.clone() } else { simplex_restarted(ev, u, it, 1) };
            (ev.penalty(&u), u)
        })
        .collect();
    // The simplex point itself is a candidate (the SQP from it may end worse).
    let x_nm = ev.to_x(&simplex_u);
    if let Some(p) = ev.performance(&x_nm) {
        let v = ev.violation(&x_nm, &p);
        s.offer(x_nm, ev.sign * ev.objective(&p), v, None);
    }
    // 4. A few SQP iterations from each of the best distinct simplex end points rank them (the
    //    simplex stalls on the kinks of the penalty; the SQP reaches its basin's constraints
    //    fast; a probe stops once it has joined the basin of an earlier one, see [`JOINED`]);
    //    the full SQP then polishes the best distinct ones.
    moved.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut probes: Vec<(f64, Vec<f64>)> = Vec::new();
    let mut probed: Vec<Vec<f64>> = Vec::new();
    let mut basins: Vec<Vec<f64>> = Vec::new();
    let short = SqpConfig { max_iterations: starts.probe_iterations, qp_tolerance: 1e-12, ..sqp_config(spec) };
    for (cost, u) in &moved {
        if probed.len() >= starts.probes {
            break;
        }
        if *cost < REFUSED_COST && distinct_by(u, &probed, DIVERSE) {
            probed.push(u.clone());
            // A probe that reaches a basin an earlier probe converged in stops there.
            let joined = |x: &[f64]| !distinct_by(&ev.to_u(x), &basins, JOINED);
            let r = sqp::minimize_until(ev, &ev.to_x(u), &ev.lower, &ev.upper, &short, &joined);
            s.qp_solves += r.qp_solves;
            if r.status == SqpStatus::Converged {
                basins.push(ev.to_u(&r.x));
            }
            if r.f.is_finite() {
                let merit = r.f + PENALTY * r.g.iter().map(|g| g.max(0.0)).sum::<f64>();
                probes.push((merit, r.x));
            }
        }
    }
    probes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut polished: Vec<Vec<f64>> = Vec::new();
    for (_, x) in &probes {
        if polished.len() >= starts.polish {
            break;
        }
        let u = ev.to_u(x);
        if distinct_by(&u, &polished, DIVERSE) {
            s.polish(ev, spec, x);
            polished.push(u);
        }
    }
    (s.value.is_finite() || s.violation.is_finite()).then_some(s)
}

/// More SQP starts from the search's Sobol sequence until two starts agree on the best point,
/// at most `extra` of them.
fn confirm(ev: &Evaluator<'_>, spec: &OptSpec, s: &mut Search, extra: usize) {
    let k = ev.dim();
    let mut tried = 0;
    let mut index = s.next_sobol;
    while tried < extra && s.agreeing() < 2 && index < s.next_sobol + 64 {
        let u = sobol_point(index, k, s.seed);
        index += 1;
        if ev.penalty(&u) >= REFUSED_COST {
            continue;
        }
        let u = simplex(ev, &u, spec.settings.simplex_iterations / 2);
        s.polish(ev, spec, &ev.to_x(&u));
        tried += 1;
    }
    s.next_sobol = index;
}

/// Starts on the far side of the box: the point x with one variable that sits on a bound moved
/// to its opposite bound, for each such variable (the relaxation's continuous teeth excluded).
/// Basins of these problems often differ by which bound a variable sits on (a narrow or a wide
/// track), and a multistart that found one such corner can miss its mirror image.
fn flipped_starts(ev: &Evaluator<'_>, x: &[f64]) -> Vec<Vec<f64>> {
    let k = ev.spec.variables.len().min(x.len());
    let mut out = Vec::new();
    for i in 0..k {
        let (l, h) = (ev.lower[i], ev.upper[i]);
        let tol = 1e-6 * (h - l);
        let other = if x[i] - l <= tol {
            h
        } else if h - x[i] <= tol {
            l
        } else {
            continue;
        };
        let mut y = x.to_vec();
        y[i] = other;
        out.push(y);
    }
    out
}

/// SQP starts from the [`flipped_starts`] of the search's best point.
fn polish_flipped(ev: &Evaluator<'_>, spec: &OptSpec, s: &mut Search) {
    if s.violation > FEASIBILITY_TOL {
        return;
    }
    for y in flipped_starts(ev, &s.x.clone()) {
        s.polish(ev, spec, &y);
    }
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
    /// The least scaled violation found; for a pruned branch, by how much the limit that prunes
    /// it is missed, in that limit's unit (∞ when the model refuses every point).
    pub violation: f64,
    pub sqp: Option<sqp::SqpResult>,
    /// The chosen point is an SQP end point (else the simplex point won, and no SQP's
    /// multipliers and KKT residual describe it).
    pub polished: bool,
    /// SQP starts run in this branch, and how many reached its best point (within
    /// [`AGREEMENT_TOL`], feasible).
    pub starts: usize,
    pub starts_agreeing: usize,
    pub qp_solves: usize,
    pub evaluations: usize,
    search: Option<Search>,
}

impl BranchOutcome {
    fn skipped(n: u32, z: Option<u32>, status: BranchStatus, reason: String) -> BranchOutcome {
        BranchOutcome {
            road_wheels: n,
            sprocket_teeth: z,
            status,
            reason,
            x: Vec::new(),
            objective: None,
            violation: f64::INFINITY,
            sqp: None,
            polished: false,
            starts: 0,
            starts_agreeing: 0,
            qp_solves: 0,
            evaluations: 0,
            search: None,
        }
    }

    /// Fills the outcome from a finished search.
    fn set_search(&mut self, ev: &Evaluator<'_>, s: Search) {
        self.objective = Some(ev.sign * s.value);
        self.violation = s.violation;
        self.status = if s.violation <= FEASIBILITY_TOL { BranchStatus::Feasible } else { BranchStatus::Infeasible };
        self.reason = if self.status == BranchStatus::Infeasible {
            format!("least scaled violation {:.3e}", s.violation)
        } else {
            String::new()
        };
        self.polished = s.sqp.is_some();
        self.sqp = s.sqp.clone();
        self.x = s.x.clone();
        self.starts = s.runs.len();
        self.starts_agreeing = s.agreeing();
        self.qp_solves = s.qp_solves;
        self.search = Some(s);
    }

    /// Minimised value (sign × objective) of a feasible outcome.
    fn feasible_value(&self, sign: f64) -> Option<f64> {
        self.objective.filter(|_| self.status == BranchStatus::Feasible).map(|o| sign * o)
    }
}

/// Why a branch is decided without a search, if it is, and by how much the limit that prunes it
/// is missed (in the limit's own unit). Both tests are proofs: δ depends on the teeth alone, and
/// the road-wheel slack is evaluated at the bounds most favourable to it.
fn prune(spec: &OptSpec, n: u32, z: Option<u32>) -> Option<(String, f64)> {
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
                // δ depends on the teeth alone: 1 − cos(π/z) (Eq. 34).
                if let Some(z) = z {
                    let d = 1.0 - (std::f64::consts::PI / f64::from(z)).cos();
                    let bad = !within_limits(d, c.lower, c.upper);
                    if bad {
                        let miss = c.lower.map_or(0.0, |l| l - d).max(c.upper.map_or(0.0, |u| d - u));
                        return Some((
                            format!(
                                "proof: δ = 1 − cos(π/{z}) = {:.4} outside [{}, {}] (Eq. 34)",
                                d,
                                c.lower.map_or("–".into(), |v| v.to_string()),
                                c.upper.map_or("–".into(), |v| v.to_string())
                            ),
                            miss,
                        ));
                    }
                }
            }
            "road_wheel_fit_m" => {
                if let Some(l) = c.lower {
                    // Slack L − (D_rs + D_fi)/2 − n(D_r + gap) rises with L and falls with every
                    // other term; D_rs = T_p/sin(π/z) is smallest at the smallest pitch.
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
                        return Some((
                            format!(
                                "proof: {n} road wheels cannot fit even at the most favourable bounds: slack {best:.4} m < {l} m (Eq. 35–36)"
                            ),
                            l - best,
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

/// Searches one integer branch (multistart: swarm, simplex, several SQP starts). A branch that
/// a proof rules out is returned as [`BranchStatus::Pruned`].
pub fn solve_branch(spec: &OptSpec, n: u32, z: Option<u32>) -> BranchOutcome {
    if let Some((why, miss)) = prune(spec, n, z) {
        let mut o = BranchOutcome::skipped(n, z, BranchStatus::Pruned, why);
        o.violation = miss;
        return o;
    }
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, n, z, &counter);
    let mut out = BranchOutcome::skipped(n, z, BranchStatus::Infeasible, String::new());
    match search(&ev, spec, branch_seed(spec.settings.seed, n, z), Starts::BRANCH) {
        None => out.reason = "the model refuses every point the search tried (lift-off, buried wheel or pitch)".into(),
        Some(mut s) => {
            polish_flipped(&ev, spec, &mut s);
            out.set_search(&ev, s);
        }
    }
    out.evaluations = counter.load(Ordering::Relaxed);
    out
}

/// A node of the integer search: road wheels n and the teeth values still open for it.
#[derive(Clone, Debug)]
struct Node {
    n: u32,
    teeth: Vec<u32>,
    /// Lower bound on the minimised value over the node (from the relaxation `from`), −∞ if none.
    bound: f64,
    from: Option<(u32, u32)>,
    /// The relaxation's optimum (x with the continuous teeth last), if it found a feasible one.
    at: Option<Vec<f64>>,
}

/// A relaxation's outcome: its minimised value (+∞ if no feasible point was found), and the
/// continuous teeth at its optimum.
struct Relaxation {
    value: f64,
    zeta: f64,
    x: Option<Vec<f64>>,
    evaluations: usize,
    qp_solves: usize,
}

fn solve_relaxation(spec: &OptSpec, n: u32, lo: u32, hi: u32) -> Relaxation {
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::relaxed(spec, n, lo, hi, &counter);
    let seed = branch_seed(spec.settings.seed ^ 0x5E1A_7A71_0000_0000 ^ u64::from(lo) << 16, n, Some(hi));
    let s = search(&ev, spec, seed, Starts::RELAXATION);
    let (value, zeta, x, q) = match &s {
        Some(s) if s.violation <= FEASIBILITY_TOL => (s.value, s.x[ev.dim() - 1], Some(s.x.clone()), s.qp_solves),
        Some(s) => (f64::INFINITY, f64::from(lo + hi) / 2.0, None, s.qp_solves),
        None => (f64::INFINITY, f64::from(lo + hi) / 2.0, None, 0),
    };
    Relaxation { value, zeta, x, evaluations: counter.load(Ordering::Relaxed), qp_solves: q }
}

/// A second look at a relaxation whose bound would skip its range although it is close to the
/// incumbent: SQP starts from the [`flipped_starts`] of its optimum. Returns the improved
/// (value, x) if one is found, with evaluations and QP solves.
fn recheck_relaxation(spec: &OptSpec, n: u32, lo: u32, hi: u32, x: &[f64]) -> (Option<(f64, Vec<f64>)>, usize, usize) {
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::relaxed(spec, n, lo, hi, &counter);
    let (mut best, mut q) = (None::<(f64, Vec<f64>)>, 0);
    // A start that comes back to the relaxation's optimum stops there: it has nothing new.
    let own = [ev.to_u(x)];
    let joined = |y: &[f64]| !distinct_by(&ev.to_u(y), &own, JOINED);
    for y in flipped_starts(&ev, x) {
        let r = sqp::minimize_until(&ev, &y, &ev.lower, &ev.upper, &sqp_config(spec), &joined);
        q += r.qp_solves;
        let feasible = r.g.iter().all(|&g| g <= FEASIBILITY_TOL);
        let ended = !matches!(r.status, SqpStatus::NotEvaluable | SqpStatus::Stopped);
        if ended && r.f.is_finite() && feasible {
            let v = r.f * ev.fscale;
            if best.as_ref().is_none_or(|b| v < b.0) {
                best = Some((v, r.x));
            }
        }
    }
    (best, counter.load(Ordering::Relaxed), q)
}

/// A relaxation (road wheels, lowest and highest teeth) of the integer search.
type RelaxKey = (u32, u32, u32);

/// The outcome of [`recheck_relaxation`] for one relaxation.
struct Recheck {
    key: RelaxKey,
    better: Option<(f64, Vec<f64>)>,
    evaluations: usize,
    qp_solves: usize,
}

/// Statistics of the integer search.
#[derive(Clone, Debug, Default)]
struct IntegerSearch {
    relaxations: usize,
    evaluations: usize,
    qp_solves: usize,
}

/// Best-first search over the teeth of each road-wheel count, bounded by continuous-teeth
/// relaxations. Every branch (n, z) is a point of the relaxation over any teeth range holding z
/// (ζ = z), so the relaxation's optimum bounds the branches of its range. A range is skipped
/// when its relaxation is worse than the incumbent by [`BOUND_MARGIN`]; since the relaxation is
/// solved by local multistart, not to proven global optimality, this is a heuristic and is
/// labelled so (`solver.exhaustive: true` turns it off). Otherwise the range is split at the
/// relaxation's ζ*: the nearest open teeth value becomes a branch, the rest two ranges.
fn bounded_search(
    spec: &OptSpec,
    open: Vec<Node>,
    outcomes: &mut [Option<BranchOutcome>],
    index: &dyn Fn(u32, u32) -> usize,
    progress: &(dyn Fn() + Sync),
) -> IntegerSearch {
    let sign = if spec.objective.sense == Sense::Maximize { -1.0 } else { 1.0 };
    let mut stats = IntegerSearch::default();
    let mut open = open;
    let mut incumbent = f64::INFINITY;
    let mut skipped: Vec<(Node, f64)> = Vec::new();
    let mut rechecked: Vec<RelaxKey> = Vec::new();
    loop {
        if incumbent.is_finite() {
            let cut = incumbent + BOUND_MARGIN * incumbent.abs().max(1e-12);
            let (mut keep, drop): (Vec<Node>, Vec<Node>) = open.into_iter().partition(|nd| nd.bound < cut);
            // A bound within NEAR_BOUND of the incumbent is looked at again before it skips
            // its range (once per relaxation; the nodes split off one share its result).
            let near = incumbent + NEAR_BOUND * incumbent.abs().max(1e-12);
            let mut recheck: Vec<(RelaxKey, Vec<f64>)> = Vec::new();
            for nd in &drop {
                if let (Some((lo, hi)), Some(x)) = (nd.from, &nd.at) {
                    let key = (nd.n, lo, hi);
                    if nd.bound < near && !rechecked.contains(&key) && !recheck.iter().any(|(k, _)| *k == key) {
                        recheck.push((key, x.clone()));
                    }
                }
            }
            let found: Vec<Recheck> = recheck
                .par_iter()
                .map(|&(key, ref x)| {
                    let (n, lo, hi) = key;
                    let (better, evaluations, qp_solves) = recheck_relaxation(spec, n, lo, hi, x);
                    Recheck { key, better, evaluations, qp_solves }
                })
                .collect();
            for r in &found {
                rechecked.push(r.key);
                stats.evaluations += r.evaluations;
                stats.qp_solves += r.qp_solves;
            }
            for mut nd in drop {
                let key = nd.from.map(|(lo, hi)| (nd.n, lo, hi));
                if let Some((v, x)) = found.iter().find(|r| Some(r.key) == key).and_then(|r| r.better.as_ref()) {
                    if *v < nd.bound {
                        nd.bound = *v;
                        nd.at = Some(x.clone());
                    }
                }
                if nd.bound < cut {
                    keep.push(nd);
                } else {
                    skipped.push((nd, incumbent));
                }
            }
            open = keep;
        }
        if open.is_empty() {
            break;
        }
        open.sort_by(|a, b| a.bound.total_cmp(&b.bound).then(a.n.cmp(&b.n)).then(a.teeth[0].cmp(&b.teeth[0])));
        let wave: Vec<Node> = open.drain(..open.len().min(WAVE)).collect();
        enum Done {
            Leaf(Box<BranchOutcome>),
            Relaxed(Relaxation),
        }
        let done: Vec<Done> = wave
            .par_iter()
            .map(|nd| {
                if nd.teeth.len() == 1 {
                    let o = solve_branch(spec, nd.n, Some(nd.teeth[0]));
                    progress();
                    Done::Leaf(Box::new(o))
                } else {
                    Done::Relaxed(solve_relaxation(spec, nd.n, nd.teeth[0], *nd.teeth.last().expect("non-empty")))
                }
            })
            .collect();
        for (nd, d) in wave.into_iter().zip(done) {
            match d {
                Done::Leaf(o) => {
                    if let Some(v) = o.feasible_value(sign) {
                        incumbent = incumbent.min(v);
                    }
                    let i = index(nd.n, nd.teeth[0]);
                    outcomes[i] = Some(*o);
                }
                Done::Relaxed(r) => {
                    stats.relaxations += 1;
                    stats.evaluations += r.evaluations;
                    stats.qp_solves += r.qp_solves;
                    let from = Some((nd.teeth[0], *nd.teeth.last().expect("non-empty")));
                    // The nearest open teeth value to ζ* becomes a branch; the rest, two ranges.
                    let z0 = *nd
                        .teeth
                        .iter()
                        .min_by(|a, b| (f64::from(**a) - r.zeta).abs().total_cmp(&(f64::from(**b) - r.zeta).abs()))
                        .expect("non-empty");
                    let left: Vec<u32> = nd.teeth.iter().copied().filter(|&z| z < z0).collect();
                    let right: Vec<u32> = nd.teeth.iter().copied().filter(|&z| z > z0).collect();
                    for teeth in [vec![z0], left, right] {
                        if !teeth.is_empty() {
                            open.push(Node { n: nd.n, teeth, bound: r.value, from, at: r.x.clone() });
                        }
                    }
                }
            }
        }
    }
    let optimum = sign * incumbent;
    for (nd, _) in skipped {
        let (lo, hi) = nd.from.expect("only bounded nodes are skipped");
        let reason = if nd.bound.is_infinite() {
            format!(
                "heuristic bound: the relaxation with continuous teeth over z ∈ [{lo}, {hi}] found no point keeping every limit"
            )
        } else {
            format!(
                "heuristic bound: the relaxation with continuous teeth over z ∈ [{lo}, {hi}] reaches {:.6} (local multistart, not a proof), short of the optimum {:.6}",
                sign * nd.bound,
                optimum
            )
        };
        for &z in &nd.teeth {
            outcomes[index(nd.n, z)] =
                Some(BranchOutcome::skipped(nd.n, Some(z), BranchStatus::Bounded, reason.clone()));
            progress();
        }
    }
    stats
}

/// The few-line diagnosis when no branch could be evaluated: how many branches fell for each
/// reason, and the closest branch (the smallest miss) with its reason.
pub fn no_branch_diagnosis(outcomes: &[BranchOutcome]) -> String {
    fn kind(o: &BranchOutcome) -> &'static str {
        if o.reason.contains("road wheels cannot fit") {
            "road wheels cannot fit between idler and sprocket (road_wheel_fit_m, Eq. 35–36)"
        } else if o.reason.contains("(Eq. 34)") {
            "speed fluctuation outside its limits for these teeth (speed_fluctuation, Eq. 34)"
        } else if o.status == BranchStatus::Pruned {
            "pruned"
        } else {
            "the model refuses every point the search tried (lift-off, buried wheel or pitch)"
        }
    }
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for o in outcomes {
        let k = kind(o);
        match counts.iter_mut().find(|(n, _)| *n == k) {
            Some((_, c)) => *c += 1,
            None => counts.push((k, 1)),
        }
    }
    let mut lines = vec![format!("none of the {} integer branches can keep every limit:", outcomes.len())];
    lines.extend(counts.iter().map(|(k, c)| format!("  {c} × {k}")));
    if let Some(o) =
        outcomes.iter().filter(|o| o.violation.is_finite()).min_by(|a, b| a.violation.total_cmp(&b.violation))
    {
        let z = o.sprocket_teeth.map_or(String::new(), |z| format!(", z = {z}"));
        lines.push(format!("closest: n = {}{z}: {}", o.road_wheels, o.reason));
    }
    lines.join("\n")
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
    /// SQP starts run in the branch, and how many reached its best point (feasible, within
    /// 1e-7 relative).
    pub starts: usize,
    pub starts_agreeing: usize,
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

/// Overall status of a solve (`status` in the JSON report; `status_reason` says why). Exit code
/// 0 for `optimal` and `feasible`, 3 for `infeasible`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// All three hold: the design keeps every limit, the SQP met its KKT tolerance there, and at
    /// least two independent SQP starts in the winning integer branch reached the same optimum
    /// (within 1e-7 relative). With no continuous variables: every integer branch evaluated.
    Optimal,
    /// The design keeps every limit, but the evidence for `optimal` is incomplete: the SQP
    /// stopped before its KKT tolerance, or fewer than two starts agree (see `status_reason`).
    Feasible,
    /// No design the search found keeps every limit; the least-violation design is reported.
    Infeasible,
}

/// The outcome of `solve`.
#[derive(Clone, Debug)]
pub struct Solution {
    pub status: Status,
    /// Why the status is what it is (the evidence, or what is missing).
    pub status_reason: String,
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
    pub reliability: Option<crate::opt::reliability::Outcome>,
}

/// Runs the whole pipeline: [`solve_once`], or for a problem with a `reliability` section the
/// verified chance-constrained solve of [`crate::opt::reliability::solve`] (itself made of
/// [`solve_once`] runs). `progress` is called once per finished branch.
pub fn solve(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Solution, Error> {
    if spec.chance.is_some() {
        crate::opt::reliability::solve(spec, progress)
    } else {
        solve_once(spec, progress)
    }
}

/// One run of the pipeline, the chance row of `spec.chance` included as it stands. `progress` is
/// called once per decided integer branch.
///
/// Integer branches: those a proof rules out are pruned first ([`BranchStatus::Pruned`]). When
/// the teeth are enumerated and `solver.exhaustive` is false, the rest are searched best-first
/// with continuous-teeth relaxations as bounds ([`bounded_search`]); otherwise every branch is
/// searched. The winning branch gets up to [`CONFIRM_STARTS`] more SQP starts when fewer than
/// two of its starts agree on its optimum.
///
/// When no branch can be evaluated (each is pruned by a limit or refused by the model everywhere),
/// the problem is infeasible: [`Error::Infeasible`] with [`no_branch_diagnosis`]; other failures
/// are [`Error::Runtime`].
pub fn solve_once(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Solution, Error> {
    let sign = if spec.objective.sense == Sense::Maximize { -1.0 } else { 1.0 };
    let (mut outcomes, integer) = decide_branches(spec, progress);
    let searched =
        outcomes.iter().filter(|o| !matches!(o.status, BranchStatus::Pruned | BranchStatus::Bounded)).count();
    let mut evaluations: usize = integer.evaluations + outcomes.iter().map(|o| o.evaluations).sum::<usize>();
    let mut qp_solves: usize = integer.qp_solves + outcomes.iter().map(|o| o.qp_solves).sum::<usize>();
    if !spec.variables.is_empty() {
        let (e, q) = cross_seed(spec, sign, &mut outcomes);
        evaluations += e;
        qp_solves += q;
    }
    let pick = pick_branch(sign, &outcomes)?;
    if !spec.variables.is_empty() {
        let (e, q) = confirm_winner(spec, &mut outcomes[pick]);
        evaluations += e;
        qp_solves += q;
    }
    let best = &outcomes[pick];
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, best.road_wheels, best.sprocket_teeth, &counter);
    let design = ev.design(&best.x);
    let (performance, slip) =
        ev.performance_of(&design).ok_or_else(|| Error::Runtime("the chosen design cannot be evaluated".into()))?;
    let feasible = best.status == BranchStatus::Feasible;
    let sqp = best.sqp.as_ref().filter(|_| best.polished);
    let (status, status_reason) = status_of(spec, best, sqp);
    // The SQP's multipliers price the limits only at a feasible SQP end point.
    let priced = sqp.filter(|_| feasible);
    let (constraints, e, q) = constraint_reports(spec, &ev, &best.x, &performance, priced);
    evaluations += e;
    qp_solves += q;
    evaluations += counter.load(Ordering::Relaxed);
    let variables = variable_reports(spec, &ev, &best.x, priced);
    let conflicts = if feasible { Vec::new() } else { conflicts_at(spec, &ev, &best.x, &performance) };
    let branches = branch_reports(&outcomes);
    Ok(Solution {
        status,
        status_reason,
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
            branches_pruned: outcomes.iter().filter(|o| o.status == BranchStatus::Pruned).count(),
            branches_bounded: outcomes.iter().filter(|o| o.status == BranchStatus::Bounded).count(),
            relaxations: integer.relaxations,
            exhaustive: spec.settings.exhaustive,
            starts: best.starts,
            starts_at_optimum: best.starts_agreeing,
        },
        reliability: None,
    })
}

/// A branch still open after pruning: its index, road wheels and teeth.
type OpenBranch = (usize, u32, Option<u32>);

/// Prunes the branches a proof rules out: the outcomes so far, and the branches left open.
fn prune_branches(
    spec: &OptSpec,
    branches: &[(u32, Option<u32>)],
    progress: &(dyn Fn() + Sync),
) -> (Vec<Option<BranchOutcome>>, Vec<OpenBranch>) {
    let mut outcomes: Vec<Option<BranchOutcome>> = vec![None; branches.len()];
    let mut open: Vec<OpenBranch> = Vec::new();
    for (i, &(n, z)) in branches.iter().enumerate() {
        match prune(spec, n, z) {
            Some((why, miss)) => {
                let mut o = BranchOutcome::skipped(n, z, BranchStatus::Pruned, why);
                o.violation = miss;
                outcomes[i] = Some(o);
                progress();
            }
            None => open.push((i, n, z)),
        }
    }
    (outcomes, open)
}

/// Decides every integer branch: pruned, then searched best-first or all (in branch order).
fn decide_branches(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> (Vec<BranchOutcome>, IntegerSearch) {
    let branches = spec.branches();
    let (mut outcomes, open) = prune_branches(spec, &branches, progress);
    let bounding = !spec.settings.exhaustive && spec.sprocket_teeth.is_some_and(|r| r.upper > r.lower);
    let mut integer = IntegerSearch::default();
    if bounding {
        let mut nodes: Vec<Node> = Vec::new();
        for &(_, n, z) in &open {
            let z = z.expect("teeth are enumerated");
            match nodes.last_mut() {
                Some(nd) if nd.n == n => nd.teeth.push(z),
                _ => nodes.push(Node { n, teeth: vec![z], bound: f64::NEG_INFINITY, from: None, at: None }),
            }
        }
        let index = |n: u32, z: u32| branches.iter().position(|&b| b == (n, Some(z))).expect("every node is a branch");
        integer = bounded_search(spec, nodes, &mut outcomes, &index, progress);
    } else {
        let done: Vec<(usize, BranchOutcome)> = open
            .par_iter()
            .map(|&(i, n, z)| {
                let o = solve_branch(spec, n, z);
                progress();
                (i, o)
            })
            .collect();
        for (i, o) in done {
            outcomes[i] = Some(o);
        }
    }
    let outcomes: Vec<BranchOutcome> = outcomes.into_iter().map(|o| o.expect("every branch is decided")).collect();
    (outcomes, integer)
}

/// Cross-seeds the best few branches with each other's optima; returns (evaluations, QP solves).
fn cross_seed(spec: &OptSpec, sign: f64, outcomes: &mut [BranchOutcome]) -> (usize, usize) {
    // Integer neighbours tend to share basins, and a basin one branch's starts found is a start
    // for the others.
    let (mut evaluations, mut qp_solves) = (0, 0);
    let mut ranked: Vec<usize> = (0..outcomes.len()).filter(|&i| outcomes[i].search.is_some()).collect();
    ranked.sort_by(|&a, &b| {
        let key = |o: &BranchOutcome| (sign * o.objective.unwrap_or(f64::NAN), o.violation);
        let (ka, kb) = (key(&outcomes[a]), key(&outcomes[b]));
        if beats(ka, kb) {
            std::cmp::Ordering::Less
        } else if beats(kb, ka) {
            std::cmp::Ordering::Greater
        } else {
            a.cmp(&b)
        }
    });
    ranked.truncate(CROSS_SEEDED);
    let points: Vec<Vec<f64>> = ranked.iter().map(|&i| outcomes[i].x.clone()).collect();
    let crossed: Vec<(usize, BranchOutcome, usize)> = ranked
        .par_iter()
        .map(|&i| {
            let mut o = outcomes[i].clone();
            let counter = AtomicUsize::new(0);
            let ev = Evaluator::new(spec, o.road_wheels, o.sprocket_teeth, &counter);
            let mut s = o.search.take().expect("searched");
            let q0 = s.qp_solves;
            for x in &points {
                if distinct_from(&ev.to_u(x), &[ev.to_u(&s.x)]) {
                    s.polish(&ev, spec, x);
                }
            }
            let q = s.qp_solves - q0;
            let evals = o.evaluations + counter.load(Ordering::Relaxed);
            o.set_search(&ev, s);
            o.evaluations = evals;
            (i, o, q)
        })
        .collect();
    for (i, o, q) in crossed {
        qp_solves += q;
        evaluations += o.evaluations - outcomes[i].evaluations;
        outcomes[i] = o;
    }
    (evaluations, qp_solves)
}

/// The winning branch: best feasible (first on ties, by objective), else least violation.
fn pick_branch(sign: f64, outcomes: &[BranchOutcome]) -> Result<usize, Error> {
    outcomes
        .iter()
        .enumerate()
        .filter(|(_, o)| o.objective.is_some())
        .fold(None, |best: Option<usize>, (i, o)| {
            let Some(b) = best else { return Some(i) };
            let ob = &outcomes[b];
            let value = |o: &BranchOutcome| sign * o.objective.unwrap_or(f64::NAN);
            let better = beats((value(o), o.violation), (value(ob), ob.violation));
            Some(if better { i } else { b })
        })
        .ok_or_else(|| Error::Infeasible(no_branch_diagnosis(outcomes)))
}

/// Runs more starts in the winner until two agree on its optimum; returns (evaluations, QP solves).
fn confirm_winner(spec: &OptSpec, o: &mut BranchOutcome) -> (usize, usize) {
    let (mut evaluations, mut qp_solves) = (0, 0);
    if let Some(mut s) = o.search.take() {
        if o.status == BranchStatus::Feasible && s.agreeing() < 2 {
            let counter = AtomicUsize::new(0);
            let ev = Evaluator::new(spec, o.road_wheels, o.sprocket_teeth, &counter);
            let q0 = s.qp_solves;
            confirm(&ev, spec, &mut s, CONFIRM_STARTS);
            let e = counter.load(Ordering::Relaxed);
            evaluations += e;
            qp_solves += s.qp_solves - q0;
            let evals = o.evaluations + e;
            o.set_search(&ev, s);
            o.evaluations = evals;
        } else {
            o.search = Some(s);
        }
    }
    (evaluations, qp_solves)
}

/// The [`Status`] of the winning branch and why (`sqp`: its end point, if that was chosen).
fn status_of(spec: &OptSpec, best: &BranchOutcome, sqp: Option<&sqp::SqpResult>) -> (Status, String) {
    let feasible = best.status == BranchStatus::Feasible;
    // Optimal needs the SQP's KKT check at the chosen point; with no continuous variable the
    // enumeration alone is exact.
    let converged =
        if spec.variables.is_empty() { true } else { sqp.is_some_and(|r| r.status == SqpStatus::Converged) };
    // Optimal also needs two independent starts agreeing on the winning branch's optimum.
    let agreed = spec.variables.is_empty() || best.starts_agreeing >= 2;
    let status = if !feasible {
        Status::Infeasible
    } else if converged && agreed {
        Status::Optimal
    } else {
        Status::Feasible
    };
    let status_reason = match status {
        Status::Infeasible => "no design the search found keeps every limit; the least-violation design is reported".into(),
        Status::Optimal if spec.variables.is_empty() => "every integer branch evaluated (no continuous variables)".into(),
        Status::Optimal => format!(
            "feasible, the SQP met its KKT tolerance, and {} of {} SQP starts in the winning branch agree on the optimum (within {AGREEMENT_TOL:e} relative)",
            best.starts_agreeing, best.starts
        ),
        Status::Feasible => {
            let mut why = Vec::new();
            match sqp {
                None => why.push("the simplex point beat every SQP end point, so no KKT test holds there".to_string()),
                Some(r) if r.status != SqpStatus::Converged => {
                    why.push(format!("the SQP stopped before its KKT tolerance ({:?})", r.status))
                }
                Some(_) => {}
            }
            if !agreed {
                why.push(format!(
                    "only {} of {} SQP starts in the winning branch reached its optimum (within {AGREEMENT_TOL:e} relative); a second agreeing start is required",
                    best.starts_agreeing, best.starts
                ));
            }
            why.join("; ")
        }
    };
    (status, status_reason)
}

/// Constraint reports at x with shadow prices, each checked by a re-solve (with its evaluations, QP solves).
fn constraint_reports(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    performance: &Performance,
    priced: Option<&sqp::SqpResult>,
) -> (Vec<ConstraintReport>, usize, usize) {
    let (mut evaluations, mut qp_solves) = (0, 0);
    let mut constraints = Vec::new();
    for (k, c) in spec.constraints.iter().enumerate() {
        let value = (c.metric.get)(performance);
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
        if let Some(r) = priced {
            for (j, row) in ev.rows.iter().enumerate() {
                if row.constraint != Some(k) {
                    continue;
                }
                let lam = r.multipliers[j];
                let tight = row.value(performance).abs() <= 1e-6;
                if lam > ACTIVE_MULTIPLIER && tight {
                    rep.active = true;
                    rep.multiplier = ev.shadow_price(j, lam);
                    if !spec.settings.verify_shadow_prices {
                        continue;
                    }
                    let step = 1e-3 * row.scale;
                    let (fp, fm, e, q) = resolve_moved(spec, ev, x, j, step);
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
    (constraints, evaluations, qp_solves)
}

/// Variable reports at x, with bound multipliers from `priced` (a feasible SQP end point).
fn variable_reports(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    priced: Option<&sqp::SqpResult>,
) -> Vec<VariableReport> {
    spec.variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let x = x[i];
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
            let multiplier = match (priced, at_bound) {
                (Some(r), Some("lower")) => ev.sign * ev.fscale * r.lower_bound_multipliers[i],
                (Some(r), Some("upper")) => -ev.sign * ev.fscale * r.upper_bound_multipliers[i],
                _ => 0.0,
            };
            VariableReport { name: v.field.name, value: x, lower: v.lower, upper: v.upper, at_bound, multiplier }
        })
        .collect()
}

/// The violated limits at the least-violation design x, each with by how much it is missed.
fn conflicts_at(spec: &OptSpec, ev: &Evaluator<'_>, x: &[f64], performance: &Performance) -> Vec<(String, f64)> {
    let chance = ev.chance_row(x);
    let chance = (chance > FEASIBILITY_TOL).then(|| {
        let target = spec.chance.as_ref().map_or(0.0, |c| c.level);
        (format!("reliability (level {target:.4}: scaled quantile of the joint violation)"), chance)
    });
    ev.rows
        .iter()
        .filter(|r| r.value(performance) > FEASIBILITY_TOL)
        .map(|r| {
            let v = (r.metric.get)(performance);
            let side = if r.upper { "max" } else { "min" };
            let name = match r.constraint {
                Some(_) => r.metric.name.to_string(),
                None => "no lift-off |6e/L| ≤ 1".to_string(),
            };
            (format!("{name} ({side} {})", r.limit), (v - r.limit).abs())
        })
        .chain(chance)
        .collect()
}

/// One report per integer branch, in branch order.
fn branch_reports(outcomes: &[BranchOutcome]) -> Vec<BranchReport> {
    outcomes
        .iter()
        .map(|o| BranchReport {
            road_wheels: o.road_wheels,
            sprocket_teeth: o.sprocket_teeth,
            objective: o.objective.filter(|_| o.status == BranchStatus::Feasible),
            feasible: o.status == BranchStatus::Feasible,
            status: o.status.clone(),
            reason: o.reason.clone(),
            starts: o.starts,
            starts_agreeing: o.starts_agreeing,
            evaluations: o.evaluations,
        })
        .collect()
}

/// Whether an SQP re-solve's objective can be used: the run converged, or it ran out of
/// iterations or radius within [`SETTLED_KKT`] times the KKT tolerance. On a degenerate optimum
/// (a valley of designs with nearly the same objective, as in `sepang-min-footprint`, whose
/// footprint 2BL is held by the pressure limit W/(2BL)) the SQP can creep along the valley with
/// the residual just above the tolerance for its whole budget, while the objective no longer
/// moves by anything the shadow price's central difference could see.
fn settled(r: &sqp::SqpResult, kkt_tolerance: f64) -> bool {
    match r.status {
        SqpStatus::Converged => true,
        SqpStatus::MaxIterations | SqpStatus::SmallTrustRegion => r.kkt_residual <= SETTLED_KKT * kkt_tolerance,
        _ => false,
    }
}

/// Re-solves the branch with row j's limit moved by ±step (SQP from the optimum); returns the
/// optimal objectives (+, −), evaluations and QP solves (a re-solve counts when [`settled`]).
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
        if settled(&r, spec.settings.kkt_tolerance) && feasible {
            *slot = moved.performance(&r.x).map(|p| moved.objective(&p));
        }
        e += counter.load(Ordering::Relaxed);
    }
    (res[0], res[1], e, q)
}
