//! `trackopt calibrate`: terrain (and unknown vehicle) parameters fitted to field measurements,
//! with leave-one-out cross-validation of how far the fit can be trusted.
//!
//! - [`spec`]: the `calibrate` section of a problem file and the measured data, checked.
//! - [`fit`]: bounded least squares (projected Levenberg–Marquardt) and the estimate's statistics.
//! - [`report`]: the Markdown report; [`plot`]: the measured-against-fitted curves as SVG.
//!
//! # Method
//! The weighted residual of quantity q in row k is w_q · w_k · (predicted − measured), in the
//! quantity's model unit (kN, fraction, m); the fit minimises their sum of squares over the box
//! of the fitted parameters. It starts from the problem's own values (clamped into the box) and
//! from `starts − 1` points of a scrambled Sobol sequence (seed [`SOBOL_SEED`]) over the box, and
//! keeps the best. Everything is deterministic.
//!
//! At the optimum, cov = s²(JᵀWJ)⁻¹ with s² = SSR/(n − p) (n weighted residuals, p parameters)
//! gives standard errors and correlations; they assume an interior optimum and a locally linear
//! model. Leave-one-out: each row in turn is dropped (all its quantities), the parameters are
//! refitted from the full fit's optimum (a warm start, not a fresh multi-start), and the dropped
//! row is predicted. Scores (RMSE, MAE, R², the t-test of Tables 4–5) are unweighted, per
//! quantity, in report units (kN, percentage points, mm).

pub mod fit;
pub mod plot;
pub mod report;
pub mod select;
pub mod spec;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::{evaluate_unchecked, Design, Performance, Terrain, Variant};
use crate::problem::Problem;
use crate::stats::{error_stats, normal_cdf};
use crate::validate::Scores;
use fit::{LmConfig, LmStatus};
use spec::{Observation, Parameter, Setup};

/// Seed of the Sobol starting points.
pub const SOBOL_SEED: u32 = 6;
/// |correlation| above which two parameters are reported as hard to tell apart.
pub const CORRELATION_WARNING: f64 = 0.95;
/// Condition number of the unit-diagonal JᵀWJ above which it is reported as near-singular: a
/// condition index √κ above 30 (Belsley, Kuh & Welsch, *Regression Diagnostics*, Wiley 1980).
pub const CONDITION_WARNING: f64 = 900.0;
/// A parameter within this fraction of its box width from a bound is "on the bound".
pub const BOUND_TOLERANCE: f64 = 1e-6;
/// Relative SSR margin within which a start counts as having reached the best fit.
pub const SAME_OPTIMUM: f64 = 1e-6;

/// One fitted parameter.
#[derive(Clone, Debug, Serialize)]
pub struct FittedParameter {
    pub name: &'static str,
    /// `terrain`, `design` or `model`.
    pub kind: &'static str,
    pub start: f64,
    pub value: f64,
    /// From cov = s²(JᵀWJ)⁻¹; null when JᵀWJ is singular.
    pub standard_error: f64,
    pub min: f64,
    pub max: f64,
    /// `min` or `max` when the fit ends on that bound.
    pub on_bound: Option<&'static str>,
    /// Smallest and largest value over the leave-one-out fits.
    pub loo_min: f64,
    pub loo_max: f64,
}

/// The Wald–Wolfowitz runs test on the signs of the residuals ordered by slip (normal
/// approximation): too few runs mean the residuals follow a pattern in slip, not noise.
#[derive(Clone, Debug, Serialize)]
pub struct RunsTest {
    /// Signs of the residuals in slip order (`+` predicted above measured, `-` below, `0` exact).
    pub signs: String,
    pub positive: usize,
    pub negative: usize,
    pub runs: usize,
    pub expected_runs: f64,
    pub z: f64,
    pub p_two_sided: f64,
}

/// How well one quantity is fitted, in report units.
#[derive(Clone, Debug, Serialize)]
pub struct QuantityFit {
    pub name: &'static str,
    pub unit: &'static str,
    /// Quantity weight of the fit.
    pub weight: f64,
    /// The problem's starting terrain and design; null when the model cannot evaluate them.
    pub start: Option<Scores>,
    pub fitted: Scores,
    /// Leave-one-out cross-validated predictions.
    pub loo: Scores,
    /// The `reference_*` column (e.g. the paper's prediction), on the rows that have it.
    pub reference: Option<Scores>,
    /// Runs test of the fitted residuals in slip order.
    pub runs: RunsTest,
}

/// One quantity at one measured row, report units.
#[derive(Clone, Debug, Serialize)]
pub struct PointValue {
    pub name: &'static str,
    pub measured: f64,
    pub start: Option<f64>,
    pub fitted: f64,
    pub loo: f64,
    pub reference: Option<f64>,
}

/// One measured row.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Line in the data file.
    pub line: usize,
    pub slip: f64,
    pub weight: f64,
    pub values: Vec<PointValue>,
    /// Motion resistance the measured drawbar pull and efficiency imply,
    /// R = DP·(μ_t(1 − i)/η − 1) with the fitted μ_t, kN (Eq. 33 solved for the thrust).
    pub implied_resistance_kn: Option<f64>,
    /// The fitted model's motion resistance R_tm, kN.
    pub model_resistance_kn: f64,
    /// Thrust the measurements imply, F = μ_t(1 − i)·DP/η (Eq. 33), kN.
    pub implied_thrust_kn: Option<f64>,
    /// The fitted model's thrust F_tt, kN.
    pub model_thrust_kn: f64,
}

/// The fitted model's resistance against what the data imply.
#[derive(Clone, Debug, Serialize)]
pub struct ResistanceCheck {
    /// R_tm of the fitted model (Eq. 21–28), kN: the same at every slip.
    pub model_kn: f64,
    /// Its internal part R_in (Eq. 27), kN: fixed by weight and speed, no terrain parameter moves it.
    pub internal_kn: f64,
    pub compaction_kn: f64,
    pub bulldozing_kn: f64,
    /// (slip, implied resistance in kN) for every row with both DP and η measured, by slip.
    pub implied: Vec<(f64, f64)>,
}

/// Does the calibrated model beat the reference prediction under cross-validation?
#[derive(Clone, Debug, Serialize)]
pub struct Verdict {
    pub reference: String,
    /// Per quantity with a reference: (name, LOO RMSE, reference RMSE, LOO better).
    pub quantities: Vec<(String, f64, f64, bool)>,
    /// Fitted parameters on a bound of their box.
    pub on_bounds: Vec<String>,
    pub beats: bool,
    pub statement: String,
    /// When it does not beat the reference: what in the model's structure stands in the way,
    /// each item computed from this calibration.
    pub evidence: Vec<String>,
    /// When it beats the reference or fits a model variant: what the data do not support, each
    /// item computed from this calibration.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub caveats: Vec<String>,
}

/// The run of the fit.
#[derive(Clone, Debug, Serialize)]
pub struct Method {
    pub algorithm: &'static str,
    pub starts: usize,
    /// Starts whose fit ended within 10⁻⁶ relative of the best SSR.
    pub reached_best: usize,
    pub best_start: usize,
    pub status: LmStatus,
    pub iterations: usize,
    pub evaluations: usize,
    pub loo: &'static str,
    pub loo_not_converged: usize,
}

