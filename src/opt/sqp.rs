//! Trust-region sequential quadratic programming (SQP) for small smooth NLPs.
//!
//! Solves
//!
//! ```text
//!     minimise f(x)   subject to   g_j(x) <= 0   (j < m),   lower <= x <= upper
//! ```
//!
//! for a handful of variables (3–10) and constraints, where `f` and `g` are
//! only available as a black box ([`NlpProblem::eval`]) that may fail in parts
//! of the box. Each QP subproblem is solved with the Clarabel interior-point
//! solver; the dense algebra (the Hessian and its eigen-decomposition, the
//! Jacobian, the least-squares correction) is nalgebra's.
//!
//! # Algorithm
//!
//! * **Scaling.** Every free variable is mapped to `u = (x - lower) / (upper - lower)`
//!   in `[0, 1]`; a variable with `lower == upper` is fixed and left out of the
//!   QP. Trust radii, finite-difference steps, the quasi-Newton matrix and the
//!   stationarity part of the KKT residual are all in these scaled units.
//! * **Gradients** of `f` and every `g_j` come from central differences with
//!   step `h = fd_relative_step` (scaled, i.e. `h·(upper-lower)` in `x`); at a
//!   bound, or where one side cannot be evaluated, the second-order one-sided
//!   formula (points `h`, `2h`) is used instead. Every call of `eval` is
//!   counted in [`SqpResult::evaluations`]; a gradient costs `2n` calls.
//! * **QP subproblem** (Fletcher's Sℓ1QP with elastic slacks `t`, so it is
//!   always feasible), in the step `d` from the current scaled point `u`:
//!
//!   ```text
//!   min_{d,t}  ½ dᵀBd + ∇fᵀd + ρ Σ_j t_j
//!   s.t.       g_j + ∇g_jᵀd <= t_j,   t_j >= 0,
//!              max(-Δ, -u_i) <= d_i <= min(Δ, 1 - u_i)
//!   ```
//!
//!   All rows go into one Clarabel `NonnegativeConeT`; the row duals of the
//!   linearised constraints are the new multiplier estimates `λ`. The QP is
//!   posed in `d/Δ` so that its data stay O(1) for any radius (Clarabel's
//!   absolute gap tolerance would otherwise end tiny-radius QPs early), and
//!   constraints that cannot become active within the radius are left out.
//!   At a feasible point, or one within 10⁻³ (scaled) of it, the QP without
//!   the slacks is solved first: when it is feasible and all its multipliers
//!   are below `ρ`, its solution with `t = 0` meets the KKT conditions of the
//!   elastic QP (the multiplier of `t_j >= 0` is `ρ - λ_j >= 0`), so it is
//!   that QP's solution, had from a QP a third smaller; otherwise the
//!   elastic QP is solved as well. (Further outside, the linearisation is
//!   mostly not met inside the radius, and trying costs a wasted solve.)
//! * **Step acceptance** by the ℓ1 merit `φ(x) = f(x) + ρ Σ_j max(0, g_j(x))`:
//!   the ratio of actual to predicted reduction (the prediction uses the QP
//!   model with the same `ρ`) decides acceptance (ratio ≥ 10⁻³) and the radius
//!   (halved to `½ min(Δ, ‖d‖∞)` below 0.25, doubled above 0.75 when the step
//!   reached the radius). Below the rounding level of `φ` the ratio is
//!   meaningless; such a step is accepted unless it visibly increases `φ`.
//!   When the ratio is below 0.75 and the constraint violation grew beyond
//!   the linearised one (curvature; the Maratos effect), a second-order
//!   correction is tried: the minimum-norm change of the step that zeroes
//!   the linearisation, at the trial point, of the constraints active in the
//!   QP or violated there (no extra QP, one extra evaluation); the better of
//!   the two points is kept. A point that cannot be evaluated is a rejected
//!   step (the radius shrinks), never a panic.
//! * **Penalty.** `ρ` starts at `max(1, 10‖∇f‖∞ / max_j ‖∇g_j‖∞)` and after
//!   each QP is multiplied by 10 when an elastic slack is active with
//!   `λ_j = ρ`, raised to `2‖λ‖∞` when below it, and otherwise relaxed
//!   towards `2‖λ‖∞` by Powell's (1978) rule `ρ ← (ρ + 2‖λ‖∞)/2` (never below
//!   10⁻³ of its start, nor above 10⁴ times it), so `ρ >= 2‖λ‖∞ > ‖λ‖∞`
//!   (exactness of the ℓ1 penalty) without a large early value amplifying
//!   rounding in `φ`.
//! * **Hessian.** `B` is the positive semidefinite part of a finite-difference
//!   Hessian of the *Lagrangian* `L = f + Σ λ_j g_j` at the current point,
//!   with the newest QP multipliers (constraint curvature matters: without it
//!   SQP stalls on curved constraints with a wrong multiplier). Second
//!   differences of `L` over scaled steps of 10⁻⁴ (backward where the
//!   forward point would leave the box) cost `n(n+3)/2` evaluations, far
//!   less than one QP; the symmetric eigen-decomposition (nalgebra) raises
//!   eigenvalues below 10⁻⁸ of the largest to that floor, so every QP is
//!   convex and a direction of zero or negative curvature is left to the
//!   trust region. This is what makes the method converge in a few
//!   iterations: a quasi-Newton matrix started from a scaled identity
//!   needed one iteration per factor of 5 of overestimated curvature along a
//!   nearly flat direction (Powell's damping). Where a point of the
//!   difference cannot be evaluated, `B` falls back to a damped BFGS update:
//!   after an accepted step `s`, `y = ∇L(u+s, λ⁺) - ∇L(u, λ⁺)`, and Powell's
//!   damping replaces `y` by `θy + (1-θ)Bs` so that `sᵀy >= 0.2 sᵀBs`
//!   (updates whose `y` is at finite-difference noise level are skipped;
//!   a diagonal entry more than 10× the finite-difference curvature of `L`
//!   is scaled down to it).
//! * **Stopping.** At the current point and with the multipliers of the QP
//!   just solved there, the KKT residual ([`SqpResult::kkt_residual`]) is
//!   the max of stationarity (projected for bounds, in scaled variables),
//!   primal infeasibility and complementarity. The run stops with
//!   [`SqpStatus::Converged`] when infeasibility and complementarity are below
//!   `kkt_tolerance` and stationarity is below `kkt_tolerance` or below the
//!   finite-difference rounding floor [`SqpResult::kkt_noise_floor`]
//!   (`2ε(1+|f|)/h`, which only matters for large `|f|`); with
//!   [`SqpStatus::SmallTrustRegion`] when `Δ < min_radius`; with
//!   [`SqpStatus::MaxIterations`] after `max_iterations` QP iterations; with
//!   [`SqpStatus::Stopped`] when the caller's test of [`minimize_until`]
//!   holds at an accepted point (the multistart stops a start that has come
//!   back to a point another start converged to). A QP
//!   that Clarabel does not solve (any status but `Solved`/`AlmostSolved`,
//!   or non-finite output) is retried once with looser tolerances, then the
//!   radius is cut to a quarter (and `B` reset to a scaled identity from the
//!   second failure on); four failures in a row end the run with
//!   [`SqpStatus::QpFailure`]. The residual can be recomputed independently
//!   from the returned point and multipliers with [`kkt_check`]. A converged
//!   point that still breaks a curved limit by a little (the last step met
//!   only its linearisation) is moved back by the minimum-norm correction
//!   of the free variables, kept when it breaks the limits by less and still
//!   meets the KKT test with the same multipliers.
//! * **Cost** per iteration: one QP (two if the tight solve fails, or if the
//!   QP without slacks was tried first and its multipliers reached `ρ`), one
//!   evaluation at the trial point, one more for a second-order correction,
//!   `2n` for the gradient and `n(n+3)/2` for the Hessian at an accepted
//!   point. Clarabel runs without iterative refinement (on these QPs of a
//!   few dozen rows it cost a fifth of the solve time and changed no
//!   outcome of the robustness set). Everything is deterministic.
//!
//! # Sign conventions
//!
//! * Constraints are `g_j(x) <= 0` and multipliers are ordinary Lagrange
//!   multipliers: `λ_j >= 0` and
//!   `∇f + Σ_j λ_j ∇g_j - μ_lower + μ_upper = 0` with `μ_lower, μ_upper >= 0`.
//! * Sensitivity: if the constraint is `g_j(x) <= b_j`, then
//!   `∂f*/∂b_j = -λ_j` (relaxing a binding limit lowers the minimum).
//!   Likewise `∂f*/∂upper_i = -μ_upper_i` and `∂f*/∂lower_i = +μ_lower_i`.
//! * [`SqpResult::multipliers`] and the bound multipliers are in the units of
//!   the original problem (`f` per unit of `g`, `f` per unit of `x`). The
//!   stationarity part of [`SqpResult::kkt_residual`] is measured in scaled
//!   variables, i.e. `(upper_i - lower_i)·|∂L/∂x_i|`.
//! * To **maximise** `F`, minimise `f = -F`; then `∂F*/∂b_j = +λ_j` (see the
//!   example on [`minimize`]).
//! * Bound multipliers of fixed variables (`lower == upper`) are reported as 0.
//!
//! # References
//!
//! * J. Nocedal and S. J. Wright, *Numerical Optimization*, 2nd ed., Springer
//!   2006: ch. 18 (sequential quadratic programming), §18.3 damped BFGS
//!   updating (Procedure 18.2), §18.5 trust-region SQP and Sℓ1QP; §15.4 the
//!   Maratos effect and second-order correction; §4.1 trust-region radius
//!   update.
//! * M. J. D. Powell, "A fast algorithm for nonlinearly constrained
//!   optimization calculations", in *Numerical Analysis (Dundee 1977)*,
//!   Lecture Notes in Mathematics 630, Springer 1978 (damped BFGS, penalty
//!   relaxation).
//! * R. Fletcher, "An ℓ1 penalty method for nonlinear constraints", in
//!   *Numerical Optimization 1984*, SIAM 1985; R. Fletcher, *Practical Methods
//!   of Optimization*, 2nd ed., Wiley 1987, ch. 14 (Sℓ1QP).
//! * P. J. Goulart and Y. Chen, "Clarabel: An interior-point solver for conic
//!   programs with quadratic objectives", arXiv:2405.12762, 2024.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use crate::fd;

