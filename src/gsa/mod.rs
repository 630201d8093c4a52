//! Global sensitivity analysis: variance-based Sobol indices (Saltelli
//! sampling, bootstrap confidence intervals), Morris elementary effects, and
//! Monte Carlo reliability of constraints.
//!
//! The analyses are model-agnostic. A model is any
//! `F: Fn(&[f64]) -> Option<Vec<f64>> + Sync` that takes one value per
//! [`Input`], **in physical units** (the samplers draw in the unit hypercube
//! and map each coordinate through the input's quantile function,
//! [`Dist::inverse_cdf`]; [`reliability`] and [`draw`], with many more
//! draws, through [`Sampler::quantile`], the same function within about
//! 1e-13 relative), and returns the output values, or `None` when the
//! evaluation fails (e.g. the vehicle sinks, a solver does not converge).
//! A `Some` result containing a non-finite value is treated as a failure too.
//! A result of the wrong length is a programming error and is reported as
//! [`GsaError::OutputLength`].
//!
//! # Determinism
//! Model evaluations run in parallel with rayon (`par_iter` over sample rows,
//! collected in order); all random numbers are derived from the seed and the
//! row index, and every reduction is done sequentially in a fixed order, so
//! results are bit-identical whatever the number of threads. The `progress`
//! callback is invoked from worker threads with the running total of finished
//! model evaluations (after each sample row); it does not affect results.
//!
//! # Sobol indices
//! Saltelli (2010) scheme: two N × k matrices A and B, and for each input i
//! the matrix A_B^(i) (A with column i taken from B): N (k + 2) evaluations.
//! The points come from an Owen-scrambled Sobol sequence of dimension 2k
//! (crate `sobol_burley`, seeded; A uses dimensions 0..k, B dimensions
//! k..2k), offset by half a cell (2⁻²⁵) so they never touch 0 or 1. That
//! generator supports at most 2¹⁶ points and 256 dimensions; beyond that (or
//! on request, [`Sampling::PseudoRandom`]) a seeded pseudo-random generator is
//! used instead; [`SobolResult::sampling`] reports what was used. With
//! V = variance (divisor 2n) of all f(A) and f(B):
//! * first order (Saltelli et al. 2010):
//!   `S_i = mean[(f(B) − m) (f(A_B^i) − f(A))] / V`, centred by the sample mean m of
//!   f(A) ∪ f(B) (the same in expectation; far smaller variance when |mean| ≫ SD);
//! * total (Jansen 1999): `ST_i = ½ mean[(f(A) − f(A_B^i))²] / V`.
//!
//! Confidence intervals: percentile bootstrap over rows (rows resampled with
//! replacement, seeded, V recomputed per resample). A constant output
//! (V = 0) gets all indices, and their intervals, equal to 0.
//!
//! **Failures (Sobol).** A row j is used only if all of its k + 2
//! evaluations f(A_j), f(B_j), f(A_B^i_j) succeeded; otherwise the whole row
//! is dropped from every estimator (point estimates, V and bootstrap), so
//! all indices of all outputs are computed on the same set of rows. The
//! analysis fails ([`GsaError::TooManyFailures`]) if more than half of the
//! evaluations fail or fewer than 2 rows remain.
//!
//! # Morris screening
//! r trajectories on a p-level grid {0, 1/(p−1), …, 1} of the unit hypercube
//! (p even), step Δ = p / (2(p − 1)) (Morris 1991). Each trajectory starts at
//! a random grid point and moves each input once, in random order; an input
//! whose start level is below 1 − Δ moves up by Δ, otherwise down (with p
//! even this is exactly Morris's randomised orientation-matrix design).
//! Elementary effects are per unit of the unit-space coordinate,
//! `EE = [f(x + Δ e_i) − f(x)] / (±Δ)`, i.e. scaled by the input's range in
//! unit space. Reported per output and input: μ (mean EE), μ* (mean |EE|,
//! Campolongo et al. 2007) and σ (sample SD of the EE, divisor r − 1).
//! Unit coordinates are mapped to physical values through
//! `inverse_cdf(clip + (1 − 2 clip) u)`; for inputs with unbounded support
//! set [`MorrisConfig::clip`] > 0 (e.g. 0.005), otherwise the grid ends would
//! map to ±∞ and [`GsaError::BadDistribution`] is returned.
//!
//! **Failures (Morris).** An elementary effect needs both of its end points;
//! if either failed, that one effect is dropped (the count used is in
//! [`MorrisIndex::effects`]). An input/output with no effect left gets NaN
//! statistics. More than half failed evaluations is an error.
//!
//! # Reliability
//! [`reliability`] draws n independent input samples (seeded) and estimates,
//! for each constraint `lower ≤ metric ≤ upper` (bounds inclusive, either
//! optional), the probability p that it holds, with standard error
//! `sqrt(p(1 − p)/n)`, plus the probability that all hold at once. A failed
//! evaluation (or a NaN metric) counts as a violation; each probability is also given among
//! the evaluations that did not fail.
//!
//! # References
//! * Saltelli, A., Annoni, P., Azzini, I., Campolongo, F., Ratto, M.,
//!   Tarantola, S. (2010) Variance based sensitivity analysis of model
//!   output. Design and estimator for the total sensitivity index.
//!   *Computer Physics Communications* 181:259–270.
//! * Jansen, M.J.W. (1999) Analysis of variance designs for model output.
//!   *Computer Physics Communications* 117:35–43.
//! * Morris, M.D. (1991) Factorial sampling plans for preliminary
//!   computational experiments. *Technometrics* 33:161–174.
//! * Campolongo, F., Cariboni, J., Saltelli, A. (2007) An effective screening
//!   design for sensitivity analysis of large models. *Environmental
//!   Modelling & Software* 22:1509–1518.
//! * Ishigami, T., Homma, T. (1990) An importance quantification technique
//!   in uncertainty analysis for computer models. *Proc. ISUMA '90, First
//!   International Symposium on Uncertainty Modelling and Analysis*,
//!   398–403.
//! * Burley, B. (2020) Practical hash-based Owen scrambling. *Journal of
//!   Computer Graphics Techniques* 9(4):1–20.

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::stats::TruncatedNormal;