/// Everything `calibrate` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    pub name: String,
    pub notes: String,
    pub model: &'static str,
    pub data: String,
    pub rows: usize,
    pub residuals: usize,
    pub unused_columns: Vec<String>,
    /// What the data's `reference_*` columns are.
    pub reference: Option<String>,
    pub method: Method,
    pub parameters: Vec<FittedParameter>,
    /// Correlation matrix of the estimates (order of `parameters`); null when singular.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// Condition number of JᵀWJ scaled to unit diagonal; null when infinite.
    pub condition_number: f64,
    /// The least-determined parameter combination (eigenvector of the smallest eigenvalue of the
    /// unit-diagonal JᵀWJ), as (name, component); reported when JᵀWJ is near-singular.
    pub weakest_direction: Vec<(&'static str, f64)>,
    /// Parameters that do not change the fit at all.
    pub no_effect: Vec<&'static str>,
    /// Weighted sum of squared residuals at the optimum, its degrees of freedom and s².
    pub ssr: f64,
    pub dof: usize,
    pub residual_variance: f64,
    pub quantities: Vec<QuantityFit>,
    pub points: Vec<Point>,
    pub resistance: ResistanceCheck,
    pub verdict: Option<Verdict>,
    pub warnings: Vec<String>,
    /// In-sample RMSE for other weights of one quantity (when the problem asks for it).
    pub tradeoff: Option<Tradeoff>,
    /// The calibrated terrain and design.
    pub terrain: Terrain,
    pub design: Design,
    /// The starting terrain and design (the problem file's).
    pub start_terrain: Terrain,
    pub start_design: Design,
    /// The fitted model variant (the problem's, with any fitted model parameter written in).
    pub variant: Variant,
    /// The selection-aware cross-validation (`calibrate.select`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub selection: Option<select::Selection>,
    /// c_t against the held μ_t (when c_t is fitted and μ_t is not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_correlation: Option<select::HeldCorrelation>,
    /// Per quantity: the slip of the row with the largest share of the leave-one-out squared
    /// error, and that share (only with a model variant).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dominant_rows: Vec<(&'static str, f64, f64)>,
}

impl Calibration {
    /// The problem's own model variant: the fitted one with each fitted model parameter back at
    /// its start.
    pub fn start_variant(&self) -> Variant {
        let mut v = self.variant;
        for p in self.parameters.iter().filter(|p| p.kind == "model") {
            if let Some(k) = Variant::parameter_index(p.name) {
                *v.parameter_mut(k) = p.start;
            }
        }
        v
    }
}

/// Evaluates parameter vectors (in their own units) over the data's slips.
pub struct Evaluator<'a> {
    pub design: Design,
    pub terrain: Terrain,
    pub variant: Variant,
    pub parameters: &'a [Parameter],
}

impl Evaluator<'_> {
    /// The design, terrain and model variant with `x` written in.
    pub fn apply(&self, x: &[f64]) -> (Design, Terrain, Variant) {
        let (mut d, mut t, mut v) = (self.design, self.terrain, self.variant);
        for (p, &x) in self.parameters.iter().zip(x) {
            p.apply(x, &mut d, &mut t, &mut v);
        }
        (d, t, v)
    }

    /// The model at each slip, or None when it refuses the inputs.
    pub fn performance(&self, x: &[f64], slips: &[f64]) -> Option<Vec<Performance>> {
        let (d, t, v) = self.apply(x);
        d.check().ok()?;
        t.check().ok()?;
        v.check().ok()?;
        slips.iter().map(|&s| evaluate_unchecked(&d, &t, s, v).ok()).collect()
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        self.parameters.iter().zip(u).map(|(p, &u)| p.min + u * (p.max - p.min)).collect()
    }
}

/// The weighted residual vector over the rows in `rows`.
fn residuals(ev: &Evaluator, setup: &Setup, weights: &[f64; 3], rows: &[usize], u: &[f64]) -> Option<Vec<f64>> {
    let slips: Vec<f64> = rows.iter().map(|&k| setup.observations[k].slip).collect();
    let perf = ev.performance(&ev.to_x(u), &slips)?;
    let mut r = Vec::new();
    for (&k, p) in rows.iter().zip(&perf) {
        let o = &setup.observations[k];
        for q in &setup.measured {
            if let Some(m) = o.measured[*q as usize] {
                r.push(weights[*q as usize] * o.weight * (q.get(p) - m));
            }
        }
    }
    Some(r)
}

fn wald_wolfowitz(residuals: &[f64]) -> RunsTest {
    let signs: Vec<bool> = residuals.iter().filter(|r| **r != 0.0).map(|r| *r > 0.0).collect();
    let n1 = signs.iter().filter(|s| **s).count();
    let n2 = signs.len() - n1;
    let runs = if signs.is_empty() { 0 } else { 1 + signs.windows(2).filter(|w| w[0] != w[1]).count() };
    let (a, b, n) = (n1 as f64, n2 as f64, signs.len() as f64);
    let expected = if n > 0.0 { 2.0 * a * b / n + 1.0 } else { f64::NAN };
    let var = if n > 1.0 { 2.0 * a * b * (2.0 * a * b - n) / (n * n * (n - 1.0)) } else { f64::NAN };
    let z = if var > 0.0 { (runs as f64 - expected) / var.sqrt() } else { f64::NAN };
    let p = if z.is_finite() { 2.0 * normal_cdf(-z.abs()) } else { f64::NAN };
    let signs = residuals
        .iter()
        .map(|r| {
            if *r > 0.0 {
                '+'
            } else if *r < 0.0 {
                '-'
            } else {
                '0'
            }
        })
        .collect();
    RunsTest { signs, positive: n1, negative: n2, runs, expected_runs: expected, z, p_two_sided: p }
}

/// Starting points in the unit box: the problem's values, then a scrambled Sobol sequence.
pub fn start_points(parameters: &[Parameter], starts: usize) -> Vec<Vec<f64>> {
    let mut out = vec![parameters.iter().map(|p| ((p.start - p.min) / (p.max - p.min)).clamp(0.0, 1.0)).collect()];
    for i in 1..starts {
        out.push(
            (0..parameters.len()).map(|d| f64::from(sobol_burley::sample(i as u32, d as u32, SOBOL_SEED))).collect(),
        );
    }
    out
}

/// Fits from every starting point; returns the runs and the index of the best (None when no
/// start can be evaluated).
fn multi_start(ev: &Evaluator, setup: &Setup, weights: &[f64; 3]) -> Option<(Vec<fit::LmResult>, usize)> {
    let all: Vec<usize> = (0..setup.observations.len()).collect();
    let f = |u: &[f64]| residuals(ev, setup, weights, &all, u);
    let starts = start_points(ev.parameters, setup.starts);
    let runs: Vec<fit::LmResult> = starts.par_iter().map(|u0| fit::minimize(&f, u0, &LmConfig::default())).collect();
    let best = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.status != LmStatus::NotEvaluable)
        .fold(None, |acc: Option<(usize, f64)>, (k, r)| match acc {
            Some((_, b)) if b <= r.ssr => acc,
            _ => Some((k, r.ssr)),
        })?
        .0;
    Some((runs, best))
}