/// A smooth NLP: minimise f(x) subject to g_j(x) <= 0 (j < m) and lower <= x <= upper.
pub trait NlpProblem {
    /// Number of variables `n`.
    fn dim(&self) -> usize;
    /// Number of inequality constraints `m`.
    fn num_constraints(&self) -> usize;
    /// Objective f(x) to minimise; writes g(x) into `g` (len m). Returns None when x cannot be evaluated (the SQP must then shrink the step, never panic).
    ///
    /// A non-finite objective or constraint value is treated like `None`.
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64>;
}

/// Tuning knobs of [`minimize`].
#[derive(Clone, Debug)]
pub struct SqpConfig {
    /// Maximum number of SQP iterations (one QP subproblem each, not
    /// counting retries after a failed QP).
    pub max_iterations: usize,
    /// Initial trust radius (∞-norm) in scaled units: fraction of the box width.
    pub initial_radius: f64,
    /// Stop with [`SqpStatus::SmallTrustRegion`] when the radius falls below this.
    pub min_radius: f64,
    /// Stop with [`SqpStatus::Converged`] when the KKT residual is below this
    /// (stationarity: or below [`SqpResult::kkt_noise_floor`]).
    pub kkt_tolerance: f64,
    /// Finite-difference step as a fraction of the box width.
    pub fd_relative_step: f64,
    /// Constraint multipliers below this are reported as 0, and a variable
    /// within this (scaled) distance of a bound counts as on the bound.
    pub active_tolerance: f64,
    /// Try a (least-squares, QP-free) second-order correction when constraint
    /// curvature made a step's violation exceed the linearised one (Maratos
    /// effect).
    pub second_order_correction: bool,
    /// Gap and feasibility tolerance of Clarabel on each QP (a failed solve is retried at
    /// `max(1e-8, qp_tolerance)`). Tight by default; a short exploratory run may use a looser one.
    pub qp_tolerance: f64,
}

impl Default for SqpConfig {
    fn default() -> Self {
        SqpConfig {
            max_iterations: 100,
            initial_radius: 1.0,
            min_radius: 1e-10,
            kkt_tolerance: 1e-8,
            fd_relative_step: 1e-6,
            active_tolerance: 1e-8,
            second_order_correction: true,
            qp_tolerance: 1e-12,
        }
    }
}

/// How [`minimize`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum SqpStatus {
    /// KKT residual below `kkt_tolerance` at a feasible point (see
    /// [`SqpResult::kkt_noise_floor`] for the one exception).
    Converged,
    /// `max_iterations` reached; the last accepted point is returned.
    MaxIterations,
    /// No further progress possible: the trust radius fell below
    /// `min_radius`, or the QP step is zero at a point that is not a KKT
    /// point (e.g. a local minimiser of the constraint violation of an
    /// infeasible problem, with the penalty at its cap).
    SmallTrustRegion,
    /// Clarabel repeatedly failed on the QP subproblem; the message says how.
    QpFailure(String),
    /// The (clamped) starting point cannot be evaluated.
    NotEvaluable,
    /// The caller's stop test held at an accepted point ([`minimize_until`]).
    Stopped,
}

