//! The integer layer over (road wheels, sprocket teeth): branches a proof rules out are pruned
//! (`prune`); with teeth enumerated the rest are searched best-first, bounded by continuous-teeth
//! relaxations (`bounded_search`).

use std::sync::atomic::{AtomicUsize, Ordering};

use super::multistart::*;
use super::nlp::*;
use super::solution::*;
use super::spec::OptSpec;
use super::sqp::{self, NlpProblem, SqpStatus};
use crate::model::{sprocket_diameter_from_teeth, Design, Metric};
use crate::tol::{within_limits, FEASIBILITY_TOL};
use rayon::prelude::*;

/// The reason of a branch the run stopped before searching.
pub(super) const NOT_SEARCHED: &str = "not searched: the run stopped first (time limit)";

/// Nodes of the integer search solved in parallel per wave (best-first).
pub(super) const WAVE: usize = 4;

/// Why a branch is decided without a search, if it is, and by how much the limit that prunes it
/// is missed (in the limit's own unit). Both tests are proofs: δ depends on the teeth alone, and
/// the road-wheel slack is evaluated at the bounds most favourable to it.
pub(super) fn prune(spec: &OptSpec, n: u32, z: Option<u32>) -> Option<(PruneReason, f64)> {
    let range = |name: &str| -> (f64, f64) {
        spec.variables.iter().find(|v| v.field.name == name).map(|v| (v.lower, v.upper)).unwrap_or_else(|| {
            let f = Design::field(name).expect("known field");
            let b = (f.get)(&spec.base);
            (b, b)
        })
    };
    for c in &spec.constraints {
        match c.metric.id {
            Metric::SpeedFluctuation => {
                // δ depends on the teeth alone: 1 − cos(π/z) (Eq. 34).
                if let Some(z) = z {
                    let d = 1.0 - (std::f64::consts::PI / f64::from(z)).cos();
                    if !within_limits(d, c.lower, c.upper) {
                        let miss = c.lower.map_or(0.0, |l| l - d).max(c.upper.map_or(0.0, |u| d - u));
                        let why =
                            PruneReason::SpeedFluctuation { teeth: z, fluctuation: d, lower: c.lower, upper: c.upper };
                        return Some((why, miss));
                    }
                }
            }
            Metric::RoadWheelFitM => {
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
                        let why = PruneReason::WheelsDoNotFit { road_wheels: n, best_slack_m: best, limit_m: l };
                        return Some((why, l - best));
                    }
                }
            }
            _ => {}
        }
    }
    None
}

/// A node of the integer search: road wheels n and the teeth values still open for it.
#[derive(Clone, Debug)]
pub(super) struct Node {
    pub(super) n: u32,
    pub(super) teeth: Vec<u32>,
    /// Lower bound on the minimised value over the node (from the relaxation `from`), −∞ if none.
    pub(super) bound: f64,
    pub(super) from: Option<(u32, u32)>,
    /// The relaxation's optimum (x with the continuous teeth last), if it found a feasible one.
    pub(super) at: Option<Vec<f64>>,
}

/// A relaxation's outcome: its minimised value (+∞ if no feasible point was found), and the
/// continuous teeth at its optimum.
pub(super) struct Relaxation {
    pub(super) value: f64,
    pub(super) zeta: f64,
    pub(super) x: Option<Vec<f64>>,
    pub(super) work: Work,
}

pub(super) fn solve_relaxation(spec: &OptSpec, n: u32, lo: u32, hi: u32) -> Relaxation {
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::relaxed(spec, n, lo, hi, &counter);
    let seed = branch_seed(spec.settings.seed ^ 0x5E1A_7A71_0000_0000 ^ u64::from(lo) << 16, n, Some(hi));
    let s = search(&ev, spec, seed, Starts::RELAXATION);
    let (value, zeta, x, q) = match &s {
        Some(s) if s.violation <= FEASIBILITY_TOL => (s.value, s.x[ev.dim() - 1], Some(s.x.clone()), s.qp_solves),
        Some(s) => (f64::INFINITY, f64::from(lo + hi) / 2.0, None, s.qp_solves),
        None => (f64::INFINITY, f64::from(lo + hi) / 2.0, None, 0),
    };
    Relaxation { value, zeta, x, work: Work { evaluations: counter.load(Ordering::Relaxed), qp_solves: q } }
}

