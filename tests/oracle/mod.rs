//! An independent optimum of an optimisation problem, sharing no search code with the pipeline
//! (only the model and its scaled constraint rows, `Evaluator`): every integer branch whose
//! speed fluctuation 1 − cos(π/z) can keep its limits is enumerated; in each, an exhaustive grid
//! of 4 levels per continuous variable, and COBYLA (the `cobyla` crate, a translation of
//! NLopt's) from the best distinct feasible grid points. Used by tests/it/solve.rs and by
//! examples/robustness.rs (scripts/robustness.sh).

#![allow(dead_code)]

use std::sync::atomic::AtomicUsize;

use rayon::prelude::*;
use trackopt::opt::nlp::Evaluator;
use trackopt::opt::spec::{OptSpec, Sense};
use trackopt::opt::sqp::NlpProblem;

/// The oracle's optimum: objective (own units) and the branch holding it.
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    pub objective: f64,
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
}

const LEVELS: usize = 4;
const COBYLA_STARTS: usize = 4;

fn delta_ok(spec: &OptSpec, z: Option<u32>) -> bool {
    let Some(z) = z else { return true };
    let d = 1.0 - (std::f64::consts::PI / f64::from(z)).cos();
    spec.constraints
        .iter()
        .filter(|c| c.metric.name == "speed_fluctuation")
        .all(|c| c.lower.is_none_or(|l| d >= l * (1.0 - 1e-7)) && c.upper.is_none_or(|u| d <= u * (1.0 + 1e-7)))
}

/// (scaled minimised objective, largest row) at the unit-cube point u, `None` if refused.
fn at(ev: &Evaluator<'_>, spec: &OptSpec, u: &[f64]) -> Option<(f64, f64)> {
    let x: Vec<f64> =
        spec.variables.iter().zip(u).map(|(v, &ui)| v.lower + ui.clamp(0.0, 1.0) * (v.upper - v.lower)).collect();
    let mut g = vec![0.0; ev.num_constraints()];
    let f = ev.eval(&x, &mut g)?;
    Some((f, g.iter().copied().fold(f64::NEG_INFINITY, f64::max)))
}

fn objective(ev: &Evaluator<'_>, spec: &OptSpec, u: &[f64]) -> f64 {
    let x: Vec<f64> =
        spec.variables.iter().zip(u).map(|(v, &ui)| v.lower + ui.clamp(0.0, 1.0) * (v.upper - v.lower)).collect();
    ev.objective(&ev.design(&x), &ev.performance(&x).expect("evaluated before"))
}

/// The best feasible point of one branch: (objective in own units, scaled minimised value).
fn branch(spec: &OptSpec, n: u32, z: Option<u32>) -> Option<(f64, f64)> {
    let counter = AtomicUsize::new(0);
    let ev = Evaluator::new(spec, n, z, &counter);
    let k = spec.variables.len();
    let mut pts: Vec<(f64, Vec<f64>)> = Vec::new();
    for idx in 0..LEVELS.pow(k as u32) {
        let u: Vec<f64> =
            (0..k).map(|i| ((idx / LEVELS.pow(i as u32)) % LEVELS) as f64 / (LEVELS - 1) as f64).collect();
        if let Some((f, g)) = at(&ev, spec, &u) {
            if g <= 0.0 {
                pts.push((f, u));
            }
        }
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut starts: Vec<Vec<f64>> = Vec::new();
    for (_, u) in pts {
        if starts.len() >= COBYLA_STARTS {
            break;
        }
        // Distinct grid points: at least two levels apart in some variable.
        if starts.iter().all(|s| s.iter().zip(&u).any(|(a, b)| (a - b).abs() > 0.5)) {
            starts.push(u);
        }
    }
    let rows = ev.num_constraints();
    let mut best: Option<(f64, f64)> = None;
    for u0 in &starts {
        let f = |u: &[f64], _: &mut ()| at(&ev, spec, u).map_or(1e3, |r| r.0);
        let cons: Vec<Box<dyn cobyla::Func<()> + '_>> = (0..rows)
            .map(|j| {
                let ev = &ev;
                Box::new(move |u: &[f64], _: &mut ()| {
                    let x: Vec<f64> = spec
                        .variables
                        .iter()
                        .zip(u)
                        .map(|(v, &ui)| v.lower + ui.clamp(0.0, 1.0) * (v.upper - v.lower))
                        .collect();
                    let mut g = vec![0.0; rows];
                    ev.eval(&x, &mut g).map_or(-1e3, |_| -g[j])
                }) as Box<dyn cobyla::Func<()> + '_>
            })
            .collect();
        let cref: Vec<&dyn cobyla::Func<()>> = cons.iter().map(|c| c.as_ref()).collect();
        let stop = cobyla::StopTols { ftol_rel: 1e-14, ftol_abs: 1e-15, xtol_rel: 1e-12, ..Default::default() };
        let bounds = vec![(0.0, 1.0); k];
        let res = cobyla::minimize(f, u0, &bounds, &cref, (), 20_000, cobyla::RhoBeg::All(0.1), Some(stop));
        let x = match res {
            Ok((_, x, _)) => x,
            Err((_, x, _)) => x,
        };
        // Feasible within the pipeline's own tolerance on the scaled rows.
        for u in [x, u0.clone()] {
            if let Some((fv, g)) = at(&ev, spec, &u) {
                if g <= 1e-7 && best.is_none_or(|b| fv < b.1) {
                    best = Some((objective(&ev, spec, &u), fv));
                }
            }
        }
    }
    best
}

/// The oracle's optimum over every branch.
pub fn reference(spec: &OptSpec) -> Option<Reference> {
    let branches: Vec<(u32, Option<u32>)> = spec.branches().into_iter().filter(|&(_, z)| delta_ok(spec, z)).collect();
    let found: Vec<(u32, Option<u32>, f64)> =
        branches.par_iter().filter_map(|&(n, z)| branch(spec, n, z).map(|(obj, _)| (n, z, obj))).collect();
    let s = if spec.objective.sense == Sense::Maximize { 1.0 } else { -1.0 };
    found.into_iter().fold(None, |best: Option<Reference>, (n, z, obj)| match best {
        Some(b) if s * b.objective >= s * obj => Some(b),
        _ => Some(Reference { objective: obj, road_wheels: n, sprocket_teeth: z }),
    })
}

/// Relative shortfall of `value` from the reference (positive: short of it).
pub fn gap(spec: &OptSpec, value: f64, reference: f64) -> f64 {
    let s = if spec.objective.sense == Sense::Maximize { 1.0 } else { -1.0 };
    s * (reference - value) / reference.abs().max(1e-12)
}

/// The problem set: every file under tests/problems, plus the bundled sepang-max-te and
/// sepang-buildable.
pub fn problem_files(root: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(root.join("tests/problems"))
        .expect("tests/problems")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v.push(root.join("problems/sepang-max-te.json"));
    v.push(root.join("problems/sepang-buildable.json"));
    v
}