/// Largest N accepted by [`sobol`].
pub const MAX_SOBOL_SAMPLES: usize = 1 << 20;
/// Smallest N accepted by [`sobol`].
pub const MIN_SOBOL_SAMPLES: usize = 16;
/// Largest number of samples accepted by [`reliability`].
pub const MAX_RELIABILITY_SAMPLES: usize = 1 << 24;
/// Largest number of trajectories accepted by [`morris`].
pub const MAX_MORRIS_TRAJECTORIES: usize = 1 << 20;

/// Distribution of one uncertain input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Uniform on `[lo, hi]`, both finite, `lo < hi`.
    Uniform { lo: f64, hi: f64 },
    /// Truncated normal.
    TruncNormal(TruncatedNormal),
}

impl Dist {
    /// Quantile function: maps `u ∈ [0, 1]` to a value of the input.
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        match self {
            Dist::Uniform { lo, hi } => {
                let u = u.clamp(0.0, 1.0);
                (lo + (hi - lo) * u).clamp(*lo, *hi)
            }
            Dist::TruncNormal(t) => t.inverse_cdf(u),
        }
    }

    /// The distribution prepared for many draws ([`Sampler::quantile`]).
    pub fn sampler(&self) -> Sampler {
        match *self {
            Dist::Uniform { lo, hi } => Sampler::Uniform { lo, hi },
            Dist::TruncNormal(t) => Sampler::TruncNormal(t.prepare()),
        }
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Dist::Uniform { lo, hi } => {
                if lo.is_finite() && hi.is_finite() && lo < hi {
                    Ok(())
                } else {
                    Err(format!("uniform: need finite lo < hi, got [{lo}, {hi}]"))
                }
            }
            Dist::TruncNormal(t) => t.validate(),
        }
    }
}

