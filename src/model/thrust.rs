//! Thrust of the track bottom and the grouser sides (Eq. 12–20; docs/MODEL.md §3, steps 11–12).

use super::terrain::ShearLaw;

/// Below this U the shear-law means are evaluated by their Taylor series (no 0/0, no
/// cancellation); with [`SERIES_TERMS`] terms the first omitted one is below 1e-17 relative.
const SERIES_BELOW: f64 = 0.1;
const SERIES_TERMS: i32 = 10;

/// Σ_{k=1}^{N} c_k U^k with c_k = coeff(k), by Horner's rule from the highest term.
fn series(u: f64, coeff: impl Fn(i32) -> f64) -> f64 {
    (1..=SERIES_TERMS).rev().fold(0.0, |acc, k| (acc + coeff(k)) * u)
}

/// 1/k!
fn inv_factorial(k: i32) -> f64 {
    (1..=k).fold(1.0, |acc, j| acc / f64::from(j))
}

/// Mean of τ/τ_max over a length ℓ sheared at slip s, with U = s·ℓ/K (docs/MODEL.md §3, step 11).
///
/// - Janosi–Hanamoto: g(U) = 1 − (1 − e^(−U))/U.
/// - Wong peak (the exact integral of Eq. 12, Eq. 13): g(U) = (e/U)(1 − (1 + U)e^(−U)).
pub fn mean_shear_ratio(law: ShearLaw, u: f64) -> f64 {
    if u <= 0.0 {
        return 0.0;
    }
    match law {
        ShearLaw::JanosiHanamoto => {
            if u < SERIES_BELOW {
                // 1 − (1 − e^−U)/U = Σ_{k≥1} (−1)^(k+1) U^k/(k + 1)! = U/2 − U²/6 + U³/24 − …
                series(u, |k| if k % 2 == 1 { 1.0 } else { -1.0 } * inv_factorial(k + 1))
            } else {
                1.0 + (-u).exp_m1() / u
            }
        }
        ShearLaw::WongPeak => {
            let e = std::f64::consts::E;
            if u < SERIES_BELOW {
                // 1 − (1 + U)e^−U = Σ_{k≥2} (−1)^k (k − 1)/k! U^k, so
                // g/e = Σ_{k≥1} (−1)^(k+1) k/(k + 1)! U^k = U/2 − U²/3 + U³/8 − U⁴/30 + …
                let sign = |k: i32| if k % 2 == 1 { 1.0 } else { -1.0 };
                e * series(u, |k| sign(k) * f64::from(k) * inv_factorial(k + 1))
            } else {
                e / u * (1.0 - (1.0 + u) * (-u).exp())
            }
        }
    }
}

/// Grouser-side angle α = arctan(cot(H/B)) = π/2 − H/B, rad, with H/B in radians (Eq. 17).
pub fn grouser_angle_rad(grouser_height_m: f64, track_width_m: f64) -> f64 {
    std::f64::consts::FRAC_PI_2 - grouser_height_m / track_width_m
}

/// Shearing perimeter per unit length of both tracks, 2B + 4H·cos α, m (bottom Eq. 14–16 plus
/// grouser sides Eq. 17–19).
pub fn shear_perimeter_m(track_width_m: f64, grouser_height_m: f64) -> f64 {
    2.0 * track_width_m + 4.0 * grouser_height_m * grouser_angle_rad(grouser_height_m, track_width_m).cos()
}

/// Thrust of one segment, bottom and sides together (Eq. 14–19):
/// F = (2B + 4H cos α)·ℓ·(c + p tan φ)·g(sℓ/K), kN.
#[allow(clippy::too_many_arguments)]
pub fn segment_thrust_kn(
    perimeter_m: f64,
    length_m: f64,
    pressure_kpa: f64,
    cohesion_kpa: f64,
    tan_friction: f64,
    slip: f64,
    shear_modulus_m: f64,
    law: ShearLaw,
) -> f64 {
    let tau_max = cohesion_kpa + pressure_kpa.max(0.0) * tan_friction;
    let u = slip * length_m / shear_modulus_m;
    perimeter_m * length_m * tau_max * mean_shear_ratio(law, u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Composite Simpson mean of the shear law over [0, U]: a different form of the same quantity.
    fn quadrature(law: ShearLaw, u: f64) -> f64 {
        let f = |x: f64| match law {
            ShearLaw::JanosiHanamoto => 1.0 - (-x).exp(),
            ShearLaw::WongPeak => x * (1.0 - x).exp(),
        };
        let n = 20_000;
        let h = u / n as f64;
        let inner: f64 = (1..n).map(|k| f(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 }).sum();
        (f(0.0) + inner + f(u)) * h / 3.0 / u
    }

    #[test]
    fn shear_means_match_quadrature() {
        for law in [ShearLaw::JanosiHanamoto, ShearLaw::WongPeak] {
            for u in [0.05, 0.6177, 2.5974, 10.0, 40.0] {
                let (a, b) = (mean_shear_ratio(law, u), quadrature(law, u));
                assert!((a - b).abs() < 1e-12, "{law:?} U={u}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn series_joins_closed_form() {
        for law in [ShearLaw::JanosiHanamoto, ShearLaw::WongPeak] {
            let below = mean_shear_ratio(law, SERIES_BELOW * (1.0 - 1e-12));
            let above = mean_shear_ratio(law, SERIES_BELOW);
            // The closed form loses ~1e-12 relative to cancellation at U = 0.1; the series does not.
            assert!((below - above).abs() < 1e-12 * above, "{law:?}: {below} vs {above}");
        }
        // g → U/2 and eU/2 as U → 0.
        assert!((mean_shear_ratio(ShearLaw::JanosiHanamoto, 1e-9) / 1e-9 - 0.5).abs() < 1e-8);
        assert!((mean_shear_ratio(ShearLaw::WongPeak, 1e-9) / 1e-9 - std::f64::consts::E / 2.0).abs() < 1e-8);
        assert_eq!(mean_shear_ratio(ShearLaw::WongPeak, 0.0), 0.0);
    }

    #[test]
    fn main_segment_thrust_of_table6() {
        // By calculator: α = π/2 − 0.2, cos α = sin 0.2 = 0.198669; perimeter 0.6 + 0.24·0.198669
        // = 0.647681. τ_max = 1.36 + 16.35·tan 23.78° = 1.36 + 16.35·0.440636 = 8.564393.
        // U = 0.1·2/0.077 = 2.597403, g = 1 − (1 − e^−U)/U = 0.643670.
        // F = 0.647681·2·8.564393·0.643670 = 7.14086 kN.
        let p = shear_perimeter_m(0.3, 0.06);
        assert!((p - 0.647_681).abs() < 1e-6);
        let f =
            segment_thrust_kn(p, 2.0, 16.35, 1.36, 23.78f64.to_radians().tan(), 0.1, 0.077, ShearLaw::JanosiHanamoto);
        assert!((f - 7.140_86).abs() < 1e-5, "{f}");
    }

    #[test]
    fn no_grouser_means_bottom_only() {
        assert_eq!(shear_perimeter_m(0.3, 0.0), 0.6);
        assert!((grouser_angle_rad(0.06, 0.3) - (std::f64::consts::FRAC_PI_2 - 0.2)).abs() < 1e-15);
    }
}
