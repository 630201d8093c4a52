//! Shadow prices: the SQP's multipliers of the active limits and bounds at the optimum, each
//! checked by re-solving with the limit moved (`constraint_reports`, `variable_reports`).

use super::multistart::*;
use super::nlp::*;
use super::solution::*;
use super::spec::OptSpec;
use super::sqp::{self, SqpStatus};
use crate::model::{Bound, Performance};
use crate::tol::FEASIBILITY_TOL;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Scaled multiplier above which an (equality-tight) constraint counts as active.
pub(super) const ACTIVE_MULTIPLIER: f64 = 1e-7;

/// A shadow-price re-solve that ends short of convergence still counts within this factor of the
/// KKT tolerance ([`settled`]).
pub(super) const SETTLED_KKT: f64 = 100.0;
/// Constraint reports at x with shadow prices, each checked by a re-solve (with what the re-solves cost).
pub(super) fn constraint_reports(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    performance: &Performance,
    priced: Option<&sqp::SqpResult>,
) -> (Vec<ConstraintReport>, Work) {
    let mut work = Work::default();
    let mut constraints = Vec::new();
    for (k, c) in spec.constraints.iter().enumerate() {
        let value = (c.metric.get)(performance);
        let margin = [c.lower.map(|l| value - l), c.upper.map(|u| u - value)]
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min);
        let mut rep = ConstraintReport {
            name: c.metric.id,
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
                    let (fp, fm, w) = resolve_moved(spec, ev, x, j, step);
                    work += w;
                    if let (Some(fp), Some(fm)) = (fp, fm) {
                        rep.resolve_multiplier = Some((fp - fm) / (2.0 * step));
                        rep.resolve_step = Some(step);
                    }
                }
            }
        }
        constraints.push(rep);
    }
    (constraints, work)
}

/// Variable reports at x, with bound multipliers from `priced` (a feasible SQP end point).
pub(super) fn variable_reports(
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
                Some(Bound::Lower)
            } else if v.upper - x <= tol {
                Some(Bound::Upper)
            } else {
                None
            };
            // ∂f_min*/∂lower = +μ_l, ∂f_min*/∂upper = −μ_u; objective = sign·fscale·f_min.
            let multiplier = match (priced, at_bound) {
                (Some(r), Some(Bound::Lower)) => ev.sign * ev.fscale * r.lower_bound_multipliers[i],
                (Some(r), Some(Bound::Upper)) => -ev.sign * ev.fscale * r.upper_bound_multipliers[i],
                _ => 0.0,
            };
            VariableReport { name: v.field.name, value: x, lower: v.lower, upper: v.upper, at_bound, multiplier }
        })
        .collect()
}

/// Whether an SQP re-solve's objective can be used: the run converged, or it ran out of
/// iterations or radius within [`SETTLED_KKT`] times the KKT tolerance. On a degenerate optimum
/// (a valley of designs with nearly the same objective, as in `sepang-min-footprint`, whose
/// footprint 2BL is held by the pressure limit W/(2BL)) the SQP can creep along the valley with
/// the residual just above the tolerance for its whole budget, while the objective no longer
/// moves by anything the shadow price's central difference could see.
pub(super) fn settled(r: &sqp::SqpResult, kkt_tolerance: f64) -> bool {
    match r.status {
        SqpStatus::Converged => true,
        SqpStatus::MaxIterations | SqpStatus::SmallTrustRegion => r.kkt_residual <= SETTLED_KKT * kkt_tolerance,
        _ => false,
    }
}

/// Re-solves the branch with row j's limit moved by ±step (SQP from the optimum); returns the
/// optimal objectives (+, −) and what the re-solves cost (a re-solve counts when [`settled`]).
pub(super) fn resolve_moved(
    spec: &OptSpec,
    ev: &Evaluator<'_>,
    x: &[f64],
    j: usize,
    step: f64,
) -> (Option<f64>, Option<f64>, Work) {
    // The two re-solves are independent and deterministic: run side by side.
    let one = |s: f64| -> (Option<f64>, Work) {
        let counter = AtomicUsize::new(0);
        let mut moved = ev.clone();
        moved.counter = &counter;
        moved.rows[j].limit += s;
        let r = sqp::minimize(&moved, x, &moved.lower, &moved.upper, &sqp_config(spec));
        let feasible = r.g.iter().all(|&g| g <= FEASIBILITY_TOL);
        let value = if settled(&r, spec.settings.kkt_tolerance) && feasible {
            moved.performance(&r.x).map(|p| moved.objective(&moved.design(&r.x), &p))
        } else {
            None
        };
        (value, Work { evaluations: counter.load(Ordering::Relaxed), qp_solves: r.qp_solves })
    };
    let ((fp, wp), (fm, wm)) = rayon::join(|| one(step), || one(-step));
    let mut work = wp;
    work += wm;
    (fp, fm, work)
}
