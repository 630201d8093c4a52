use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use trackopt::gsa::*;
use trackopt::stats::TruncatedNormal;

fn no_progress(_: usize) {}

fn ishigami(x: &[f64]) -> Option<Vec<f64>> {
    let (a, b) = (7.0, 0.1);
    Some(vec![x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()])
}

fn ishigami_inputs() -> Vec<Input> {
    (1..=3).map(|i| Input::uniform(format!("x{i}"), -PI, PI)).collect()
}

/// Analytic (S1, ST) of the Ishigami function, a = 7, b = 0.1.
fn ishigami_exact() -> ([f64; 3], [f64; 3]) {
    let (a, b) = (7.0f64, 0.1f64);
    let p4 = PI.powi(4);
    let p8 = PI.powi(8);
    let v = a * a / 8.0 + b * p4 / 5.0 + b * b * p8 / 18.0 + 0.5;
    let v1 = b * p4 / 5.0 + b * b * p8 / 50.0 + 0.5;
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * p8 / 225.0;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[test]
fn ishigami_sobol_indices() {
    let (s1, st) = ishigami_exact();
    // Cross-check against the published values.
    for (a, b) in s1.iter().zip([0.3139, 0.4424, 0.0]) {
        assert!((a - b).abs() < 1e-4);
    }
    for (a, b) in st.iter().zip([0.5576, 0.4424, 0.2437]) {
        assert!((a - b).abs() < 1e-4);
    }
    let cfg = SobolConfig { samples: 1 << 13, seed: 42, ..Default::default() };
    let calls = AtomicUsize::new(0);
    let maxdone = AtomicUsize::new(0);
    let progress = |d: usize| {
        calls.fetch_add(1, Ordering::Relaxed);
        maxdone.fetch_max(d, Ordering::Relaxed);
    };
    let r = sobol(&ishigami_inputs(), 1, ishigami, &cfg, &progress).unwrap();
    assert_eq!(r.evaluations, (1 << 13) * 5);
    assert_eq!(r.failed, 0);
    assert_eq!(r.rows_used, 1 << 13);
    assert_eq!(r.sampling, Sampling::Sobol);
    assert_eq!(maxdone.load(Ordering::Relaxed), r.evaluations);
    assert_eq!(calls.load(Ordering::Relaxed), 1 << 13);
    for i in 0..3 {
        let ix = r.indices[0][i];
        eprintln!("x{}: {ix:?}  exact S1 {:.4} ST {:.4}", i + 1, s1[i], st[i]);
        assert!((ix.first - s1[i]).abs() < 0.02, "S1 x{i}: {ix:?}");
        assert!((ix.total - st[i]).abs() < 0.02, "ST x{i}: {ix:?}");
        assert!(ix.first_ci.0 <= s1[i] && s1[i] <= ix.first_ci.1, "S1 CI x{i}: {ix:?}");
        assert!(ix.total_ci.0 <= st[i] && st[i] <= ix.total_ci.1, "ST CI x{i}: {ix:?}");
        assert!(ix.first_ci.0 <= ix.first && ix.first <= ix.first_ci.1);
    }
}

#[test]
fn ishigami_pseudo_random_sampling() {
    let (s1, st) = ishigami_exact();
    let cfg = SobolConfig { samples: 1 << 14, seed: 7, sampling: Sampling::PseudoRandom, ..Default::default() };
    let r = sobol(&ishigami_inputs(), 1, ishigami, &cfg, &no_progress).unwrap();
    assert_eq!(r.sampling, Sampling::PseudoRandom);
    // iid sampling: 95% intervals miss about 5% of the time (checked over 40
    // seeds: 11/240 misses, max error 0.038), so only the estimates are checked.
    for i in 0..3 {
        let ix = r.indices[0][i];
        assert!((ix.first - s1[i]).abs() < 0.05, "S1 x{i}: {ix:?}");
        assert!((ix.total - st[i]).abs() < 0.05, "ST x{i}: {ix:?}");
    }
}

#[test]
fn sobol_falls_back_beyond_2_16_points() {
    let cfg = SobolConfig { samples: 1 << 17, bootstrap: 0, ..Default::default() };
    let inputs = [Input::uniform("x", 0.0, 1.0)];
    let r = sobol(&inputs, 1, |x| Some(vec![x[0]]), &cfg, &no_progress).unwrap();
    assert_eq!(r.sampling, Sampling::PseudoRandom);
    assert!((r.indices[0][0].first - 1.0).abs() < 0.01);
    assert!(r.indices[0][0].first_ci.0.is_nan());
}

fn linear_setup() -> (Vec<Input>, [f64; 4], [f64; 4]) {
    let a = [1.0, 2.0, -3.0, 0.5];
    let sd = [1.0, 0.5, 0.3, 2.0];
    let means = [10.0, -2.0, 0.0, 5.0];
    let inputs = (0..4)
        .map(|i| Input::trunc_normal(format!("x{i}"), means[i], sd[i], f64::NEG_INFINITY, f64::INFINITY).unwrap())
        .collect();
    (inputs, a, sd)
}

#[test]
fn linear_model_sobol() {
    let (inputs, a, sd) = linear_setup();
    let model = move |x: &[f64]| {
        let y: f64 = x.iter().zip(&a).map(|(x, a)| a * x).sum();
        Some(vec![y, x[0]])
    };
    let cfg = SobolConfig { samples: 1 << 13, seed: 3, ..Default::default() };
    let r = sobol(&inputs, 2, model, &cfg, &no_progress).unwrap();
    let tot: f64 = (0..4).map(|i| (a[i] * sd[i]).powi(2)).sum();
    for i in 0..4 {
        let s = (a[i] * sd[i]).powi(2) / tot;
        let ix = r.indices[0][i];
        assert!((ix.first - s).abs() < 0.02, "x{i}: {ix:?} vs {s}");
        assert!((ix.total - s).abs() < 0.02, "x{i}: {ix:?} vs {s}");
        // Second output depends on x0 only.
        let want = if i == 0 { 1.0 } else { 0.0 };
        assert!((r.indices[1][i].first - want).abs() < 0.02);
        assert!((r.indices[1][i].total - want).abs() < 0.02);
    }
    assert!((r.variance[0] - tot).abs() / tot < 0.05);
}

#[test]
fn constant_output_gives_zero_indices() {
    let inputs = ishigami_inputs();
    let cfg = SobolConfig { samples: 64, bootstrap: 20, ..Default::default() };
    let r = sobol(&inputs, 1, |_| Some(vec![3.0]), &cfg, &no_progress).unwrap();
    for ix in &r.indices[0] {
        assert_eq!((ix.first, ix.total, ix.first_ci, ix.total_ci), (0.0, 0.0, (0.0, 0.0), (0.0, 0.0)));
    }
}

#[test]
fn sobol_failures() {
    // Fails when x1 > 2.5 (about 10% of points): those rows are dropped.
    let model = |x: &[f64]| if x[0] > 2.5 { None } else { ishigami(x) };
    let cfg = SobolConfig { samples: 1 << 10, bootstrap: 50, ..Default::default() };
    let r = sobol(&ishigami_inputs(), 1, model, &cfg, &no_progress).unwrap();
    assert!(r.failed > 0);
    assert!(r.rows_used < 1 << 10 && r.rows_used > 1 << 9);
    assert!(r.indices[0].iter().all(|ix| ix.first.is_finite() && ix.total.is_finite()));
    // NaN outputs count as failures as well.
    let r2 = sobol(
        &ishigami_inputs(),
        1,
        |x: &[f64]| {
            if x[0] > 2.5 {
                Some(vec![f64::NAN])
            } else {
                ishigami(x)
            }
        },
        &cfg,
        &no_progress,
    )
    .unwrap();
    assert_eq!(format!("{r:?}"), format!("{r2:?}"));
    // Mostly failing model: error.
    let e = sobol(&ishigami_inputs(), 1, |x: &[f64]| if x[1] > -2.0 { None } else { ishigami(x) }, &cfg, &no_progress)
        .unwrap_err();
    assert!(matches!(e, GsaError::TooManyFailures { .. }), "{e}");
    // Wrong output length.
    let e = sobol(&ishigami_inputs(), 2, ishigami, &cfg, &no_progress).unwrap_err();
    assert_eq!(e, GsaError::OutputLength { expected: 2, got: 1 });
}

#[test]
fn bad_configurations_are_errors() {
    let inputs = ishigami_inputs();
    let never = |_: &[f64]| -> Option<Vec<f64>> { panic!("model must not be called") };
    let mk = |n| SobolConfig { samples: n, ..Default::default() };
    assert_eq!(sobol(&inputs, 1, never, &mk(0), &no_progress).unwrap_err(), GsaError::ZeroSamples);
    assert_eq!(sobol(&inputs, 1, never, &mk(1000), &no_progress).unwrap_err(), GsaError::SamplesNotPowerOfTwo(1000));
    assert!(matches!(
        sobol(&inputs, 1, never, &mk(1 << 30), &no_progress).unwrap_err(),
        GsaError::TooManySamples { .. }
    ));
    assert!(matches!(
        sobol(&inputs, 1, never, &mk(usize::MAX), &no_progress).unwrap_err(),
        GsaError::TooManySamples { .. }
    ));
    assert!(matches!(sobol(&inputs, 1, never, &mk(8), &no_progress).unwrap_err(), GsaError::TooFewSamples { .. }));
    assert_eq!(sobol(&[], 1, never, &mk(64), &no_progress).unwrap_err(), GsaError::NoInputs);
    assert_eq!(sobol(&inputs, 0, never, &mk(64), &no_progress).unwrap_err(), GsaError::NoOutputs);
    let bad = [Input::uniform("flipped", 1.0, 0.0)];
    let e = sobol(&bad, 1, never, &mk(64), &no_progress).unwrap_err();
    assert!(matches!(e, GsaError::BadDistribution { .. }));
    assert!(e.to_string().contains("flipped"));
    let bad_tn = [Input {
        name: "tn".into(),
        dist: Dist::TruncNormal(TruncatedNormal { mean: 0.0, sd: -1.0, lower: 0.0, upper: 1.0 }),
    }];
    assert!(matches!(sobol(&bad_tn, 1, never, &mk(64), &no_progress).unwrap_err(), GsaError::BadDistribution { .. }));
    let mut c = mk(64);
    c.confidence = 1.0;
    assert!(matches!(sobol(&inputs, 1, never, &c, &no_progress).unwrap_err(), GsaError::BadConfig(_)));
    // Morris.
    let m = |r, p| MorrisConfig { trajectories: r, levels: p, ..Default::default() };
    assert_eq!(morris(&inputs, 1, never, &m(0, 4), &no_progress).unwrap_err(), GsaError::ZeroSamples);
    assert!(matches!(
        morris(&inputs, 1, never, &m(1 << 30, 4), &no_progress).unwrap_err(),
        GsaError::TooManySamples { .. }
    ));
    assert!(matches!(morris(&inputs, 1, never, &m(10, 3), &no_progress).unwrap_err(), GsaError::BadConfig(_)));
    let unbounded = [Input::trunc_normal("n", 0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap()];
    assert!(matches!(
        morris(&unbounded, 1, never, &m(10, 4), &no_progress).unwrap_err(),
        GsaError::BadDistribution { .. }
    ));
    // Reliability.
    let rc = |n| ReliabilityConfig { samples: n, seed: 0 };
    let lim = [(None, Some(1.0))];
    assert_eq!(reliability(&inputs, &lim, never, &rc(0), &no_progress).unwrap_err(), GsaError::ZeroSamples);
    assert!(matches!(
        reliability(&inputs, &lim, never, &rc(1 << 30), &no_progress).unwrap_err(),
        GsaError::TooManySamples { .. }
    ));
    assert_eq!(reliability(&inputs, &[], never, &rc(10), &no_progress).unwrap_err(), GsaError::NoOutputs);
}

#[test]
fn morris_linear_model() {
    let a = [1.0, -2.0, 3.0];
    let inputs = [Input::uniform("x0", 0.0, 1.0), Input::uniform("x1", -1.0, 1.0), Input::uniform("x2", 0.0, 10.0)];
    let range = [1.0, 2.0, 10.0];
    let model = move |x: &[f64]| Some(vec![x.iter().zip(&a).map(|(x, a)| a * x).sum::<f64>()]);
    let cfg = MorrisConfig { seed: 5, ..Default::default() };
    let r = morris(&inputs, 1, model, &cfg, &no_progress).unwrap();
    assert_eq!(r.evaluations, 20 * 4);
    assert!((r.delta - 2.0 / 3.0).abs() < 1e-15);
    for i in 0..3 {
        let ix = r.indices[0][i];
        assert_eq!(ix.effects, 20);
        assert!((ix.mu_star - a[i].abs() * range[i]).abs() < 1e-9, "{ix:?}");
        assert!((ix.mu - a[i] * range[i]).abs() < 1e-9, "{ix:?}");
        assert!(ix.sigma < 1e-9, "{ix:?}");
    }
}

#[test]
fn morris_ishigami_ranks() {
    // p = 8: with p = 4 the grid {±π, ±π/3} is a known artefact for Ishigami
    // (sin²x2 always jumps by 0.75, giving μ*(x2) = 7.875 > μ*(x1) ≈ 7.70).
    for seed in [11, 12, 13] {
        let cfg = MorrisConfig { trajectories: 50, levels: 8, seed, ..Default::default() };
        let r = morris(&ishigami_inputs(), 1, ishigami, &cfg, &no_progress).unwrap();
        let ix = &r.indices[0];
        eprintln!("{ix:?}");
        assert!(ix[0].mu_star > ix[1].mu_star && ix[0].mu_star > ix[2].mu_star);
        assert!(ix[2].mu_star > 0.0);
        // x3 acts only through the interaction with x1: large σ relative to |μ|.
        assert!(ix[2].sigma > ix[2].mu.abs());
    }
}

#[test]
fn morris_with_clip_and_failures() {
    let inputs =
        [Input::trunc_normal("n", 0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap(), Input::uniform("u", 0.0, 1.0)];
    let cfg = MorrisConfig { trajectories: 40, clip: 0.01, ..Default::default() };
    let model = |x: &[f64]| {
        if x[1] > 0.9 {
            None
        } else {
            Some(vec![x[0] + x[1]])
        }
    };
    let r = morris(&inputs, 1, model, &cfg, &no_progress).unwrap();
    assert!(r.failed > 0);
    assert!(r.indices[0].iter().all(|ix| ix.effects < 40 && ix.effects > 0));
    assert!(r.indices[0][0].mu_star > 0.0 && r.indices[0][0].mu_star.is_finite());
}

#[test]
fn reliability_normal() {
    let inputs = [Input::trunc_normal("x", 0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap()];
    let cfg = ReliabilityConfig { samples: 20_000, seed: 9 };
    let r =
        reliability(&inputs, &[(None, Some(1.0)), (Some(-1.0), None)], |x| Some(vec![x[0], x[0]]), &cfg, &no_progress)
            .unwrap();
    let c = r.constraints[0];
    assert!((c.p - 0.841_344_746).abs() < 3.0 * c.se, "{c:?}");
    assert!((c.se - (0.8413f64 * 0.1587 / 20_000.0).sqrt()).abs() < 1e-4);
    let c = r.constraints[1];
    assert!((c.p - 0.841_344_746).abs() < 3.0 * c.se, "{c:?}");
    assert!((r.all.p - 0.682_689_492).abs() < 3.0 * r.all.se, "{:?}", r.all);
    assert_eq!((r.evaluations, r.failed), (20_000, 0));
    // A failed evaluation violates every constraint.
    let r = reliability(
        &inputs,
        &[(None, Some(1.0))],
        |x| if x[0] < -1.0 { None } else { Some(vec![x[0]]) },
        &cfg,
        &no_progress,
    )
    .unwrap();
    assert!(r.failed > 0);
    let want = 0.841_344_746 - 0.158_655_254;
    assert!((r.constraints[0].p - want).abs() < 3.0 * r.constraints[0].se);
    assert_eq!(r.constraints[0], r.all);
}

#[test]
fn deterministic_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let s = sobol(
                &ishigami_inputs(),
                1,
                ishigami,
                &SobolConfig { samples: 1 << 10, bootstrap: 50, seed: 1, ..Default::default() },
                &no_progress,
            )
            .unwrap();
            let sp = sobol(
                &ishigami_inputs(),
                1,
                |x: &[f64]| if x[0] > 2.8 { None } else { ishigami(x) },
                &SobolConfig {
                    samples: 1 << 10,
                    bootstrap: 50,
                    seed: 1,
                    sampling: Sampling::PseudoRandom,
                    ..Default::default()
                },
                &no_progress,
            )
            .unwrap();
            let m = morris(&ishigami_inputs(), 1, ishigami, &MorrisConfig::default(), &no_progress).unwrap();
            let rel = reliability(
                &ishigami_inputs(),
                &[(None, Some(5.0)), (Some(0.0), None)],
                ishigami.clone_output(),
                &ReliabilityConfig { samples: 5000, seed: 2 },
                &no_progress,
            )
            .unwrap();
            (s, sp, m, rel)
        })
    };
    let (a, b) = (run(1), run(2));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let sobol_bits = |r: &SobolResult| {
        r.indices
            .iter()
            .flatten()
            .flat_map(|ix| bits(&[ix.first, ix.first_ci.0, ix.first_ci.1, ix.total, ix.total_ci.0, ix.total_ci.1]))
            .collect::<Vec<_>>()
    };
    assert_eq!(sobol_bits(&a.0), sobol_bits(&b.0));
    assert_eq!(sobol_bits(&a.1), sobol_bits(&b.1));
    assert_eq!(a.1.failed, b.1.failed);
    let morris_bits = |r: &MorrisResult| {
        r.indices.iter().flatten().flat_map(|ix| bits(&[ix.mu, ix.mu_star, ix.sigma])).collect::<Vec<_>>()
    };
    assert_eq!(morris_bits(&a.2), morris_bits(&b.2));
    assert_eq!(a.3, b.3);
}

