//! The SQP's working state: the box scaling and evaluation count ([`Scaled`]), the iterate with
//! its finite-difference derivatives ([`Iterate`]), and the KKT measurement in scaled variables
//! ([`kkt_scaled`], the one KKT test both the solver and [`super::kkt_check`] use).

use nalgebra::{DMatrix, DVector};

use crate::fd;

use super::*;

/// Step (scaled) of the finite-difference Hessian of the Lagrangian.
pub(super) const HESSIAN_STEP: f64 = 1e-4;

/// Box scaling and evaluation bookkeeping.
pub(super) struct Scaled<'a, P: NlpProblem + ?Sized> {
    pub(super) problem: &'a P,
    pub(super) lower: &'a [f64],
    pub(super) upper: &'a [f64],
    /// Indices of the free variables.
    pub(super) free: Vec<usize>,
    /// Full-length point used as template (fixed variables already set).
    pub(super) x_full: Vec<f64>,
    pub(super) m: usize,
    pub(super) evaluations: usize,
}

impl<'a, P: NlpProblem + ?Sized> Scaled<'a, P> {
    pub(super) fn new(problem: &'a P, lower: &'a [f64], upper: &'a [f64]) -> Self {
        let n = problem.dim();
        assert_eq!(lower.len(), n, "sqp: lower has wrong length");
        assert_eq!(upper.len(), n, "sqp: upper has wrong length");
        for i in 0..n {
            assert!(
                lower[i].is_finite() && upper[i].is_finite() && lower[i] <= upper[i],
                "sqp: bounds of variable {i} must be finite with lower <= upper"
            );
        }
        let free = (0..n).filter(|&i| lower[i] < upper[i]).collect();
        Scaled { problem, lower, upper, free, x_full: lower.to_vec(), m: problem.num_constraints(), evaluations: 0 }
    }

    pub(super) fn width(&self, k: usize) -> f64 {
        let i = self.free[k];
        self.upper[i] - self.lower[i]
    }

    /// Original-space value of free variable `k` at scaled value `u`.
    pub(super) fn x_of(&self, k: usize, u: f64) -> f64 {
        let i = self.free[k];
        (self.lower[i] + u * (self.upper[i] - self.lower[i])).clamp(self.lower[i], self.upper[i])
    }

    pub(super) fn to_x(&self, u: &DVector<f64>) -> Vec<f64> {
        let mut x = self.x_full.clone();
        for (k, &uk) in u.iter().enumerate() {
            x[self.free[k]] = self.x_of(k, uk);
        }
        x
    }

