//! The pieces of an SQP iteration: the start (Hessian, radius, penalty), the trial step with its
//! second-order correction and merit test, the penalty update, and the quasi-Newton update.

use nalgebra::{DMatrix, DVector};

use super::qp::*;
use super::scaled::*;
use super::*;

/// Powell-damped BFGS update of the symmetric `b` (Nocedal & Wright Procedure 18.2). Returns
/// false if skipped.
pub(super) fn damped_bfgs(b: &mut DMatrix<f64>, s: &DVector<f64>, y: &DVector<f64>) -> bool {
    let bs = &*b * s;
    let sbs = s.dot(&bs);
    let sy = s.dot(y);
    if sbs.is_nan() || sbs <= 1e-300 || !sy.is_finite() {
        return false;
    }
    let theta = if sy >= 0.2 * sbs { 1.0 } else { 0.8 * sbs / (sbs - sy) };
    let r = theta * y + (1.0 - theta) * &bs;
    let sr = s.dot(&r);
    if sr.is_nan() || sr <= 0.0 {
        return false;
    }
    // B + r rᵀ/sᵀr − Bs (Bs)ᵀ/sᵀBs, kept exactly symmetric.
    *b += &r * r.transpose() / sr - &bs * bs.transpose() / sbs;
    *b = (&*b + b.transpose()) * 0.5;
    b.iter().all(|v| v.is_finite())
}

/// Where a diagonal entry of `B` exceeds 10× the finite-difference
/// curvature of the Lagrangian (floored at 1e-3 of the largest), scale that
/// row and column down to it (a diagonal congruence: B stays positive
/// definite). Damped BFGS lowers overestimated curvature only slowly.
pub(super) fn diagonal_safeguard(b: &mut DMatrix<f64>, diag: &DVector<f64>) {
    let dmax = diag.iter().filter(|c| c.is_finite()).fold(0.0f64, |a, c| a.max(c.abs()));
    if dmax <= 0.0 {
        return;
    }
    let scale = DVector::from_fn(diag.len(), |k, _| {
        let c = diag[k];
        let bkk = b[(k, k)];
        if c.is_finite() && bkk > 0.0 {
            let cap = 10.0 * c.abs().max(1e-3 * dmax);
            if bkk > cap {
                return (cap / bkk).sqrt();
            }
        }
        1.0
    });
    // B ← S B S with S = diag(scale), entrywise b_ij s_i s_j.
    b.component_mul_assign(&(&scale * scale.transpose()));
}

/// A trial point that passed the ratio test.
pub(super) struct Candidate {
    pub(super) u: DVector<f64>,
    pub(super) f: f64,
    pub(super) g: DVector<f64>,
    pub(super) ratio: f64,
    /// ∞-norm of the step that led to it (scaled).
    pub(super) step: f64,
}

/// A converged point may still break a limit by a little (the last step's linearisation is met,
/// the curved constraint only to second order). The minimum-norm correction of the free
/// variables that zeroes the active constraints' values ([`least_squares_correction`] with a
/// zero step) moves it back; the corrected point replaces it when it breaks the limits by less
/// and still meets the KKT test with the same multipliers (one evaluation and one gradient).
pub(super) fn restore_feasibility<P: NlpProblem + ?Sized>(
    sc: &mut Scaled<'_, P>,
    it: &Iterate,
    lambda: &DVector<f64>,
    config: &SqpConfig,
    h: f64,
) -> Option<Iterate> {
    let zero = DVector::zeros(it.u.len());
    let c = least_squares_correction(it, &zero, &it.g, lambda, config.active_tolerance)?;
    let u = c.zip_map(&it.u, |ci, ui| (ui + ci).clamp(0.0, 1.0));
    let (f, g) = sc.eval_u(&u)?;
    if violation(&g) >= violation(&it.g) {
        return None;
    }
    let derivs = sc.gradients(&u, f, &g, h);
    let restored = Iterate::new(u, f, g, derivs);
    let kkt = kkt_scaled(&restored, lambda, config.active_tolerance);
    let met = kkt.stationarity < config.kkt_tolerance.max(noise_floor(restored.f, h))
        && kkt.infeasibility < config.kkt_tolerance
        && kkt.complementarity < config.kkt_tolerance;
    met.then_some(restored)
}