/// One uncertain model input.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    pub name: String,
    pub dist: Dist,
}

impl Input {
    /// Uniform input on `[lo, hi]`.
    pub fn uniform(name: impl Into<String>, lo: f64, hi: f64) -> Self {
        Self { name: name.into(), dist: Dist::Uniform { lo, hi } }
    }

    /// Truncated-normal input (bounds may be infinite).
    pub fn trunc_normal(name: impl Into<String>, mean: f64, sd: f64, lower: f64, upper: f64) -> Result<Self, String> {
        Ok(Self { name: name.into(), dist: Dist::TruncNormal(TruncatedNormal::new(mean, sd, lower, upper)?) })
    }
}

/// Errors of the analyses.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GsaError {
    /// Sample count is zero.
    #[error("number of samples must be > 0")]
    ZeroSamples,
    /// Sobol N is not a power of two.
    #[error("number of samples {0} is not a power of two")]
    SamplesNotPowerOfTwo(usize),
    /// Sample count below the minimum.
    #[error("number of samples {samples} is below the minimum {min}")]
    TooFewSamples { samples: usize, min: usize },
    /// Sample count above the maximum (checked before allocating).
    #[error("number of samples {samples} exceeds the maximum {max}")]
    TooManySamples { samples: usize, max: usize },
    /// No inputs given.
    #[error("no inputs given")]
    NoInputs,
    /// `n_outputs` (or the number of constraints) is zero.
    #[error("number of outputs must be > 0")]
    NoOutputs,
    /// An input distribution is invalid.
    #[error("input '{input}': bad distribution: {reason}")]
    BadDistribution { input: String, reason: String },
    /// Another configuration value is invalid.
    #[error("bad configuration: {0}")]
    BadConfig(String),
    /// The model returned a vector of the wrong length.
    #[error("model returned {got} values, expected {expected}")]
    OutputLength { expected: usize, got: usize },
    /// More than half of the model evaluations failed (or too few usable
    /// rows remained).
    #[error("too many failed model evaluations: {failed} of {evaluations}")]
    TooManyFailures { failed: usize, evaluations: usize },
    /// The run was stopped ([`SobolConfig::stop`]).
    #[error("stopped")]
    Stopped,
}

/// Point generator for the Saltelli design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Owen-scrambled Sobol sequence (falls back to pseudo-random when
    /// N > 2¹⁶ or 2k > 256).
    Sobol,
    /// Seeded pseudo-random (`StdRng`, one stream per row).
    PseudoRandom,
}

/// Configuration of [`sobol`].
#[derive(Clone, Debug, PartialEq)]
pub struct SobolConfig {
    /// Base sample size N: power of two, 16 ≤ N ≤ 2²⁰.
    pub samples: usize,
    /// Bootstrap resamples for the intervals (0: intervals are NaN).
    pub bootstrap: usize,
    /// Confidence level of the percentile intervals, in (0, 1).
    pub confidence: f64,
    pub seed: u64,
    pub sampling: Sampling,
    /// The run's stop request ([`crate::control`]): once set, the bootstrap resamples no more and
    /// [`sobol`] ends with [`GsaError::Stopped`].
    pub stop: crate::control::Stop,
}

impl Default for SobolConfig {
    fn default() -> Self {
        Self {
            samples: 1024,
            bootstrap: 200,
            confidence: 0.95,
            seed: 0,
            sampling: Sampling::Sobol,
            stop: crate::control::Stop::default(),
        }
    }
}

/// Sobol indices of one input for one output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SobolIndex {
    pub first: f64,
    pub first_ci: (f64, f64),
    pub total: f64,
    pub total_ci: (f64, f64),
}

