//! Descriptive statistics of prediction errors, the Student-t and normal
//! distributions, and a truncated normal sampler.
//!
//! Everything here is self-contained (no special-function crate): the normal
//! CDF uses its Taylor series near 0 and the continued fraction of the
//! incomplete gamma function Q(½, x²/2) in the tails, the normal quantile uses Acklam's rational approximation
//! polished with one Halley step (relative error below 1e-14 over
//! `(1e-300, 1 - 1e-16)`), and the Student-t CDF uses the regularised
//! incomplete beta function evaluated by its continued fraction with the
//! modified Lentz method (Numerical Recipes, 3rd ed., §6.4).
//!
//! [`error_stats`] reproduces what SAS `PROC TTEST` (paired) / `PROC MEANS`
//! report for the differences `d = predicted − measured`: mean, sample
//! standard deviation (n − 1), standard error, t = mean / SE and the
//! two-sided p-value with n − 1 degrees of freedom; plus RMSE, MAE and
//! R² = 1 − SS_res / SS_tot(measured).
//!
//! # Degenerate cases (documented conventions, no panics)
//! * `n = 0`: every statistic is NaN except `p_two_sided = 1` (no evidence
//!   against a zero mean).
//! * `n = 1`: `mean`, `rmse`, `mae` are defined; `sd`, `se`, `t` are NaN and
//!   `p_two_sided = 1`.
//! * `sd = 0` (all differences equal, n ≥ 2): if the mean is 0, `t = 0` and
//!   `p = 1`; otherwise `t = ±∞` and `p = 0`.
//! * `SS_tot = 0` (all measured values equal): `r2 = 1` if the predictions are
//!   exact, else `r2 = 0` (the convention of scikit-learn's `r2_score`).
//!
//! # References
//! * Cody, W.J. (1993) Algorithm 715: SPECFUN — a portable FORTRAN package
//!   of special function routines and test drivers. *ACM Transactions on
//!   Mathematical Software* 19:22–32 (the exp(−x²/2) splitting used in its
//!   ANORM/CALERF routines).
//! * Acklam, P.J. (2003) An algorithm for computing the inverse normal
//!   cumulative distribution function (web note).
//! * Press, W.H., Teukolsky, S.A., Vetterling, W.T., Flannery, B.P. (2007)
//!   *Numerical Recipes*, 3rd ed., Cambridge University Press, §6.1 (Lanczos
//!   ln Γ), §6.2 (incomplete gamma continued fraction), §6.4 (incomplete beta, Lentz continued fraction).
//! * Lentz, W.J. (1976) Generating Bessel functions in Mie scattering
//!   calculations using continued fractions. *Applied Optics* 15:668–671.

use rand::distr::Open01;
use rand::Rng;

/// Descriptive statistics of the differences `predicted − measured`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct ErrorStats {
    /// Number of pairs.
    pub n: usize,
    /// Mean difference (bias), predicted − measured.
    pub mean: f64,
    /// Sample standard deviation of the differences (divisor n − 1).
    pub sd: f64,
    /// Standard error of the mean difference, `sd / sqrt(n)`.
    pub se: f64,
    /// Paired t statistic, `mean / se`, with n − 1 degrees of freedom.
    pub t: f64,
    /// Two-sided p-value of `t` (H0: mean difference = 0).
    pub p_two_sided: f64,
    /// Root mean square error, `sqrt(mean(d²))`.
    pub rmse: f64,
    /// Mean absolute error, `mean(|d|)`.
    pub mae: f64,
    /// Coefficient of determination `1 − SS_res / SS_tot`, with `SS_tot`
    /// about the mean of the measured values.
    pub r2: f64,
}

/// Statistics of `predicted − measured`: paired t-test (like SAS PROC TTEST /
/// PROC MEANS on the differences), RMSE, MAE and R² = 1 − SS_res/SS_tot(measured).
///
/// See the module documentation for the conventions used when `n < 2`, the
/// standard deviation is zero, or the measured values have no spread.
///
/// # Panics
/// If the two slices have different lengths.
pub fn error_stats(predicted: &[f64], measured: &[f64]) -> ErrorStats {
    assert_eq!(predicted.len(), measured.len(), "error_stats: predicted and measured must have the same length");
    let n = predicted.len();
    let d: Vec<f64> = predicted.iter().zip(measured).map(|(p, m)| p - m).collect();
    let m = mean(&d);
    let sd = sample_sd(&d);
    let nf = n as f64;
    let se = sd / nf.sqrt();
    let (t, p) = if n < 2 {
        (f64::NAN, 1.0)
    } else if se == 0.0 {
        if m == 0.0 {
            (0.0, 1.0)
        } else {
            (m.signum() * f64::INFINITY, 0.0)
        }
    } else {
        let t = m / se;
        (t, student_t_two_sided_p(t, nf - 1.0))
    };
    let ss_res: f64 = d.iter().map(|x| x * x).sum();
    let rmse = if n == 0 { f64::NAN } else { (ss_res / nf).sqrt() };
    let mae = if n == 0 { f64::NAN } else { d.iter().map(|x| x.abs()).sum::<f64>() / nf };
    let r2 = if n == 0 {
        f64::NAN
    } else {
        let mm = mean(measured);
        let ss_tot: f64 = measured.iter().map(|x| (x - mm) * (x - mm)).sum();
        if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else if ss_res == 0.0 {
            1.0
        } else {
            0.0
        }
    };
    ErrorStats { n, mean: m, sd, se, t, p_two_sided: p, rmse, mae, r2 }
}

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.iter().sum::<f64>() / x.len() as f64
}