/// The result of a start the model cannot evaluate.
pub(super) fn not_evaluable<P: NlpProblem + ?Sized>(
    sc: &Scaled<'_, P>,
    u0: DVector<f64>,
    config: &SqpConfig,
) -> SqpResult {
    let (nf, m) = (u0.len(), sc.m);
    let it = Iterate::new(u0, f64::NAN, DVector::from_element(m, f64::NAN), Derivs::zero(nf, m));
    let mut r = build_result(sc, &it, &DVector::zeros(m), config, (0, 0), SqpStatus::NotEvaluable);
    r.kkt_residual = f64::INFINITY;
    r
}

/// Initial B: the reliable finite-difference curvatures of f (absolute
/// values, floored at 1e-3 of the largest); identity if there are none, and
/// then B is rescaled to (yᵀy/sᵀy) I before the first update. Returns B and
/// whether it is already scaled.
pub(super) fn initial_hessian(curv0: &DVector<f64>) -> (DMatrix<f64>, bool) {
    let cmax = curv0.iter().filter(|c| c.is_finite()).fold(0.0f64, |a, c| a.max(c.abs()));
    let b_scaled = cmax > 0.0;
    let diag = if b_scaled {
        curv0.map(|c| if c.is_finite() { c.abs().max(1e-3 * cmax) } else { cmax })
    } else {
        curv0.map(|_| 1.0)
    };
    (DMatrix::from_diagonal(&diag), b_scaled)
}

/// The first trust radius: the setting (at most 1, default if not positive), at least twice the
/// smallest radius.
pub(super) fn initial_radius(config: &SqpConfig, min_radius: f64) -> f64 {
    if config.initial_radius.is_finite() && config.initial_radius > 0.0 {
        config.initial_radius.min(1.0)
    } else {
        SqpConfig::default().initial_radius
    }
    .max(2.0 * min_radius)
    .max(1e-12)
}

/// The first penalty ρ: ten times the objective's gradient over the largest constraint gradient,
/// in `[1, 1e8]`.
pub(super) fn initial_penalty(it: &Iterate) -> f64 {
    let gmax = it.jac.amax();
    if gmax > 0.0 {
        (10.0 * it.grad.amax() / gmax).clamp(1.0, 1e8)
    } else {
        1.0
    }
}

/// The ℓ1 merit φ = f + ρ·violation at the current point, the reduction the QP model predicts for
/// step `d`, the linearised violation after it and the rounding level of merit differences.
pub(super) struct Merit {
    pub(super) phi0: f64,
    pub(super) pred: f64,
    pub(super) lin_viol: f64,
    pub(super) noise: f64,
    pub(super) rho: f64,
}

impl Merit {
    pub(super) fn new(it: &Iterate, b: &DMatrix<f64>, d: &DVector<f64>, rho: f64) -> Merit {
        // Predicted and actual merit reduction.
        let viol0 = violation(&it.g);
        let phi0 = it.f + rho * viol0;
        let lin_viol = linear_violation(it, d);
        let model = it.grad.dot(d) + 0.5 * d.dot(&(b * d)) + rho * lin_viol;
        let pred = rho * viol0 - model;
        // Rounding level of merit differences: below it the ratio test is
        // meaningless and a step is accepted unless it visibly increases φ.
        // Each value is taken to carry rounding of the order of ε times its
        // own size plus its variation over the box (‖∇‖₁ in scaled units),
        // a proxy for the size of the terms it is summed from.
        let f_scale = it.f.abs() + it.grad.lp_norm(1);
        let g_scale: f64 = it.g.iter().zip(it.jac.row_iter()).map(|(gj, row)| gj.abs() + row.lp_norm(1)).sum();
        let noise = 20.0 * f64::EPSILON * (1.0 + f_scale + rho * g_scale);
        Merit { phi0, pred, lin_viol, noise, rho }
    }

    /// Actual over predicted reduction for a trial point of objective `f` and constraints `g`.
    pub(super) fn ratio(&self, f: f64, g: &DVector<f64>) -> f64 {
        let ared = self.phi0 - (f + self.rho * violation(g));
        if self.pred > self.noise {
            ared / self.pred
        } else if ared >= -self.noise {
            // Model predicts (almost) nothing; accept a step that does not
            // increase the merit beyond rounding.
            1.0
        } else {
            -1.0
        }
    }
}

