//! Ground pressure and sinkage under the idler, the main straight track and the sprocket
//! (paper Eq. 1–4; docs/MODEL.md §3, step 1–5 and 9).

/// Mean ground pressure σ = W / (2BL), kPa, for two tracks (docs/MODEL.md §3, step 1).
pub fn mean_pressure_kpa(weight_kn: f64, track_width_m: f64, contact_length_m: f64) -> f64 {
    weight_kn / (2.0 * track_width_m * contact_length_m)
}

/// Hydraulic diameter of a B × ℓ contact patch, D_h = 4Bℓ / (2(ℓ + B)), m (with Eq. 1).
pub fn hydraulic_diameter_m(track_width_m: f64, length_m: f64) -> f64 {
    4.0 * track_width_m * length_m / (2.0 * (length_m + track_width_m))
}

/// Sinkage under pressure p (Eq. 1–2): the positive root of (4m_m/D_h)·z² + k_p·z − p = 0, m.
///
/// Written as z = 2p / (k_p + √(k_p² + 16 m_m p / D_h)), the rationalised root, which needs no
/// division by m_m (m_m = 0 gives z = p/k_p) and loses no digits to cancellation. z = 0 for p ≤ 0.
pub fn sinkage_m(
    pressure_kpa: f64,
    mat_stiffness_kn_m3: f64,
    peat_stiffness_kn_m3: f64,
    hydraulic_diameter_m: f64,
) -> f64 {
    if pressure_kpa <= 0.0 {
        return 0.0;
    }
    let k = peat_stiffness_kn_m3;
    let disc = k * k + 16.0 * mat_stiffness_kn_m3 * pressure_kpa / hydraulic_diameter_m;
    2.0 * pressure_kpa / (k + disc.sqrt())
}

/// End pressures (idler, sprocket) from the CG offset, kPa: the linear pressure of a rigid track
/// in moment balance, p = σ(1 ∓ 6e/L) (docs/MODEL.md §3, step 4). Valid for |6e/L| ≤ 1.
pub fn end_pressures_kpa(mean_pressure_kpa: f64, cg_offset_m: f64, contact_length_m: f64) -> (f64, f64) {
    let r = 6.0 * cg_offset_m / contact_length_m;
    (mean_pressure_kpa * (1.0 - r), mean_pressure_kpa * (1.0 + r))
}

/// Rowland's mean maximum pressure of a link or segmented track,
/// MMP = 1.26·W / (2·n·B·√(T_p·D_r)), kPa, with W in kN, n road wheels per side, and B, T_p and
/// D_r in m. The peak pressure under the road wheels that the wheel count and diameter set, the
/// measure NRMM-style specifications limit; it does not enter the ground model.
///
/// Sources: D. Rowland, "Tracked vehicle ground pressure and its effect on soft ground
/// performance", Proc. 4th International Conference of the ISTVS, Stockholm, 1972; J.Y. Wong,
/// *Theory of Ground Vehicles*, 3rd ed., Wiley, 2001 (section on the mean maximum pressure).
pub fn mean_maximum_pressure_kpa(
    weight_kn: f64,
    road_wheels: u32,
    track_width_m: f64,
    track_pitch_m: f64,
    road_wheel_diameter_m: f64,
) -> f64 {
    1.26 * weight_kn / (2.0 * f64::from(road_wheels) * track_width_m * (track_pitch_m * road_wheel_diameter_m).sqrt())
}

/// Road-wheel spacing s_r = D_r + G (Eq. 35 with equal wheels), m.
pub fn road_wheel_spacing_m(road_wheel_diameter_m: f64, road_wheel_gap_m: f64) -> f64 {
    road_wheel_diameter_m + road_wheel_gap_m
}