/// Result of [`sobol`].
#[derive(Clone, Debug, PartialEq)]
pub struct SobolResult {
    /// `indices[output][input]`.
    pub indices: Vec<Vec<SobolIndex>>,
    /// Variance V of each output over the rows used.
    pub variance: Vec<f64>,
    /// Model evaluations made, N (k + 2).
    pub evaluations: usize,
    /// Evaluations that failed.
    pub failed: usize,
    /// Rows used by the estimators (rows with no failure).
    pub rows_used: usize,
    /// Generator actually used.
    pub sampling: Sampling,
}

/// Configuration of [`morris`].
#[derive(Clone, Debug, PartialEq)]
pub struct MorrisConfig {
    /// Number of trajectories r (≥ 2).
    pub trajectories: usize,
    /// Number of grid levels p (even, ≥ 2).
    pub levels: usize,
    pub seed: u64,
    /// Probability clip in [0, 0.5): unit coordinate u is mapped through
    /// `inverse_cdf(clip + (1 − 2 clip) u)`. Must be > 0 for inputs with
    /// unbounded support.
    pub clip: f64,
}

impl Default for MorrisConfig {
    fn default() -> Self {
        Self { trajectories: 20, levels: 4, seed: 0, clip: 0.0 }
    }
}

/// Morris statistics of one input for one output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorrisIndex {
    pub mu: f64,
    pub mu_star: f64,
    pub sigma: f64,
    /// Elementary effects used (r minus those lost to failures).
    pub effects: usize,
}

/// Result of [`morris`].
#[derive(Clone, Debug, PartialEq)]
pub struct MorrisResult {
    /// `indices[output][input]`.
    pub indices: Vec<Vec<MorrisIndex>>,
    /// Model evaluations made, r (k + 1).
    pub evaluations: usize,
    pub failed: usize,
    /// Grid step Δ in unit space.
    pub delta: f64,
}

/// Configuration of [`reliability`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReliabilityConfig {
    /// Monte Carlo sample size n, 1 ≤ n ≤ 2²⁴.
    pub samples: usize,
    pub seed: u64,
}

impl Default for ReliabilityConfig {
    fn default() -> Self {
        Self { samples: 10_000, seed: 0 }
    }
}

/// A probability estimate and its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probability {
    pub p: f64,
    pub se: f64,
}

impl Probability {
    fn from_count(k: usize, n: usize) -> Self {
        let p = k as f64 / n as f64;
        Self { p, se: (p * (1.0 - p) / n as f64).sqrt() }
    }
}

/// Result of [`reliability`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReliabilityResult {
    /// Probability that each constraint holds, in the order given (a failed evaluation counts as
    /// a violation).
    pub constraints: Vec<Probability>,
    /// Probability that each constraint holds among the evaluations that did not fail (`None`
    /// when every evaluation failed): what a constraint that does not depend on the inputs reads
    /// as 1.
    pub constraints_accepted: Option<Vec<Probability>>,
    /// Probability that all constraints hold at once.
    pub all: Probability,
    pub evaluations: usize,
    pub failed: usize,
}

// ---------------------------------------------------------------------------
// helpers

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = x;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Independent RNG for (seed, stream, index).
fn rng_for(seed: u64, stream: u64, index: u64) -> StdRng {
    let s = splitmix64(splitmix64(seed ^ splitmix64(stream)) ^ index);
    StdRng::seed_from_u64(s)
}

fn check_inputs(inputs: &[Input]) -> Result<(), GsaError> {
    if inputs.is_empty() {
        return Err(GsaError::NoInputs);
    }
    for inp in inputs {
        inp.dist.validate().map_err(|reason| GsaError::BadDistribution { input: inp.name.clone(), reason })?;
    }
    Ok(())
}

/// Result of one evaluation after validation: `Ok(Some)` success,
/// `Ok(None)` failure, `Err` wrong length.
fn eval<F>(model: &F, x: &[f64], n_out: usize) -> Result<Option<Vec<f64>>, GsaError>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    match model(x) {
        None => Ok(None),
        Some(y) => {
            if y.len() != n_out {
                Err(GsaError::OutputLength { expected: n_out, got: y.len() })
            } else if y.iter().all(|v| v.is_finite()) {
                Ok(Some(y))
            } else {
                Ok(None)
            }
        }
    }
}

