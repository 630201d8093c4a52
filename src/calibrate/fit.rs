//! Box-constrained nonlinear least squares: a projected Levenberg–Marquardt method with an
//! active set, in variables scaled to the unit box, and the statistics of the estimate.
//!
//! Minimises SSR(u) = Σ r_k(u)² for u ∈ [0, 1]^p. Each iteration:
//! 1. J = ∂r/∂u by central differences (step `fd_step`; one-sided at a bound or where one side
//!    cannot be evaluated).
//! 2. A variable sitting on a bound whose gradient component g = Jᵀr pushes it outward is held
//!    there (the active set); the rest take the step δ = −(JᵀJ + λ D)⁻¹ g, with D the diagonal of
//!    JᵀJ (floored at 10⁻¹² of its largest entry: Marquardt's scale-invariant damping).
//! 3. u + δ is projected onto the box. A step that lowers the SSR is taken and λ shrinks (÷3);
//!    otherwise λ grows (×4) and the step is recomputed. A point the model cannot evaluate is a
//!    failed step.
//! 4. The run stops when the projected gradient vanishes, when a taken step changes the SSR by
//!    less than 10⁻¹² relative (and moves u by less than 10⁻⁹), when λ exceeds 10¹⁶ (no descent
//!    left at rounding level), or after `max_iterations`.
//!
//! References: K. Levenberg (1944), D. W. Marquardt, J. SIAM 11 (1963) 431–441; J. Nocedal and
//! S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006, §10.3 and §16.7 (projection).

use nalgebra::{DMatrix, DVector};

use crate::fd;

/// Settings of [`minimize`].
#[derive(Clone, Debug)]
pub struct LmConfig {
    pub max_iterations: usize,
    /// Finite-difference step in scaled units (fraction of the box width).
    pub fd_step: f64,
}