/// Evaluates the trial point `u_trial` = u + d (clamped) and, where it helps, its second-order
/// correction; the accepted candidate if its ratio reaches η = 1e-3.
pub(super) fn trial_step<P: NlpProblem + ?Sized>(
    sc: &mut Scaled<'_, P>,
    it: &Iterate,
    d: &DVector<f64>,
    u_trial: DVector<f64>,
    lambda: &DVector<f64>,
    merit: &Merit,
    config: &SqpConfig,
) -> Option<Candidate> {
    let eta = 1e-3;
    let (ft, gt) = sc.eval_u(&u_trial)?;
    let ratio = merit.ratio(ft, &gt);
    // Second-order correction when the step is not clearly good and
    // constraint curvature made the violation larger than the
    // linearisation predicted: re-linearise at the trial point
    // (least-squares, no QP) and keep whichever point is better.
    let soc = if config.second_order_correction
        && sc.m > 0
        && ratio < 0.75
        && violation(&gt) > merit.lin_viol + merit.noise
    {
        least_squares_correction(it, d, &gt, lambda, config.active_tolerance).and_then(|sd| {
            let u_soc = (&it.u + &sd).map(|v| v.clamp(0.0, 1.0));
            let (fs, gs) = sc.eval_u(&u_soc)?;
            let ratio_s = merit.ratio(fs, &gs);
            Some(Candidate { u: u_soc, f: fs, g: gs, ratio: ratio_s, step: sd.amax() })
        })
    } else {
        None
    };
    match soc {
        Some(c) if c.ratio >= eta && c.ratio > ratio => Some(c),
        _ if ratio >= eta => Some(Candidate { u: u_trial, f: ft, g: gt, ratio, step: d.amax() }),
        _ => None,
    }
}

/// The penalty for the next iteration (ρ > max λ, with margin, within `(rho_min, rho_max)`) and
/// whether the step left a linearised constraint violated at a multiplier near ρ (elastic).
pub(super) fn updated_penalty(
    it: &Iterate,
    d: &DVector<f64>,
    lambda: &DVector<f64>,
    rho: f64,
    (rho_min, rho_max): (f64, f64),
) -> (f64, bool) {
    let lam_max = lambda.iter().fold(0.0f64, |a, &l| a.max(l));
    let lin = it.linearised(d);
    let elastic = (0..lambda.len()).any(|j| lin[j] > 1e-9 * (1.0 + it.g[j].abs()) && lambda[j] >= 0.99 * rho);
    let rho = if elastic {
        (10.0 * rho).min(rho_max)
    } else if lam_max > 0.5 * rho {
        (2.0 * lam_max).min(rho_max)
    } else {
        // Powell's (1978) rule: let ρ relax towards 2‖λ‖∞ gradually, so a
        // large early estimate does not amplify rounding in the merit.
        (0.5 * (rho + 2.0 * lam_max)).max(rho_min)
    };
    (rho, elastic)
}

/// The quasi-Newton update from `it` to `new_it`: a first scaling of B to (yᵀy/sᵀy) I if it is
/// not scaled yet, the damped BFGS update unless y is at finite-difference noise level, then the
/// diagonal safeguard.
pub(super) fn update_hessian(
    b: &mut DMatrix<f64>,
    b_scaled: &mut bool,
    it: &Iterate,
    new_it: &Iterate,
    lambda: &DVector<f64>,
    h: f64,
) {
    let nf = it.u.len();
    let s = &new_it.u - &it.u;
    let y = lagrangian_gradient(new_it, lambda) - lagrangian_gradient(it, lambda);
    let sy = s.dot(&y);
    // Skip the update when y is at the level of finite-difference
    // noise (tiny steps near convergence).
    let lam_g = lambda.dot(&it.g.abs());
    let y_noise = 1e2 * f64::EPSILON * (1.0 + it.f.abs() + lam_g) / h;
    let informative = y.amax() > y_noise;
    if informative && !*b_scaled && sy > 0.0 {
        let scale = y.norm_squared() / sy;
        if scale.is_finite() && scale > 0.0 {
            *b = DMatrix::from_diagonal_element(nf, nf, scale);
            *b_scaled = true;
        }
    }
    let backup = b.clone();
    if informative && !damped_bfgs(b, &s, &y) {
        *b = backup;
    }
    diagonal_safeguard(b, &new_it.lagrangian_curvature(lambda));
}