/// Percentile (linear interpolation, "type 7") of sorted data.
fn percentile_sorted(s: &[f64], q: f64) -> f64 {
    if s.is_empty() {
        return f64::NAN;
    }
    let h = q * (s.len() - 1) as f64;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

fn percentile_ci(mut v: Vec<f64>, confidence: f64) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let a = 0.5 * (1.0 - confidence);
    (percentile_sorted(&v, a), percentile_sorted(&v, 1.0 - a))
}

// ---------------------------------------------------------------------------
// Sobol

/// Per-row values kept for the estimators: f(A), f(B), f(A_B^i) for every
/// output, laid out `[out][0: A, 1: B, 2 + i: AB_i]`.
type Row = Vec<f64>;

/// (S_i, ST_i) of one output for all inputs, and V, from the rows `idx`.
fn sobol_estimates(rows: &[Row], idx: &[usize], out: usize, k: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let stride = k + 2;
    let base = out * stride;
    let n = idx.len() as f64;
    // Variance over f(A) ∪ f(B), two-pass, fixed order.
    let mut s = 0.0;
    for &j in idx {
        s += rows[j][base] + rows[j][base + 1];
    }
    let m = s / (2.0 * n);
    let mut ss = 0.0;
    for &j in idx {
        let a = rows[j][base] - m;
        let b = rows[j][base + 1] - m;
        ss += a * a + b * b;
    }
    let v = ss / (2.0 * n);
    let mut first = vec![0.0; k];
    let mut total = vec![0.0; k];
    if v <= 0.0 {
        return (first, total, 0.0);
    }
    for i in 0..k {
        let mut s1 = 0.0;
        let mut st = 0.0;
        for &j in idx {
            let r = &rows[j];
            let fa = r[base];
            let fb = r[base + 1];
            let fab = r[base + 2 + i];
            // Centred by the sample mean m: E[m (f(A_B^i) − f(A))] = 0, so this is the same
            // estimator in expectation, without the variance that a large mean adds (an output
            // like η ≈ 0.8 with an SD of 0.01 otherwise gets intervals wider than [0, 1]).
            s1 += (fb - m) * (fab - fa);
            st += (fa - fab) * (fa - fab);
        }
        first[i] = s1 / n / v;
        total[i] = 0.5 * st / n / v;
    }
    (first, total, v)
}

/// The checks of [`sobol`]'s settings, before any allocation; the number of model evaluations.
fn sobol_evaluations(inputs: &[Input], n_outputs: usize, cfg: &SobolConfig) -> Result<usize, GsaError> {
    let n = cfg.samples;
    if n == 0 {
        return Err(GsaError::ZeroSamples);
    }
    if n > MAX_SOBOL_SAMPLES {
        return Err(GsaError::TooManySamples { samples: n, max: MAX_SOBOL_SAMPLES });
    }
    if !n.is_power_of_two() {
        return Err(GsaError::SamplesNotPowerOfTwo(n));
    }
    if n < MIN_SOBOL_SAMPLES {
        return Err(GsaError::TooFewSamples { samples: n, min: MIN_SOBOL_SAMPLES });
    }
    check_inputs(inputs)?;
    if n_outputs == 0 {
        return Err(GsaError::NoOutputs);
    }
    if !(cfg.confidence > 0.0 && cfg.confidence < 1.0) {
        return Err(GsaError::BadConfig(format!("confidence {} must be in (0, 1)", cfg.confidence)));
    }
    let stride = inputs.len() + 2;
    n.checked_mul(stride)
        .filter(|e| e.checked_mul(n_outputs).is_some())
        .ok_or_else(|| GsaError::BadConfig("design too large".into()))
}