/// A second look at a relaxation whose bound would skip its range: SQP starts from `others` (the
/// incumbent's point, and for a bound close to the incumbent the other relaxations' optima),
/// their teeth clamped into this range: integer neighbours share basins, and one that this
/// relaxation's own light search missed is often the one the incumbent or a neighbour found.
/// Returns the improved (value, x) if one is found, with what the starts cost.
pub(super) fn recheck_relaxation(
    spec: &OptSpec,
    n: u32,
    lo: u32,
    hi: u32,
    x: &[f64],
    others: &[Vec<f64>],
) -> (Option<(f64, Vec<f64>)>, Work) {
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::relaxed(spec, n, lo, hi, &counter);
    let (mut best, mut q) = (None::<(f64, Vec<f64>)>, 0);
    // A start that comes back to the relaxation's optimum stops there: it has nothing new.
    let own = [ev.to_u(x)];
    let joined = |y: &[f64]| !distinct_by(&ev.to_u(y), &own, JOINED);
    let k = ev.dim();
    let mut starts = Vec::new();
    let mut tried: Vec<Vec<f64>> = vec![ev.to_u(x)];
    for o in others.iter().filter(|o| o.len() == k) {
        let mut y = o.clone();
        y[k - 1] = y[k - 1].clamp(ev.lower[k - 1], ev.upper[k - 1]);
        let u = ev.to_u(&y);
        if distinct_from(&u, &tried) {
            tried.push(u);
            starts.push(y);
        }
    }
    for y in starts {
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
    (best, Work { evaluations: counter.load(Ordering::Relaxed), qp_solves: q })
}

/// A branch not searched, evaluated once at a relaxation's optimum `x` (continuous teeth last)
/// with its teeth rounded to the nearest of `teeth`: `None` when the model refuses that point.
pub(super) fn rounded_relaxation(spec: &OptSpec, n: u32, teeth: &[u32], x: &[f64]) -> Option<BranchOutcome> {
    let (&zeta, xs) = x.split_last()?;
    let z = *teeth.iter().min_by(|a, b| (f64::from(**a) - zeta).abs().total_cmp(&(f64::from(**b) - zeta).abs()))?;
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, n, Some(z), &counter);
    if xs.len() != ev.dim() {
        return None;
    }
    let p = ev.performance(xs)?;
    let violation = ev.violation(xs, &p);
    let feasible = violation <= FEASIBILITY_TOL;
    let mut o = BranchOutcome::skipped(
        n,
        Some(z),
        if feasible { BranchStatus::Feasible } else { BranchStatus::Infeasible },
        format!("not searched (the run stopped first): the continuous-teeth relaxation's optimum with ζ = {zeta:.3} rounded to z = {z}, evaluated once"),
    );
    o.x = xs.to_vec();
    o.objective = Some(ev.objective(&ev.design(xs), &p));
    o.violation = violation;
    o.evaluations = counter.load(Ordering::Relaxed);
    Some(o)
}

/// A relaxation (road wheels, lowest and highest teeth) of the integer search.
pub(super) type RelaxKey = (u32, u32, u32);

/// The outcome of [`recheck_relaxation`] for one relaxation.
pub(super) struct Recheck {
    pub(super) key: RelaxKey,
    pub(super) better: Option<(f64, Vec<f64>)>,
    pub(super) work: Work,
}

/// Statistics of the integer search.
#[derive(Clone, Debug, Default)]
pub(super) struct IntegerSearch {
    pub(super) relaxations: usize,
    pub(super) work: Work,
}