/// Sinkage of road wheel k (1-based), z_k = z_fi + k·s_r·sin θ_ti (Eq. 3, with the trim angle in
/// place of the printed θ_fi, which gives metre-scale sinkage), m.
pub fn road_wheel_sinkage_m(front_sinkage_m: f64, k: u32, spacing_m: f64, trim_rad: f64) -> f64 {
    front_sinkage_m + f64::from(k) * spacing_m * trim_rad.sin()
}

/// Main-part sinkage, the mean of the n road-wheel sinkages (Eq. 4) in closed form:
/// z_mp = z_fi + s_r·sin θ_ti·(n + 1)/2, m.
pub fn main_sinkage_m(front_sinkage_m: f64, road_wheels: u32, spacing_m: f64, trim_rad: f64) -> f64 {
    front_sinkage_m + spacing_m * trim_rad.sin() * (f64::from(road_wheels) + 1.0) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table6_pressure_and_hydraulic_diameter() {
        // 19.62 / (2·0.3·2) = 16.35 kPa; 4·0.3·2 / (2·2.3) = 2.4/4.6 = 0.521739 m (hand computed).
        assert!((mean_pressure_kpa(19.62, 0.3, 2.0) - 16.35).abs() < 1e-12);
        assert!((hydraulic_diameter_m(0.3, 2.0) - 0.521_739_130_434_8).abs() < 1e-12);
    }

    #[test]
    fn sinkage_is_the_root_of_the_quadratic() {
        // Hand: a = 4·13.6/0.521739 = 104.267; z = (−171.54 + √(171.54² + 4a·16.35)) / (2a)
        //     = (−171.54 + 190.378) / 208.533 = 0.090335 m, the textbook form of the root.
        let dh = hydraulic_diameter_m(0.3, 2.0);
        let z = sinkage_m(16.35, 13.6, 171.54, dh);
        let a = 4.0 * 13.6 / dh;
        let textbook = (-171.54 + (171.54f64.powi(2) + 4.0 * a * 16.35).sqrt()) / (2.0 * a);
        assert!((z - textbook).abs() < 1e-14);
        assert!((z - 0.090_35).abs() < 5e-6);
        // The residual of the quadratic vanishes.
        assert!((a * z * z + 171.54 * z - 16.35).abs() < 1e-12);
    }

    #[test]
    fn table6_mean_maximum_pressure() {
        // Hand: √(0.10·0.22) = 0.148324; 2·7·0.30·0.148324 = 0.622961; 1.26·19.62 = 24.7212;
        // 24.7212 / 0.622961 = 39.683 kPa (issue 10: 39.7).
        let mmp = mean_maximum_pressure_kpa(19.62, 7, 0.30, 0.10, 0.22);
        assert!((mmp - 39.683).abs() < 5e-4, "{mmp}");
    }

    #[test]
    fn sinkage_limits() {
        assert_eq!(sinkage_m(0.0, 10.0, 100.0, 0.5), 0.0);
        assert_eq!(sinkage_m(-3.0, 10.0, 100.0, 0.5), 0.0);
        // Without a mat the pressure–sinkage law is linear: z = p/k_p.
        assert!((sinkage_m(10.0, 0.0, 200.0, 0.5) - 0.05).abs() < 1e-15);
    }

    #[test]
    fn end_pressures_balance_the_moment() {
        // e = 0.2, L = 2: 6e/L = 0.6, so 16.35·0.4 = 6.54 and 16.35·1.6 = 26.16 kPa.
        let (f, r) = end_pressures_kpa(16.35, 0.2, 2.0);
        assert!((f - 6.54).abs() < 1e-12 && (r - 26.16).abs() < 1e-12);
    }

    #[test]
    fn main_sinkage_is_the_mean_of_the_wheels() {
        let (zf, s, t, n) = (0.04, 0.225, 0.05, 7);
        let mean: f64 = (1..=n).map(|k| road_wheel_sinkage_m(zf, k, s, t)).sum::<f64>() / f64::from(n);
        assert!((main_sinkage_m(zf, n, s, t) - mean).abs() < 1e-15);
    }
}