/// The 2k unit-cube coordinates of row `j`: a scrambled Sobol' point (half-cell offset) or
/// pseudo-random draws from the row's own seeded stream.
fn unit_point(j: usize, k: usize, sampling: Sampling, sobol_seed: u32, seed: u64) -> Vec<f64> {
    let mut u = vec![0.0f64; 2 * k];
    match sampling {
        Sampling::Sobol => {
            for (d, ud) in u.iter_mut().enumerate() {
                let s = sobol_burley::sample(j as u32, d as u32, sobol_seed);
                // Half-cell offset: f32 values are multiples of 2^-24.
                *ud = s as f64 + 2f64.powi(-25);
            }
        }
        Sampling::PseudoRandom => {
            let mut rng = rng_for(seed, 1, j as u64);
            for ud in u.iter_mut() {
                *ud = rng.sample(rand::distr::Open01);
            }
        }
    }
    u
}

/// The model at the k + 2 points of one row (A, B and each A with input i from B), laid out
/// `[out][point]`; `None` with the number of failed points if any failed.
fn sobol_row<F>(inputs: &[Input], n_outputs: usize, model: &F, u: &[f64]) -> Result<(Option<Row>, usize), GsaError>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    let k = inputs.len();
    let stride = k + 2;
    let a: Vec<f64> = (0..k).map(|i| inputs[i].dist.inverse_cdf(u[i])).collect();
    let b: Vec<f64> = (0..k).map(|i| inputs[i].dist.inverse_cdf(u[k + i])).collect();
    let mut vals: Vec<Option<Vec<f64>>> = Vec::with_capacity(stride);
    let mut failed = 0usize;
    let mut record = |y: Option<Vec<f64>>| {
        if y.is_none() {
            failed += 1;
        }
        vals.push(y);
    };
    record(eval(model, &a, n_outputs)?);
    record(eval(model, &b, n_outputs)?);
    let mut ab = a.clone();
    for i in 0..k {
        ab[i] = b[i];
        record(eval(model, &ab, n_outputs)?);
        ab[i] = a[i];
    }
    if failed > 0 {
        return Ok((None, failed));
    }
    let mut row = vec![0.0; n_outputs * stride];
    for (p, y) in vals.iter().enumerate() {
        let y = y.as_ref().expect("checked above");
        for (o, &yo) in y.iter().enumerate() {
            row[o * stride + p] = yo;
        }
    }
    Ok((Some(row), 0))
}

/// The indices of every output from the evaluated rows, with bootstrap percentile intervals.
fn sobol_indices(rows: &[Row], n_outputs: usize, k: usize, cfg: &SobolConfig) -> (Vec<Vec<SobolIndex>>, Vec<f64>) {
    let m = rows.len();
    let all: Vec<usize> = (0..m).collect();

    // Bootstrap: resample b uses its own seeded stream; resamples are
    // computed in parallel and collected in order.
    let boot: Vec<Vec<(Vec<f64>, Vec<f64>)>> = (0..cfg.bootstrap)
        .into_par_iter()
        .map(|b| {
            if cfg.stop.stopped() {
                // Thrown away: `sobol` returns `Stopped`.
                return vec![(vec![f64::NAN; k], vec![f64::NAN; k]); n_outputs];
            }
            let mut rng = rng_for(cfg.seed, 2, b as u64);
            let idx: Vec<usize> = (0..m).map(|_| rng.random_range(0..m)).collect();
            (0..n_outputs)
                .map(|o| {
                    let (s1, st, _) = sobol_estimates(rows, &idx, o, k);
                    (s1, st)
                })
                .collect()
        })
        .collect();

    let mut indices = Vec::with_capacity(n_outputs);
    let mut variance = Vec::with_capacity(n_outputs);
    for o in 0..n_outputs {
        let (s1, st, v) = sobol_estimates(rows, &all, o, k);
        variance.push(v);
        let mut per_input = Vec::with_capacity(k);
        for i in 0..k {
            let (first_ci, total_ci) = if cfg.bootstrap == 0 {
                ((f64::NAN, f64::NAN), (f64::NAN, f64::NAN))
            } else {
                let f: Vec<f64> = boot.iter().map(|r| r[o].0[i]).collect();
                let t: Vec<f64> = boot.iter().map(|r| r[o].1[i]).collect();
                (percentile_ci(f, cfg.confidence), percentile_ci(t, cfg.confidence))
            };
            per_input.push(SobolIndex { first: s1[i], first_ci, total: st[i], total_ci });
        }
        indices.push(per_input);
    }
    (indices, variance)
}

