//! The search inside one integer branch: a seeded particle swarm and Sobol starts, Nelder–Mead,
//! then SQP polish from several distinct starts (`search`), with the evidence that two of them
//! agree ([`BranchOutcome`]).

use super::nlp::*;
use super::solution::*;
use super::spec::OptSpec;
use super::sqp::{self, NlpProblem, SqpConfig, SqpStatus};
use crate::tol::FEASIBILITY_TOL;
use argmin::core::{Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use nalgebra::DVector;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rayon::prelude::*;

/// The starts of a search: besides the simplex point of the swarm's best particle, distinct
/// swarm particles and points of a scrambled Sobol set, each moved by a short simplex run; the
/// SQP then polishes the best `polish` distinct end points. The swarm has `solver.particles` and
/// `solver.swarm_iterations` divided by `swarm_divisor` (at least 2 particles).
#[derive(Clone, Copy, Debug)]
pub(super) struct Starts {
    pub(super) particles: usize,
    pub(super) sobol: usize,
    pub(super) probes: usize,
    pub(super) probe_iterations: usize,
    pub(super) polish: usize,
    pub(super) swarm_divisor: usize,
}

impl Starts {
    /// An integer branch.
    pub(super) const BRANCH: Starts =
        Starts { particles: 2, sobol: 8, probes: 8, probe_iterations: 8, polish: 3, swarm_divisor: 1 };
    /// A relaxation: it only bounds, and a bound that skips a range is looked at again before it
    /// does ([`recheck_relaxation`](super::integer::recheck_relaxation): from the incumbent's point
    /// and the other relaxations' optima), so its own search is a light one: a swarm of a quarter
    /// of the work, the simplex point alone, one probe, one polished start. (Issue 23: the
    /// relaxations were two thirds of `sepang-max-te`'s work, and after a first lightening still
    /// 46 % of its model evaluations; the robustness check, 440 seeded solves against the oracle,
    /// and the same check over seeds 41–160 are unchanged by the lighter search.)
    pub(super) const RELAXATION: Starts =
        Starts { particles: 0, sobol: 0, probes: 1, probe_iterations: 8, polish: 1, swarm_divisor: 2 };
}

/// Points of the Sobol set tried for starts (refused points are skipped).
pub(super) const SOBOL_POOL: u32 = 64;
/// Branches (the best by objective) that share their optima as starts with each other.
pub(super) const CROSS_SEEDED: usize = 4;
/// Extra SQP starts in the winning branch when fewer than two starts agree on its optimum.
pub(super) const CONFIRM_STARTS: usize = 6;
/// Two starts agree on an optimum when their objectives differ by at most this, relative.
pub const AGREEMENT_TOL: f64 = 1e-7;
/// Starts closer than this (∞-norm on the unit cube) are not distinct.
pub(super) const DISTINCT: f64 = 0.05;
/// The points probed and polished by the SQP are at least this far apart (∞-norm on the unit
/// cube), so that they stand for different basins.
pub(super) const DIVERSE: f64 = 0.3;
/// A relaxation prunes a range only if its optimum is worse than the incumbent by this relative
/// margin (a guard against a relaxation that the local multistart solved slightly short).
pub(super) const BOUND_MARGIN: f64 = 1e-4;
/// A relaxation bound that would skip its range but lies within this relative distance of the
/// incumbent is re-examined from the other relaxations' optima too, not only from the
/// incumbent's point ([`recheck_relaxation`](super::integer::recheck_relaxation)).
pub(super) const NEAR_BOUND: f64 = 0.02;
/// A probe (or a relaxation's re-check start) whose SQP iterate comes this close (∞-norm on the
/// unit cube) to a point an earlier run converged to has joined that basin, and stops there: the
/// SQP with the Lagrangian's Hessian would end at the same point, and another QP buys nothing.
pub(super) const JOINED: f64 = 1e-3;
/// The result of one multistart search of an evaluator (a branch or a relaxation).
#[derive(Clone, Debug)]
pub(super) struct Search {
    pub(super) x: Vec<f64>,
    /// sign × objective (minimised), in the objective's units.
    pub(super) value: f64,
    pub(super) violation: f64,
    /// The SQP run whose end point is `x`, if one is.
    pub(super) sqp: Option<sqp::SqpResult>,
    /// (value, violation) at the end point of every SQP start.
    pub(super) runs: Vec<(f64, f64)>,
    pub(super) qp_solves: usize,
    /// Next unused index of the branch's Sobol sequence.
    pub(super) next_sobol: u32,
    pub(super) seed: u64,
}

/// Whether (value, violation) `a` beats `b`: feasible first, then by value; else less violation.
pub(super) fn beats(a: (f64, f64), b: (f64, f64)) -> bool {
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
    pub(super) fn agreeing(&self) -> usize {
        if self.violation > FEASIBILITY_TOL {
            return 0;
        }
        let tol = AGREEMENT_TOL * self.value.abs().max(1e-12);
        self.runs.iter().filter(|&&(v, g)| g <= FEASIBILITY_TOL && (v - self.value).abs() <= tol).count()
    }

    /// Offers a point; keeps it if it beats the best.
    pub(super) fn offer(&mut self, x: Vec<f64>, value: f64, violation: f64, sqp: Option<sqp::SqpResult>) {
        if beats((value, violation), (self.value, self.violation)) {
            self.x = x;
            self.value = value;
            self.violation = violation;
            self.sqp = sqp;
        }
    }

    /// One SQP start from x0 (in model units).
    pub(super) fn polish(&mut self, ev: &Evaluator<'_>, spec: &OptSpec, x0: &[f64]) {
        self.record(ev, sqp::minimize(ev, x0, &ev.lower, &ev.upper, &sqp_config(spec)));
    }

    /// Records the end of one SQP start: its cost, its end point among the runs, and the point
    /// itself if it beats the best.
    pub(super) fn record(&mut self, ev: &Evaluator<'_>, r: sqp::SqpResult) {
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
pub(super) fn sobol_point(i: u32, k: usize, seed: u64) -> Vec<f64> {
    (0..k).map(|d| f64::from(sobol_burley::sample(i, d as u32, (seed ^ (seed >> 32)) as u32))).collect()
}

pub(super) fn distinct_from(u: &[f64], chosen: &[Vec<f64>]) -> bool {
    distinct_by(u, chosen, DISTINCT)
}

pub(super) fn distinct_by(u: &[f64], chosen: &[Vec<f64>], d: f64) -> bool {
    chosen.iter().all(|c| c.iter().zip(u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) >= d)
}

/// Nelder–Mead on the penalty from u (unit cube), at most `iterations`; the best vertex.
pub(super) fn simplex(ev: &Evaluator<'_>, u: &[f64], iterations: u64) -> Vec<f64> {
    simplex_step(ev, u, iterations, 0.05)
}

/// A simplex run with initial edge `step`, then restarts from its best vertex with edges of a
/// fifth (a fresh simplex gets Nelder–Mead off the kinks of the exact penalty).
pub(super) fn simplex_restarted(ev: &Evaluator<'_>, u: &[f64], iterations: u64, restarts: usize) -> Vec<f64> {
    let mut u = simplex_step(ev, u, iterations, 0.05);
    let mut step = 0.05;
    for _ in 0..restarts {
        step *= 0.2;
        u = simplex_step(ev, &u, iterations, step);
    }
    u
}

pub(super) fn simplex_step(ev: &Evaluator<'_>, u: &[f64], iterations: u64, step: f64) -> Vec<f64> {
    if ev.spec.stop.stopped() {
        return u.to_vec();
    }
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
pub(super) fn search(ev: &Evaluator<'_>, spec: &OptSpec, seed: u64, starts: Starts) -> Option<Search> {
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
        s.offer(Vec::new(), ev.sign * ev.objective(&ev.design(&[]), &p), ev.violation(&[], &p), None);
        return Some(s);
    }
    // 1. Particle swarm over the unit cube; keep its final population for further starts.
    let particles = (spec.settings.particles / starts.swarm_divisor).max(2);
    let iterations = spec.settings.swarm_iterations / starts.swarm_divisor as u64;
    let swarm = ParticleSwarm::new((DVector::zeros(k), DVector::from_element(k, 1.0)), particles)
        .with_rng_generator(StdRng::seed_from_u64(seed));
    let mut best_u = vec![0.5; k];
    let mut population: Vec<(f64, Vec<f64>)> = Vec::new();
    if let Ok(res) = Executor::new(PenaltyCost(ev), swarm).configure(|st| st.max_iters(iterations)).run() {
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
    // The runs are independent and deterministic: side by side, in the order of the seeds, so
    // that a core left idle by the other nodes of a wave takes a share.
    let it = spec.settings.simplex_iterations / 4;
    let mut moved: Vec<(f64, Vec<f64>)> = seeds
        .par_iter()
        .enumerate()
        .map(|(i, u)| {
            let u = if i == 0 { u.clone() } else { simplex_restarted(ev, u, it, 1) };
            (ev.penalty(&u), u)
        })
        .collect();
    // The simplex point itself is a candidate (the SQP from it may end worse).
    let x_nm = ev.to_x(&simplex_u);
    if let Some(p) = ev.performance(&x_nm) {
        let v = ev.violation(&x_nm, &p);
        let f = ev.sign * ev.objective(&ev.design(&x_nm), &p);
        s.offer(x_nm, f, v, None);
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
pub(super) fn confirm(ev: &Evaluator<'_>, spec: &OptSpec, s: &mut Search, extra: usize) {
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
pub(super) fn flipped_starts(ev: &Evaluator<'_>, x: &[f64]) -> Vec<Vec<f64>> {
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

/// SQP starts from the [`flipped_starts`] of the search's best point. The starts do not depend
/// on each other's ends, so they run side by side and are recorded in their order.
pub(super) fn polish_flipped(ev: &Evaluator<'_>, spec: &OptSpec, s: &mut Search) {
    if s.violation > FEASIBILITY_TOL {
        return;
    }
    let runs: Vec<sqp::SqpResult> = flipped_starts(ev, &s.x)
        .par_iter()
        .map(|y| sqp::minimize(ev, y, &ev.lower, &ev.upper, &sqp_config(spec)))
        .collect();
    for r in runs {
        s.record(ev, r);
    }
}

/// The outcome of one integer branch.
#[derive(Clone, Debug)]
pub struct BranchOutcome {
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
    pub status: BranchStatus,
    pub reason: String,
    /// The proof that rules the branch out, when it is [`BranchStatus::Pruned`] by one.
    pub pruned: Option<PruneReason>,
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
    pub(super) search: Option<Search>,
}

impl BranchOutcome {
    pub(super) fn skipped(n: u32, z: Option<u32>, status: BranchStatus, reason: String) -> BranchOutcome {
        BranchOutcome {
            road_wheels: n,
            sprocket_teeth: z,
            status,
            reason,
            pruned: None,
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

    /// A branch a proof rules out, missing its limit by `miss` (in the limit's unit).
    pub(super) fn pruned(n: u32, z: Option<u32>, why: PruneReason, miss: f64) -> BranchOutcome {
        let mut o = BranchOutcome::skipped(n, z, BranchStatus::Pruned, why.text());
        o.violation = miss;
        o.pruned = Some(why);
        o
    }

    /// Fills the outcome from a finished search.
    pub(super) fn set_search(&mut self, ev: &Evaluator<'_>, s: Search) {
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
    pub(super) fn feasible_value(&self, sign: f64) -> Option<f64> {
        self.objective.filter(|_| self.status == BranchStatus::Feasible).map(|o| sign * o)
    }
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
pub(super) fn branch_seed(seed: u64, n: u32, z: Option<u32>) -> u64 {
    let mut h = seed ^ (u64::from(n) << 32) ^ u64::from(z.unwrap_or(0)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    h ^ (h >> 31)
}
