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

use nalgebra::{DMatrix, DVector};

mod qp;
mod scaled;
mod steps;

use qp::*;
use scaled::*;
use steps::*;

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
    /// Whether the run this problem belongs to asks to stop ([`crate::control`]): checked before
    /// every iteration, ending it with [`SqpStatus::Stopped`] at the last accepted point. Default:
    /// never.
    fn stop_requested(&self) -> bool {
        false
    }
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
#[non_exhaustive]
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

impl SqpStatus {
    /// The status as one stable word, as reports and JSON give it (`converged`,
    /// `max_iterations`, `small_trust_region`, `qp_failure`, `not_evaluable`, `stopped`).
    pub fn word(&self) -> &'static str {
        match self {
            SqpStatus::Converged => "converged",
            SqpStatus::MaxIterations => "max_iterations",
            SqpStatus::SmallTrustRegion => "small_trust_region",
            SqpStatus::QpFailure(_) => "qp_failure",
            SqpStatus::NotEvaluable => "not_evaluable",
            SqpStatus::Stopped => "stopped",
        }
    }
}

impl serde::Serialize for SqpStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.word())
    }
}

impl SqpStatus {
    /// Every [`SqpStatus::word`], in order.
    pub const WORDS: [&'static str; 6] =
        ["converged", "max_iterations", "small_trust_region", "qp_failure", "not_evaluable", "stopped"];

    /// The status of a word, as a result's JSON holds it (a `qp_failure`'s message is not in the
    /// JSON: it reads back empty).
    pub fn of_word(word: &str) -> Option<SqpStatus> {
        Some(match word {
            "converged" => SqpStatus::Converged,
            "max_iterations" => SqpStatus::MaxIterations,
            "small_trust_region" => SqpStatus::SmallTrustRegion,
            "qp_failure" => SqpStatus::QpFailure(String::new()),
            "not_evaluable" => SqpStatus::NotEvaluable,
            "stopped" => SqpStatus::Stopped,
            _ => return None,
        })
    }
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

/// Why the SQP iterations end before the next one, if they do: a stop request, the iteration
/// limit, or a trust region below its smallest radius.
fn iterations_end<P: NlpProblem + ?Sized>(
    problem: &P,
    iterations: usize,
    config: &SqpConfig,
    delta: f64,
    min_radius: f64,
) -> Option<SqpStatus> {
    if problem.stop_requested() {
        Some(SqpStatus::Stopped)
    } else if iterations >= config.max_iterations {
        Some(SqpStatus::MaxIterations)
    } else if delta < min_radius {
        Some(SqpStatus::SmallTrustRegion)
    } else {
        None
    }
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
        if let Some(end) = iterations_end(problem, iterations, config, delta, min_radius) {
            status = end;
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
