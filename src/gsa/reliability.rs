//! Monte Carlo reliability of constraints ([`reliability`]) and the seeded draws behind it
//! ([`draw`]), through prepared quantile functions ([`Sampler`]).

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::Rng;
use rayon::prelude::*;

use super::{
    check_inputs, rng_for, Dist, GsaError, Input, Probability, ReliabilityConfig, ReliabilityResult,
    MAX_RELIABILITY_SAMPLES,
};
use crate::stats::PreparedTruncatedNormal;

/// A [`Dist`] prepared for the many draws of [`draw`] and [`reliability`] ([`Dist::sampler`]): a
/// truncated normal's bound probabilities computed once, and its quantile by Wichura's AS 241
/// ([`PreparedTruncatedNormal::inverse_cdf_fast`]: equal to [`Dist::inverse_cdf`] within about
/// 1e-13 relative, without its evaluations of Φ). Sobol and Morris keep [`Dist::inverse_cdf`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampler {
    Uniform { lo: f64, hi: f64 },
    TruncNormal(PreparedTruncatedNormal),
}

impl Sampler {
    /// The value of the input at probability `u ∈ [0, 1]`.
    pub fn quantile(&self, u: f64) -> f64 {
        match self {
            Sampler::Uniform { lo, hi } => Dist::Uniform { lo: *lo, hi: *hi }.inverse_cdf(u),
            Sampler::TruncNormal(t) => t.inverse_cdf_fast(u),
        }
    }
}

/// The stream of [`reliability`]'s draws: [`draw`] with it gives the same draws for the same seed.
pub const RELIABILITY_STREAM: u64 = 4;

/// The checks of a Monte Carlo sample of `n` draws of the inputs, and the inputs' samplers.
fn samplers_for(inputs: &[Input], n: usize) -> Result<Vec<Sampler>, GsaError> {
    if n == 0 {
        return Err(GsaError::ZeroSamples);
    }
    if n > MAX_RELIABILITY_SAMPLES {
        return Err(GsaError::TooManySamples { samples: n, max: MAX_RELIABILITY_SAMPLES });
    }
    check_inputs(inputs)?;
    Ok(inputs.iter().map(|inp| inp.dist.sampler()).collect())
}

/// Draw s of the inputs, from its own seeded stream `(seed, stream, s)`.
fn draw_one(samplers: &[Sampler], seed: u64, stream: u64, s: usize) -> Vec<f64> {
    let mut rng = rng_for(seed, stream, s as u64);
    samplers.iter().map(|d| d.quantile(rng.sample(rand::distr::Open01))).collect()
}

/// `n` independent draws of the inputs, row-major (`n × inputs.len()`): draw s comes from its own
/// seeded stream `(seed, stream, s)`, so the draws do not depend on the thread count. With
/// [`RELIABILITY_STREAM`] they are the draws of [`reliability`] with the same seed.
pub fn draw(inputs: &[Input], n: usize, seed: u64, stream: u64) -> Result<Vec<Vec<f64>>, GsaError> {
    let samplers = samplers_for(inputs, n)?;
    Ok((0..n).into_par_iter().map(|s| draw_one(&samplers, seed, stream, s)).collect())
}

/// Monte Carlo probability that each constraint `lower ≤ metric_j ≤ upper`
/// holds (bounds inclusive, `None` = unbounded), and that all hold at once.
///
/// `model` must return one metric per entry of `limits`; a failed
/// evaluation (or a NaN metric) violates every constraint. Input sample s
/// uses its own seeded stream, so results do not depend on the thread count.
pub fn reliability<F>(
    inputs: &[Input],
    limits: &[(Option<f64>, Option<f64>)],
    model: F,
    cfg: &ReliabilityConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<ReliabilityResult, GsaError>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    let n = cfg.samples;
    let samplers = samplers_for(inputs, n)?;
    if limits.is_empty() {
        return Err(GsaError::NoOutputs);
    }
    for (j, (lo, hi)) in limits.iter().enumerate() {
        if lo.is_some_and(f64::is_nan) || hi.is_some_and(f64::is_nan) {
            return Err(GsaError::BadConfig(format!("limit {j} is NaN")));
        }
    }
    let m = limits.len();
    let done = AtomicUsize::new(0);
    // Each sample → bitset of satisfied constraints (None = failed).
    let results: Vec<Result<Option<Vec<bool>>, GsaError>> = (0..n)
        .into_par_iter()
        .map(|s| {
            let x = draw_one(&samplers, cfg.seed, RELIABILITY_STREAM, s);
            let y = match model(&x) {
                None => None,
                Some(y) if y.len() != m => {
                    return Err(GsaError::OutputLength { expected: m, got: y.len() });
                }
                Some(y) => Some(
                    y.iter()
                        .zip(limits)
                        .map(|(&v, &(lo, hi))| !v.is_nan() && lo.is_none_or(|l| v >= l) && hi.is_none_or(|h| v <= h))
                        .collect(),
                ),
            };
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Ok(y)
        })
        .collect();
    let mut counts = vec![0usize; m];
    let mut all_count = 0usize;
    let mut failed = 0usize;
    for r in results {
        match r? {
            None => failed += 1,
            Some(ok) => {
                for (c, &b) in counts.iter_mut().zip(&ok) {
                    *c += b as usize;
                }
                all_count += ok.iter().all(|&b| b) as usize;
            }
        }
    }
    let accepted = n - failed;
    Ok(ReliabilityResult {
        constraints: counts.iter().map(|&c| Probability::from_count(c, n)).collect(),
        constraints_accepted: (accepted > 0)
            .then(|| counts.iter().map(|&c| Probability::from_count(c, accepted)).collect()),
        all: Probability::from_count(all_count, n),
        evaluations: n,
        failed,
    })
}