/// Helper so the reliability model returns two metrics from Ishigami.
trait CloneOutput {
    fn clone_output(self) -> impl Fn(&[f64]) -> Option<Vec<f64>> + Sync;
}
impl<F: Fn(&[f64]) -> Option<Vec<f64>> + Sync> CloneOutput for F {
    fn clone_output(self) -> impl Fn(&[f64]) -> Option<Vec<f64>> + Sync {
        move |x| self(x).map(|y| vec![y[0], y[0]])
    }
}

/// `draw` and `reliability` map their uniforms through `Sampler::quantile`: a uniform exactly as
/// `Dist::inverse_cdf`, a truncated normal within 1e-12 relative of it (AS 241 in place of the
/// Halley-refined quantile), tails and truncation ends included; and `draw` with stream 4 gives
/// the terrains `reliability` counts with the same seed.
#[test]
fn samplers_are_the_quantile_functions() {
    let dists = [
        Dist::Uniform { lo: -2.0, hi: 5.0 },
        Dist::TruncNormal(TruncatedNormal::new(13.6, 13.47, 1e-6, 1e5).unwrap()),
        Dist::TruncNormal(TruncatedNormal::new(0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap()),
        Dist::TruncNormal(TruncatedNormal::new(0.0, 1.0, 4.0, 9.0).unwrap()),
        Dist::TruncNormal(TruncatedNormal::new(171.54, 52.84, 1e-6, 1e6).unwrap()),
    ];
    // Equal, infinite ends of an unbounded normal included, or within 1e-12 relative.
    let close = |a: f64, b: f64| a == b || (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    for d in dists {
        let s = d.sampler();
        for i in 0..=2000 {
            let u = i as f64 / 2000.0;
            let (fast, exact) = (s.quantile(u), d.inverse_cdf(u));
            match d {
                Dist::Uniform { .. } => assert_eq!(fast, exact, "{d:?} at {u}"),
                _ => assert!(close(fast, exact), "{d:?} at {u}: {fast} vs {exact}"),
            }
        }
        for u in [1e-300, 1e-12, 1.0 - 1e-12] {
            let (fast, exact) = (s.quantile(u), d.inverse_cdf(u));
            assert!(close(fast, exact), "{d:?} at {u}: {fast} vs {exact}");
        }
    }
    let inputs = [Input::trunc_normal("x", 0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY).unwrap()];
    let draws = draw(&inputs, 5_000, 3, 4).unwrap();
    let held = draws.iter().filter(|x| x[0] <= 0.5).count();
    let cfg = ReliabilityConfig { samples: 5_000, seed: 3 };
    let r = reliability(&inputs, &[(None, Some(0.5))], |x| Some(vec![x[0]]), &cfg, &no_progress).unwrap();
    assert_eq!(r.constraints[0].p, held as f64 / 5_000.0);
}