/// Variance-based first-order and total Sobol indices with bootstrap
/// confidence intervals (see the module documentation).
///
/// `model` receives one physical value per input and must return
/// `n_outputs` values (or `None` on failure).
pub fn sobol<F>(
    inputs: &[Input],
    n_outputs: usize,
    model: F,
    cfg: &SobolConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SobolResult, GsaError>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    let evaluations = sobol_evaluations(inputs, n_outputs, cfg)?;
    let n = cfg.samples;
    let k = inputs.len();
    let stride = k + 2;

    let sampling =
        if cfg.sampling == Sampling::Sobol && n <= (1 << 16) && 2 * k <= sobol_burley::NUM_DIMENSIONS as usize {
            Sampling::Sobol
        } else {
            Sampling::PseudoRandom
        };
    let sobol_seed = (splitmix64(cfg.seed) >> 32) as u32;
    let done = AtomicUsize::new(0);

    // Evaluate the k + 2 points of every row; a row is None if any failed.
    let results: Vec<Result<(Option<Row>, usize), GsaError>> = (0..n)
        .into_par_iter()
        .map(|j| {
            let u = unit_point(j, k, sampling, sobol_seed, cfg.seed);
            let row = sobol_row(inputs, n_outputs, &model, &u)?;
            let d = done.fetch_add(stride, Ordering::Relaxed) + stride;
            progress(d);
            Ok(row)
        })
        .collect();

    let mut rows: Vec<Row> = Vec::with_capacity(n);
    let mut failed = 0usize;
    for r in results {
        let (row, f) = r?;
        failed += f;
        if let Some(row) = row {
            rows.push(row);
        }
    }
    if 2 * failed > evaluations || rows.len() < 2 {
        return Err(GsaError::TooManyFailures { failed, evaluations });
    }

    if cfg.stop.stopped() {
        return Err(GsaError::Stopped);
    }
    let (indices, variance) = sobol_indices(&rows, n_outputs, k, cfg);
    if cfg.stop.stopped() {
        return Err(GsaError::Stopped);
    }
    Ok(SobolResult { indices, variance, evaluations, failed, rows_used: rows.len(), sampling })
}

// ---------------------------------------------------------------------------
// Morris