/// One leave-one-out fold: the fit without row k, its parameters and its prediction of row k.
type Fold = (fit::LmResult, Vec<f64>, Performance);

/// Up to this many rows each leave-one-out fold is refitted ([`refit_leave_one_out`]); above it
/// the folds come from the Gauss–Newton linearisation at the full fit ([`linearised_leave_one_out`]),
/// so that the cost grows linearly with the rows.
pub const EXACT_LOO_MAX_ROWS: usize = 200;

/// The most data rows `calibrate` accepts: the multi-start fit itself is linear in the rows, but
/// each of its model evaluations covers every row.
pub const MAX_ROWS: usize = 20_000;

/// Leave-one-out folds: refits up to [`EXACT_LOO_MAX_ROWS`] rows, the linearised folds above.
fn leave_one_out(ev: &Evaluator, setup: &Setup, weights: &[f64; 3], u_best: &[f64]) -> Option<Vec<Fold>> {
    if setup.observations.len() <= EXACT_LOO_MAX_ROWS {
        refit_leave_one_out(ev, setup, weights, u_best)
    } else {
        linearised_leave_one_out(ev, setup, weights, u_best)
    }
}

/// How the folds are computed, for the report.
fn loo_method(rows: usize) -> &'static str {
    if rows <= EXACT_LOO_MAX_ROWS {
        "each fold refitted from the full fit's optimum (warm start)"
    } else {
        "each fold by one Gauss-Newton step from the full fit without its row (the leverage formula on the \
         linearisation at the optimum), then the model at the fold's parameters"
    }
}

/// Approximate leave-one-out for least squares: one Newton step from the full fit. With r the
/// residuals and J their Jacobian at the full fit u*, the objective ½Σr² has gradient g = Jᵀr
/// (zero in the interior variables at the optimum) and Hessian H = JᵀJ + Σᵢ rᵢ∇²rᵢ; row k (its
/// residual block r_k, J_k) contributes g_k = J_kᵀr_k and H_k = J_kᵀJ_k + Σ_{i∈k} rᵢ∇²rᵢ.
/// Without row k the Newton step is u₋ₖ = u* − (H − H_k)⁻¹(g − g_k) over the box
/// ([`box_newton_step`]). For a model linear in u this is the exact leave-one-out (the
/// hat-matrix identity e₋ₖ = (I − H_kk)⁻¹ r_k); the second-derivative term keeps it close for
/// the large residuals of a model that cannot match every row (Gauss–Newton alone, JᵀJ, is off
/// by up to 1.4 kN on the Kubota rows), and the step is held within [`LOO_TRUST_RADIUS`]. H comes from central differences of the per-row
/// gradients J_kᵀr_k (2p + 1 Jacobians of the whole data); the row's prediction is the model at
/// u₋ₖ. Linear in the rows.
fn linearised_leave_one_out(ev: &Evaluator, setup: &Setup, weights: &[f64; 3], u_best: &[f64]) -> Option<Vec<Fold>> {
    use nalgebra::{DMatrix, DVector};
    let n = setup.observations.len();
    let p = u_best.len();
    let all: Vec<usize> = (0..n).collect();
    let f = |u: &[f64]| residuals(ev, setup, weights, &all, u);
    let fd = LmConfig::default().fd_step;
    let at = |u: &[f64]| -> Option<(Vec<f64>, DMatrix<f64>)> {
        let r = f(u)?;
        let (j, _) = fit::jacobian(&f, u, &r, fd);
        Some((r, j))
    };
    let (r, j) = at(u_best)?;
    // Residual rows of each data row, in the order `residuals` writes them.
    let mut block = Vec::with_capacity(n);
    let mut start = 0;
    for o in &setup.observations {
        let m = setup.measured.iter().filter(|q| o.measured[**q as usize].is_some()).count();
        block.push(start..start + m);
        start += m;
    }
    let row_gradient = |r: &[f64], j: &DMatrix<f64>, k: usize| -> DVector<f64> {
        DVector::from_fn(p, |i, _| block[k].clone().map(|row| j[(row, i)] * r[row]).sum())
    };
    // Per-row Hessian columns: central differences of J_kᵀr_k (one-sided at a bound).
    const H2: f64 = 1e-4;
    let mut columns: Vec<Vec<DVector<f64>>> = vec![Vec::with_capacity(p); n];
    for i in 0..p {
        let (lo, hi) = ((u_best[i] - H2).max(0.0), (u_best[i] + H2).min(1.0));
        let shifted = |x: f64| {
            let mut v = u_best.to_vec();
            v[i] = x;
            at(&v)
        };
        let (rl, jl) = shifted(lo)?;
        let (rh, jh) = shifted(hi)?;
        for (k, col) in columns.iter_mut().enumerate() {
            col.push((row_gradient(&rh, &jh, k) - row_gradient(&rl, &jl, k)) / (hi - lo));
        }
    }
    let hessian_k = |k: usize| DMatrix::from_fn(p, p, |a, b| 0.5 * (columns[k][b][a] + columns[k][a][b]));
    let mut h = DMatrix::zeros(p, p);
    for k in 0..n {
        h += hessian_k(k);
    }
    let g = j.transpose() * DVector::from_column_slice(&r);
    (0..n)
        .into_par_iter()
        .map(|k| {
            // The full fit is stationary in its interior variables (its gradient there is zero up
            // to the fit's tolerance, and is taken as zero so that only the dropped row moves
            // them); at a bound the true gradient decides whether the variable stays.
            let g_full = DVector::from_fn(p, |i, _| if u_best[i] > 0.0 && u_best[i] < 1.0 { 0.0 } else { g[i] });
            let gk = g_full - row_gradient(&r, &j, k);
            let hk = &h - hessian_k(k);
            // Where the second-derivative term leaves the Hessian indefinite, the Newton step is
            // no minimiser: Gauss–Newton's JᵀJ − J_kᵀJ_k (positive semidefinite) is used instead.
            let hk = if hk.clone().cholesky().is_some() {
                hk
            } else {
                let mut a = j.transpose() * &j;
                for row in block[k].clone() {
                    for i in 0..p {
                        for l in 0..p {
                            a[(i, l)] -= j[(row, i)] * j[(row, l)];
                        }
                    }
                }
                a
            };
            let u = box_newton_step(&hk, &gk, u_best);
            let xk = ev.to_x(&u);
            let perf = ev.performance(&xk, &[setup.observations[k].slip])?[0];
            let res = fit::LmResult {
                u,
                residuals: Vec::new(),
                ssr: f64::NAN,
                iterations: 1,
                evaluations: 1,
                status: LmStatus::Converged,
            };
            Some((res, xk, perf))
        })
        .collect()
}

/// How far (in the unit box) a linearised fold may move from the full fit: the quadratic model is
/// trusted this far only. The refitted folds of the Kubota data move at most 0.007.
pub const LOO_TRUST_RADIUS: f64 = 0.02;

