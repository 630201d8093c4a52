//! Chance-constrained (reliability-based) design: the best design whose terrain-dependent limits
//! hold jointly on at least a target share of the uncertain peat (a problem file's `reliability`
//! section; docs/MODEL.md §5, "Chance constraints").
//!
//! # Meaning
//!
//! The terrain is drawn from the distributions of `sensitivity` ([`crate::uncertainty::distributions`]:
//! the model document's defaults with the problem file's `sensitivity.distributions` overrides —
//! one source for both commands). Every limit that depends on the terrain must hold jointly with
//! probability ≥ `target`; a draw the model refuses (a buried idler or sprocket, or a terrain
//! outside the model's domain) counts as a violation. Limits that do not depend on the terrain hold
//! as usual, and the objective is evaluated at the problem's own terrain.
//!
//! # Which limits depend on the terrain
//!
//! By perturbation ([`terrain_dependence`]): each constrained metric is evaluated at probe designs
//! (the problem's design, the centre of the box and seeded points in it, at the lowest, middle and
//! highest integers) on the problem's terrain and on the terrain with each of the six fields moved
//! by ±20 %; a metric that moves anywhere is terrain-dependent. For the bundled problems this gives
//! what the equations say: the sinkages (Eq. 1–4), and everything after them, depend on the
//! terrain; pressures, geometry, wheel fit, δ and the footprint do not.
//!
//! # Method: sample-average approximation with common random numbers
//!
//! N terrains are drawn once (seeded, `samples`, `seed`) and kept for the whole solve, so every
//! design is judged on the same draws. For a design x and draw i let h_i(x) be the largest scaled
//! violation over the terrain-dependent limits (the solver's row scaling, (v − limit)/|limit|),
//! or over burial of the idler and sprocket ((z − R)/R); the limits hold jointly on draw i when
//! h_i ≤ 0. The chance constraint "P(h ≤ 0) ≥ β" is the quantile condition q_β(h(x)) ≤ 0, and the
//! sample version allows at most N(1 − β) of the N draws to exceed 0.
//!
//! To give the SQP a smooth row, the empirical quantile is replaced by the root q of a
//! kernel-smoothed exceedance count, Σ_i E((h_i − q)/b) = N(1 − β), with E the integrated biweight
//! kernel (C², compact support). The bandwidth b is one standard error of the quantile in rank
//! (the spread of the order statistics ±√(N(1 − β)) ranks around the quantile, at the problem's
//! design): a smoothing bias far below the sampling error.
//!
//! # Solved by deterministic solves on a surrogate
//!
//! The pipeline (swarm, simplex, SQP, integer branches, status rules) does not evaluate q at every
//! model evaluation ([`Method::Quantile`], the method before issue 23, kept as the reference).
//! Instead ([`Method::Surrogate`], sequential optimisation and reliability assessment after Du &
//! Chen 2004): at the current design x₀, the chance row is replaced by its [`Surrogate`], the joint
//! violation on one terrain t̄ (the kernel-weighted mean of the draws at the quantile) shifted by
//! q(x₀) − h(x₀; t̄): q's value at x₀ and its gradient up to terms of second order in the spread
//! of those draws. The pipeline solves the problem with that deterministic row; the surrogate is rebuilt
//! at the new design, and so on, until q and the surrogate the design was solved with agree there
//! within [`SURROGATE_AGREEMENT`] (at most [`MAX_SURROGATE_SOLVES`] solves per level). The first
//! surrogate is built at the deterministic optimum (or at a given start, [`Start`]).
//!
//! # Structure used
//!
//! When every terrain-dependent limit is a sinkage (`sinkage_front_m`, `sinkage_main_m`,
//! `sinkage_rear_m`, `max_sinkage_m`), h depends on the terrain only through m_m and k_p (Eq. 1–4),
//! and the draws are evaluated by the sinkage steps of the model alone (the same functions
//! [`crate::model::evaluate`] calls, so bitwise the same sinkages). With upper limits only, h is
//! then non-increasing in m_m and k_p, and a draw that is stiffer in both than K others can never
//! be among the K largest h for any design: such draws are dropped once, exactly (K a margin
//! above N(1 − β); an evaluation that would need them falls back to all draws). Other
//! terrain-dependent metrics (thrust, resistance, efficiency) evaluate the full model on every draw.
//!
//! # Verification and the target actually enforced
//!
//! The returned design is always checked by a fresh Monte Carlo of `verify_samples` draws with
//! seed `seed + 1` (the full model, the limits within the solver's feasibility tolerance, exactly
//! as `sensitivity` counts them). The SAA enforces β + 2·√(β(1 − β)/N), two standard errors of its
//! own estimate above the target, so that the sampling error of the N draws does not leave the
//! design below the target; if the verified probability still falls short, the level is raised by
//! the shortfall plus two verification standard errors and the problem is solved again (at most
//! three times). The target is met when the lower bound of the verified probability's Wilson
//! score interval, at `reliability.confidence` (default 95 %), is at least the target; a design
//! whose lower bound falls below it is never reported as meeting it: the solve's status is then
//! `infeasible` with reason `chance_unverified` (exit 3).