impl Default for LmConfig {
    fn default() -> Self {
        LmConfig { max_iterations: 300, fd_step: 1e-6 }
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LmStatus {
    /// Projected gradient zero, or SSR and step below the tolerances.
    Converged,
    /// The damping grew past 10¹⁶ without a descent step: a minimum at rounding level.
    NoDescent,
    MaxIterations,
    /// The start cannot be evaluated.
    NotEvaluable,
}

/// Outcome of [`minimize`].
#[derive(Clone, Debug)]
pub struct LmResult {
    pub u: Vec<f64>,
    pub residuals: Vec<f64>,
    pub ssr: f64,
    pub iterations: usize,
    pub evaluations: usize,
    pub status: LmStatus,
}

fn ssr(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Residuals that are all finite, else None.
fn eval<F: Fn(&[f64]) -> Option<Vec<f64>>>(f: &F, u: &[f64], count: &mut usize) -> Option<Vec<f64>> {
    *count += 1;
    f(u).filter(|r| r.iter().all(|x| x.is_finite()))
}

/// J = ∂r/∂u (rows: residuals, columns: variables) by finite differences at u in [0, 1]^p.
/// A column that cannot be evaluated on either side is zero. Returns J and the evaluations spent.
pub fn jacobian<F: Fn(&[f64]) -> Option<Vec<f64>>>(f: &F, u: &[f64], r0: &[f64], h: f64) -> (DMatrix<f64>, usize) {
    let (n, p) = (r0.len(), u.len());
    let mut j = DMatrix::zeros(n, p);
    let mut count = 0;
    for i in 0..p {
        let probe = |step: f64| {
            let mut v = u.to_vec();
            v[i] = u[i] + step;
            eval(f, &v, &mut count).filter(|r| r.len() == n).map(|values| fd::Point { offset: step, values })
        };
        // The near points stay in the unit box; the far one-sided point may leave it.
        let in_box = |step: f64| if step > 0.0 { u[i] + step <= 1.0 } else { u[i] + step >= 0.0 };
        let col = fd::stencil(h, in_box, probe).and_then(|s| s.derivative(r0, h, fd::Formula::Values));
        if let Some(c) = col {
            for k in 0..n {
                j[(k, i)] = c[k];
            }
        }
    }
    (j, count)
}

/// Minimises Σ r(u)² over the unit box from `u0` (clamped into the box).
pub fn minimize<F: Fn(&[f64]) -> Option<Vec<f64>>>(f: &F, u0: &[f64], cfg: &LmConfig) -> LmResult {
    let p = u0.len();
    let mut evaluations = 0;
    let mut u: Vec<f64> = u0.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    let Some(mut r) = eval(f, &u, &mut evaluations) else {
        return LmResult {
            u,
            residuals: Vec::new(),
            ssr: f64::INFINITY,
            iterations: 0,
            evaluations,
            status: LmStatus::NotEvaluable,
        };
    };
    let mut s = ssr(&r);
    let mut lambda = 1e-3;
    let mut status = LmStatus::MaxIterations;
    let mut iterations = 0;
    'outer: while iterations < cfg.max_iterations {
        iterations += 1;
        let (j, c) = jacobian(f, &u, &r, cfg.fd_step);
        evaluations += c;
        let rv = DVector::from_column_slice(&r);
        let g = j.transpose() * &rv;
        let a = j.transpose() * &j;
        let free: Vec<usize> =
            (0..p).filter(|&i| !((u[i] <= 0.0 && g[i] > 0.0) || (u[i] >= 1.0 && g[i] < 0.0))).collect();
        let pg = free.iter().map(|&i| g[i].abs()).fold(0.0, f64::max);
        if free.is_empty() || pg <= 1e-300 || pg <= f64::EPSILON * 1e-4 * (1.0 + s) {
            status = LmStatus::Converged;
            break;
        }
        let nf = free.len();
        let amax = free.iter().map(|&i| a[(i, i)]).fold(0.0, f64::max);
        let floor = (amax * 1e-12).max(1e-300);
        loop {
            let mut m = DMatrix::zeros(nf, nf);
            let mut b = DVector::zeros(nf);
            for (ri, &i) in free.iter().enumerate() {
                b[ri] = -g[i];
                for (ci, &k) in free.iter().enumerate() {
                    m[(ri, ci)] = a[(i, k)];
                }
                m[(ri, ri)] += lambda * a[(i, i)].max(floor);
            }
            let Some(delta) = m.cholesky().map(|ch| ch.solve(&b)) else {
                lambda *= 4.0;
                if lambda > 1e16 {
                    status = LmStatus::NoDescent;
                    break 'outer;
                }
                continue;
            };
            let mut trial = u.clone();
            for (ri, &i) in free.iter().enumerate() {
                trial[i] = (u[i] + delta[ri]).clamp(0.0, 1.0);
            }
            let step = trial.iter().zip(&u).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            if let Some(rt) = eval(f, &trial, &mut evaluations) {
                let st = ssr(&rt);
                if st < s {
                    let small = (s - st) <= 1e-12 * s && step <= 1e-9;
                    u = trial;
                    r = rt;
                    s = st;
                    lambda = (lambda / 3.0).max(1e-12);
                    if small {
                        status = LmStatus::Converged;
                        break 'outer;
                    }
                    break;
                }
            }
            lambda *= 4.0;
            if lambda > 1e16 || step == 0.0 {
                status = LmStatus::NoDescent;
                break 'outer;
            }
        }
    }
    LmResult { u, residuals: r, ssr: s, iterations, evaluations, status }
}

/// Covariance, standard errors and correlations of a least-squares estimate.
#[derive(Clone, Debug)]
pub struct Uncertainty {
    /// cov = s²(JᵀWJ)⁻¹ in the parameters' units; None when JᵀWJ is singular.
    pub covariance: Option<DMatrix<f64>>,
    pub standard_errors: Vec<f64>,
    pub correlation: Option<DMatrix<f64>>,
    /// Condition number of JᵀWJ scaled to unit diagonal (invariant to the parameters' units);
    /// infinite when singular.
    pub condition_number: f64,
    /// s² = SSR/(n − p).
    pub residual_variance: f64,
    /// Eigenvector of the smallest eigenvalue of the unit-diagonal JᵀWJ: the parameter
    /// combination (in units of each parameter's own curvature scale) the data determine least.
    /// Empty when a parameter has no effect at all.
    pub weakest_direction: Vec<f64>,
    /// Parameters whose Jacobian column is zero: they do not change the fit.
    pub no_effect: Vec<usize>,
}

/// Statistics of the estimate from the Jacobian of the weighted residuals `j` (n × p, in the
/// parameters' units) and the SSR: cov = s²(JᵀJ)⁻¹ with s² = SSR/(n − p). A matrix whose scaled
/// form has an eigenvalue at or below 10⁻¹⁴ of its largest (or a zero column) counts as singular.
pub fn uncertainty(j: &DMatrix<f64>, ssr: f64) -> Uncertainty {
    let (n, p) = j.shape();
    let s2 = if n > p { ssr / (n - p) as f64 } else { f64::NAN };
    let a = j.transpose() * j;
    let d: Vec<f64> = (0..p).map(|i| a[(i, i)]).collect();
    let singular = |cond: f64, weakest: Vec<f64>, no_effect: Vec<usize>| Uncertainty {
        covariance: None,
        standard_errors: vec![f64::NAN; p],
        correlation: None,
        condition_number: cond,
        residual_variance: s2,
        weakest_direction: weakest,
        no_effect,
    };
    let no_effect: Vec<usize> = (0..p).filter(|&i| !(d[i] > 0.0 && d[i].is_finite())).collect();
    if !no_effect.is_empty() {
        return singular(f64::INFINITY, Vec::new(), no_effect);
    }
    let scaled = DMatrix::from_fn(p, p, |i, k| a[(i, k)] / (d[i] * d[k]).sqrt());
    let eig = scaled.clone().symmetric_eigen();
    let max = eig.eigenvalues.iter().copied().fold(f64::MIN, f64::max);
    let min = eig.eigenvalues.iter().copied().fold(f64::MAX, f64::min);
    let cond = if min > 0.0 { max / min } else { f64::INFINITY };
    let k_min = (0..p).fold(0, |k, i| if eig.eigenvalues[i] < eig.eigenvalues[k] { i } else { k });
    let mut weakest: Vec<f64> = eig.eigenvectors.column(k_min).iter().copied().collect();
    // Sign convention: the largest component positive.
    let big = weakest.iter().copied().fold(0.0, |a: f64, b| if b.abs() > a.abs() { b } else { a });
    if big < 0.0 {
        weakest.iter_mut().for_each(|x| *x = -*x);
    }
    if min.is_nan() || min <= 1e-14 * max {
        return singular(cond, weakest, Vec::new());
    }
    // (JᵀJ)⁻¹ = D^(−½) S⁻¹ D^(−½), with S⁻¹ from the eigen-decomposition.
    let inv_values = DMatrix::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l));
    let s_inv = &eig.eigenvectors * inv_values * eig.eigenvectors.transpose();
    let cov = DMatrix::from_fn(p, p, |i, k| s2 * s_inv[(i, k)] / (d[i] * d[k]).sqrt());
    let se: Vec<f64> = (0..p).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let corr = DMatrix::from_fn(p, p, |i, k| if i == k { 1.0 } else { cov[(i, k)] / (se[i] * se[k]) });
    Uncertainty {
        covariance: Some(cov),
        standard_errors: se,
        correlation: Some(corr),
        condition_number: cond,
        residual_variance: s2,
        weakest_direction: weakest,
        no_effect: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10(u1 − u0²), 1 − u0), minimum at (1, 1) → a corner.
    #[test]
    fn rosenbrock_reaches_its_minimum() {
        let f = |u: &[f64]| {
            let (x, y) = (-1.5 + 3.0 * u[0], -1.0 + 3.0 * u[1]);
            Some(vec![10.0 * (y - x * x), 1.0 - x])
        };
        let r = minimize(&f, &[0.0, 0.0], &LmConfig::default());
        let (x, y) = (-1.5 + 3.0 * r.u[0], -1.0 + 3.0 * r.u[1]);
        assert!((x - 1.0).abs() < 1e-7 && (y - 1.0).abs() < 1e-7, "{x} {y} {:?}", r.status);
    }