/// Outcome of [`minimize`].
#[derive(Clone, Debug)]
pub struct SqpResult {
    /// Final point (inside the box).
    pub x: Vec<f64>,
    /// Objective at `x`.
    pub f: f64,
    /// Constraint values at `x`.
    pub g: Vec<f64>,
    /// λ_j >= 0 for g_j <= 0; ∂f*/∂b_j = −λ_j for g_j(x) <= b_j
    ///
    /// From the last QP, solved at `x` when the run converged (values below
    /// `active_tolerance` are reported as 0).
    pub multipliers: Vec<f64>,
    /// μ_lower_i >= 0 (original units); ∂f*/∂lower_i = +μ_lower_i.
    pub lower_bound_multipliers: Vec<f64>,
    /// μ_upper_i >= 0 (original units); ∂f*/∂upper_i = −μ_upper_i.
    pub upper_bound_multipliers: Vec<f64>,
    /// max of stationarity (inf-norm of ∇f + Σλ∇g − μ_l + μ_u, in scaled variables), primal infeasibility, complementarity
    ///
    /// Evaluated at `x` with `multipliers`; the bound multipliers are those
    /// that minimise it (projection of `∇f + Σλ∇g` on the active bounds).
    pub kkt_residual: f64,
    /// Rounding floor of the finite-difference stationarity at `x`,
    /// `2 ε (1 + |f|) / fd_relative_step`. [`SqpStatus::Converged`] means
    /// stationarity below `max(kkt_tolerance, kkt_noise_floor)` with
    /// infeasibility and complementarity below `kkt_tolerance`, so
    /// `kkt_residual` can exceed `kkt_tolerance` only up to this floor.
    pub kkt_noise_floor: f64,
    /// SQP iterations performed.
    pub iterations: usize,
    /// Clarabel solves (one per iteration plus retries after failures).
    pub qp_solves: usize,
    /// Calls of [`NlpProblem::eval`] (including finite differences).
    pub evaluations: usize,
    /// How the run ended.
    pub status: SqpStatus,
}

/// Independent KKT measurement at a given point, see [`kkt_check`].
#[derive(Clone, Debug)]
pub struct KktCheck {
    /// max(`stationarity`, `infeasibility`, `complementarity`).
    pub residual: f64,
    /// ∞-norm of the projected Lagrangian gradient in scaled variables.
    pub stationarity: f64,
    /// max(0, max_j g_j).
    pub infeasibility: f64,
    /// max of |λ_j g_j| and of the bound complementarity products (scaled).
    pub complementarity: f64,
    /// Bound multipliers derived from the projected gradient (original units).
    pub lower_bound_multipliers: Vec<f64>,
    /// Bound multipliers derived from the projected gradient (original units).
    pub upper_bound_multipliers: Vec<f64>,
    /// Objective at the point.
    pub f: f64,
    /// Constraints at the point.
    pub g: Vec<f64>,
    /// Evaluations spent (one plus the finite differences).
    pub evaluations: usize,
}

// ---------------------------------------------------------------------------
// Internals
// ---------------------------------------------------------------------------

/// Step (scaled) of the finite-difference Hessian of the Lagrangian.
const HESSIAN_STEP: f64 = 1e-4;

/// Box scaling and evaluation bookkeeping.
struct Scaled<'a, P: NlpProblem + ?Sized> {
    problem: &'a P,
    lower: &'a [f64],
    upper: &'a [f64],
    /// Indices of the free variables.
    free: Vec<usize>,
    /// Full-length point used as template (fixed variables already set).
    x_full: Vec<f64>,
    m: usize,
    evaluations: usize,
}

impl<'a, P: NlpProblem + ?Sized> Scaled<'a, P> {
    fn new(problem: &'a P, lower: &'a [f64], upper: &'a [f64]) -> Self {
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

    fn width(&self, k: usize) -> f64 {
        let i = self.free[k];
        self.upper[i] - self.lower[i]
    }

    /// Original-space value of free variable `k` at scaled value `u`.
    fn x_of(&self, k: usize, u: f64) -> f64 {
        let i = self.free[k];
        (self.lower[i] + u * (self.upper[i] - self.lower[i])).clamp(self.lower[i], self.upper[i])
    }

    fn to_x(&self, u: &DVector<f64>) -> Vec<f64> {
        let mut x = self.x_full.clone();
        for (k, &uk) in u.iter().enumerate() {
            x[self.free[k]] = self.x_of(k, uk);
        }
        x
    }

    fn to_u(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.free.len(),
            self.free.iter().map(|&i| ((x[i] - self.lower[i]) / (self.upper[i] - self.lower[i])).clamp(0.0, 1.0)),
        )
    }

    /// Evaluate at a full-length point; `None` if not evaluable or non-finite.
    fn eval_x(&mut self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
        self.evaluations += 1;
        let mut g = vec![0.0; self.m];
        let f = self.problem.eval(x, &mut g)?;
        if f.is_finite() && g.iter().all(|v| v.is_finite()) {
            Some((f, g))
        } else {
            None
        }
    }

    fn eval_u(&mut self, u: &DVector<f64>) -> Option<(f64, DVector<f64>)> {
        let x = self.to_x(u);
        self.eval_x(&x).map(|(f, g)| (f, DVector::from_vec(g)))
    }