use crate::error::{Error, Result};
use crate::opt::solve::{Optimum, Status};
use crate::opt::spec::OptSpec;
use crate::problem::Problem;

pub use super::chance::*;
pub use crate::problem::schema::ReliabilitySpec;
pub use crate::problem::{
    reliability_settings as settings, ReliabilitySettings as Settings, DEFAULT_RELIABILITY_SAMPLES as DEFAULT_SAMPLES,
    DEFAULT_RELIABILITY_SEED as DEFAULT_SEED, DEFAULT_VERIFY_SAMPLES, MAX_SAA_SAMPLES as MAX_SAMPLES,
    MIN_EXPECTED_FAILURES,
};

/// Re-solves after a verification that falls short of the target.
pub const MAX_ROUNDS: usize = 3;

/// Most deterministic solves of the surrogate loop at one level ([`Method::Surrogate`]).
pub const MAX_SURROGATE_SOLVES: usize = 8;

/// The surrogate loop stops when the chance row and the surrogate it was solved with agree at the
/// solve's design within this (scaled violation; a hundredth of the feasibility tolerance).
pub const SURROGATE_AGREEMENT: f64 = 1e-9;

/// The work of a chance-constrained solve beyond its last pipeline run.
#[derive(Clone, Copy, Debug, Default)]
struct Work {
    evaluations: usize,
    qp_solves: usize,
}

impl Work {
    fn add(&mut self, o: &Optimum) {
        self.evaluations += o.stats.evaluations;
        self.qp_solves += o.stats.qp_solves;
    }
}