/// The minimiser of the quadratic model ½δᵀAδ + gᵀδ over the unit box intersected with the trust
/// box of [`LOO_TRUST_RADIUS`] around `u`, by active sets: a variable held at a bound of the unit
/// box by the gradient, or whose step would cross a bound, is fixed at that bound and the step
/// re-solved for the rest (at most p rounds).
fn box_newton_step(a: &nalgebra::DMatrix<f64>, g: &nalgebra::DVector<f64>, u: &[f64]) -> Vec<f64> {
    let p = u.len();
    let lo: Vec<f64> = u.iter().map(|x| (x - LOO_TRUST_RADIUS).max(0.0)).collect();
    let hi: Vec<f64> = u.iter().map(|x| (x + LOO_TRUST_RADIUS).min(1.0)).collect();
    let mut fixed: Vec<Option<f64>> = (0..p)
        .map(|i| {
            if u[i] <= 0.0 && g[i] > 0.0 {
                Some(0.0)
            } else if u[i] >= 1.0 && g[i] < 0.0 {
                Some(1.0)
            } else {
                None
            }
        })
        .collect();
    for _ in 0..=p {
        let free: Vec<usize> = (0..p).filter(|&i| fixed[i].is_none()).collect();
        if free.is_empty() {
            break;
        }
        let delta_fixed = |l: usize| fixed[l].map_or(0.0, |b| b - u[l]);
        // A_ff δ_f = −(g_f + A_fb δ_b)
        let af = nalgebra::DMatrix::from_fn(free.len(), free.len(), |i, l| a[(free[i], free[l])]);
        let rhs = nalgebra::DVector::from_fn(free.len(), |i, _| {
            -(g[free[i]] + (0..p).map(|l| a[(free[i], l)] * delta_fixed(l)).sum::<f64>())
        });
        let Some(step) = af.lu().solve(&rhs) else { break };
        let mut crossed = false;
        for (i, &v) in free.iter().enumerate() {
            let to = u[v] + step[i];
            if !to.is_finite() || to < lo[v] {
                fixed[v] = Some(lo[v]);
                crossed = true;
            } else if to > hi[v] {
                fixed[v] = Some(hi[v]);
                crossed = true;
            }
        }
        if !crossed {
            let mut out: Vec<f64> = (0..p).map(|l| fixed[l].unwrap_or(u[l])).collect();
            for (i, &v) in free.iter().enumerate() {
                out[v] = u[v] + step[i];
            }
            return out;
        }
    }
    (0..p).map(|l| fixed[l].unwrap_or(u[l])).collect()
}

/// Refits without each row in turn, starting from `u_best`; None when a fold's optimum cannot
/// predict its row.
fn refit_leave_one_out(ev: &Evaluator, setup: &Setup, weights: &[f64; 3], u_best: &[f64]) -> Option<Vec<Fold>> {
    let n = setup.observations.len();
    (0..n)
        .into_par_iter()
        .map(|k| {
            let rows: Vec<usize> = (0..n).filter(|&r| r != k).collect();
            let f = |u: &[f64]| residuals(ev, setup, weights, &rows, u);
            let r = fit::minimize(&f, u_best, &LmConfig::default());
            let xk = ev.to_x(&r.u);
            let perf = ev.performance(&xk, &[setup.observations[k].slip])?[0];
            Some((r, xk, perf))
        })
        .collect()
}

/// RMSE per measured quantity (report units) of predictions `perf[k]` for row k.
fn rmse_by_quantity(setup: &Setup, perf: &[Performance]) -> Vec<(&'static str, f64)> {
    setup
        .measured
        .iter()
        .map(|&m| {
            let (pred, meas): (Vec<f64>, Vec<f64>) = setup
                .observations
                .iter()
                .zip(perf)
                .filter_map(|(o, p)| {
                    o.measured[m as usize].map(|v| (m.report_scale() * m.get(p), m.report_scale() * v))
                })
                .unzip();
            (m.name(), error_stats(&pred, &meas).rmse)
        })
        .collect()
}