    pub(super) fn to_u(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.free.len(),
            self.free.iter().map(|&i| ((x[i] - self.lower[i]) / (self.upper[i] - self.lower[i])).clamp(0.0, 1.0)),
        )
    }

    /// Evaluate at a full-length point; `None` if not evaluable or non-finite.
    pub(super) fn eval_x(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        self.evaluations += 1;
        let mut g = vec![0.0; self.m];
        let f = self.problem.eval(x, &mut g)?;
        if f.is_finite() && g.iter().all(|v| v.is_finite()) {
            Some((f, g))
        } else {
            None
        }
    }

    pub(super) fn eval_u(&mut self, u: &DVector<f64>) -> Option<(f64, DVector<f64>)> {
        let x = self.to_x(u);
        self.eval_x(&x).map(|(f, g)| (f, DVector::from_vec(g)))
    }

    /// Evaluate with free variable `k` moved by `du` (scaled) from `x`;
    /// returns the actual scaled offset and the values. `None` when the
    /// moved point leaves the box or cannot be evaluated.
    pub(super) fn probe(&mut self, x: &mut [f64], k: usize, u: f64, du: f64) -> Option<(f64, f64, Vec<f64>)> {
        let target = u + du;
        if !(0.0..=1.0).contains(&target) {
            return None;
        }
        let i = self.free[k];
        let xi = x[i];
        let xt = self.x_of(k, target);
        let offset = (xt - xi) / self.width(k);
        if offset == 0.0 {
            return None;
        }
        x[i] = xt;
        let r = self.eval_x(x);
        x[i] = xi;
        r.map(|(f, g)| (offset, f, g))
    }

    /// Finite-difference gradient of f and Jacobian of g (rows j, scaled
    /// columns) at `u`, where `f0`, `g0` are the values at `u`: central
    /// differences where both sides are in the box and evaluable, otherwise
    /// the second-order one-sided formula on the available side (first
    /// order if only one extra point works), zero if no side works.
    /// Also returns the diagonal second derivatives `∂²f/∂u_k²` and
    /// `∂²g_j/∂u_k²` where the three points allow a reliable estimate (NaN
    /// elsewhere); they scale and safeguard the quasi-Newton matrix.
    pub(super) fn gradients(&mut self, u: &DVector<f64>, f0: f64, g0: &DVector<f64>, h: f64) -> Derivs {
        let nf = u.len();
        let mut out = Derivs::zero(nf, self.m);
        let mut x = self.to_x(u);
        // f and g together: component 0 is f, component 1 + j is g_j.
        let v0: Vec<f64> = std::iter::once(f0).chain(g0.iter().copied()).collect();
        for (k, &uk) in u.iter().enumerate() {
            let probe = |du: f64| {
                self.probe(&mut x, k, uk, du)
                    .map(|(offset, f, g)| fd::Point { offset, values: std::iter::once(f).chain(g).collect() })
            };
            let Some(s) = fd::stencil(h, |_| true, probe) else { continue };
            let d = s.derivative(&v0, h, fd::Formula::Offsets).expect("offset weights need no far point");
            out.grad[k] = d[0];
            out.jac.column_mut(k).copy_from_slice(&d[1..]);
            if let Some(c) = s.curvature(&v0) {
                out.curv_f[k] = c[0];
                out.curv_g.column_mut(k).copy_from_slice(&c[1..]);
            }
        }
        out
    }

    /// Finite-difference Hessian of the Lagrangian at the iterate `it` with multipliers `lambda`
    /// (scaled variables): second differences of L = f + Σ λ_j g_j over steps of `hh`,
    /// `(L(u + a_i + a_j) − L(u + a_i) − L(u + a_j) + L(u)) / (a_i a_j)` with `a_k = ±hh e_k`
    /// (backward where the forward point would leave the box), n(n+3)/2 evaluations. `None` when
    /// a point cannot be evaluated.
    pub(super) fn lagrangian_hessian(&mut self, it: &Iterate, lambda: &DVector<f64>, hh: f64) -> Option<DMatrix<f64>> {
        let nf = it.u.len();
        let lag = |f: f64, g: &DVector<f64>| f + lambda.dot(g);
        let l0 = lag(it.f, &it.g);
        let step = it.u.map(|u| if u + 2.0 * hh <= 1.0 { hh } else { -hh });
        let mut single = DVector::zeros(nf);
        for k in 0..nf {
            let mut u = it.u.clone();
            u[k] += step[k];
            let (f, g) = self.eval_u(&u)?;
            single[k] = lag(f, &g);
        }
        let mut hess = DMatrix::zeros(nf, nf);
        for i in 0..nf {
            for j in 0..=i {
                let mut u = it.u.clone();
                u[i] += step[i];
                u[j] += step[j];
                let (f, g) = self.eval_u(&u)?;
                let v = if i == j {
                    // u + 2a_i: (L(u + 2a) − 2L(u + a) + L(u)) / a².
                    (lag(f, &g) - 2.0 * single[i] + l0) / (step[i] * step[i])
                } else {
                    (lag(f, &g) - single[i] - single[j] + l0) / (step[i] * step[j])
                };
                hess[(i, j)] = v;
                hess[(j, i)] = v;
            }
        }
        hess.iter().all(|v| v.is_finite()).then_some(hess)
    }
}

/// The positive semidefinite part of a symmetric matrix: eigenvalues below a floor of 1e-8 of
/// the largest magnitude (and 1e-12) are raised to it, so every QP stays convex while a direction
/// of zero or negative curvature is left to the trust region.
pub(super) fn psd_part(hess: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let eig = nalgebra::SymmetricEigen::new(hess);
    let top = eig.eigenvalues.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if !top.is_finite() {
        return None;
    }
    let floor = (1e-8 * top).max(1e-12);
    let clipped = eig.eigenvalues.map(|v| v.max(floor));
    let b = &eig.eigenvectors * DMatrix::from_diagonal(&clipped) * eig.eigenvectors.transpose();
    Some((&b + b.transpose()) * 0.5)
}

/// Finite-difference derivatives at a point (scaled variables): the gradient of f, the Jacobian
/// of g (row j is ∇g_jᵀ) and the diagonal second derivatives of f and of each g_j (row j).
pub(super) struct Derivs {
    pub(super) grad: DVector<f64>,
    pub(super) jac: DMatrix<f64>,
    pub(super) curv_f: DVector<f64>,
    pub(super) curv_g: DMatrix<f64>,
}

impl Derivs {
    /// `nf` variables and `m` constraints: zero first derivatives, unknown (NaN) curvatures.
    pub(super) fn zero(nf: usize, m: usize) -> Derivs {
        Derivs {
            grad: DVector::zeros(nf),
            jac: DMatrix::zeros(m, nf),
            curv_f: DVector::from_element(nf, f64::NAN),
            curv_g: DMatrix::from_element(m, nf, f64::NAN),
        }
    }
}

/// An evaluated iterate with derivatives (scaled variables).
#[derive(Clone)]
pub(super) struct Iterate {
    pub(super) u: DVector<f64>,
    pub(super) f: f64,
    pub(super) g: DVector<f64>,
    pub(super) grad: DVector<f64>,
    /// Jacobian of g, `m × nf` (row j is ∇g_jᵀ).
    pub(super) jac: DMatrix<f64>,
    pub(super) curv_f: DVector<f64>,
    pub(super) curv_g: DMatrix<f64>,
}