/// Solves a spec with a chance constraint: the deterministic optimum, then the surrogate solves,
/// verified, re-solved at a raised level while the verification falls short (module docs).
pub fn solve(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Optimum> {
    solve_runs(spec, progress, &|_| {})
}

/// [`solve`], calling `run` with what each pipeline run is before it starts (the deterministic
/// solve, then each surrogate or quantile solve); `progress` is called once per integer branch
/// each run decides (see [`crate::opt::optimise_reporting`]).
pub fn solve_runs(spec: &OptSpec, progress: &(dyn Fn() + Sync), run: &dyn Fn(&str)) -> Result<Optimum> {
    let chance = spec.chance.clone().ok_or_else(|| Error::Runtime("no reliability section".into()))?;
    run("integer branches (deterministic solve)");
    let det = crate::opt::solve::solve_once(&spec.with_chance(None), progress)?;
    if spec.stop.stopped() {
        return stopped_unverified(spec, det);
    }
    let verifier = chance.verifier()?;
    solve_with_runs(spec, progress, run, &det, &verifier, &Start { design: None, method: Method::Surrogate })
}

/// Where a chance-constrained solve starts and how it solves each level.
#[derive(Clone, Copy, Debug)]
pub struct Start {
    /// The design whose surrogate the first solve uses (`None`: the deterministic optimum's).
    pub design: Option<crate::model::Design>,
    pub method: Method,
}

/// [`solve`] given the deterministic optimum (the spec without its chance constraint) and the
/// verification draws, for callers that solve one problem at several targets.
pub fn solve_with(
    spec: &OptSpec,
    progress: &(dyn Fn() + Sync),
    det: &Optimum,
    verifier: &Verifier,
    start: &Start,
) -> Result<Optimum> {
    solve_with_runs(spec, progress, &|_| {}, det, verifier, start)
}

/// [`solve_with`], calling `run` with what each pipeline run is before it starts.
pub fn solve_with_runs(
    spec: &OptSpec,
    progress: &(dyn Fn() + Sync),
    run: &dyn Fn(&str),
    det: &Optimum,
    verifier: &Verifier,
    start: &Start,
) -> Result<Optimum> {
    let chance = spec.chance.clone().ok_or_else(|| Error::Runtime("no reliability section".into()))?;
    let set = chance.model.settings;
    let det_ok = det.status != Status::Infeasible;
    let det_p = det_ok.then(|| verifier.probability(spec, &det.design).p);
    let mut level = chance.level;
    let mut solves = 0;
    let mut rounds = 0;
    let mut work = Work::default();
    work.add(det);
    let mut from = start.design.unwrap_or(det.design);
    let (sol, p, ch) = loop {
        let ch = chance.at_level(level);
        let sol = match start.method {
            Method::Quantile => {
                rounds += 1;
                run(&format!("integer branches (quantile solve {rounds}, level {level:.4})"));
                crate::opt::solve::solve_once(&spec.with_chance(Some(ch.clone())), progress)?
            }
            Method::Surrogate => {
                let mut sur = ch.surrogate_at(&from);
                let mut here = 0;
                loop {
                    run(&format!("integer branches (surrogate solve {}, level {level:.4})", rounds + 1));
                    let sol = crate::opt::solve::solve_once(&spec.with_chance(Some(sur.clone())), progress)?;
                    rounds += 1;
                    here += 1;
                    let exact = ch.value(&sol.design);
                    let agree = (exact - sur.value(&sol.design)).abs() <= SURROGATE_AGREEMENT;
                    if agree || here >= MAX_SURROGATE_SOLVES {
                        break sol;
                    }
                    work.add(&sol);
                    sur = ch.surrogate_at(&sol.design);
                }
            }
        };
        solves += 1;
        from = sol.design;
        if spec.stop.stopped() {
            return stopped_unverified(spec, sol);
        }
        let p = verifier.probability(spec, &sol.design);
        let low = verified_interval(p, set.verify_samples, set.confidence).low;
        let next = (level + (set.target - low) + 2.0 * p.se).min(set.max_level());
        if sol.status == Status::Infeasible || low >= set.target || solves > MAX_ROUNDS || next <= level {
            break (sol, p, ch);
        }
        work.add(&sol);
        level = next;
    };
    let mut sol = sol;
    let interval = verified_interval(p, set.verify_samples, set.confidence);
    let meets = sol.status != Status::Infeasible && interval.low >= set.target;
    let det_obj = det_ok.then_some(det.objective);
    let binding = ch.binding(&sol.design);
    if !meets && sol.status != Status::Infeasible {
        sol.status = Status::Infeasible;
        sol.reason = crate::opt::solve::StatusReason::ChanceUnverified;
        sol.status_reason = format!(
            "the design keeps every deterministic limit, but the verified probability {:.5} has the {} % Wilson lower bound {:.5}, below the target {}",
            p.p,
            100.0 * set.confidence,
            interval.low,
            set.target
        );
        sol.conflicts.push((format!("reliability (target {})", set.target), set.target - interval.low));
    }
    sol.certificate.chance = Some(crate::opt::solve::ChanceCertificate {
        target: set.target,
        confidence: set.confidence,
        lower_bound: interval.low,
        meets_target: meets,
    });
    sol.reliability = Some(Outcome {
        target: set.target,
        achieved: p.p,
        achieved_se: p.se,
        confidence: set.confidence,
        achieved_interval: interval,
        verify_samples: set.verify_samples,
        verify_seed: set.verify_seed(),
        deterministic_objective: det_obj,
        // What the reliability costs: the objective given up, ≥ 0 when the target costs.
        cost: det_obj.map(|d| spec.objective.sense.to_minimise() * (sol.objective - d)),
        deterministic_achieved: det_p,
        meets_target: meets,
        samples: set.samples,
        seed: set.seed,
        saa_level: level,
        solves,
        pipeline_runs: rounds + 1,
        solve_method: start.method,
        chance_row_at_optimum: ch.value(&sol.design),
        method: ch.model.path,
        draws_evaluated: ch.draws_evaluated(),
        bandwidth: ch.model.bandwidth,
        terrain_dependent: ch.model.dependent.clone(),
        terrain_independent: ch.model.independent.clone(),
        binding,
    });
    sol.stats.evaluations += work.evaluations;
    sol.stats.qp_solves += work.qp_solves;
    Ok(sol)
}

/// The Wilson interval at `confidence` of a probability verified on `n` draws.
pub fn verified_interval(p: crate::gsa::Probability, n: usize, confidence: f64) -> crate::stats::Interval {
    // p is held / n exactly, so the count is recovered without rounding error.
    let held = (p.p * n as f64).round() as u64;
    crate::stats::wilson_interval(held.min(n as u64), n as u64, confidence)
}

/// A chance-constrained solve stopped before its design was verified: the last pipeline run's
/// design with status `time_limit` (an interruption is an error).
fn stopped_unverified(spec: &OptSpec, mut sol: Optimum) -> Result<Optimum> {
    spec.stop.check("the chance-constrained solve").or_else(|e| match e {
        Error::TimeLimit(_) => Ok(()),
        other => Err(other),
    })?;
    if sol.status != Status::TimeLimit {
        sol.status = Status::TimeLimit;
        sol.reason = crate::opt::solve::StatusReason::TimeLimit;
        sol.status_reason = "the time limit was reached".into();
        sol.certificate.stopped = spec.stop.reason();
    }
    sol.status_reason.push_str("; the chance constraint was not verified (no fresh Monte Carlo)");
    Ok(sol)
}

// ---------------------------------------------------------------------------
// The price-of-reliability curve

/// The targets of the curve.
pub const TARGETS: [f64; 9] = [0.5, 0.7, 0.8, 0.85, 0.9, 0.925, 0.95, 0.975, 0.99];

/// One point of the curve.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct CurvePoint {
    pub target: f64,
    /// Optimal objective, or `None` when no design meets the target.
    pub objective: Option<f64>,
    /// Verified probability of that optimum.
    pub achieved: f64,
}