    /// Evaluate with free variable `k` moved by `du` (scaled) from `x`;
    /// returns the actual scaled offset and the values. `None` when the
    /// moved point leaves the box or cannot be evaluated.
    fn probe(&mut self, x: &mut [f64], k: usize, u: f64, du: f64) -> Option<(f64, f64, Vec<f64>)> {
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
    fn gradients(&mut self, u: &DVector<f64>, f0: f64, g0: &DVector<f64>, h: f64) -> Derivs {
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
    fn lagrangian_hessian(&mut self, it: &Iterate, lambda: &DVector<f64>, hh: f64) -> Option<DMatrix<f64>> {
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
fn psd_part(hess: DMatrix<f64>) -> Option<DMatrix<f64>> {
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
struct Derivs {
    grad: DVector<f64>,
    jac: DMatrix<f64>,
    curv_f: DVector<f64>,
    curv_g: DMatrix<f64>,
}

impl Derivs {
    /// `nf` variables and `m` constraints: zero first derivatives, unknown (NaN) curvatures.
    fn zero(nf: usize, m: usize) -> Derivs {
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
struct Iterate {
    u: DVector<f64>,
    f: f64,
    g: DVector<f64>,
    grad: DVector<f64>,
    /// Jacobian of g, `m × nf` (row j is ∇g_jᵀ).
    jac: DMatrix<f64>,
    curv_f: DVector<f64>,
    curv_g: DMatrix<f64>,
}

impl Iterate {
    fn new(u: DVector<f64>, f: f64, g: DVector<f64>, d: Derivs) -> Self {
        Iterate { u, f, g, grad: d.grad, jac: d.jac, curv_f: d.curv_f, curv_g: d.curv_g }
    }

    /// Diagonal of the Lagrangian Hessian from the finite differences (NaN
    /// where a needed term is unavailable; constraints with `λ_j = 0` do not count).
    fn lagrangian_curvature(&self, lambda: &DVector<f64>) -> DVector<f64> {
        let mut c = self.curv_f.clone();
        for (j, &l) in lambda.iter().enumerate() {
            if l > 0.0 {
                c += l * self.curv_g.row(j).transpose();
            }
        }
        c
    }

    /// The linearised constraints `g + J d` after step `d`.
    fn linearised(&self, d: &DVector<f64>) -> DVector<f64> {
        &self.g + &self.jac * d
    }
}

/// Σ_j max(0, g_j).
fn violation(g: &DVector<f64>) -> f64 {
    g.iter().map(|v| v.max(0.0)).sum()
}

/// Gradient of the Lagrangian `∇f + Jᵀλ` (scaled variables).
fn lagrangian_gradient(it: &Iterate, lambda: &DVector<f64>) -> DVector<f64> {
    &it.grad + it.jac.tr_mul(lambda)
}

/// Powell-damped BFGS update of the symmetric `b` (Nocedal & Wright Procedure 18.2). Returns
/// false if skipped.
fn damped_bfgs(b: &mut DMatrix<f64>, s: &DVector<f64>, y: &DVector<f64>) -> bool {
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
fn diagonal_safeguard(b: &mut DMatrix<f64>, diag: &DVector<f64>) {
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

/// KKT measurement in scaled variables, with the scaled bound multipliers μ_l, μ_u.
struct KktScaled {
    residual: f64,
    stationarity: f64,
    infeasibility: f64,
    complementarity: f64,
    mu_lower: DVector<f64>,
    mu_upper: DVector<f64>,
}

fn kkt_scaled(it: &Iterate, lambda: &DVector<f64>, active_tol: f64) -> KktScaled {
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

/// A trial point that passed the ratio test.
struct Candidate {
    u: DVector<f64>,
    f: f64,
    g: DVector<f64>,
    ratio: f64,
    /// ∞-norm of the step that led to it (scaled).
    step: f64,
}

struct QpSolution {
    d: DVector<f64>,
    lambda: DVector<f64>,
}

/// The QP without slacks is tried first at points whose scaled constraint values are all at most
/// this: at a feasible point (`p = 0` keeps its rows) and just outside, where the linearisation
/// is still met inside the radius in nearly every case. Further out it mostly is not, and the
/// infeasible QP would be a wasted solve. Only the cost depends on it, not the step.
const NEARLY_FEASIBLE: f64 = 1e-3;

/// Solve the elastic QP subproblem with Clarabel. `Err` carries the reason
/// when neither the tight nor the relaxed solve produced a usable answer.
/// `solves` is incremented for each Clarabel call.
///
/// The QP is posed in `p = d/Δ` (and `τ = t/Δ`) with the objective divided
/// by `Δ`, so its data stay O(1) however small the radius: Clarabel's
/// absolute gap tolerance would otherwise stop early on tiny radii. The row
/// duals are unchanged by this scaling and are the multipliers `λ`.
/// Constraints that cannot become active inside the radius
/// (`g_j + Δ‖∇g_j‖₁ < 0`) are left out and get `λ_j = 0`.
///
/// At a feasible or [`NEARLY_FEASIBLE`] point the QP without elastic variables is solved first:
/// when it is feasible and its multipliers are all below ρ, (p, τ = 0) meets the KKT conditions
/// of the elastic QP (the multiplier of τ_j ≥ 0 is ρ − λ_j ≥ 0), so it is that QP's solution,
/// found with fewer variables and rows. Otherwise the elastic QP is solved.
fn solve_qp(
    b: &DMatrix<f64>,
    it: &Iterate,
    rho: f64,
    delta: f64,
    qp_tolerance: f64,
    solves: &mut usize,
) -> Result<QpSolution, String> {
    let kept: Vec<usize> = (0..it.g.len()).filter(|&j| it.g[j] + delta * it.jac.row(j).lp_norm(1) >= 0.0).collect();
    if kept.iter().all(|&j| it.g[j] <= NEARLY_FEASIBLE) {
        if let Ok(sol) = solve_qp_form(b, it, &kept, None, delta, qp_tolerance, solves) {
            if sol.lambda.iter().all(|&l| l < rho) {
                return Ok(sol);
            }
        }
    }
    solve_qp_form(b, it, &kept, Some(rho), delta, qp_tolerance, solves)
}

/// One form of the QP of [`solve_qp`] over the `kept` constraints: elastic with penalty ρ when
/// `elastic` is `Some(ρ)`, else with the linearised constraints as hard rows.
fn solve_qp_form(
    b: &DMatrix<f64>,
    it: &Iterate,
    kept: &[usize],
    elastic: Option<f64>,
    delta: f64,
    qp_tolerance: f64,
    solves: &mut usize,
) -> Result<QpSolution, String> {
    let nf = it.u.len();
    let m = kept.len();
    let me = if elastic.is_some() { m } else { 0 };
    let nv = nf + me;
    let rows = m + me + 2 * nf;

    // P: upper triangle of blockdiag(ΔB, 0), column-wise.
    let mut pcol = vec![0usize];
    let mut prow = Vec::new();
    let mut pval = Vec::new();
    for j in 0..nf {
        for i in 0..=j {
            let v = 0.5 * delta * (b[(i, j)] + b[(j, i)]);
            if v != 0.0 || i == j {
                prow.push(i);
                pval.push(v);
            }
        }
        pcol.push(prow.len());
    }
    for _ in 0..me {
        pcol.push(prow.len());
    }
    let p = CscMatrix::new(nv, nv, pcol, prow, pval);

    let mut q: Vec<f64> = it.grad.iter().copied().collect();
    q.extend(std::iter::repeat_n(elastic.unwrap_or(0.0), me));

    // A and b: rows [0,m) linearised constraints J p - τ <= -g/Δ (no τ when not elastic),
    // [m,m+me) -τ <= 0, then [m+me, m+me+nf) p <= hi, [m+me+nf, m+me+2nf) -p <= -lo.
    let box0 = m + me;
    let mut acol = vec![0usize];
    let mut arow = Vec::new();
    let mut aval = Vec::new();
    for k in 0..nf {
        for (r, &j) in kept.iter().enumerate() {
            let v = it.jac[(j, k)];
            if v != 0.0 {
                arow.push(r);
                aval.push(v);
            }
        }
        arow.push(box0 + k);
        aval.push(1.0);
        arow.push(box0 + nf + k);
        aval.push(-1.0);
        acol.push(arow.len());
    }
    for r in 0..me {
        arow.push(r);
        aval.push(-1.0);
        arow.push(m + r);
        aval.push(-1.0);
        acol.push(arow.len());
    }
    let a = CscMatrix::new(rows, nv, acol, arow, aval);

    let mut rhs = Vec::with_capacity(rows);
    rhs.extend(kept.iter().map(|&j| -it.g[j] / delta));
    rhs.extend(std::iter::repeat_n(0.0, me));
    rhs.extend(it.u.iter().map(|u| ((1.0 - u) / delta).clamp(0.0, 1.0)));
    rhs.extend(it.u.iter().map(|u| (u / delta).clamp(0.0, 1.0)));
    let cones = [SupportedConeT::NonnegativeConeT(rows)];
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(finite(&p.nzval) && finite(&q) && finite(&a.nzval) && finite(&rhs)) {
        return Err("non-finite QP data".to_string());
    }

    let mut last_err = String::new();
    for tight in [true, false] {
        let tol = if tight { qp_tolerance } else { qp_tolerance.max(1e-8) };
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        *solves += 1;
        let mut solver = match DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings) {
            Ok(s) => s,
            Err(e) => return Err(format!("clarabel setup: {e}")),
        };
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                if sol.x.len() == nv && sol.z.len() == rows && sol.x.iter().chain(sol.z.iter()).all(|v| v.is_finite()) {
                    let d = DVector::from_iterator(nf, sol.x[..nf].iter().map(|v| v * delta));
                    let mut lambda = DVector::zeros(it.g.len());
                    for (r, &j) in kept.iter().enumerate() {
                        lambda[j] = sol.z[r].max(0.0);
                    }
                    return Ok(QpSolution { d, lambda });
                }
                last_err = format!("{:?} with non-finite or malformed output", sol.status);
            }
            SolverStatus::Unsolved
            | SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible
            | SolverStatus::MaxIterations
            | SolverStatus::MaxTime
            | SolverStatus::NumericalError
            | SolverStatus::InsufficientProgress
            | SolverStatus::CallbackTerminated => {
                last_err = format!("{:?}", sol.status);
            }
        }
    }
    Err(last_err)
}

/// Linearised violation Σ max(0, g_j + ∇g_jᵀd).
fn linear_violation(it: &Iterate, d: &DVector<f64>) -> f64 {
    violation(&it.linearised(d))
}

/// Second-order correction without a QP: the minimum-norm change `c` of
/// the free components (not on a bound at `u + d`) with
/// `J_A c = -g_A(u + d)` for the constraints active in the QP; returns
/// `d + c`, or `None` if there is nothing to correct or the system is
/// singular.
fn least_squares_correction(
    it: &Iterate,
    d: &DVector<f64>,
    g_trial: &DVector<f64>,
    lambda: &DVector<f64>,
    active_tol: f64,
) -> Option<DVector<f64>> {
    let lin = it.linearised(d);
    let active: Vec<usize> = (0..g_trial.len())
        .filter(|&j| lambda[j] > active_tol || lin[j] >= -1e-9 * (1.0 + it.g[j].abs()) || g_trial[j] > 0.0)
        .collect();
    let free: Vec<usize> = (0..d.len())
        .filter(|&k| {
            let ut = it.u[k] + d[k];
            ut > active_tol && ut < 1.0 - active_tol
        })
        .collect();
    let na = active.len();
    if na == 0 || free.len() < na {
        return None;
    }
    // c = J_AFᵀ y with the normal equations (J_AF J_AFᵀ) y = -g_A(trial), by Cholesky.
    let j_af = DMatrix::from_fn(na, free.len(), |a, k| it.jac[(active[a], free[k])]);
    let normal = &j_af * j_af.transpose();
    let chol = normal.clone().cholesky()?;
    // A pivot l_ii² at rounding level of M_ii: numerically singular.
    let l = chol.l_dirty();
    if (0..na).any(|i| l[(i, i)] * l[(i, i)] <= 1e-14 * normal[(i, i)].max(1e-300)) {
        return None;
    }
    let y = chol.solve(&DVector::from_fn(na, |a, _| -g_trial[active[a]]));
    let c = j_af.tr_mul(&y);
    let mut out = d.clone();
    for (&k, ck) in free.iter().zip(c.iter()) {
        out[k] += ck;
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The finite-difference step actually used (NaN or out-of-range settings
/// fall back to the default or are clamped to `[1e-12, 0.1]`).
fn fd_step(config: &SqpConfig) -> f64 {
    fd::relative_step(config.fd_relative_step, SqpConfig::default().fd_relative_step)
}

/// Rounding floor of the stationarity measure: central differences of an
/// objective of size |f| carry an error of about ε|f|/h (scaled units).
fn noise_floor(f: f64, h: f64) -> f64 {
    fd::noise_floor(f, h)
}

/// Bound multipliers of the free variables (scaled) in original units, zero for the fixed ones.
fn bound_multipliers<P: NlpProblem + ?Sized>(sc: &Scaled<'_, P>, kkt: &KktScaled) -> (Vec<f64>, Vec<f64>) {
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

fn build_result<P: NlpProblem + ?Sized>(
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

/// Recompute the KKT residual of `x` with constraint multipliers
/// `multipliers` (e.g. those of an [`SqpResult`]), using fresh
/// finite-difference gradients; bound multipliers are derived from the
/// projected Lagrangian gradient. Returns `None` if `x` cannot be evaluated.
///
/// # Panics
/// On inconsistent lengths or invalid bounds (as [`minimize`]).
pub fn kkt_check<P: NlpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    lower: &[f64],
    upper: &[f64],
    multipliers: &[f64],
    config: &SqpConfig,
) -> Option<KktCheck> {
    let mut sc = Scaled::new(problem, lower, upper);
    assert_eq!(x.len(), problem.dim(), "sqp: x has wrong length");
    assert_eq!(multipliers.len(), sc.m, "sqp: multipliers have wrong length");
    let u = sc.to_u(x);
    let (f, g) = sc.eval_u(&u)?;
    let derivs = sc.gradients(&u, f, &g, fd_step(config));
    let it = Iterate::new(u, f, g, derivs);
    let k = kkt_scaled(&it, &DVector::from_column_slice(multipliers), config.active_tolerance);
    let (lo, up) = bound_multipliers(&sc, &k);
    Some(KktCheck {
        residual: k.residual,
        stationarity: k.stationarity,
        infeasibility: k.infeasibility,
        complementarity: k.complementarity,
        lower_bound_multipliers: lo,
        upper_bound_multipliers: up,
        f: it.f,
        g: it.g.iter().copied().collect(),
        evaluations: sc.evaluations,
    })
}

/// Minimise `problem` over `lower <= x <= upper` from `x0` (clamped into the
/// box) by trust-region SQP; see the [module docs](self) for the algorithm
/// and sign conventions. Never panics on evaluation failures or solver
/// trouble: those end up in [`SqpResult::status`].
///
/// # Panics
/// If `x0`, `lower`, `upper` do not have length `problem.dim()`, or a bound
/// is non-finite or `lower > upper` (programming errors).
///
/// # Example
///
/// Minimise `(x-2)² + (y-1)²` on the unit disc, then *maximise* `x·y`
/// subject to `x + y <= 2` by minimising `-x·y`:
///
/// ```
/// use trackopt::opt::sqp::{minimize, NlpProblem, SqpConfig, SqpStatus};
///
/// struct Disc;
/// impl NlpProblem for Disc {
///     fn dim(&self) -> usize { 2 }
///     fn num_constraints(&self) -> usize { 1 }
///     fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
///         g[0] = x[0] * x[0] + x[1] * x[1] - 1.0; // x² + y² <= 1
///         Some((x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2))
///     }
/// }
/// let r = minimize(&Disc, &[0.5, -0.5], &[-2.0, -2.0], &[2.0, 2.0], &SqpConfig::default());
/// assert_eq!(r.status, SqpStatus::Converged);
/// let s = 5f64.sqrt();
/// assert!((r.x[0] - 2.0 / s).abs() < 1e-7 && (r.x[1] - 1.0 / s).abs() < 1e-7);
/// // ∂f*/∂b = -λ for x² + y² - 1 <= b:
/// assert!((r.multipliers[0] - (s - 1.0)).abs() < 1e-6);
///
/// /// Maximise F = x·y  <=>  minimise f = -x·y.
/// struct MaxProduct;
/// impl NlpProblem for MaxProduct {
///     fn dim(&self) -> usize { 2 }
///     fn num_constraints(&self) -> usize { 1 }
///     fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
///         g[0] = x[0] + x[1] - 2.0;
///         Some(-(x[0] * x[1]))
///     }
/// }
/// let r = minimize(&MaxProduct, &[0.2, 0.1], &[0.0, 0.0], &[3.0, 3.0], &SqpConfig::default());
/// assert_eq!(r.status, SqpStatus::Converged);
/// let max_value = -r.f; // F* = 1 at (1, 1)
/// assert!((max_value - 1.0).abs() < 1e-8);
/// // For the maximum, ∂F*/∂b = +λ (here λ = 1).
/// assert!((r.multipliers[0] - 1.0).abs() < 1e-6);
/// ```
pub fn minimize<P: NlpProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    config: &SqpConfig,
) -> SqpResult {
    minimize_until(problem, x0, lower, upper, config, &|_| false)
}

/// [`minimize`] that also stops, with [`SqpStatus::Stopped`], at the first accepted point x
/// (model units) where `stop(x)` holds.
pub fn minimize_until<P: NlpProblem + ?Sized>(
    problem: &P,
    x0: &[f64],
    lower: &[f64],
    upper: &[f64],
    config: &SqpConfig,
    stop: &dyn Fn(&[f64]) -> bool,
) -> SqpResult {
    let mut sc = Scaled::new(problem, lower, upper);
    assert_eq!(x0.len(), problem.dim(), "sqp: x0 has wrong length");
    let m = sc.m;
    let h = fd_step(config);
    let min_radius = if config.min_radius.is_finite() { config.min_radius.clamp(0.0, 0.5) } else { 0.0 };
    let mut qp_solves = 0usize;
    let mut iterations = 0usize;

    // Starting point (clamped into the box; non-finite entries -> midpoint).
    let x0c: Vec<f64> = (0..problem.dim())
        .map(|i| if x0[i].is_finite() { x0[i].clamp(lower[i], upper[i]) } else { 0.5 * (lower[i] + upper[i]) })
        .collect();
    let u0 = sc.to_u(&x0c);
    let Some((f0, g0)) = sc.eval_u(&u0) else {
        return not_evaluable(&sc, u0, config);
    };
    let derivs0 = sc.gradients(&u0, f0, &g0, h);
    let curv0 = derivs0.curv_f.clone();
    let mut it = Iterate::new(u0, f0, g0, derivs0);
    let nf = it.u.len();
    let mut lambda = DVector::zeros(m);

    if nf == 0 {
        // Everything fixed: nothing to optimise.
        let k = kkt_scaled(&it, &lambda, config.active_tolerance);
        let status = if k.residual < config.kkt_tolerance { SqpStatus::Converged } else { SqpStatus::SmallTrustRegion };
        return build_result(&sc, &it, &lambda, config, (0, 0), status);
    }

    // The Hessian of f (no multipliers yet); the curvature diagonal only where it cannot be had.
    let (mut b, mut b_scaled) = match sc.lagrangian_hessian(&it, &DVector::zeros(m), HESSIAN_STEP).and_then(psd_part) {
        Some(hs) => (hs, true),
        None => initial_hessian(&curv0),
    };
    let mut delta = initial_radius(config, min_radius);
    let mut rho = initial_penalty(&it);
    // Bounds on ρ relative to its start keep the QP data well scaled.
    let rho_min = 1e-3 * rho;
    let rho_max = 1e4 * rho;
    let mut qp_failures = 0usize;
    let status;

    loop {
        if iterations >= config.max_iterations {
            status = SqpStatus::MaxIterations;
            break;
        }
        if delta < min_radius {
            status = SqpStatus::SmallTrustRegion;
            break;
        }
        iterations += 1;

        let qp = match solve_qp(&b, &it, rho, delta, config.qp_tolerance, &mut qp_solves) {
            Ok(q) => {
                qp_failures = 0;
                q
            }
            Err(msg) => {
                qp_failures += 1;
                if qp_failures >= 4 {
                    status = SqpStatus::QpFailure(msg);
                    break;
                }
                if qp_failures >= 2 {
                    let scale = b.trace() / nf as f64;
                    let scale = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
                    b = DMatrix::from_diagonal_element(nf, nf, scale);
                }
                delta *= 0.25;
                continue;
            }
        };
        lambda = qp.lambda;
        let d = qp.d;

        // Convergence test at the current point with the fresh multipliers.
        let kkt = kkt_scaled(&it, &lambda, config.active_tolerance);
        let floor = noise_floor(it.f, h);
        if kkt.stationarity < config.kkt_tolerance.max(floor)
            && kkt.infeasibility < config.kkt_tolerance
            && kkt.complementarity < config.kkt_tolerance
        {
            status = SqpStatus::Converged;
            break;
        }

        let merit = Merit::new(&it, &b, &d, rho);
        let dnorm = d.amax();
        let u_trial = (&it.u + &d).map(|v| v.clamp(0.0, 1.0));
        let zero_step = u_trial == it.u;
        // A zero step leaves nothing to evaluate (handled after the penalty update).
        let accepted = if zero_step { None } else { trial_step(&mut sc, &it, &d, u_trial, &lambda, &merit, config) };

        // Penalty update for the next iteration (ρ > max λ, with margin).
        let elastic;
        (rho, elastic) = updated_penalty(&it, &d, &lambda, rho, (rho_min, rho_max));

        if zero_step {
            // Stationary for the penalty model at this ρ but not a KKT point:
            // only a larger penalty can still make progress.
            if elastic && rho < rho_max {
                continue;
            }
            status = SqpStatus::SmallTrustRegion;
            break;
        }

        match accepted {
            None => {
                delta = 0.5 * dnorm.min(delta);
            }
            Some(Candidate { u: u_new, f: f_new, g: g_new, ratio, step: step_norm }) => {
                if ratio < 0.25 {
                    delta = 0.5 * step_norm.min(delta);
                } else if ratio > 0.75 && step_norm >= 0.99 * delta {
                    delta = (2.0 * delta).min(1.0);
                }
                let derivs = sc.gradients(&u_new, f_new, &g_new, h);
                let new_it = Iterate::new(u_new, f_new, g_new, derivs);
                if stop(&sc.to_x(&new_it.u)) {
                    it = new_it;
                    status = SqpStatus::Stopped;
                    break;
                }
                match sc.lagrangian_hessian(&new_it, &lambda, HESSIAN_STEP).and_then(psd_part) {
                    Some(hs) => b = hs,
                    None => update_hessian(&mut b, &mut b_scaled, &it, &new_it, &lambda, h),
                }
                it = new_it;
            }
        }
    }

    if status == SqpStatus::Converged && violation(&it.g) > 0.0 {
        if let Some(restored) = restore_feasibility(&mut sc, &it, &lambda, config, h) {
            it = restored;
        }
    }
    build_result(&sc, &it, &lambda, config, (iterations, qp_solves), status)
}

/// A converged point may still break a limit by a little (the last step's linearisation is met,
/// the curved constraint only to second order). The minimum-norm correction of the free
/// variables that zeroes the active constraints' values ([`least_squares_correction`] with a
/// zero step) moves it back; the corrected point replaces it when it breaks the limits by less
/// and still meets the KKT test with the same multipliers (one evaluation and one gradient).
fn restore_feasibility<P: NlpProblem + ?Sized>(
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
fn not_evaluable<P: NlpProblem + ?Sized>(sc: &Scaled<'_, P>, u0: DVector<f64>, config: &SqpConfig) -> SqpResult {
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
fn initial_hessian(curv0: &DVector<f64>) -> (DMatrix<f64>, bool) {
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
fn initial_radius(config: &SqpConfig, min_radius: f64) -> f64 {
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
fn initial_penalty(it: &Iterate) -> f64 {
    let gmax = it.jac.amax();
    if gmax > 0.0 {
        (10.0 * it.grad.amax() / gmax).clamp(1.0, 1e8)
    } else {
        1.0
    }
}

/// The ℓ1 merit φ = f + ρ·violation at the current point, the reduction the QP model predicts for
/// step `d`, the linearised violation after it and the rounding level of merit differences.
struct Merit {
    phi0: f64,
    pred: f64,
    lin_viol: f64,
    noise: f64,
    rho: f64,
}

impl Merit {
    fn new(it: &Iterate, b: &DMatrix<f64>, d: &DVector<f64>, rho: f64) -> Merit {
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
    fn ratio(&self, f: f64, g: &DVector<f64>) -> f64 {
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
fn trial_step<P: NlpProblem + ?Sized>(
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
fn updated_penalty(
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
fn update_hessian(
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

#[cfg(test)]
mod tests {
    use super::*;

    fn iterate(nf: usize, m: usize) -> Iterate {
        let mut d = Derivs::zero(nf, m);
        d.grad.fill(1.0);
        d.jac.fill(1.0);
        Iterate::new(DVector::from_element(nf, 0.5), 0.0, DVector::zeros(m), d)
    }

    fn identity(n: usize) -> DMatrix<f64> {
        DMatrix::identity(n, n)
    }

    fn vector(v: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(v)
    }

    #[test]
    fn qp_with_non_finite_data_is_an_error_not_a_panic() {
        let mut it = iterate(2, 1);
        it.grad[0] = f64::NAN;
        let mut solves = 0;
        let r = solve_qp(&identity(2), &it, 1.0, 0.1, 1e-12, &mut solves);
        assert!(r.is_err());
        assert_eq!(solves, 0);
    }

    #[test]
    fn qp_step_and_multiplier() {
        // At u = (0.5, 0.5) with ∇f = (0.1, 0.1), B = I, g = 0, ∇g = (1, 1):
        // min ½|d|² + 0.1(d1 + d2) + ρt s.t. d1 + d2 <= t gives d = (-0.1, -0.1)
        // and λ = 0 (the linearisation does not bind).
        let mut it = iterate(2, 1);
        it.grad = vector(&[0.1, 0.1]);
        let mut solves = 0;
        let r = solve_qp(&identity(2), &it, 10.0, 2.0, 1e-12, &mut solves).unwrap();
        assert!((r.d[0] + 0.1).abs() < 1e-9 && (r.d[1] + 0.1).abs() < 1e-9, "{:?}", r.d);
        assert!(r.lambda[0] < 1e-9);
        // With g = 0.4 the row d1 + d2 <= -0.4 binds: d = (-0.2, -0.2) and
        // stationarity d + 0.1 + λ = 0 gives λ = 0.1.
        it.g = vector(&[0.4]);
        let r = solve_qp(&identity(2), &it, 10.0, 2.0, 1e-12, &mut solves).unwrap();
        assert!((r.d[0] + 0.2).abs() < 1e-9 && (r.d[1] + 0.2).abs() < 1e-9, "{:?}", r.d);
        assert!((r.lambda[0] - 0.1).abs() < 1e-9, "{:?}", r.lambda);
        // The radius 0.05 cuts the step; the box (u = 0.5) would allow 0.5.
        it.g = vector(&[0.0]);
        let r = solve_qp(&identity(2), &it, 10.0, 0.05, 1e-12, &mut solves).unwrap();
        assert!((r.d[0] + 0.05).abs() < 1e-9, "{:?}", r.d);
        // One solve each: the feasible points take the QP without slacks, the infeasible one
        // (g = 0.4) the elastic QP.
        assert_eq!(solves, 3);
    }

    #[test]
    fn qp_without_slacks_is_the_elastic_solution_or_falls_back() {
        // At u = (0.5, 0.5) with ∇f = (−1, −1), B = I, g = 0, ∇g = (1, 1), Δ = 2 (|d_i| <= 0.5
        // by the box): min ½|d|² − (d1 + d2) s.t. d1 + d2 <= 0 gives d = 0, λ = 1.
        let mut it = iterate(2, 1);
        it.grad = vector(&[-1.0, -1.0]);
        let kept = [0];
        // ρ = 10 > λ: one solve, and the elastic QP has the same solution.
        let mut solves = 0;
        let r = solve_qp(&identity(2), &it, 10.0, 2.0, 1e-12, &mut solves).unwrap();
        assert_eq!(solves, 1);
        let e = solve_qp_form(&identity(2), &it, &kept, Some(10.0), 2.0, 1e-12, &mut solves).unwrap();
        assert!(r.d.amax() < 1e-9 && e.d.amax() < 1e-9, "{:?} {:?}", r.d, e.d);
        assert!((r.lambda[0] - 1.0).abs() < 1e-9 && (e.lambda[0] - 1.0).abs() < 1e-9);
        // ρ = 0.8 < λ: the slack pays, so the elastic QP is solved too. Stationarity
        // d_i − 1 + λ = 0 with λ = ρ gives d = (0.2, 0.2), t = 0.4.
        let mut solves = 0;
        let r = solve_qp(&identity(2), &it, 0.8, 2.0, 1e-12, &mut solves).unwrap();
        assert_eq!(solves, 2);
        assert!((r.d[0] - 0.2).abs() < 1e-9 && (r.d[1] - 0.2).abs() < 1e-9, "{:?}", r.d);
        assert!((r.lambda[0] - 0.8).abs() < 1e-9, "{:?}", r.lambda);
    }

    #[test]
    fn minimize_until_stops_at_the_first_point_its_test_accepts() {
        let (lower, upper) = ([0.0, 0.0], [1.0, 1.0]);
        let config = SqpConfig::default();
        let full = minimize(&Quadratic, &[0.3, 0.6], &lower, &upper, &config);
        let stopped = minimize_until(&Quadratic, &[0.3, 0.6], &lower, &upper, &config, &|_| true);
        assert_eq!(stopped.status, SqpStatus::Stopped);
        assert!(stopped.iterations < full.iterations, "{} vs {}", stopped.iterations, full.iterations);
        assert!(stopped.x != vec![0.3, 0.6], "it stops at an accepted point, not at the start");
        // A test that never holds is the plain minimize.
        let never = minimize_until(&Quadratic, &[0.3, 0.6], &lower, &upper, &config, &|_| false);
        assert_eq!((never.x, never.status, never.evaluations), (full.x, full.status, full.evaluations));
    }

    #[test]
    fn damped_bfgs_keeps_positive_definite() {
        let mut b = identity(2);
        // Negative curvature along s: damping must keep sᵀBs > 0.
        let s = vector(&[1.0, 0.0]);
        assert!(damped_bfgs(&mut b, &s, &vector(&[-1.0, 0.0])));
        assert!(s.dot(&(&b * &s)) > 0.0);
        assert!(b[(0, 0)] > 0.0 && b[(1, 1)] > 0.0 && b.determinant() > 0.0);
        assert_eq!(b, b.transpose());
    }

    /// f = u₀² + 3u₀u₁ − 2u₁², g = u₀u₁ − 1: ∇²L = [[2, 3 + λ], [3 + λ, −4]] everywhere.
    struct Quadratic;

    impl NlpProblem for Quadratic {
        fn dim(&self) -> usize {
            2
        }
        fn num_constraints(&self) -> usize {
            1
        }
        fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
            g[0] = x[0] * x[1] - 1.0;
            Some(x[0] * x[0] + 3.0 * x[0] * x[1] - 2.0 * x[1] * x[1])
        }
    }

    #[test]
    fn lagrangian_hessian_of_a_quadratic_is_exact() {
        let (lower, upper) = ([0.0, 0.0], [1.0, 1.0]);
        let mut sc = Scaled::new(&Quadratic, &lower, &upper);
        // An interior point (forward steps) and a corner (backward steps on both variables).
        for u in [DVector::from_vec(vec![0.3, 0.6]), DVector::from_vec(vec![1.0, 1.0])] {
            let (f, g) = sc.eval_u(&u).unwrap();
            let d = sc.gradients(&u, f, &g, 1e-6);
            let it = Iterate::new(u.clone(), f, g, d);
            let before = sc.evaluations;
            let h = sc.lagrangian_hessian(&it, &DVector::from_element(1, 0.5), HESSIAN_STEP).unwrap();
            assert_eq!(sc.evaluations - before, 5, "n(n+3)/2 evaluations");
            let want = DMatrix::from_row_slice(2, 2, &[2.0, 3.5, 3.5, -4.0]);
            assert!((&h - &want).abs().max() < 1e-6, "at {u:?}: {h:?}");
        }
    }

    /// max x₀ + x₁ on the disc x₀² + x₁² <= 0.5: the optimum (0.5, 0.5) on the curved boundary.
    struct Disc;

    impl NlpProblem for Disc {
        fn dim(&self) -> usize {
            2
        }
        fn num_constraints(&self) -> usize {
            1
        }
        fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
            g[0] = x[0] * x[0] + x[1] * x[1] - 0.5;
            Some(-(x[0] + x[1]))
        }
    }

    #[test]
    fn a_converged_point_keeps_its_curved_limit() {
        let (lower, upper) = ([0.0, 0.0], [1.0, 1.0]);
        for x0 in [[0.1, 0.2], [0.9, 0.05], [0.3, 0.95], [0.6, 0.6]] {
            let r = minimize(&Disc, &x0, &lower, &upper, &SqpConfig::default());
            assert_eq!(r.status, SqpStatus::Converged, "from {x0:?}");
            assert!(r.g[0] <= 0.0, "from {x0:?}: g = {:e}", r.g[0]);
            assert!((r.x[0] - 0.5).abs() < 1e-7 && (r.x[1] - 0.5).abs() < 1e-7, "from {x0:?}: {:?}", r.x);
        }
    }

    #[test]
    fn psd_part_raises_negative_eigenvalues_to_the_floor() {
        // [[2, 3.5], [3.5, −4]] has eigenvalues −1 ± √(9 + 12.25) = 3.6098 and −5.6098.
        let b = psd_part(DMatrix::from_row_slice(2, 2, &[2.0, 3.5, 3.5, -4.0])).unwrap();
        let (l1, l2) = (-1.0 + 21.25f64.sqrt(), -1.0 - 21.25f64.sqrt());
        assert!(l2 < 0.0);
        let eig = nalgebra::SymmetricEigen::new(b.clone());
        let mut ev: Vec<f64> = eig.eigenvalues.iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        assert!((ev[1] - l1).abs() < 1e-12, "{ev:?}");
        assert!((ev[0] - 1e-8 * l2.abs()).abs() < 1e-15, "{ev:?}");
        // Exactly symmetric.
        assert_eq!(b[(0, 1)], b[(1, 0)]);
    }
}
