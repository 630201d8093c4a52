//! Integration tests for the trust-region SQP (`trackopt::opt::sqp`).

use trackopt::opt::sqp::{kkt_check, minimize, NlpProblem, SqpConfig, SqpResult, SqpStatus};

fn report(name: &str, r: &SqpResult) {
    eprintln!(
        "{name}: status={:?} iterations={} qp_solves={} evaluations={} kkt={:.2e} x={:?} lambda={:?}",
        r.status, r.iterations, r.qp_solves, r.evaluations, r.kkt_residual, r.x, r.multipliers
    );
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// min (x-2)² + (y-1)² s.t. x² + y² <= r2 (optionally not evaluable for x < cut).
struct Disc {
    r2: f64,
}

impl NlpProblem for Disc {
    fn dim(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        g[0] = x[0] * x[0] + x[1] * x[1] - self.r2;
        Some((x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2))
    }
}

const BOX_LO: [f64; 2] = [-2.0, -2.0];
const BOX_HI: [f64; 2] = [2.0, 2.0];

#[test]
fn disc_constraint_active() {
    let cfg = SqpConfig::default();
    let r = minimize(&Disc { r2: 1.0 }, &[0.5, -0.5], &BOX_LO, &BOX_HI, &cfg);
    report("disc", &r);
    assert_eq!(r.status, SqpStatus::Converged);
    let s = 5f64.sqrt();
    assert!(dist(&r.x, &[2.0 / s, 1.0 / s]) < 1e-8, "x = {:?}", r.x);
    assert!((r.f - (s - 1.0).powi(2)).abs() < 1e-10);
    assert!((r.multipliers[0] - (s - 1.0)).abs() < 1e-6, "lambda = {:?}", r.multipliers);
    assert!(r.kkt_residual < 1e-8);
    assert!(r.qp_solves <= 20, "qp_solves = {}", r.qp_solves);
    assert!(r.lower_bound_multipliers.iter().chain(&r.upper_bound_multipliers).all(|&m| m == 0.0));
    // The residual is re-derivable at the final point from x and λ alone.
    let k = kkt_check(&Disc { r2: 1.0 }, &r.x, &BOX_LO, &BOX_HI, &r.multipliers, &cfg).unwrap();
    assert!(k.residual < 1e-8, "re-derived residual {:e}", k.residual);
}

/// min (x-3)² + (y-1)², only the box x <= 2 is active; inactive disc of radius² 100.
struct BoundActive;

impl NlpProblem for BoundActive {
    fn dim(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        g[0] = x[0] * x[0] + x[1] * x[1] - 100.0;
        Some((x[0] - 3.0).powi(2) + (x[1] - 1.0).powi(2))
    }
}

#[test]
fn active_bound_multiplier() {
    let (lo, hi) = ([-2.0, -2.0], [2.0, 2.0]);
    let r = minimize(&BoundActive, &[0.0, 0.0], &lo, &hi, &SqpConfig::default());
    report("bound", &r);
    assert_eq!(r.status, SqpStatus::Converged);
    assert!(dist(&r.x, &[2.0, 1.0]) < 1e-8, "x = {:?}", r.x);
    assert_eq!(r.multipliers, vec![0.0]);
    // ∂f/∂x = 2(x-3) = -2 at x = 2, so μ_upper = 2 (∂f*/∂upper = -2).
    assert!((r.upper_bound_multipliers[0] - 2.0).abs() < 1e-6, "{:?}", r.upper_bound_multipliers);
    assert!(r.upper_bound_multipliers[1].abs() < 1e-12);
    assert!(r.lower_bound_multipliers.iter().all(|&m| m == 0.0));
    // Moving the upper bound confirms the sign: f*(upper = 2 + e) ≈ f* - 2e.
    let e = 1e-4;
    let r2 = minimize(&BoundActive, &[0.0, 0.0], &lo, &[2.0 + e, 2.0], &SqpConfig::default());
    assert_eq!(r2.status, SqpStatus::Converged);
    assert!(((r2.f - r.f) / e + 2.0).abs() < 1e-3);
}

/// Hock–Schittkowski 43 (Rosen–Suzuki).
struct Hs43;

impl NlpProblem for Hs43 {
    fn dim(&self) -> usize {
        4
    }
    fn num_constraints(&self) -> usize {
        3
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        let (x1, x2, x3, x4) = (x[0], x[1], x[2], x[3]);
        g[0] = x1 * x1 + x2 * x2 + x3 * x3 + x4 * x4 + x1 - x2 + x3 - x4 - 8.0;
        g[1] = x1 * x1 + 2.0 * x2 * x2 + x3 * x3 + 2.0 * x4 * x4 - x1 - x4 - 10.0;
        g[2] = 2.0 * x1 * x1 + x2 * x2 + x3 * x3 + 2.0 * x1 - x2 - x4 - 5.0;
        Some(x1 * x1 + x2 * x2 + 2.0 * x3 * x3 + x4 * x4 - 5.0 * x1 - 5.0 * x2 - 21.0 * x3 + 7.0 * x4)
    }
}

#[test]
fn hs43_rosen_suzuki() {
    let lo = [-10.0; 4];
    let hi = [10.0; 4];
    let r = minimize(&Hs43, &[0.0; 4], &lo, &hi, &SqpConfig::default());
    report("hs43", &r);
    assert_eq!(r.status, SqpStatus::Converged);
    assert!(dist(&r.x, &[0.0, 1.0, 2.0, -1.0]) < 1e-7, "x = {:?}", r.x);
    assert!((r.f + 44.0).abs() < 1e-8, "f = {}", r.f);
    assert!(dist(&r.multipliers, &[1.0, 0.0, 2.0]) < 1e-6, "lambda = {:?}", r.multipliers);
    assert_eq!(r.multipliers[1], 0.0);
    assert!(r.kkt_residual < 1e-8, "kkt = {:e}", r.kkt_residual);
}

#[test]
fn infeasible_start_converges() {
    let r = minimize(&Disc { r2: 1.0 }, &[-1.5, 1.8], &BOX_LO, &BOX_HI, &SqpConfig::default());
    report("infeasible-start", &r);
    assert_eq!(r.status, SqpStatus::Converged);
    let s = 5f64.sqrt();
    assert!(dist(&r.x, &[2.0 / s, 1.0 / s]) < 1e-8, "x = {:?}", r.x);
    assert!((r.multipliers[0] - (s - 1.0)).abs() < 1e-6);
    assert!(r.g[0] <= 1e-8);
}

#[test]
fn multiplier_matches_resolve() {
    let cfg = SqpConfig::default();
    let x0 = [0.5, -0.5];
    let base = minimize(&Disc { r2: 1.0 }, &x0, &BOX_LO, &BOX_HI, &cfg);
    assert_eq!(base.status, SqpStatus::Converged);
    let db = 1e-4;
    let up = minimize(&Disc { r2: 1.0 + db }, &x0, &BOX_LO, &BOX_HI, &cfg);
    let dn = minimize(&Disc { r2: 1.0 - db }, &x0, &BOX_LO, &BOX_HI, &cfg);
    assert_eq!(up.status, SqpStatus::Converged);
    assert_eq!(dn.status, SqpStatus::Converged);
    let slope = (up.f - dn.f) / (2.0 * db);
    eprintln!(
        "resolve: df*/db = {slope:.9}, -lambda = {:.9}, diff = {:.2e}",
        -base.multipliers[0],
        (slope + base.multipliers[0]).abs()
    );
    // g(x) = x² + y² - 1 <= b with b = ±db: ∂f*/∂b = -λ.
    assert!((slope + base.multipliers[0]).abs() < 1e-5);
    // One-sided changes agree with -λ·Δb too.
    assert!(((up.f - base.f) + base.multipliers[0] * db).abs() < 1e-5 * db + 1e-8);
    assert!(((dn.f - base.f) - base.multipliers[0] * db).abs() < 1e-5 * db + 1e-8);
}

/// Not evaluable for x < -1.5 (returns None there);
/// min sqrt(1 + 25(x+1.4)²) + (y-0.5)² s.t. y <= 0.3: x* = (-1.4, 0.3), λ = 0.4.
/// The pseudo-Huber term has small curvature far from its minimum, so the
/// first quasi-Newton step overshoots to the left edge of the box, into the
/// region that cannot be evaluated.
struct Holey {
    calls_in_hole: std::cell::Cell<usize>,
}

impl NlpProblem for Holey {
    fn dim(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        if x[0] < -1.5 {
            self.calls_in_hole.set(self.calls_in_hole.get() + 1);
            return None;
        }
        g[0] = x[1] - 0.3;
        Some((1.0 + 25.0 * (x[0] + 1.4).powi(2)).sqrt() + (x[1] - 0.5).powi(2))
    }
}

#[test]
fn not_evaluable_region_does_not_panic() {
    let lo = [-2.0, -2.0];
    let hi = [2.0, 2.0];
    let cfg = SqpConfig { initial_radius: 0.5, ..SqpConfig::default() };
    let p = Holey { calls_in_hole: std::cell::Cell::new(0) };
    let r = minimize(&p, &[-0.5, 0.0], &lo, &hi, &cfg);
    report("holey", &r);
    eprintln!("holey: evaluations refused = {}", p.calls_in_hole.get());
    assert!(p.calls_in_hole.get() > 0, "the test must actually hit the hole");
    assert_eq!(r.status, SqpStatus::Converged);
    assert!(dist(&r.x, &[-1.4, 0.3]) < 1e-7, "x = {:?}", r.x);
    assert!((r.multipliers[0] - 0.4).abs() < 1e-6);
    // An unevaluable start is reported, not a panic.
    let bad = minimize(&p, &[-1.9, 0.0], &lo, &hi, &cfg);
    assert_eq!(bad.status, SqpStatus::NotEvaluable);
    assert_eq!(bad.evaluations, 1);
    assert!(bad.f.is_nan());
}

/// Unconstrained (m = 0) with a fixed variable (lower == upper).
struct Fixed;

impl NlpProblem for Fixed {
    fn dim(&self) -> usize {
        3
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn eval(&self, x: &[f64], _g: &mut [f64]) -> Option<f64> {
        Some((x[0] - 0.3).powi(2) + 2.0 * (x[1] + 0.2).powi(2) + x[2] * x[0])
    }
}

#[test]
fn fixed_variable_and_no_constraints() {
    let r = minimize(&Fixed, &[0.0, 0.0, 5.0], &[-1.0, -1.0, 0.5], &[1.0, 1.0, 0.5], &SqpConfig::default());
    report("fixed", &r);
    assert_eq!(r.status, SqpStatus::Converged);
    // x0 = 0.3 - 0.5/2 = 0.05, x1 = -0.2, x2 fixed at 0.5.
    assert!(dist(&r.x, &[0.05, -0.2, 0.5]) < 1e-8, "x = {:?}", r.x);
}

/// x² + y² <= -1 cannot hold: the run must end without panicking and
/// without claiming convergence.
struct Infeasible;

impl NlpProblem for Infeasible {
    fn dim(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        g[0] = x[0] * x[0] + x[1] * x[1] + 1.0;
        Some(x[0] + x[1])
    }
}

#[test]
fn infeasible_problem_is_reported() {
    let cfg = SqpConfig { max_iterations: 30, ..SqpConfig::default() };
    let r = minimize(&Infeasible, &[0.5, 0.5], &[-1.0, -1.0], &[1.0, 1.0], &cfg);
    report("infeasible", &r);
    assert_ne!(r.status, SqpStatus::Converged);
    assert!(r.g[0] >= 1.0 - 1e-9);
    assert!(r.iterations <= 30);
}

#[test]
fn deterministic() {
    let a = minimize(&Hs43, &[0.0; 4], &[-10.0; 4], &[10.0; 4], &SqpConfig::default());
    let b = minimize(&Hs43, &[0.0; 4], &[-10.0; 4], &[10.0; 4], &SqpConfig::default());
    assert_eq!(a.x, b.x);
    assert_eq!(a.multipliers, b.multipliers);
    assert_eq!(a.qp_solves, b.qp_solves);
}