/// The problem file's own design on the curve's axes.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct GivenPoint {
    /// Verified probability that its terrain-dependent limits hold (with no burial).
    pub achieved: f64,
    pub objective: f64,
    /// The terrain-independent limits it breaks (on every terrain).
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub broken: Vec<crate::version::Name>,
}

/// The curve and the marked designs of a problem.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Curve {
    pub points: Vec<CurvePoint>,
    /// (verified probability, objective) of the deterministic optimum.
    pub deterministic: Option<(f64, f64)>,
    /// The given design (the problem file's own), when the model evaluates it.
    pub given: Option<GivenPoint>,
    /// The problem's own target, if it has a `reliability` section.
    pub problem_target: Option<f64>,
}

/// The problem with its `reliability` section at `target` (the problem's other settings kept, or
/// the defaults).
pub fn at_target(problem: &Problem, target: f64) -> Result<OptSpec> {
    let mut raw = problem.raw.clone();
    let mut r = raw.reliability.clone().unwrap_or(ReliabilitySpec {
        target,
        samples: None,
        seed: None,
        verify_samples: None,
        confidence: None,
    });
    r.target = target;
    raw.reliability = Some(r);
    OptSpec::from_problem(Problem::from_raw(raw, &problem.file)?)
}

/// Solves the problem at each target of [`TARGETS`] that its sample sizes allow.
pub fn curve(problem: &Problem) -> Result<Curve> {
    curve_with_progress(problem, &crate::progress::Quiet)
}