/// One weight of a trade-off sweep: in-sample and leave-one-out RMSE of each quantity (report
/// units).
#[derive(Clone, Debug, Serialize)]
pub struct TradeoffRow {
    pub weight: f64,
    pub rmse: Vec<(&'static str, f64)>,
    pub loo_rmse: Vec<(&'static str, f64)>,
    pub on_bounds: Vec<&'static str>,
    /// Every quantity with a reference has a smaller in-sample RMSE than the reference.
    pub beats_reference: Option<bool>,
    /// The same with the leave-one-out RMSE.
    pub loo_beats_reference: Option<bool>,
}

/// The trade-off sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Tradeoff {
    pub quantity: &'static str,
    pub rows: Vec<TradeoffRow>,
}

fn tradeoff(ev: &Evaluator, setup: &Setup, quantities: &[QuantityFit]) -> Option<Tradeoff> {
    let (q, ws) = setup.tradeoff.as_ref()?;
    let slips: Vec<f64> = setup.observations.iter().map(|o| o.slip).collect();
    let rows = ws
        .iter()
        .filter_map(|&w| {
            let mut weights = setup.weights;
            weights[*q as usize] = w;
            let (runs, best) = multi_start(ev, setup, &weights)?;
            let u = &runs[best].u;
            let perf = ev.performance(&ev.to_x(u), &slips)?;
            let rmse = rmse_by_quantity(setup, &perf);
            let folds = leave_one_out(ev, setup, &weights, u)?;
            let loo_perf: Vec<Performance> = folds.iter().map(|f| f.2).collect();
            let loo_rmse = rmse_by_quantity(setup, &loo_perf);
            let beats = |scores: &[(&'static str, f64)]| {
                let refs: Vec<(f64, f64)> = quantities
                    .iter()
                    .filter_map(|qf| {
                        let r = qf.reference.as_ref()?;
                        scores.iter().find(|x| x.0 == qf.name).map(|x| (x.1, r.rmse))
                    })
                    .collect();
                (!refs.is_empty()).then(|| refs.iter().all(|(a, b)| a < b))
            };
            let on_bounds = setup
                .parameters
                .iter()
                .zip(u)
                .filter(|(_, &u)| u <= BOUND_TOLERANCE || u >= 1.0 - BOUND_TOLERANCE)
                .map(|(p, _)| p.name)
                .collect();
            Some(TradeoffRow {
                weight: w,
                beats_reference: beats(&rmse),
                loo_beats_reference: beats(&loo_rmse),
                rmse,
                loo_rmse,
                on_bounds,
            })
        })
        .collect();
    Some(Tradeoff { quantity: q.name(), rows })
}

/// The fit of each measured quantity: start, fitted, leave-one-out and reference scores, and the
/// runs test of its residuals in slip order.
fn quantity_fits(
    setup: &Setup,
    slips: &[f64],
    fitted: &[Performance],
    folds: &[Fold],
    start_perf: Option<&[Performance]>,
) -> Vec<QuantityFit> {
    let all: Vec<usize> = (0..setup.observations.len()).collect();
    let mut quantities = Vec::new();
    for &q in &setup.measured {
        let qi = q as usize;
        let s = q.report_scale();
        let rows: Vec<usize> = all.iter().copied().filter(|&k| setup.observations[k].measured[qi].is_some()).collect();
        let meas: Vec<f64> = rows.iter().map(|&k| s * setup.observations[k].measured[qi].unwrap_or(f64::NAN)).collect();
        let fit_v: Vec<f64> = rows.iter().map(|&k| s * q.get(&fitted[k])).collect();
        let loo_v: Vec<f64> = rows.iter().map(|&k| s * q.get(&folds[k].2)).collect();
        let start = start_perf.map(|sp| {
            let v: Vec<f64> = rows.iter().map(|&k| s * q.get(&sp[k])).collect();
            Scores::from(error_stats(&v, &meas))
        });
        let ref_rows: Vec<usize> =
            rows.iter().copied().filter(|&k| setup.observations[k].reference[qi].is_some()).collect();
        let reference = (!ref_rows.is_empty()).then(|| {
            let v: Vec<f64> =
                ref_rows.iter().map(|&k| s * setup.observations[k].reference[qi].unwrap_or(0.0)).collect();
            let m: Vec<f64> = ref_rows.iter().map(|&k| s * setup.observations[k].measured[qi].unwrap_or(0.0)).collect();
            Scores::from(error_stats(&v, &m))
        });
        // Residuals in slip order for the runs test.
        let mut ordered: Vec<(f64, f64)> =
            rows.iter().zip(fit_v.iter().zip(&meas)).map(|(&k, (f, m))| (slips[k], f - m)).collect();
        ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
        let res: Vec<f64> = ordered.iter().map(|r| r.1).collect();
        quantities.push(QuantityFit {
            name: q.name(),
            unit: q.report_unit(),
            weight: setup.weights[qi],
            start,
            fitted: error_stats(&fit_v, &meas),
            loo: error_stats(&loo_v, &meas),
            reference,
            runs: wald_wolfowitz(&res),
        });
    }
    quantities
}

/// Every data row with its measured, start, fitted, leave-one-out and reference values, and the
/// resistance and thrust the measurements imply.
fn data_points(
    setup: &Setup,
    mu_t: f64,
    fitted: &[Performance],
    folds: &[Fold],
    start_perf: Option<&[Performance]>,
) -> Vec<Point> {
    let n_rows = setup.observations.len();
    (0..n_rows)
        .map(|k| {
            let o: &Observation = &setup.observations[k];
            let values = setup
                .measured
                .iter()
                .filter_map(|&q| {
                    let (qi, s) = (q as usize, q.report_scale());
                    o.measured[qi].map(|m| PointValue {
                        name: q.name(),
                        measured: s * m,
                        start: start_perf.map(|sp| s * q.get(&sp[k])),
                        fitted: s * q.get(&fitted[k]),
                        loo: s * q.get(&folds[k].2),
                        reference: o.reference[qi].map(|v| s * v),
                    })
                })
                .collect();
            let thrust = match (o.measured[0], o.measured[1]) {
                (Some(dp), Some(te)) if te > 0.0 => Some(mu_t * (1.0 - o.slip) * dp / te),
                _ => None,
            };
            let implied = thrust.zip(o.measured[0]).map(|(f, dp)| f - dp);
            Point {
                line: o.line,
                slip: o.slip,
                weight: o.weight,
                values,
                implied_resistance_kn: implied,
                model_resistance_kn: fitted[k].resistance_kn,
                implied_thrust_kn: thrust,
                model_thrust_kn: fitted[k].thrust_kn,
            }
        })
        .collect()
}

/// The model's resistance beside the resistance the measurements imply, in slip order.
fn resistance_check(points: &[Point], fitted: &[Performance]) -> ResistanceCheck {
    let mut implied: Vec<(f64, f64)> =
        points.iter().filter_map(|pt| pt.implied_resistance_kn.map(|r| (pt.slip, r))).collect();
    implied.sort_by(|a, b| a.0.total_cmp(&b.0));
    ResistanceCheck {
        model_kn: fitted[0].resistance_kn,
        internal_kn: fitted[0].internal_kn,
        compaction_kn: fitted[0].compaction_kn,
        bulldozing_kn: fitted[0].bulldozing_kn,
        implied,
    }
}

/// The fitted parameters with their standard errors, bounds and leave-one-out spread.
fn fitted_parameters(
    setup: &Setup,
    u_best: &[f64],
    x: &[f64],
    unc: &fit::Uncertainty,
    folds: &[Fold],
) -> Vec<FittedParameter> {
    setup
        .parameters
        .iter()
        .enumerate()
        .map(|(i, par)| {
            let on_bound = if u_best[i] <= BOUND_TOLERANCE {
                Some("min")
            } else if u_best[i] >= 1.0 - BOUND_TOLERANCE {
                Some("max")
            } else {
                None
            };
            let fold_values = folds.iter().map(|f| f.1[i]);
            FittedParameter {
                name: par.name,
                kind: par.kind(),
                start: par.start,
                value: x[i],
                standard_error: unc.standard_errors[i],
                min: par.min,
                max: par.max,
                on_bound,
                loo_min: fold_values.clone().fold(f64::INFINITY, f64::min),
                loo_max: fold_values.fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect()
}

/// Runs the calibration of a problem with a `calibrate` section.
pub fn calibrate(problem: &Problem) -> Result<Calibration> {
    calibrate_with_progress(problem, &crate::progress::Quiet)
}

/// [`calibrate`], reporting its stages to `progress`: the multi-start fit, the leave-one-out
/// refits, and the weight trade-off when the problem asks for one.
pub fn calibrate_with_progress(problem: &Problem, progress: &dyn crate::progress::Progress) -> Result<Calibration> {
    let setup = spec::setup(problem)?;
    progress.begin("calibrate: fit, leave-one-out, trade-off", Some(2 + u64::from(setup.tradeoff.is_some())));
    let cal = calibrate_setup(problem, &setup, progress);
    progress.finish();
    cal
}

fn calibrate_setup(
    problem: &Problem,
    setup: &spec::Setup,
    progress: &dyn crate::progress::Progress,
) -> Result<Calibration> {
    let ev = Evaluator {
        design: problem.design,
        terrain: problem.terrain,
        variant: problem.variant,
        parameters: &setup.parameters,
    };
    let p = setup.parameters.len();
    let n_rows = setup.observations.len();
    let all: Vec<usize> = (0..n_rows).collect();

    // Multi-start fit.
    let f_all = |u: &[f64]| residuals(&ev, setup, &setup.weights, &all, u);
    let (runs, best_start) = multi_start(&ev, setup, &setup.weights).ok_or_else(|| {
        Error::input(
            &problem.file,
            "calibrate.fit",
            "the model cannot be evaluated at any starting point (every start buries the idler or the sprocket, \
             or breaks a design limit); narrow the bounds",
        )
    })?;
    progress.step();
    let best = &runs[best_start];
    let reached_best = runs.iter().filter(|r| r.ssr <= best.ssr * (1.0 + SAME_OPTIMUM) + 1e-300).count();
    let x = ev.to_x(&best.u);
    let n_res = best.residuals.len();

    // Statistics of the estimate: J in the parameters' units.
    let (mut j, _) = fit::jacobian(&f_all, &best.u, &best.residuals, LmConfig::default().fd_step);
    for (i, par) in setup.parameters.iter().enumerate() {
        let width = par.max - par.min;
        for k in 0..n_res {
            j[(k, i)] /= width;
        }
    }
    let unc = fit::uncertainty(&j, best.ssr);

    // Leave-one-out, warm-started from the full fit.
    let folds = leave_one_out(&ev, setup, &setup.weights, &best.u)
        .ok_or_else(|| Error::Runtime("a leave-one-out fit ended where the model cannot be evaluated".into()))?;
    progress.step();

    // Predictions at the data.
    let slips: Vec<f64> = setup.observations.iter().map(|o| o.slip).collect();
    let fitted =
        ev.performance(&x, &slips).ok_or_else(|| Error::Runtime("the fitted model cannot be evaluated".into()))?;
    let start_perf = crate::sweep::sweep(&problem.design, &problem.terrain, problem.variant, &slips).ok();
    let (design, terrain, variant) = ev.apply(&x);

    let quantities = quantity_fits(setup, &slips, &fitted, &folds, start_perf.as_deref());
    let points = data_points(setup, design.transmission_efficiency, &fitted, &folds, start_perf.as_deref());
    let resistance = resistance_check(&points, &fitted);
    let parameters = fitted_parameters(setup, &best.u, &x, &unc, &folds);

    let loo_not_converged = folds.iter().filter(|f| f.0.status == LmStatus::MaxIterations).count();
    let method = Method {
        algorithm: "projected Levenberg-Marquardt (box-constrained, active set), central-difference Jacobian",
        starts: setup.starts,
        reached_best,
        best_start,
        status: best.status,
        iterations: best.iterations,
        evaluations: runs.iter().map(|r| r.evaluations).sum(),
        loo: loo_method(n_rows),
        loo_not_converged,
    };

    let correlation = unc.correlation.as_ref().map(|c| (0..p).map(|i| (0..p).map(|k| c[(i, k)]).collect()).collect());
    let mut cal = Calibration {
        name: problem.name.clone(),
        notes: problem.notes.clone(),
        model: problem.variant.name(),
        data: setup.spec.data.clone(),
        rows: n_rows,
        residuals: n_res,
        unused_columns: setup.unused_columns.clone(),
        reference: setup.spec.reference.clone(),
        method,
        parameters,
        correlation,
        condition_number: unc.condition_number,
        weakest_direction: if unc.condition_number > CONDITION_WARNING {
            setup.parameters.iter().zip(&unc.weakest_direction).map(|(p, &v)| (p.name, v)).collect()
        } else {
            Vec::new()
        },
        no_effect: unc.no_effect.iter().map(|&i| setup.parameters[i].name).collect(),
        ssr: best.ssr,
        dof: n_res - p,
        residual_variance: unc.residual_variance,
        quantities,
        points,
        resistance,
        verdict: None,
        warnings: Vec::new(),
        tradeoff: None,
        terrain,
        design,
        start_terrain: problem.terrain,
        start_design: problem.design,
        variant,
        selection: None,
        held_correlation: None,
        dominant_rows: Vec::new(),
    };
    if !problem.variant.is_reading_only() {
        cal.held_correlation = select::held_correlation(&ev, setup, &best.u);
        let loo: Vec<Performance> = folds.iter().map(|f| f.2).collect();
        cal.dominant_rows = select::dominant_rows(setup, &loo);
    }
    let references: Vec<(&'static str, f64)> =
        cal.quantities.iter().filter_map(|q| q.reference.as_ref().map(|r| (q.name, r.rmse))).collect();
    cal.selection = select::selection(problem, setup, &references)?;
    cal.tradeoff = tradeoff(&ev, setup, &cal.quantities);
    if cal.tradeoff.is_some() {
        progress.step();
    }
    cal.warnings = warnings(&cal);
    cal.verdict = verdict(&cal, setup.spec.reference.as_deref());
    Ok(cal)
}

fn warnings(c: &Calibration) -> Vec<String> {
    let mut w = Vec::new();
    for p in &c.parameters {
        if let Some(b) = p.on_bound {
            let v = if b == "min" { p.min } else { p.max };
            w.push(format!(
                "`{}` ends on its {b} bound {v}: the data push it further; its standard error assumes an interior \
                 optimum and is not a confidence statement",
                p.name
            ));
        }
    }
    if let Some(corr) = &c.correlation {
        for (i, row) in corr.iter().enumerate() {
            for (k, &r) in row.iter().enumerate().skip(i + 1) {
                if r.abs() > CORRELATION_WARNING {
                    w.push(format!(
                        "`{}` and `{}` cannot be told apart by these data: correlation {r:.4}",
                        c.parameters[i].name, c.parameters[k].name
                    ));
                }
            }
        }
    }
    let direction = || {
        let mut v: Vec<&(&str, f64)> = c.weakest_direction.iter().filter(|x| x.1.abs() >= 0.1).collect();
        v.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        v.iter().map(|(n, x)| format!("{x:+.2}·`{n}`")).collect::<Vec<_>>().join(" ")
    };
    if !c.no_effect.is_empty() {
        w.push(format!(
            "{} do not change the fit at all (zero Jacobian column); no standard errors",
            c.no_effect.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        ));
    } else if c.correlation.is_none() {
        w.push(format!(
            "JᵀWJ is singular (condition number {}): the combination {} (in each parameter's curvature scale) does not \
             change the fit; no standard errors",
            crate::table::sig(c.condition_number, 3),
            direction()
        ));
    } else if c.condition_number > CONDITION_WARNING {
        w.push(format!(
            "JᵀWJ is near-singular: condition number {} of its unit-diagonal form (above {CONDITION_WARNING}, a \
             condition index above 30); the data hardly fix the combination {}",
            crate::table::sig(c.condition_number, 3),
            direction()
        ));
    }
    if c.method.status == LmStatus::MaxIterations {
        w.push("the best fit stopped at the iteration limit".into());
    }
    if c.method.starts > 1 && c.method.reached_best == 1 {
        w.push(format!(
            "only 1 of {} starts reached the best fit: there may be a better optimum elsewhere",
            c.method.starts
        ));
    }
    if c.method.loo_not_converged > 0 {
        w.push(format!("{} leave-one-out fits stopped at the iteration limit", c.method.loo_not_converged));
    }
    for q in &c.quantities {
        if q.runs.p_two_sided < 0.05 {
            w.push(format!(
                "the {} residuals follow a pattern in slip: {} sign runs where {:.1} are expected by chance \
                 (runs test p = {}); the model's shape, not noise, limits this fit",
                q.name,
                q.runs.runs,
                q.runs.expected_runs,
                crate::table::sig(q.runs.p_two_sided, 2)
            ));
        }
    }
    w
}

fn verdict(c: &Calibration, reference: Option<&str>) -> Option<Verdict> {
    let quantities: Vec<(String, f64, f64, bool)> = c
        .quantities
        .iter()
        .filter_map(|q| q.reference.as_ref().map(|r| (q.name.to_string(), q.loo.rmse, r.rmse, q.loo.rmse < r.rmse)))
        .collect();
    if quantities.is_empty() {
        return None;
    }
    let on_bounds: Vec<String> =
        c.parameters.iter().filter(|p| p.on_bound.is_some()).map(|p| p.name.to_string()).collect();
    // Better under cross-validation in every quantity; parameters on a bound do not change that,
    // but they are the first caveat.
    let beats = quantities.iter().all(|q| q.3);
    let reference = reference.unwrap_or("the reference prediction").to_string();
    let unit = |name: &str| c.quantities.iter().find(|q| q.name == name).map_or("", |q| q.unit);
    let parts: Vec<String> = quantities
        .iter()
        .map(|(name, loo, r, better)| {
            format!(
                "{name} {} vs {} {} ({})",
                crate::table::sig(*loo, 3),
                crate::table::sig(*r, 3),
                unit(name),
                if *better { "better" } else { "worse" }
            )
        })
        .collect();
    let mut statement = format!(
        "Under leave-one-out cross-validation the calibrated model {} {reference}: RMSE {}.",
        if beats { "beats" } else { "does not beat" },
        parts.join("; ")
    );
    if !on_bounds.is_empty() && beats {
        statement.push_str(&format!(
            " Parameters on a bound of the fit box: {} (the fit wants values outside it: those values are the box's \
             edge, not estimates).",
            on_bounds.join(", ")
        ));
    } else if !on_bounds.is_empty() {
        statement.push_str(&format!(
            " Parameters on a bound of the fit box: {} (the fit wants values outside it; a calibration whose box is \
             the plausible range must keep every parameter inside it).",
            on_bounds.join(", ")
        ));
    }
    if let Some(t) = &c.tradeoff {
        let list = |f: &dyn Fn(&TradeoffRow) -> bool| -> Vec<String> {
            t.rows.iter().filter(|r| f(r)).map(|r| crate::table::num(r.weight)).collect()
        };
        let loo = list(&|r| r.loo_beats_reference == Some(true));
        let ins = list(&|r| r.beats_reference == Some(true));
        statement.push_str(&format!(" Trade-off sweep over the weight of `{}` ({} fits): ", t.quantity, t.rows.len()));
        statement.push_str(&if loo.is_empty() {
            format!("no weight beats {reference} in every quantity under cross-validation")
        } else {
            format!("weights {} beat {reference} in every quantity under cross-validation", loo.join(", "))
        });
        statement.push_str(&if ins.is_empty() {
            ", nor in-sample.".to_string()
        } else {
            format!("; in-sample (optimistic) weights {} do.", ins.join(", "))
        });
    }
    let evidence = if beats { Vec::new() } else { evidence(c) };
    let caveats = if beats || !c.variant.is_reading_only() { caveats(c, &reference) } else { Vec::new() };
    Some(Verdict { reference, quantities, on_bounds, beats, statement, evidence, caveats })
}

/// What a calibration that beats the reference, or fits a model variant, does not establish:
/// each item computed from this calibration.
fn caveats(c: &Calibration, reference: &str) -> Vec<String> {
    use crate::table::{num, sig};
    let mut out = Vec::new();
    for p in c.parameters.iter().filter(|p| p.on_bound.is_some()) {
        let (b, v) = if p.on_bound == Some("min") { ("bottom", p.min) } else { ("top", p.max) };
        out.push(format!(
            "`{}` sits on the {b} of the fit box ({}): the data want a value beyond the box, so its fitted value is the \
             box's edge and its standard error means nothing.",
            p.name,
            num(v)
        ));
    }
    if let Some(corr) = &c.correlation {
        for (i, row) in corr.iter().enumerate() {
            for (k, &r) in row.iter().enumerate().skip(i + 1) {
                if r.abs() > CORRELATION_WARNING {
                    out.push(format!(
                        "`{}` and `{}` cannot be told apart by these data (correlation of the estimates {r:.4}).",
                        c.parameters[i].name, c.parameters[k].name
                    ));
                }
            }
        }
    }
    if let Some(h) = &c.held_correlation {
        out.push(format!(
            "`{}` against `{}` (held at {}): had both been fitted, their estimates would correlate at {:.4} (from JᵀWJ \
             over {}), so {}.",
            h.fitted,
            h.held,
            num(h.held_value),
            h.correlation,
            h.over.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "),
            if h.correlation.abs() > CORRELATION_WARNING {
                "these data cannot tell a running-gear loss from a transmission loss: the fitted value is the loss the \
                 data see with μ_t as assumed"
            } else {
                "these data tell them apart only partly"
            }
        ));
    }
    for q in &c.quantities {
        out.push(format!(
            "Runs test of the {} residuals (fitted − measured, slip ascending, `{}`): {} runs where {:.1} are expected \
             by chance (p = {}){}.",
            q.name,
            q.runs.signs,
            q.runs.runs,
            q.runs.expected_runs,
            sig(q.runs.p_two_sided, 2),
            if q.runs.p_two_sided < 0.05 {
                ": the residuals follow a pattern in slip, the fitted shape differs from the data's"
            } else {
                ": no pattern in slip at the 5 % level"
            }
        ));
    }
    for &(name, slip, share) in &c.dominant_rows {
        if share >= 0.25 {
            out.push(format!(
                "The row at slip {} carries {:.0} % of the leave-one-out squared error of {name}: that score rests \
                 largely on one row.",
                num(slip),
                100.0 * share
            ));
        }
    }
    if let Some(s) = &c.selection {
        let parts: Vec<String> = s
            .loo_rmse
            .iter()
            .map(|(name, r)| {
                let unit = c.quantities.iter().find(|q| q.name == *name).map_or("", |q| q.unit);
                format!("{name} {} {unit}", sig(*r, 3))
            })
            .collect();
        out.push(format!(
            "Selection-aware check (the variant chosen by AICc on the training rows of each fold, among {} \
             candidates): leave-one-out RMSE {}, which {} {reference}; the full data choose `{}`, the folds chose {}.",
            s.candidates.len(),
            parts.join(", "),
            match s.beats_reference {
                Some(true) => "beats",
                Some(false) => "does not beat",
                None => "has no reference to beat in",
            },
            s.chosen_on_all_rows,
            s.candidates
                .iter()
                .filter(|k| k.chosen_in_folds > 0)
                .map(|k| format!("`{}` in {} of {}", k.model, k.chosen_in_folds, s.chosen_per_fold.len()))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    out.push(format!(
        "The evidence is {} rows of one vehicle (one design, `{}`): a variant that fits them is supported for this \
         vehicle on this peat, not shown to transfer to another design.",
        c.rows, c.data
    ));
    out
}

/// Structural reasons a calibration cannot match the data, each from this calibration's numbers.
fn evidence(c: &Calibration) -> Vec<String> {
    use crate::table::{num, sig};
    let mut out = Vec::new();
    let r = &c.resistance;
    if let (Some(lo), Some(hi)) = (r.implied.first(), r.implied.last()) {
        let below = r.implied.iter().filter(|x| x.1 < r.internal_kn).count();
        let mut s = format!(
            "Motion resistance does not depend on slip in the model (Eq. 21–28): the fit settles on {} kN at every \
             slip, while the measured drawbar pull and efficiency imply {} kN at slip {} and {} kN at slip {} \
             (Eq. 33 solved for the thrust).",
            sig(r.model_kn, 3),
            sig(lo.1, 3),
            num(lo.0),
            sig(hi.1, 3),
            num(hi.0)
        );
        if below > 0 {
            let min = r.implied.iter().fold((f64::NAN, f64::INFINITY), |a, x| if x.1 < a.1 { *x } else { a });
            s.push_str(&format!(
                " The internal resistance alone, {} kN (Eq. 27: weight and speed only), exceeds the implied \
                 resistance at {below} of {} slips (lowest {} kN at slip {}), so no terrain can match both \
                 measurements of those rows.",
                sig(r.internal_kn, 3),
                r.implied.len(),
                sig(min.1, 3),
                num(min.0)
            ));
        }
        out.push(s);
    }
    let mut thrust: Vec<(f64, f64, f64)> =
        c.points.iter().filter_map(|p| p.implied_thrust_kn.map(|f| (p.slip, f, p.model_thrust_kn))).collect();
    thrust.sort_by(|a, b| a.0.total_cmp(&b.0));
    if thrust.len() >= 4 {
        let (q1, last) = (thrust[thrust.len() / 4], thrust[thrust.len() - 1]);
        out.push(format!(
            "Thrust shape: at slip {} (the lower quartile of the measured slips) the fitted thrust is already {:.0} % \
             of its value at slip {}, while the thrust the measurements imply, μ_t(1 − i)·DP/η, is {:.0} % of its \
             value there ({} of {} kN). One shear modulus K cannot give both the early rise the efficiency needs and \
             the late growth the drawbar pull shows.",
            num(q1.0),
            100.0 * q1.2 / last.2,
            num(last.0),
            100.0 * q1.1 / last.1,
            sig(q1.1, 3),
            sig(last.1, 3)
        ));
    }
    for q in &c.quantities {
        if q.runs.p_two_sided < 0.05 {
            out.push(format!(
                "The {} residuals (fitted − measured, slip ascending) run `{}`: {} runs where {:.1} are expected by \
                 chance (p = {}): the fitted curve's shape in slip differs from the data's, the misfit is not noise.",
                q.name,
                q.runs.signs,
                q.runs.runs,
                q.runs.expected_runs,
                sig(q.runs.p_two_sided, 2)
            ));
        }
    }
    if let Some(t) = &c.tradeoff {
        let refs: Vec<(&str, f64)> =
            c.quantities.iter().filter_map(|q| q.reference.as_ref().map(|r| (q.name, r.rmse))).collect();
        let get = |v: &[(&str, f64)], name: &str| v.iter().find(|x| x.0 == name).map_or(f64::NAN, |x| x.1);
        for &(name, ref_rmse) in &refs {
            // Over the sweep rows whose cross-validated `name` RMSE beats the reference, the best
            // cross-validated RMSE of every other quantity.
            let rows: Vec<&TradeoffRow> = t.rows.iter().filter(|row| get(&row.loo_rmse, name) < ref_rmse).collect();
            for &(other, other_ref) in refs.iter().filter(|x| x.0 != name) {
                let best = rows.iter().map(|row| get(&row.loo_rmse, other)).fold(f64::INFINITY, f64::min);
                if rows.is_empty() {
                    out.push(format!(
                        "No weight in the trade-off sweep brings the cross-validated {name} RMSE below the \
                         reference's {}.",
                        sig(ref_rmse, 3)
                    ));
                } else if best >= other_ref {
                    out.push(format!(
                        "Trade-off (cross-validated): every fit of the sweep with {name} RMSE below the reference's {} \
                         has {other} RMSE {} or more (reference {}); one set of parameters cannot serve both.",
                        sig(ref_rmse, 3),
                        sig(best, 3),
                        sig(other_ref, 3)
                    ));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Measured: 0.199 kN and 0.077 (the low-slip row 1, which the model cannot match, is the
    /// worst; in efficiency 14 of the 19 rows agree within 0.001). For scale: the paper's RMSE is 0.92 kN and 0.029.
    const LOO_TOLERANCE_DP_KN: f64 = 0.25;
    const LOO_TOLERANCE_TE: f64 = 0.08;

    /// The linearised leave-one-out (used above [`EXACT_LOO_MAX_ROWS`] rows) against the true
    /// refits, on the paper's 19 Kubota rows: each row's prediction agrees within the stated
    /// tolerance.
    #[test]
    fn linearised_leave_one_out_matches_the_refits_on_the_kubota_data() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/kubota-rc20p-calibrate.json");
        let problem = Problem::from_file(&path).unwrap();
        let setup = spec::setup(&problem).unwrap();
        let ev = Evaluator {
            design: problem.design,
            terrain: problem.terrain,
            variant: problem.variant,
            parameters: &setup.parameters,
        };
        let (runs, best) = multi_start(&ev, &setup, &setup.weights).unwrap();
        let u = &runs[best].u;
        let exact = refit_leave_one_out(&ev, &setup, &setup.weights, u).unwrap();
        let approx = linearised_leave_one_out(&ev, &setup, &setup.weights, u).unwrap();
        assert_eq!(exact.len(), 19);
        let (mut dp, mut te) = (0.0f64, 0.0f64);
        for (e, a) in exact.iter().zip(&approx) {
            dp = dp.max((e.2.drawbar_pull_kn - a.2.drawbar_pull_kn).abs());
            te = te.max((e.2.tractive_efficiency - a.2.tractive_efficiency).abs());
        }
        eprintln!("linearised vs refitted leave-one-out: max |ΔDP| {dp:.3e} kN, max |Δη| {te:.3e}");
        assert!(dp <= LOO_TOLERANCE_DP_KN && te <= LOO_TOLERANCE_TE, "ΔDP {dp}, Δη {te}");
    }

    #[test]
    fn runs_test_by_hand() {
        // + + − − +: n1 = 3, n2 = 2, 3 runs; E = 2·3·2/5 + 1 = 3.4, Var = 2·6·(12 − 5)/(25·4) = 0.84.
        let r = wald_wolfowitz(&[1.0, 2.0, -1.0, -0.5, 0.3]);
        assert_eq!((r.positive, r.negative, r.runs), (3, 2, 3));
        assert!((r.expected_runs - 3.4).abs() < 1e-12);
        assert!((r.z - (-0.4 / 0.84f64.sqrt())).abs() < 1e-12);
        assert!((r.p_two_sided - 2.0 * normal_cdf(-0.4 / 0.84f64.sqrt())).abs() < 1e-15);
    }

    #[test]
    fn starts_begin_at_the_problem_values_and_stay_in_the_box() {
        let p = |start: f64| Parameter {
            name: "cohesion_kpa",
            target: spec::Target::Terrain(1),
            min: 0.0,
            max: 4.0,
            start,
        };
        let s = start_points(&[p(1.0), p(9.0)], 8);
        assert_eq!(s[0], vec![0.25, 1.0]);
        assert_eq!(s.len(), 8);
        assert!(s.iter().flatten().all(|u| (0.0..=1.0).contains(u)));
        assert_eq!(s, start_points(&[p(1.0), p(9.0)], 8), "deterministic");
    }
}