/// The open nodes of a stopped run: their branches are left not searched, but a relaxation's
/// optimum, its teeth rounded into the node's range, is evaluated once: a design found, when the
/// stop came before any branch was searched.
fn leave_not_searched(
    spec: &OptSpec,
    open: Vec<Node>,
    outcomes: &mut [Option<BranchOutcome>],
    index: &dyn Fn(u32, u32) -> usize,
    progress: &(dyn Fn() + Sync),
) {
    for nd in open {
        let quick = nd.at.as_ref().and_then(|x| rounded_relaxation(spec, nd.n, &nd.teeth, x));
        for &z in &nd.teeth {
            let o = match &quick {
                Some(o) if o.sprocket_teeth == Some(z) => o.clone(),
                _ => BranchOutcome::skipped(nd.n, Some(z), BranchStatus::NotSearched, NOT_SEARCHED.into()),
            };
            outcomes[index(nd.n, z)] = Some(o);
            progress();
        }
    }
}

/// Best-first search over the teeth of each road-wheel count, bounded by continuous-teeth
/// relaxations. Every branch (n, z) is a point of the relaxation over any teeth range holding z
/// (ζ = z), so the relaxation's optimum bounds the branches of its range. A range is skipped
/// when its relaxation is worse than the incumbent by [`BOUND_MARGIN`]; since the relaxation is
/// solved by local multistart, not to proven global optimality, this is a heuristic and is
/// labelled so (`solver.exhaustive: true` turns it off). Otherwise the range is split at the
/// relaxation's ζ*: the nearest open teeth value becomes a branch, the rest two ranges.
pub(super) fn bounded_search(
    spec: &OptSpec,
    open: Vec<Node>,
    outcomes: &mut [Option<BranchOutcome>],
    index: &dyn Fn(u32, u32) -> usize,
    progress: &(dyn Fn() + Sync),
) -> IntegerSearch {
    let sign = spec.objective.sense.to_minimise();
    let mut stats = IntegerSearch::default();
    let mut open = open;
    let mut incumbent = f64::INFINITY;
    // The incumbent's point with its teeth as a last coordinate, and the relaxations' optima.
    let mut incumbent_x: Option<Vec<f64>> = None;
    let mut optima: Vec<Vec<f64>> = Vec::new();
    let mut skipped: Vec<(Node, f64)> = Vec::new();
    let mut rechecked: Vec<RelaxKey> = Vec::new();
    loop {
        if incumbent.is_finite() {
            let cut = incumbent + BOUND_MARGIN * incumbent.abs().max(1e-12);
            let (mut keep, drop): (Vec<Node>, Vec<Node>) = open.into_iter().partition(|nd| nd.bound < cut);
            // A bound that would skip its range is looked at again first, from the incumbent's
            // point; one within NEAR_BOUND of the incumbent also from the other relaxations'
            // optima (once per relaxation; the nodes split off one share its result).
            let near = incumbent + NEAR_BOUND * incumbent.abs().max(1e-12);
            let mut recheck: Vec<(RelaxKey, Vec<f64>, bool)> = Vec::new();
            for nd in &drop {
                if let (Some((lo, hi)), Some(x)) = (nd.from, &nd.at) {
                    let key = (nd.n, lo, hi);
                    if !rechecked.contains(&key) && !recheck.iter().any(|(k, _, _)| *k == key) {
                        recheck.push((key, x.clone(), nd.bound < near));
                    }
                }
            }
            let all: Vec<Vec<f64>> = incumbent_x.iter().chain(&optima).cloned().collect();
            let found: Vec<Recheck> = recheck
                .par_iter()
                .map(|&(key, ref x, close)| {
                    let (n, lo, hi) = key;
                    let others = if close { &all[..] } else { &all[..all.len().min(1)] };
                    let (better, work) = recheck_relaxation(spec, n, lo, hi, x, others);
                    Recheck { key, better, work }
                })
                .collect();
            for r in &found {
                rechecked.push(r.key);
                stats.work += r.work;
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
        if spec.stop.stopped() {
            leave_not_searched(spec, open, outcomes, index, progress);
            break;
        }
        open.sort_by(|a, b| a.bound.total_cmp(&b.bound).then(a.n.cmp(&b.n)).then(a.teeth[0].cmp(&b.teeth[0])));
        let wave = interleaved(open.drain(..open.len().min(WAVE)).collect());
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
                        if v < incumbent {
                            incumbent = v;
                            incumbent_x = Some(o.x.iter().copied().chain([f64::from(nd.teeth[0])]).collect());
                        }
                    }
                    let i = index(nd.n, nd.teeth[0]);
                    outcomes[i] = Some(*o);
                }
                Done::Relaxed(r) => {
                    stats.relaxations += 1;
                    stats.work += r.work;
                    optima.extend(r.x.clone());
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
        match &o.pruned {
            Some(why) => why.kind(),
            None if o.status == BranchStatus::Pruned => "pruned",
            None => "the model refuses every point the search tried (lift-off, buried wheel or pitch)",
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

/// A branch still open after pruning: its index, road wheels and teeth.
pub(super) type OpenBranch = (usize, u32, Option<u32>);

/// Prunes the branches a proof rules out: the outcomes so far, and the branches left open.
pub(super) fn prune_branches(
    spec: &OptSpec,
    branches: &[(u32, Option<u32>)],
    progress: &(dyn Fn() + Sync),
) -> (Vec<Option<BranchOutcome>>, Vec<OpenBranch>) {
    let mut outcomes: Vec<Option<BranchOutcome>> = vec![None; branches.len()];
    let mut open: Vec<OpenBranch> = Vec::new();
    for (i, &(n, z)) in branches.iter().enumerate() {
        match prune(spec, n, z) {
            Some((why, miss)) => {
                outcomes[i] = Some(BranchOutcome::pruned(n, z, why, miss));
                progress();
            }
            None => open.push((i, n, z)),
        }
    }
    (outcomes, open)
}

/// Decides every integer branch: pruned, then searched best-first or all (in branch order).
pub(super) fn decide_branches(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> (Vec<BranchOutcome>, IntegerSearch) {
    let branches = spec.branches();
    let (mut outcomes, open) = prune_branches(spec, &branches, progress);
    // Without continuous variables a branch is one model evaluation: enumerating them all is exact
    // and cheaper than any relaxation.
    let bounding = !spec.settings.exhaustive
        && !spec.variables.is_empty()
        && spec.sprocket_teeth.is_some_and(|r| r.upper > r.lower);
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
                let o = if spec.stop.stopped() {
                    BranchOutcome::skipped(n, z, BranchStatus::NotSearched, NOT_SEARCHED.into())
                } else {
                    solve_branch(spec, n, z)
                };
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

/// Searches one integer branch (multistart: swarm, simplex, several SQP starts). A branch that
/// a proof rules out is returned as [`BranchStatus::Pruned`].
pub fn solve_branch(spec: &OptSpec, n: u32, z: Option<u32>) -> BranchOutcome {
    if let Some((why, miss)) = prune(spec, n, z) {
        return BranchOutcome::pruned(n, z, why, miss);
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

/// The wave's nodes with the branches (a full search each) and the relaxations (a light one)
/// alternating, branches first: rayon splits a wave into halves, so alternating puts a share of
/// each kind on each half, and the two cores finish a wave together.
pub(super) fn interleaved(wave: Vec<Node>) -> Vec<Node> {
    let (mut leaves, mut relaxations): (Vec<Node>, Vec<Node>) = wave.into_iter().partition(|nd| nd.teeth.len() == 1);
    leaves.reverse();
    relaxations.reverse();
    let mut out = Vec::with_capacity(leaves.len() + relaxations.len());
    while let Some(nd) = leaves.pop().or_else(|| relaxations.pop()) {
        out.push(nd);
        if let Some(r) = relaxations.pop() {
            out.push(r);
        }
    }
    out
}
