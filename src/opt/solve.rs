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

use rayon::prelude::*;

use super::spec::OptSpec;
use super::sqp::{self, SqpStatus};
use crate::error::Error;
use crate::model::Performance;
use crate::tol::FEASIBILITY_TOL;

use super::integer::*;
use super::multistart::*;
use super::nlp::*;
use super::pricing::*;
pub use super::solution::*;

/// One run of the pipeline, the chance row of `spec.chance` included as it stands. `progress` is
/// called once per decided integer branch.
///
/// Integer branches: those a proof rules out are pruned first ([`BranchStatus::Pruned`]). When
/// the teeth are enumerated and `solver.exhaustive` is false, the rest are searched best-first
/// with continuous-teeth relaxations as bounds (`integer::bounded_search`); otherwise every branch is
/// searched. The winning branch gets up to `CONFIRM_STARTS` more SQP starts when fewer than
/// two of its starts agree on its optimum.
///
/// When no branch can be evaluated (each is pruned by a limit or refused by the model everywhere),
/// the problem is infeasible: [`Error::Infeasible`] with [`no_branch_diagnosis`]; other failures
/// are [`Error::Runtime`].
///
/// A stop request ([`OptSpec::stop`](super::formulation::Formulation::stop)): at the time limit
/// the best design found so far is returned with [`Status::TimeLimit`] and the branches not
/// searched as [`BranchStatus::NotSearched`] (no confirming starts, no re-solved shadow prices);
/// an interruption is [`Error::Interrupted`].
pub fn solve_once(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Optimum, Error> {
    let sign = spec.objective.sense.to_minimise();
    let (mut outcomes, integer) = decide_branches(spec, progress);
    let searched = outcomes
        .iter()
        .filter(|o| !matches!(o.status, BranchStatus::Pruned | BranchStatus::Bounded | BranchStatus::NotSearched))
        .count();
    let mut work = integer.work;
    work += outcomes.iter().map(|o| Work { evaluations: o.evaluations, qp_solves: o.qp_solves }).sum();
    let stopped = |what: &str| spec.stop.check(what);
    if spec.stop.reason() == Some(crate::control::StopReason::Interrupted) {
        stopped("the solve's integer search")?;
    }
    if !spec.variables.is_empty() && !spec.stop.stopped() {
        work += cross_seed(spec, sign, &mut outcomes);
    }
    let pick = match pick_branch(sign, &outcomes) {
        Err(_) if spec.stop.stopped() => {
            return Err(stopped("the solve before any integer branch was evaluated").expect_err("stopped"))
        }
        other => other?,
    };
    if !spec.variables.is_empty() && !spec.stop.stopped() {
        work += confirm_winner(spec, &mut outcomes[pick]);
        work += certify_simplex_point(spec, &mut outcomes[pick]);
    }
    let best = &outcomes[pick];
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, best.road_wheels, best.sprocket_teeth, &counter);
    let design = ev.design(&best.x);
    let (performance, slip) =
        ev.performance_of(&design).ok_or_else(|| Error::Runtime("the chosen design cannot be evaluated".into()))?;
    let feasible = best.status == BranchStatus::Feasible;
    let sqp = best.sqp.as_ref().filter(|_| best.polished);
    let certificate = certificate_of(spec, best, sqp, &outcomes);
    let (status, reason, status_reason) = status_of(spec, best, sqp, &certificate);
    // The SQP's multipliers price the limits only at a feasible SQP end point (and not after a
    // stop: the re-solves that check them would be cut short).
    let priced = sqp.filter(|_| feasible && !spec.stop.stopped());
    let (constraints, priced_work) = constraint_reports(spec, &ev, &best.x, &performance, priced);
    work += priced_work;
    work.evaluations += counter.load(Ordering::Relaxed);
    let variables = variable_reports(spec, &ev, &best.x, priced);
    let conflicts = if feasible { Vec::new() } else { conflicts_at(spec, &ev, &best.x, &performance) };
    let branches = branch_reports(&outcomes);
    if spec.stop.reason() == Some(crate::control::StopReason::Interrupted) {
        stopped("the solve")?;
    }
    Ok(Optimum {
        status,
        reason,
        status_reason,
        certificate,
        objective: ev.objective(&design, &performance),
        design,
        performance,
        slip,
        constraints,
        variables,
        conflicts,
        branches,
        stats: SolverStats {
            evaluations: work.evaluations,
            qp_solves: work.qp_solves,
            kkt_residual: sqp.map(|r| r.kkt_residual),
            seed: spec.settings.seed,
            sqp_status: best.sqp.as_ref().map(|r| r.status.clone()),
            sqp_polished: best.sqp.is_some() && best.polished,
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

/// Cross-seeds the best few branches with each other's optima; returns what it cost.
pub(super) fn cross_seed(spec: &OptSpec, sign: f64, outcomes: &mut [BranchOutcome]) -> Work {
    // Integer neighbours tend to share basins, and a basin one branch's starts found is a start
    // for the others.
    let mut work = Work::default();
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
        work += Work { evaluations: o.evaluations - outcomes[i].evaluations, qp_solves: q };
        outcomes[i] = o;
    }
    work
}

/// The winning branch: best feasible (first on ties, by objective), else least violation.
pub(super) fn pick_branch(sign: f64, outcomes: &[BranchOutcome]) -> Result<usize, Error> {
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

/// Runs more starts in the winner until two agree on its optimum; returns what it cost.
pub(super) fn confirm_winner(spec: &OptSpec, o: &mut BranchOutcome) -> Work {
    let mut work = Work::default();
    if let Some(mut s) = o.search.take() {
        if o.status == BranchStatus::Feasible && s.agreeing() < 2 {
            let counter = AtomicUsize::new(0);
            let ev = Evaluator::new(spec, o.road_wheels, o.sprocket_teeth, &counter);
            let q0 = s.qp_solves;
            confirm(&ev, spec, &mut s, CONFIRM_STARTS);
            let e = counter.load(Ordering::Relaxed);
            work += Work { evaluations: e, qp_solves: s.qp_solves - q0 };
            let evals = o.evaluations + e;
            o.set_search(&ev, s);
            o.evaluations = evals;
        } else {
            o.search = Some(s);
        }
    }
    work
}

/// A winning point that the simplex found and no SQP end point beat (a vertex of the box, where
/// every variable sits on a bound, is the usual case): an SQP run from the point itself gives
/// the limits' multipliers, and the KKT test is made at the point with them (at a vertex it is
/// the signs of the bound multipliers). When it holds, that SQP run describes the point, which
/// keeps its value; returns what it cost.
pub(super) fn certify_simplex_point(spec: &OptSpec, o: &mut BranchOutcome) -> Work {
    if o.polished || o.status != BranchStatus::Feasible {
        return Work::default();
    }
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, o.road_wheels, o.sprocket_teeth, &counter);
    let config = sqp_config(spec);
    let r = sqp::minimize(&ev, &o.x, &ev.lower, &ev.upper, &config);
    let qp_solves = r.qp_solves;
    if r.status == SqpStatus::Converged {
        let check = sqp::kkt_check(&ev, &o.x, &ev.lower, &ev.upper, &r.multipliers, &config);
        if let Some(k) = check.filter(|k| k.residual <= config.kkt_tolerance && k.infeasibility <= FEASIBILITY_TOL) {
            o.sqp = Some(sqp::SqpResult {
                x: o.x.clone(),
                f: k.f,
                g: k.g,
                lower_bound_multipliers: k.lower_bound_multipliers,
                upper_bound_multipliers: k.upper_bound_multipliers,
                kkt_residual: k.residual,
                ..r
            });
            o.polished = true;
        }
    }
    let evaluations = counter.load(Ordering::Relaxed);
    o.evaluations += evaluations;
    o.qp_solves += qp_solves;
    Work { evaluations, qp_solves }
}

/// The evidence at the winning branch `best` (`sqp`: its end point, if that was chosen) and over
/// every branch.
pub(super) fn certificate_of(
    spec: &OptSpec,
    best: &BranchOutcome,
    sqp: Option<&sqp::SqpResult>,
    outcomes: &[BranchOutcome],
) -> Certificate {
    let count = |s: BranchStatus| outcomes.iter().filter(|o| o.status == s).count();
    let (pruned, bounded, not_searched) =
        (count(BranchStatus::Pruned), count(BranchStatus::Bounded), count(BranchStatus::NotSearched));
    Certificate {
        feasible: best.status == BranchStatus::Feasible,
        // With no continuous variable there is nothing for a KKT test to check.
        kkt_met: spec.variables.is_empty() || sqp.is_some_and(|r| r.status == SqpStatus::Converged),
        kkt_residual: sqp.map(|r| r.kkt_residual),
        kkt_tolerance: spec.settings.kkt_tolerance,
        starts: best.starts,
        starts_agreeing: best.starts_agreeing,
        branches: outcomes.len(),
        branches_solved: outcomes.len() - pruned - bounded - not_searched,
        branches_pruned_by_proof: pruned,
        branches_bounded_heuristically: bounded,
        branches_not_searched: not_searched,
        stopped: spec.stop.reason(),
        chance: None,
    }
}

/// The [`Status`] of the winning branch, its reason and the sentence that says it.
pub(super) fn status_of(
    spec: &OptSpec,
    best: &BranchOutcome,
    sqp: Option<&sqp::SqpResult>,
    c: &Certificate,
) -> (Status, StatusReason, String) {
    // Optimal also needs two independent starts agreeing on the winning branch's optimum.
    let agreed = spec.variables.is_empty() || best.starts_agreeing >= 2;
    let evidence = format!(
        "the SQP met its KKT tolerance, and {} of {} SQP starts in the winning branch agree on the optimum (within {AGREEMENT_TOL:e} relative)",
        best.starts_agreeing, best.starts
    );
    if c.stopped.is_some() {
        let limit = spec.settings.time_limit_s.map_or(String::new(), |t| format!(" of {t} s"));
        let design = if c.feasible {
            "the best design found so far keeps every limit"
        } else {
            "no design found so far keeps every limit (the least-violation design is reported)"
        };
        let detail = format!(
            "the time limit{limit} was reached: {design}; {} of {} integer branches searched (some cut short), {} not searched, {} pruned by a proof, {} bounded heuristically",
            c.branches_solved, c.branches, c.branches_not_searched, c.branches_pruned_by_proof, c.branches_bounded_heuristically
        );
        return (Status::TimeLimit, StatusReason::TimeLimit, detail);
    }
    if !c.feasible {
        return (
            Status::Infeasible,
            StatusReason::NoFeasiblePoint,
            "no design the search found keeps every limit; the least-violation design is reported".into(),
        );
    }
    if c.kkt_met && agreed {
        if spec.variables.is_empty() {
            return (
                Status::Optimal,
                StatusReason::Enumeration,
                "every integer branch evaluated (no continuous variables)".into(),
            );
        }
        if c.branches_bounded_heuristically > 0 {
            return (
                Status::HeuristicOptimal,
                StatusReason::HeuristicBounding,
                format!(
                    "feasible and {evidence}; but {} of {} integer branches were skipped by the heuristic relaxation bound (local multistart, not a proof; solver.exhaustive: true searches them)",
                    c.branches_bounded_heuristically, c.branches
                ),
            );
        }
        return (
            Status::Optimal,
            StatusReason::KktAndMultistart,
            format!(
                "feasible, {evidence}, and every other integer branch was searched ({}) or pruned by a proof ({})",
                c.branches_solved.saturating_sub(1),
                c.branches_pruned_by_proof
            ),
        );
    }
    let mut why = Vec::new();
    let mut reason = StatusReason::StartsDisagree;
    match sqp {
        None => {
            reason = StatusReason::SimplexPoint;
            why.push("the simplex point beat every SQP end point, so no KKT test holds there".to_string())
        }
        Some(r) if r.status != SqpStatus::Converged => {
            reason = StatusReason::KktNotMet;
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
    (Status::Feasible, reason, why.join("; "))
}

/// The violated limits at the least-violation design x, each with by how much it is missed.
pub(super) fn conflicts_at(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    performance: &Performance,
) -> Vec<(String, f64)> {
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
pub(super) fn branch_reports(outcomes: &[BranchOutcome]) -> Vec<BranchReport> {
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