/// Sample standard deviation (divisor n − 1, two-pass); NaN when `n < 2`.
pub fn sample_sd(x: &[f64]) -> f64 {
    if x.len() < 2 {
        return f64::NAN;
    }
    let m = mean(x);
    let ss: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
    (ss / (x.len() as f64 - 1.0)).sqrt()
}

/// Two-sided p-value `P(|T| ≥ |t|)` for Student's t with `dof` degrees of
/// freedom (`dof` need not be an integer).
///
/// Returns NaN if `t` or `dof` is NaN or `dof ≤ 0`; 0 for infinite `t`;
/// the normal limit for infinite `dof`. Computed as `I_x(dof/2, 1/2)` with
/// `x = dof / (dof + t²)`. Relative error (vs mpmath) ≲ 2e-12 for
/// dof ≤ 1e5 and ≲ 3e-10 up to dof = 1e7 (rounding accumulates in the
/// continued fraction, which needs O(√dof) terms).
pub fn student_t_two_sided_p(t: f64, dof: f64) -> f64 {
    if t.is_nan() || dof.is_nan() || dof <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return 0.0;
    }
    if dof.is_infinite() {
        return 2.0 * normal_cdf(-t.abs());
    }
    let at = t.abs();
    // x = dof/(dof+t²), y = 1 − x = t²/(dof+t²), and their logarithms,
    // computed without overflow, underflow or cancellation.
    let (x, y, ln_x, ln_y) = if at > dof.sqrt() {
        let q = dof.sqrt() / at;
        let r = q * q;
        (r / (1.0 + r), 1.0 / (1.0 + r), 2.0 * q.ln() - r.ln_1p(), -r.ln_1p())
    } else {
        let q = at / dof.sqrt();
        let s = q * q;
        (1.0 / (1.0 + s), s / (1.0 + s), -s.ln_1p(), 2.0 * q.ln() - s.ln_1p())
    };
    reg_inc_beta_b_half(0.5 * dof, x, y, ln_x, ln_y).clamp(0.0, 1.0)
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; relative error ~1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection formula.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// ln(Γ(a + ½) / Γ(a)), accurate also for large `a` (asymptotic series).
fn ln_gamma_ratio_half(a: f64) -> f64 {
    if a < 1000.0 {
        ln_gamma(a + 0.5) - ln_gamma(a)
    } else {
        let ia = 1.0 / a;
        let s = 1.0 - ia / 8.0 + ia * ia / 128.0 + 5.0 * ia.powi(3) / 1024.0 - 21.0 * ia.powi(4) / 32768.0;
        0.5 * a.ln() + s.ln()
    }
}

/// Regularised incomplete beta `I_x(a, ½)`, with `y = 1 − x`, `ln x` and
/// `ln y` supplied accurately by the caller (`x` may underflow to 0 while
/// `ln x` is finite).
fn reg_inc_beta_b_half(a: f64, x: f64, y: f64, ln_x: f64, ln_y: f64) -> f64 {
    let b = 0.5;
    if ln_x == f64::NEG_INFINITY {
        return 0.0;
    }
    if y <= 0.0 {
        return 1.0;
    }
    // ln[Γ(a+b)/(Γ(a)Γ(b))] with b = 1/2; ln Γ(1/2) = ln √π.
    let ln_norm = ln_gamma_ratio_half(a) - 0.5 * std::f64::consts::PI.ln();
    let front = (ln_norm + a * ln_x + b * ln_y).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, y) / b
    }
}