/// [`curve`], reporting each target solved to `progress` (one step per target). The terrain draws,
/// the deterministic optimum and the verification draws are made once for every target, and each
/// target's surrogate solves start from its neighbour's optimum. The curve stops, with
/// [`Error::Interrupted`] or [`Error::TimeLimit`] (`solver.time_limit_s`), when `progress` asks.
pub fn curve_with_progress(problem: &Problem, progress: &dyn crate::progress::Progress) -> Result<Curve> {
    let limit = crate::control::problem_time_limit(problem)?;
    crate::control::watched(progress, limit, |stop| curve_stopping(problem, progress, stop))
}

fn curve_stopping(
    problem: &Problem,
    progress: &dyn crate::progress::Progress,
    stop: &crate::control::Stop,
) -> Result<Curve> {
    if problem.raw.objective.is_none() || problem.raw.variables.as_ref().is_none_or(|v| v.is_empty()) {
        return Err(Error::input(
            &problem.file,
            "objective",
            "the reliability figure needs an optimisation problem (`variables` and `objective`)",
        ));
    }
    let samples =
        problem.raw.reliability.as_ref().and_then(|r| r.samples).unwrap_or(crate::opt::reliability::DEFAULT_SAMPLES);
    let verify = problem.raw.reliability.as_ref().and_then(|r| r.verify_samples).unwrap_or(DEFAULT_VERIFY_SAMPLES);
    let fits = |t: f64| (samples.min(verify) as f64) * (1.0 - t) >= MIN_EXPECTED_FAILURES;
    let mut points = Vec::new();
    let mut deterministic = None;
    let mut given = None;
    // One deterministic solve and one set of verification draws serve every target (they do not
    // depend on it).
    let mut first = at_target(problem, 0.5)?;
    first.stop = stop.clone();
    let base = first.chance.clone().expect("a reliability section");
    let targets: Vec<f64> = TARGETS.iter().copied().filter(|&t| fits(t)).collect();
    progress.begin("reliability targets", Some(targets.len() as u64));
    let det = crate::opt::solve::solve_once(&first.with_chance(None), &|| {})?;
    stop.check("the reliability curve's deterministic solve")?;
    let verifier = base.verifier()?;
    let mut from = None;
    for &t in &targets {
        // The same draws at each target (what `at_target(problem, t)` would draw again).
        let spec = first.with_chance(Some(base.at_target(&first, t)));
        // Each target starts from its neighbour's optimum.
        let sol = solve_with(&spec, &|| {}, &det, &verifier, &Start { design: from, method: Method::Surrogate })?;
        stop.check(&format!("the reliability curve at target {t}"))?;
        from = Some(sol.design);
        let r = sol.reliability.as_ref().ok_or_else(|| Error::Runtime("no reliability outcome".into()))?;
        if deterministic.is_none() {
            deterministic = r.deterministic_objective.zip(r.deterministic_achieved).map(|(f, p)| (p, f));
            let pr = &spec.problem;
            given = pr
                .design
                .check()
                .ok()
                .and_then(|()| spec.objective.slip.evaluate(&pr.design, &pr.terrain, pr.variant).ok())
                .map(|(p, _)| {
                    // Its terrain-dependent limits on the draws (the x axis), and the limits it
                    // breaks whatever the terrain.
                    let ch = spec.chance.as_ref().expect("a reliability section");
                    let broken = spec
                        .constraints
                        .iter()
                        .enumerate()
                        .filter(|&(k, c)| {
                            !ch.covers(k) && !crate::tol::within_limits((c.metric.get)(&p), c.lower, c.upper)
                        })
                        .map(|(_, c)| c.metric.name)
                        .collect();
                    let dependent = verifier.probability_of(&spec, &pr.design, |k| ch.covers(k)).p;
                    GivenPoint { achieved: dependent, objective: spec.objective.quantity.value(&pr.design, &p), broken }
                });
        }
        let ok = !matches!(sol.status, Status::Infeasible | Status::TimeLimit) && r.meets_target;
        points.push(CurvePoint { target: t, objective: ok.then_some(sol.objective), achieved: r.achieved });
        progress.step();
    }
    progress.finish();
    Ok(Curve { points, deterministic, given, problem_target: problem.raw.reliability.as_ref().map(|r| r.target) })
}