/// Morris elementary-effects screening (see the module documentation).
pub fn morris<F>(
    inputs: &[Input],
    n_outputs: usize,
    model: F,
    cfg: &MorrisConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<MorrisResult, GsaError>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    let r = cfg.trajectories;
    if r == 0 {
        return Err(GsaError::ZeroSamples);
    }
    if r < 2 {
        return Err(GsaError::TooFewSamples { samples: r, min: 2 });
    }
    if r > MAX_MORRIS_TRAJECTORIES {
        return Err(GsaError::TooManySamples { samples: r, max: MAX_MORRIS_TRAJECTORIES });
    }
    let p = cfg.levels;
    if p < 2 || !p.is_multiple_of(2) {
        return Err(GsaError::BadConfig(format!("levels {p} must be even and >= 2")));
    }
    if !(cfg.clip >= 0.0 && cfg.clip < 0.5) {
        return Err(GsaError::BadConfig(format!("clip {} must be in [0, 0.5)", cfg.clip)));
    }
    check_inputs(inputs)?;
    if n_outputs == 0 {
        return Err(GsaError::NoOutputs);
    }
    let clip = cfg.clip;
    let to_phys = |inp: &Input, u: f64| inp.dist.inverse_cdf(clip + (1.0 - 2.0 * clip) * u);
    for inp in inputs {
        if !(to_phys(inp, 0.0).is_finite() && to_phys(inp, 1.0).is_finite()) {
            return Err(GsaError::BadDistribution {
                input: inp.name.clone(),
                reason: "unbounded support: set MorrisConfig::clip > 0".into(),
            });
        }
    }
    let k = inputs.len();
    let evaluations = r
        .checked_mul(k + 1)
        .filter(|e| e.checked_mul(n_outputs).is_some())
        .ok_or_else(|| GsaError::BadConfig("design too large".into()))?;
    let step = 1.0 / (p - 1) as f64;
    let delta = p as f64 / (2.0 * (p - 1) as f64);
    let done = AtomicUsize::new(0);

    // Per trajectory: Vec over outputs of Vec over inputs of Option<EE>.
    type Traj = (Vec<Vec<Option<f64>>>, usize);
    let results: Vec<Result<Traj, GsaError>> = (0..r)
        .into_par_iter()
        .map(|t| {
            let mut rng = rng_for(cfg.seed, 3, t as u64);
            let mut u: Vec<f64> = (0..k).map(|_| rng.random_range(0..p) as f64 * step).collect();
            let mut order: Vec<usize> = (0..k).collect();
            order.shuffle(&mut rng);
            let mut x: Vec<f64> = (0..k).map(|i| to_phys(&inputs[i], u[i])).collect();
            let mut failed = 0usize;
            let mut prev = eval(&model, &x, n_outputs)?;
            if prev.is_none() {
                failed += 1;
            }
            let mut ee = vec![vec![None; k]; n_outputs];
            for &i in &order {
                let dir = if u[i] + delta <= 1.0 + 1e-12 { 1.0 } else { -1.0 };
                u[i] = (u[i] + dir * delta).clamp(0.0, 1.0);
                x[i] = to_phys(&inputs[i], u[i]);
                let cur = eval(&model, &x, n_outputs)?;
                if cur.is_none() {
                    failed += 1;
                }
                if let (Some(y0), Some(y1)) = (&prev, &cur) {
                    for o in 0..n_outputs {
                        ee[o][i] = Some((y1[o] - y0[o]) / (dir * delta));
                    }
                }
                prev = cur;
            }
            let d = done.fetch_add(k + 1, Ordering::Relaxed) + k + 1;
            progress(d);
            Ok((ee, failed))
        })
        .collect();

    let mut failed = 0usize;
    let mut trajs = Vec::with_capacity(r);
    for res in results {
        let (ee, f) = res?;
        failed += f;
        trajs.push(ee);
    }
    if 2 * failed > evaluations {
        return Err(GsaError::TooManyFailures { failed, evaluations });
    }
    let mut indices = Vec::with_capacity(n_outputs);
    for o in 0..n_outputs {
        let mut per_input = Vec::with_capacity(k);
        for i in 0..k {
            let e: Vec<f64> = trajs.iter().filter_map(|t| t[o][i]).collect();
            let c = e.len();
            let (mu, mu_star, sigma) = if c == 0 {
                (f64::NAN, f64::NAN, f64::NAN)
            } else {
                let mu = e.iter().sum::<f64>() / c as f64;
                let mu_star = e.iter().map(|v| v.abs()).sum::<f64>() / c as f64;
                let sigma = if c < 2 {
                    f64::NAN
                } else {
                    (e.iter().map(|v| (v - mu) * (v - mu)).sum::<f64>() / (c - 1) as f64).sqrt()
                };
                (mu, mu_star, sigma)
            };
            per_input.push(MorrisIndex { mu, mu_star, sigma, effects: c });
        }
        indices.push(per_input);
    }
    Ok(MorrisResult { indices, evaluations, failed, delta })
}

mod reliability;
pub use reliability::{draw, reliability, Sampler, RELIABILITY_STREAM};