    #[test]
    fn a_bound_is_held() {
        // min (u − 2)² on [0, 1]: u = 1.
        let r = minimize(&|u: &[f64]| Some(vec![u[0] - 2.0]), &[0.3], &LmConfig::default());
        assert_eq!(r.u, vec![1.0]);
        assert_eq!(r.status, LmStatus::Converged);
    }

    #[test]
    fn unevaluable_region_is_avoided() {
        // The model fails for u > 0.6; the minimum of (u − 0.5)² lies inside the good part.
        let f = |u: &[f64]| if u[0] > 0.6 { None } else { Some(vec![u[0] - 0.5]) };
        let r = minimize(&f, &[0.0], &LmConfig::default());
        assert!((r.u[0] - 0.5).abs() < 1e-9);
        assert_eq!(minimize(&f, &[0.9], &LmConfig::default()).status, LmStatus::NotEvaluable);
    }

    #[test]
    fn straight_line_standard_errors_match_the_textbook() {
        // y = a + b x with x = 0..4, y = (0.1, 0.9, 2.2, 2.8, 4.1): textbook OLS.
        // Sxx = 10, b = Sxy/Sxx = 9.9/10 = 0.99, ȳ = 2.02, a = 2.02 − 0.99·2 = 0.04.
        let xs = [0.0, 1.0, 2.0, 3.0, 4.0];
        let ys = [0.1, 0.9, 2.2, 2.8, 4.1];
        let res: Vec<f64> = xs.iter().zip(ys).map(|(x, y)| 0.04 + 0.99 * x - y).collect();
        let ssr: f64 = res.iter().map(|r| r * r).sum();
        let j = DMatrix::from_fn(5, 2, |k, i| if i == 0 { 1.0 } else { xs[k] });
        let u = uncertainty(&j, ssr);
        let s2 = ssr / 3.0;
        // SE(b) = s/√Sxx, SE(a) = s·√(1/n + x̄²/Sxx), corr(a, b) = −x̄/√(Sxx/n + x̄²).
        assert!((u.standard_errors[1] - (s2 / 10.0).sqrt()).abs() < 1e-12);
        assert!((u.standard_errors[0] - (s2 * (0.2 + 0.4)).sqrt()).abs() < 1e-12);
        let corr = u.correlation.unwrap()[(0, 1)];
        assert!((corr - (-2.0 / (2.0f64 + 4.0).sqrt())).abs() < 1e-12, "{corr}");
    }

    #[test]
    fn collinear_columns_are_singular() {
        let j = DMatrix::from_fn(4, 2, |k, _| k as f64 + 1.0);
        let u = uncertainty(&j, 1.0);
        assert!(u.covariance.is_none() && u.standard_errors[0].is_nan());
        assert!(u.condition_number > 1e14);
        // The combination that does not change the fit: equal and opposite scaled parameters.
        let w = &u.weakest_direction;
        assert!((w[0] + w[1]).abs() < 1e-6 && (w[0].abs() - 0.5f64.sqrt()).abs() < 1e-6, "{w:?}");
        let zero = DMatrix::from_fn(3, 2, |k, i| if i == 0 { k as f64 } else { 0.0 });
        assert_eq!(uncertainty(&zero, 1.0).no_effect, vec![1]);
    }
}