impl Iterate {
    pub(super) fn new(u: DVector<f64>, f: f64, g: DVector<f64>, d: Derivs) -> Self {
        Iterate { u, f, g, grad: d.grad, jac: d.jac, curv_f: d.curv_f, curv_g: d.curv_g }
    }

    /// Diagonal of the Lagrangian Hessian from the finite differences (NaN
    /// where a needed term is unavailable; constraints with `λ_j = 0` do not count).
    pub(super) fn lagrangian_curvature(&self, lambda: &DVector<f64>) -> DVector<f64> {
        let mut c = self.curv_f.clone();
        for (j, &l) in lambda.iter().enumerate() {
            if l > 0.0 {
                c += l * self.curv_g.row(j).transpose();
            }
        }
        c
    }

    /// The linearised constraints `g + J d` after step `d`.
    pub(super) fn linearised(&self, d: &DVector<f64>) -> DVector<f64> {
        &self.g + &self.jac * d
    }
}

/// Σ_j max(0, g_j).
pub(super) fn violation(g: &DVector<f64>) -> f64 {
    g.iter().map(|v| v.max(0.0)).sum()
}

/// Gradient of the Lagrangian `∇f + Jᵀλ` (scaled variables).
pub(super) fn lagrangian_gradient(it: &Iterate, lambda: &DVector<f64>) -> DVector<f64> {
    &it.grad + it.jac.tr_mul(lambda)
}

/// KKT measurement in scaled variables, with the scaled bound multipliers μ_l, μ_u.
pub(super) struct KktScaled {
    pub(super) residual: f64,
    pub(super) stationarity: f64,
    pub(super) infeasibility: f64,
    pub(super) complementarity: f64,
    pub(super) mu_lower: DVector<f64>,
    pub(super) mu_upper: DVector<f64>,
}

pub(super) fn kkt_scaled(it: &Iterate, lambda: &DVector<f64>, active_tol: f64) -> KktScaled {
    let r = lagrangian_gradient(it, lambda);
    let nf = r.len();
    let mut mu_lower = DVector::zeros(nf);
    let mut mu_upper = DVector::zeros(nf);
    let mut stat: f64 = 0.0;
    let mut comp: f64 = 0.0;
    for k in 0..nf {
        let u = it.u[k];
        if u <= active_tol && r[k] > 0.0 {
            mu_lower[k] = r[k];
            comp = comp.max(r[k] * u);
        } else if u >= 1.0 - active_tol && r[k] < 0.0 {
            mu_upper[k] = -r[k];
            comp = comp.max(-r[k] * (1.0 - u));
        } else {
            stat = stat.max(r[k].abs());
        }
    }
    comp = comp.max(it.g.component_mul(lambda).amax());
    let infeas = it.g.iter().fold(0.0f64, |m, v| m.max(*v));
    KktScaled {
        residual: stat.max(infeas).max(comp),
        stationarity: stat,
        infeasibility: infeas,
        complementarity: comp,
        mu_lower,
        mu_upper,
    }
}

/// The finite-difference step actually used (NaN or out-of-range settings
/// fall back to the default or are clamped to `[1e-12, 0.1]`).
pub(super) fn fd_step(config: &SqpConfig) -> f64 {
    fd::relative_step(config.fd_relative_step, SqpConfig::default().fd_relative_step)
}

/// Rounding floor of the stationarity measure: central differences of an
/// objective of size |f| carry an error of about ε|f|/h (scaled units).
pub(super) fn noise_floor(f: f64, h: f64) -> f64 {
    fd::noise_floor(f, h)
}

/// Bound multipliers of the free variables (scaled) in original units, zero for the fixed ones.
pub(super) fn bound_multipliers<P: NlpProblem + ?Sized>(sc: &Scaled<'_, P>, kkt: &KktScaled) -> (Vec<f64>, Vec<f64>) {
    let n = sc.problem.dim();
    let mut lo = vec![0.0; n];
    let mut up = vec![0.0; n];
    for (k, &i) in sc.free.iter().enumerate() {
        let w = sc.width(k);
        lo[i] = kkt.mu_lower[k] / w;
        up[i] = kkt.mu_upper[k] / w;
    }
    (lo, up)
}

pub(super) fn build_result<P: NlpProblem + ?Sized>(
    sc: &Scaled<'_, P>,
    it: &Iterate,
    lambda: &DVector<f64>,
    config: &SqpConfig,
    counts: (usize, usize),
    status: SqpStatus,
) -> SqpResult {
    let lam = lambda.map(|l| if l < config.active_tolerance { 0.0 } else { l });
    let kkt = kkt_scaled(it, &lam, config.active_tolerance);
    let (lo, up) = bound_multipliers(sc, &kkt);
    SqpResult {
        x: sc.to_x(&it.u),
        f: it.f,
        g: it.g.iter().copied().collect(),
        multipliers: lam.iter().copied().collect(),
        lower_bound_multipliers: lo,
        upper_bound_multipliers: up,
        kkt_residual: kkt.residual,
        kkt_noise_floor: noise_floor(it.f, fd_step(config)),
        iterations: counts.0,
        qp_solves: counts.1,
        evaluations: sc.evaluations,
        status,
    }
}