/// Continued fraction for the incomplete beta function, modified Lentz.
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const MAXIT: usize = 100_000;
    const EPS: f64 = 3e-16;
    const FPMIN: f64 = 1e-300;
    let qab = a + b;
    let qap = a + 1.0;
    let qam = a - 1.0;
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < FPMIN {
        d = FPMIN;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=MAXIT {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < FPMIN {
            d = FPMIN;
        }
        c = 1.0 + aa / c;
        if c.abs() < FPMIN {
            c = FPMIN;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < FPMIN {
            d = FPMIN;
        }
        c = 1.0 + aa / c;
        if c.abs() < FPMIN {
            c = FPMIN;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// Standard normal CDF Φ(x), with full relative accuracy in the lower tail
/// (relative error ≲ 1e-14 for x > −37.5; below that the result underflows
/// towards 0). NaN → NaN.
///
/// For |x| < 2 the Taylor series `Φ(x) = ½ + φ(x) Σ x^(2n+1)/(2n+1)!!`; for
/// |x| ≥ 2 the tail `Φ(−|x|) = ½ Q(½, x²/2)` from Legendre's continued
/// fraction of the incomplete gamma function (modified Lentz).
pub fn normal_cdf(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    let ax = x.abs();
    let tail = if ax > 40.0 {
        0.0
    } else if ax < 2.0 {
        let x2 = ax * ax;
        let mut term = ax;
        let mut sum = ax;
        for n in 1..200 {
            term *= x2 / (2 * n + 1) as f64;
            sum += term;
            if term <= 1e-17 * sum {
                break;
            }
        }
        0.5 - normal_pdf(ax) * sum
    } else {
        // Q(a, z) = e^(−z) z^a / Γ(a) · CF with a = ½, z = x²/2; the prefactor
        // is x φ(x).
        const FPMIN: f64 = 1e-300;
        let a = 0.5;
        let z = 0.5 * ax * ax;
        let mut b = z + 1.0 - a;
        let mut c = 1.0 / FPMIN;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < FPMIN {
                d = FPMIN;
            }
            c = b + an / c;
            if c.abs() < FPMIN {
                c = FPMIN;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 3e-16 {
                break;
            }
        }
        0.5 * ax * normal_pdf(ax) * h
    };
    if x > 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// Standard normal density φ(x), with exp(−x²/2) evaluated as
/// exp(−xs²/2)·exp(−(x−xs)(x+xs)/2), xs = x rounded down to 1/16, so the
/// rounding of x² does not spoil the relative accuracy for large x (as in
/// Cody's SPECFUN).
pub fn normal_pdf(x: f64) -> f64 {
    let ax = x.abs();
    let xs = (ax * 16.0).trunc() / 16.0;
    (-0.5 * xs * xs).exp() * (-0.5 * (ax - xs) * (ax + xs)).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal quantile Φ⁻¹(p) (Acklam's approximation, refined by one
/// Halley step against [`normal_cdf`]; relative error ≲ 1e-14).
/// Returns −∞ for p = 0, +∞ for p = 1 and NaN outside [0, 1].
pub fn normal_inv_cdf(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    if p > 0.5 {
        // Work in the lower tail, where Φ is computed without cancellation.
        return -lower_quantile(1.0 - p);
    }
    lower_quantile(p)
}

/// Φ⁻¹(q) for 0 < q ≤ 0.5.
fn lower_quantile(q: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] =
        [7.784_695_709_041_462e-3, 3.224_671_290_700_398e-1, 2.445_134_137_142_996, 3.754_408_661_907_416];
    const P_LOW: f64 = 0.02425;
    let x = if q < P_LOW {
        let r = (-2.0 * q.ln()).sqrt();
        (((((C[0] * r + C[1]) * r + C[2]) * r + C[3]) * r + C[4]) * r + C[5])
            / ((((D[0] * r + D[1]) * r + D[2]) * r + D[3]) * r + 1.0)
    } else {
        let s = q - 0.5;
        let r = s * s;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * s
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // One Halley step. Below −37.5 normal_cdf underflows; Acklam's 1e-9
    // relative accuracy is then kept.
    if x < -37.5 {
        return x;
    }
    let e = normal_cdf(x) - q;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// Standard normal quantile Φ⁻¹(p) by Wichura's algorithm AS 241 (PPND16): rational
/// approximations in three ranges, relative error about 1e-16, no refinement against Φ.
/// Returns −∞ for p = 0, +∞ for p = 1 and NaN outside [0, 1].
///
/// Reference: M. J. Wichura, "Algorithm AS 241: The percentage points of the normal
/// distribution", *Applied Statistics* 37(3), 477–484 (1988); the coefficients are the paper's,
/// digit for digit (more digits than an f64 holds, kept so they can be checked against it).
#[allow(clippy::excessive_precision)]
pub fn normal_inv_cdf_as241(p: f64) -> f64 {
    const A: [f64; 8] = [
        3.387_132_872_796_366_608,
        1.331_416_678_917_843_774_5e2,
        1.971_590_950_306_551_442_7e3,
        1.373_169_376_550_946_112_5e4,
        4.592_195_393_154_987_145_7e4,
        6.726_577_092_700_870_085_3e4,
        3.343_057_558_358_812_810_5e4,
        2.509_080_928_730_122_672_7e3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.231_333_070_160_091_125_2e1,
        6.871_870_074_920_579_083e2,
        5.394_196_021_424_751_107_7e3,
        2.121_379_430_158_659_586_7e4,
        3.930_789_580_009_271_061e4,
        2.872_908_573_572_194_267_4e4,
        5.226_495_278_852_854_561e3,
    ];
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        2.417_807_251_774_506_117_7e-1,
        2.272_384_498_926_918_458_33e-2,
        7.745_450_142_783_414_076_4e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        6.897_673_349_851_000_045_5e-1,
        1.481_039_764_274_800_745_9e-1,
        1.519_866_656_361_645_719_66e-2,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        2.965_605_718_285_048_912_3e-1,
        2.653_218_952_657_612_309_3e-2,
        1.242_660_947_388_078_438_6e-3,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.998_322_065_558_879_376_9e-1,
        1.369_298_809_227_358_053_1e-1,
        1.487_536_129_085_061_485_25e-2,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    fn horner(c: &[f64; 8], x: f64) -> f64 {
        c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
    }
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q * horner(&A, r) / horner(&B, r);
    }
    let r = (-(if q < 0.0 { p } else { 1.0 - p }).ln()).sqrt();
    let v = if r <= 5.0 {
        let r = r - 1.6;
        horner(&C, r) / horner(&D, r)
    } else {
        let r = r - 5.0;
        horner(&E, r) / horner(&F, r)
    };
    if q < 0.0 {
        -v
    } else {
        v
    }
}

/// A two-sided score interval for a binomial proportion: Wilson (1927), "Probable inference, the
/// law of succession, and statistical inference", JASA 22: 209–212.
///
/// `successes` of `n` trials at confidence `level` (e.g. 0.95): the interval
/// (p̂ + z²/2n ± z·√(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n), z = Φ⁻¹((1 + level)/2). Unlike the normal
/// (Wald) interval it never has zero width at p̂ = 0 or 1: 0 of 100 gives [0, 0.0370] at 95 %.
/// `n = 0` gives the uninformative [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Interval {
    pub low: f64,
    pub high: f64,
}

/// The Wilson score interval of `successes` of `n` at two-sided confidence `level` in (0, 1).
pub fn wilson_interval(successes: u64, n: u64, level: f64) -> Interval {
    debug_assert!(successes <= n && level > 0.0 && level < 1.0);
    if n == 0 {
        return Interval { low: 0.0, high: 1.0 };
    }
    let z = normal_inv_cdf(0.5 + 0.5 * level);
    let (nf, p) = (n as f64, successes as f64 / n as f64);
    let z2 = z * z;
    let centre = p + z2 / (2.0 * nf);
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    let denom = 1.0 + z2 / nf;
    // At p̂ = 0 (1) the low (high) end is exactly 0 (1); clamp the rounding of the other cases.
    let low = if successes == 0 { 0.0 } else { ((centre - half) / denom).max(0.0) };
    let high = if successes == n { 1.0 } else { ((centre + half) / denom).min(1.0) };
    Interval { low, high }
}

/// Normal distribution N(mean, sd²) truncated to `[lower, upper]` (either
/// bound may be infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruncatedNormal {
    pub mean: f64,
    pub sd: f64,
    pub lower: f64,
    pub upper: f64,
}

impl TruncatedNormal {
    /// Validates: `mean` finite, `sd` finite and ≥ 0, bounds not NaN,
    /// `lower ≤ upper`, and (for `sd > 0`) `lower < upper`. `sd = 0` gives a
    /// point mass at `mean` clamped to the bounds.
    pub fn new(mean: f64, sd: f64, lower: f64, upper: f64) -> Result<Self, String> {
        if !mean.is_finite() {
            return Err(format!("truncated normal: mean {mean} is not finite"));
        }
        if !sd.is_finite() || sd < 0.0 {
            return Err(format!("truncated normal: sd {sd} must be finite and >= 0"));
        }
        if lower.is_nan() || upper.is_nan() {
            return Err("truncated normal: bounds must not be NaN".into());
        }
        if lower > upper || (sd > 0.0 && lower == upper) {
            return Err(format!("truncated normal: need lower < upper, got [{lower}, {upper}]"));
        }
        Ok(Self { mean, sd, lower, upper })
    }

    /// Checks the invariants of [`TruncatedNormal::new`] (fields are public).
    pub fn validate(&self) -> Result<(), String> {
        Self::new(self.mean, self.sd, self.lower, self.upper).map(|_| ())
    }

    /// Quantile function: maps `u ∈ (0, 1)` to the truncated normal by
    /// inversion, `x = μ + σ Φ⁻¹(Φ(α) + u (Φ(β) − Φ(α)))`. Monotone in `u`;
    /// `u` is clamped to [0, 1] (u = 0 → `lower`, u = 1 → `upper`, which may
    /// be infinite); NaN → NaN. The result is always inside the bounds.
    ///
    /// When the whole interval lies above the mean the upper-tail form is
    /// used, so deep truncations (e.g. α = 8) stay accurate; if the interval
    /// is so far in the tail that its probability underflows (|α| ≳ 37), the
    /// exponential tail limit is used.
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        self.prepare().inverse_cdf(u)
    }

    /// The distribution with the normal CDF at its bounds computed once, for many quantiles
    /// ([`PreparedTruncatedNormal::inverse_cdf`] gives exactly [`TruncatedNormal::inverse_cdf`]).
    pub fn prepare(&self) -> PreparedTruncatedNormal {
        let (a, b) = if self.sd == 0.0 {
            (0.0, 0.0)
        } else {
            ((self.lower - self.mean) / self.sd, (self.upper - self.mean) / self.sd)
        };
        let (c0, c1) = if self.sd == 0.0 {
            (0.0, 0.0)
        } else if a >= 0.0 {
            (normal_cdf(-a), normal_cdf(-b))
        } else {
            (normal_cdf(a), normal_cdf(b))
        };
        PreparedTruncatedNormal { t: *self, a, b, c0, c1 }
    }
    /// Draws one value by inversion of an open-interval uniform.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u: f64 = rng.sample(Open01);
        self.inverse_cdf(u)
    }
}

/// A [`TruncatedNormal`] prepared for many quantiles ([`TruncatedNormal::prepare`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreparedTruncatedNormal {
    t: TruncatedNormal,
    /// Standardised bounds.
    a: f64,
    b: f64,
    /// Φ(−a), Φ(−b) when the interval lies above the mean, else Φ(a), Φ(b).
    c0: f64,
    c1: f64,
}

impl PreparedTruncatedNormal {
    /// [`TruncatedNormal::inverse_cdf`].
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        self.inverse_with(u, normal_inv_cdf)
    }

    /// [`PreparedTruncatedNormal::inverse_cdf`] with Wichura's AS 241 quantile
    /// ([`normal_inv_cdf_as241`]) in place of [`normal_inv_cdf`]: the same distribution, the
    /// same inversion, equal to it within about 1e-13 relative, and faster (no evaluation of Φ).
    /// For the many draws of `trackopt map`.
    pub fn inverse_cdf_fast(&self, u: f64) -> f64 {
        self.inverse_with(u, normal_inv_cdf_as241)
    }

    fn inverse_with(&self, u: f64, normal_inv_cdf: fn(f64) -> f64) -> f64 {
        if u.is_nan() {
            return f64::NAN;
        }
        let u = u.clamp(0.0, 1.0);
        if self.t.sd == 0.0 {
            return self.t.mean.clamp(self.t.lower, self.t.upper);
        }
        let (a, b) = (self.a, self.b);
        let z = if a >= 0.0 {
            // Upper half: use Q(z) = Φ(−z), decreasing from Q(a) to Q(b).
            let (qa, qb) = (self.c0, self.c1);
            if qa - qb > 0.0 {
                -normal_inv_cdf(qa - u * (qa - qb))
            } else {
                exp_tail(a, b, u)
            }
        } else if b <= 0.0 {
            // Lower half, mirror image.
            let (pa, pb) = (self.c0, self.c1);
            if pb - pa > 0.0 {
                normal_inv_cdf(pa + u * (pb - pa))
            } else {
                -exp_tail(-b, -a, 1.0 - u)
            }
        } else {
            let (pa, pb) = (self.c0, self.c1);
            normal_inv_cdf(pa + u * (pb - pa))
        };
        let z = z.clamp(a, b);
        (self.t.mean + self.t.sd * z).clamp(self.t.lower, self.t.upper)
    }
}

/// Standard normal restricted to `[a, b]`, `a ≥ 0` far in the tail, where the
/// density is ∝ exp(−a(z − a)): truncated exponential with rate `a`.
fn exp_tail(a: f64, b: f64, u: f64) -> f64 {
    if a <= 0.0 {
        return a + u * (b - a);
    }
    let span = if b.is_finite() { -(-a * (b - a)).exp_m1() } else { 1.0 };
    a - (-u * span).ln_1p() / a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_by_hand() {
        // 0 of 100 at 95 %: high = z²/(n + z²) with z = 1.959964: 3.8415/103.8415 = 0.036994.
        let i = wilson_interval(0, 100, 0.95);
        assert_eq!(i.low, 0.0);
        assert!((i.high - 0.036_994).abs() < 1e-6, "{i:?}");
        let j = wilson_interval(100, 100, 0.95);
        assert_eq!(j.high, 1.0);
        assert!((j.low - (1.0 - 0.036_994)).abs() < 1e-6, "{j:?}");
        // 50 of 100: (0.5 + 0.019208 ± 1.959964·√(0.0025 + 0.00009604)) / 1.038415 = [0.40383, 0.59617].
        let k = wilson_interval(50, 100, 0.95);
        assert!((k.low - 0.403_83).abs() < 1e-5 && (k.high - 0.596_17).abs() < 1e-5, "{k:?}");
        assert_eq!(wilson_interval(0, 0, 0.95), Interval { low: 0.0, high: 1.0 });
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn t_p_values_against_references() {
        // References: mpmath 1.3 betainc (40 digits).
        let cases = [
            (2.086, 20.0, 0.049_996_354_457_440_22),
            (5.04, 18.0, 8.514_888_977_342_484e-5),
            (3.24, 18.0, 0.004_544_410_845_307_823),
            (1.0, 1.0, 0.5),
            (2.5, 3.0, 0.087_706_647_008_065_55),
            (10.0, 4.0, 5.620_036_227_159_912e-4),
            (1.5, 1000.0, 0.133_930_038_822_086_17),
            (0.3, 2.5, 0.787_342_371_495_197_2),
            (40.0, 30.0, 1.372_604_519_440_640_3e-27),
            (1.96, 1e6, 0.049_996_067_585_269_79),
        ];
        for (t, v, p) in cases {
            let got = student_t_two_sided_p(t, v);
            let tol = if v > 1e5 { 1e-10 } else { 1e-11 };
            assert!(rel(got, p) < tol, "t={t} dof={v}: {got} vs {p}");
            assert_eq!(got, student_t_two_sided_p(-t, v));
        }
        // Table values: t_{0.975,20} = 2.086, t_{0.975,10} = 2.228.
        assert!((student_t_two_sided_p(2.086, 20.0) - 0.05).abs() < 1e-4);
        assert!((student_t_two_sided_p(2.228, 10.0) - 0.05).abs() < 1e-4);
        assert_eq!(student_t_two_sided_p(0.0, 5.0), 1.0);
        assert_eq!(student_t_two_sided_p(f64::INFINITY, 5.0), 0.0);
        assert!(student_t_two_sided_p(1.0, 0.0).is_nan());
        assert!(student_t_two_sided_p(f64::NAN, 3.0).is_nan());
        let pn = student_t_two_sided_p(1.96, f64::INFINITY);
        assert!((pn - 0.049_995_790_296_440_6).abs() < 1e-13);
        // Huge t does not overflow.
        let p = student_t_two_sided_p(1e200, 1.0);
        assert!(p > 0.0 && p < 1e-199);
    }

    #[test]
    fn normal_cdf_and_quantile() {
        // References: mpmath ncdf.
        let cdf = [
            (-20.0, 2.753_624_118_606_233_7e-89),
            (-8.0, 6.220_960_574_271_784e-16),
            (-5.0, 2.866_515_718_791_939e-7),
            (-2.0, 0.022_750_131_948_179_21),
            (-1.0, 0.158_655_253_931_457_05),
            (-0.5, 0.308_537_538_725_986_9),
            (0.3, 0.617_911_422_188_952_6),
            (1.0, 0.841_344_746_068_542_9),
            (3.0, 0.998_650_101_968_369_9),
        ];
        for (x, p) in cdf {
            let got = normal_cdf(x);
            assert!(rel(got, p) < 1e-13, "x={x}: {got} vs {p}");
        }
        assert_eq!(normal_cdf(0.0), 0.5);
        assert_eq!(normal_cdf(f64::NEG_INFINITY), 0.0);
        assert_eq!(normal_cdf(f64::INFINITY), 1.0);
        // References: Python statistics.NormalDist.inv_cdf (Wichura AS241).
        let q = [
            (1e-300, -37.047_096_299_361_2),
            (1e-20, -9.262_340_089_798_405),
            (1e-10, -6.361_340_902_404_056),
            (1e-5, -4.264_890_793_922_825_6),
            (0.001, -3.090_232_306_167_813),
            (0.02425, -1.972_961_051_311_884_5),
            (0.025, -1.959_963_984_540_053_8),
            (0.3, -0.524_400_512_708_040_7),
            (0.7, 0.524_400_512_708_040_7),
            (0.975, 1.959_963_984_540_053_6),
            (0.999_999_999_999, 7.034_486_910_047_835_6),
        ];
        for (p, x) in q {
            let got = normal_inv_cdf(p);
            assert!(rel(got, x) < 1e-12, "p={p}: {got} vs {x}");
        }
        assert_eq!(normal_inv_cdf(0.5), 0.0);
        assert_eq!(normal_inv_cdf(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_inv_cdf(1.0), f64::INFINITY);
        assert!(normal_inv_cdf(1.5).is_nan());
        // Round trip.
        for i in 1..1000 {
            let p = i as f64 / 1000.0;
            assert!((normal_cdf(normal_inv_cdf(p)) - p).abs() < 1e-15);
        }
    }

    #[test]
    fn ln_gamma_values() {
        assert!(ln_gamma(1.0).abs() < 1e-15);
        assert!(ln_gamma(2.0).abs() < 1e-15);
        assert!((ln_gamma(0.5) - 0.5 * std::f64::consts::PI.ln()).abs() < 1e-14);
        assert!(rel(ln_gamma(10.0), 362_880f64.ln()) < 1e-14);
        // Series vs Lanczos at the switch-over.
        let a = 1000.0;
        assert!((ln_gamma(a + 0.5) - ln_gamma(a) - ln_gamma_ratio_half(a + 1e-9)).abs() < 1e-11);
    }

    #[test]
    fn hand_computed_small_example() {
        // d = [1, -1, 2, 0]: mean 0.5, SS about mean 5, sd = sqrt(5/3),
        // se = sd/2, t = 0.5/se, rmse = sqrt(6/4), mae = 1.
        let measured = [1.0, 2.0, 3.0, 4.0];
        let predicted = [2.0, 1.0, 5.0, 4.0];
        let s = error_stats(&predicted, &measured);
        assert_eq!(s.n, 4);
        assert!((s.mean - 0.5).abs() < 1e-15);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.se - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-15);
        assert!((s.t - 0.5 / ((5.0f64 / 3.0).sqrt() / 2.0)).abs() < 1e-14);
        assert!((s.p_two_sided - student_t_two_sided_p(s.t, 3.0)).abs() < 1e-15);
        assert!((s.rmse - 1.5f64.sqrt()).abs() < 1e-15);
        assert!((s.mae - 1.0).abs() < 1e-15);
        // SS_tot = 5, SS_res = 6: r2 = -0.2.
        assert!((s.r2 + 0.2).abs() < 1e-15);
        assert!((mean(&[1.0, 2.0, 6.0]) - 3.0).abs() < 1e-15);
        assert!((sample_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]) - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn degenerate_cases() {
        let s = error_stats(&[], &[]);
        assert_eq!(s.n, 0);
        assert!(s.mean.is_nan() && s.rmse.is_nan());
        assert_eq!(s.p_two_sided, 1.0);
        let s = error_stats(&[3.0], &[1.0]);
        assert_eq!((s.mean, s.rmse, s.mae), (2.0, 2.0, 2.0));
        assert!(s.sd.is_nan() && s.t.is_nan());
        assert_eq!(s.p_two_sided, 1.0);
        // Constant offset: sd = 0, t infinite, p = 0.
        let s = error_stats(&[2.0, 3.0, 4.0], &[1.0, 2.0, 3.0]);
        assert_eq!(s.sd, 0.0);
        assert_eq!(s.t, f64::INFINITY);
        assert_eq!(s.p_two_sided, 0.0);
        // Exact predictions: t = 0, p = 1, r2 = 1.
        let s = error_stats(&[1.0, 2.0], &[1.0, 2.0]);
        assert_eq!((s.t, s.p_two_sided, s.r2), (0.0, 1.0, 1.0));
        // Constant measured values.
        assert_eq!(error_stats(&[1.0, 1.0], &[1.0, 1.0]).r2, 1.0);
        assert_eq!(error_stats(&[1.0, 2.0], &[1.0, 1.0]).r2, 0.0);
    }

    /// `x` rounds to `want` at 3 significant figures.
    fn sig3(x: f64, want: f64) -> bool {
        let half_unit = 0.5 * 10f64.powf(want.abs().log10().floor() - 2.0);
        (x - want).abs() <= half_unit * (1.0 + 1e-9)
    }

    #[test]
    fn paper_check_sinkage() {
        let predicted = [
            0.64748, 0.74872, 1.56854, 2.14731, 2.76129, 3.58242, 3.86117, 4.33110, 4.53494, 4.70333, 5.23689, 5.73993,
            6.38425, 6.93215, 7.32373, 7.44424, 7.58895, 7.71568, 7.76219,
        ];
        let measured = [
            0.49050, 0.54936, 1.37340, 1.82466, 1.96200, 2.35440, 2.74680, 2.94300, 3.33540, 3.67875, 4.51260, 4.51260,
            4.90500, 5.39550, 6.37650, 6.86700, 7.65180, 7.93850, 8.21950,
        ];
        let s = error_stats(&predicted, &measured);
        assert_eq!(s.n, 19);
        assert!(sig3(s.mean, 0.704), "{s:?}");
        assert!(sig3(s.sd, 0.609), "{s:?}");
        assert!(sig3(s.se, 0.140), "{s:?}");
        assert!(sig3(s.t, 5.04), "{s:?}");
        assert!(sig3(s.rmse, 0.920), "{s:?}");
        assert!(s.p_two_sided > 7e-5 && s.p_two_sided < 1e-4, "{s:?}");
    }

    #[test]
    fn paper_check_tractive_efficiency() {
        let predicted = [
            27.5174, 61.5109, 69.5897, 70.8440, 70.9720, 71.6858, 71.6643, 71.3393, 70.6963, 70.0198, 69.4179, 66.3930,
            62.7069, 59.0370, 55.1446, 51.3733, 47.5176, 43.6120, 39.6850,
        ];
        let measured = [
            31.0, 59.0, 66.0, 67.0, 68.0, 69.5, 70.6, 71.0, 70.0, 69.0, 68.0, 66.0, 60.0, 55.0, 53.0, 45.0, 48.0, 46.0,
            35.0,
        ];
        let s = error_stats(&predicted, &measured);
        assert!((s.mean - 1.770).abs() < 5e-4, "{s:?}");
        assert!((s.sd - 2.379).abs() < 5e-4, "{s:?}");
        assert!((s.se - 0.546).abs() < 5e-4, "{s:?}");
        assert!((s.t - 3.24).abs() < 5e-3, "{s:?}");
        assert!((s.rmse - 2.91).abs() < 5e-3, "{s:?}");
        assert!((s.p_two_sided - 0.0045).abs() < 5e-5, "{s:?}");
    }

    #[test]
    fn as241_quantile_agrees_with_the_refined_one() {
        // Hand values: Φ⁻¹(0.975) = 1.959963984540054, Φ⁻¹(0.5) = 0, Φ⁻¹(1e-10) = −6.361340902404056.
        assert!((normal_inv_cdf_as241(0.975) - 1.959_963_984_540_054).abs() < 1e-15);
        assert_eq!(normal_inv_cdf_as241(0.5), 0.0);
        assert!((normal_inv_cdf_as241(1e-10) + 6.361_340_902_404_056).abs() < 1e-13);
        assert_eq!(normal_inv_cdf_as241(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_inv_cdf_as241(1.0), f64::INFINITY);
        assert!(normal_inv_cdf_as241(1.5).is_nan() && normal_inv_cdf_as241(f64::NAN).is_nan());
        // All three ranges (|q| ≤ 0.425, r ≤ 5, r > 5) against the refined Acklam quantile.
        for k in 1..2000 {
            let p = k as f64 / 2000.0;
            for v in [p, p * 1e-6, p * 1e-30, 1.0 - p * 1e-6] {
                let (a, b) = (normal_inv_cdf_as241(v), normal_inv_cdf(v));
                assert!((a - b).abs() <= 1e-13 * b.abs().max(1.0), "{v}: {a} {b}");
            }
        }
        let t = TruncatedNormal::new(27.07, 13.47, 1e-6, 1e5).unwrap().prepare();
        for k in 1..100 {
            let u = k as f64 / 100.0;
            assert!((t.inverse_cdf_fast(u) - t.inverse_cdf(u)).abs() < 1e-12 * 27.07);
        }
    }

    #[test]
    fn truncated_normal() {
        use rand::SeedableRng;
        assert!(TruncatedNormal::new(0.0, -1.0, -1.0, 1.0).is_err());
        assert!(TruncatedNormal::new(0.0, 1.0, 1.0, -1.0).is_err());
        assert!(TruncatedNormal::new(0.0, 1.0, 1.0, 1.0).is_err());
        assert!(TruncatedNormal::new(f64::NAN, 1.0, -1.0, 1.0).is_err());
        // Degenerate.
        let d = TruncatedNormal::new(5.0, 0.0, 0.0, 3.0).unwrap();
        assert_eq!(d.inverse_cdf(0.2), 3.0);
        // Untruncated: equals the normal quantile.
        let n = TruncatedNormal::new(2.0, 3.0, f64::NEG_INFINITY, f64::INFINITY).unwrap();
        assert!((n.inverse_cdf(0.975) - (2.0 + 3.0 * 1.959_963_984_540_054)).abs() < 1e-12);
        assert_eq!(n.inverse_cdf(0.5), 2.0);
        // Half-normal on [0, inf): median = Φ⁻¹(0.75).
        let h = TruncatedNormal::new(0.0, 1.0, 0.0, f64::INFINITY).unwrap();
        assert!((h.inverse_cdf(0.5) - 0.674_489_750_196_081_7).abs() < 1e-13);
        assert_eq!(h.inverse_cdf(0.0), 0.0);
        // Interval [a, b] maps to the ends; monotone; inside bounds.
        let t = TruncatedNormal::new(1.0, 2.0, -0.5, 4.0).unwrap();
        assert!((t.inverse_cdf(0.0) + 0.5).abs() < 1e-12);
        assert!((t.inverse_cdf(1.0) - 4.0).abs() < 1e-12);
        let mut last = f64::NEG_INFINITY;
        for i in 0..=1000 {
            let x = t.inverse_cdf(i as f64 / 1000.0);
            assert!(x >= last && (-0.5..=4.0).contains(&x));
            last = x;
        }
        // Deep tail: [8, 9] sd 1. CDF check at the quantile.
        let tail = TruncatedNormal::new(0.0, 1.0, 8.0, 9.0).unwrap();
        let x = tail.inverse_cdf(0.5);
        let qa = normal_cdf(-8.0);
        let qb = normal_cdf(-9.0);
        assert!(((qa - normal_cdf(-x)) / (qa - qb) - 0.5).abs() < 1e-9);
        // Mirror image in the lower tail.
        let ltail = TruncatedNormal::new(0.0, 1.0, -9.0, -8.0).unwrap();
        assert!((ltail.inverse_cdf(0.5) + x).abs() < 1e-12);
        // Underflowing tail: exponential limit, still inside.
        let far = TruncatedNormal::new(0.0, 1.0, 50.0, 51.0).unwrap();
        let y = far.inverse_cdf(0.5);
        assert!(y > 50.0 && y < 50.1);
        // Sampling mean of a symmetric truncation.
        let s = TruncatedNormal::new(10.0, 2.0, 8.0, 12.0).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let xs: Vec<f64> = (0..20_000).map(|_| s.sample(&mut rng)).collect();
        assert!(xs.iter().all(|x| (8.0..=12.0).contains(x)));
        assert!((mean(&xs) - 10.0).abs() < 0.03);
        // SD of N(0,1) truncated to [-1,1] is sqrt(1 - 2φ(1)/(2Φ(1)-1)) = 0.53956.
        let u = TruncatedNormal::new(0.0, 1.0, -1.0, 1.0).unwrap();
        let xs: Vec<f64> = (0..20_000).map(|_| u.sample(&mut rng)).collect();
        assert!((sample_sd(&xs) - 0.539_560).abs() < 0.01);
    }
}
