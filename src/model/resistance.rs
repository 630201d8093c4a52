//! Motion resistance: compaction (Eq. 21–23), bulldozing (Eq. 24–26) and internal (Eq. 27);
//! docs/MODEL.md §3, steps 13–16.

/// Standard gravity used to turn the weight into a mass, m/s².
pub const G_M_S2: f64 = 9.81;

/// Compaction work per unit area to sink z, C(z) = ∫₀^z p dz = k_p z²/2 + 4m_m z³/(3D_h),
/// kN/m (Eq. 21–22).
pub fn compaction_work_kn_m(
    sinkage_m: f64,
    mat_stiffness_kn_m3: f64,
    peat_stiffness_kn_m3: f64,
    hydraulic_diameter_m: f64,
) -> f64 {
    let z = sinkage_m;
    peat_stiffness_kn_m3 * z * z / 2.0 + 4.0 * mat_stiffness_kn_m3 * z * z * z / (3.0 * hydraulic_diameter_m)
}

/// Compaction resistance of both tracks, length-weighted over the three segments (Eq. 23):
/// R_c = 2B·[(L_fib/L)·C(z_fi) + (L_mp/L)·C(z_mp) + (L_rsb/L)·C(z_rs)], with
/// L_mp = max(L − L_fib − L_rsb, 0) and the whole-track D_h, kN. Uniform sinkage gives Eq. 22.
pub fn compaction_kn(track_width_m: f64, contact_length_m: f64, lengths_m: [f64; 3], works_kn_m: [f64; 3]) -> f64 {
    let weighted: f64 = lengths_m.iter().zip(works_kn_m).map(|(l, c)| l * c).sum();
    2.0 * track_width_m * weighted / contact_length_m
}

/// Passive-earth-pressure coefficient N_φ = tan²(45° + φ/2) (Eq. 24–26).
pub fn n_phi(friction_angle_rad: f64) -> f64 {
    let t = (std::f64::consts::FRAC_PI_4 + friction_angle_rad / 2.0).tan();
    t * t
}

/// Bulldozing resistance of both tracks at one segment's sinkage (Eq. 24–26, as docs/MODEL.md reads
/// them): R_b(z) = 2B·[γ_d z² N_φ + c z √N_φ], kN.
pub fn bulldozing_kn(
    track_width_m: f64,
    sinkage_m: f64,
    bulk_density_kn_m3: f64,
    cohesion_kpa: f64,
    n_phi: f64,
) -> f64 {
    let z = sinkage_m;
    2.0 * track_width_m * (bulk_density_kn_m3 * z * z * n_phi + cohesion_kpa * z * n_phi.sqrt())
}

/// Internal resistance (Eq. 27, Bekker/Wong: 222 + 3v N per tonne): R_in = m(222 + 3v_t)/10⁶ kN,
/// with m = 1000·W/9.81 kg.
pub fn internal_kn(weight_kn: f64, speed_kmh: f64) -> f64 {
    let mass_kg = 1000.0 * weight_kn / G_M_S2;
    mass_kg * (222.0 + 3.0 * speed_kmh) / 1.0e6
}

/// Running-gear loss proportional to the thrust, R_in = c_t·F_tt, kN: the opt-in
/// `internal_resistance = thrust` variant, in place of Eq. 27 (docs/MODEL.md §3, "Opt-in model
/// variants"). c_t is the running-gear loss fraction.
pub fn thrust_internal_kn(running_gear_loss_fraction: f64, thrust_kn: f64) -> f64 {
    running_gear_loss_fraction * thrust_kn
}

/// Slip resistance R_s = f_s·i·W, kN: the opt-in `slip_resistance = linear` variant, an external
/// resistance added to Eq. 28's R_tm. f_s is the slip-resistance coefficient.
pub fn slip_resistance_kn(slip_resistance_coeff: f64, slip: f64, weight_kn: f64) -> f64 {
    slip_resistance_coeff * slip * weight_kn
}

/// Slip sinkage z·(1 + k_s·i), m: the opt-in `slip_resistance = slip-sinkage` variant, the
/// sinkage used in compaction (Eq. 21–23) and bulldozing (Eq. 24–26) only. k_s is the slip-sinkage
/// coefficient.
pub fn slip_sinkage_m(sinkage_m: f64, slip_sinkage_coeff: f64, slip: f64) -> f64 {
    sinkage_m * (1.0 + slip_sinkage_coeff * slip)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compaction_work_is_the_integral_of_pressure() {
        // Simpson's rule on p(z) = k z + (4m/D) z²: exact for a quadratic, a different form.
        let (z, m, k, d) = (0.09035, 13.6, 171.54, 0.521_739);
        let p = |z: f64| k * z + 4.0 * m / d * z * z;
        let simpson = z / 6.0 * (p(0.0) + 4.0 * p(z / 2.0) + p(z));
        assert!((compaction_work_kn_m(z, m, k, d) - simpson).abs() < 1e-14);
        // Hand: 171.54·0.0081632/2 + 4·13.6·0.00073755/(3·0.521739) = 0.700157 + 0.025635 = 0.72579.
        assert!((compaction_work_kn_m(z, m, k, d) - 0.725_79).abs() < 2e-5);
    }

    #[test]
    fn uniform_sinkage_reduces_to_eq22() {
        let c = 0.72579;
        let r = compaction_kn(0.3, 2.0, [0.2, 1.6, 0.2], [c, c, c]);
        assert!((r - 0.6 * c).abs() < 1e-15);
    }

    #[test]
    fn bulldozing_of_table6_level() {
        // φ = 23.78°: tan(56.89°) = 1.533413, N_φ = 2.351352 (calculator).
        // 0.6·(1.53·0.09035²·2.351352 + 1.36·0.09035·1.533413) = 0.130672.
        let nphi = n_phi(23.78f64.to_radians());
        assert!((nphi - 2.351_352).abs() < 1e-6);
        assert!((bulldozing_kn(0.3, 0.09035, 1.53, 1.36, nphi) - 0.130_672).abs() < 1e-6);
    }

    #[test]
    fn internal_resistance_of_table6() {
        // 2000 kg · 252 N/t = 504 N.
        assert!((internal_kn(19.62, 10.0) - 0.504).abs() < 1e-12);
    }

    #[test]
    fn variant_terms_by_hand() {
        // c_t·F_tt: 0.18 · 8.086 = 1.45548 kN.
        assert!((thrust_internal_kn(0.18, 8.086) - 1.455_48).abs() < 1e-12);
        // f_s·i·W: 0.05 · 0.10 · 25.95 = 0.12975 kN.
        assert!((slip_resistance_kn(0.05, 0.10, 25.95) - 0.129_75).abs() < 1e-12);
        // z(1 + k_s·i): 0.09035 · (1 + 2 · 0.25) = 0.135525 m.
        assert!((slip_sinkage_m(0.09035, 2.0, 0.25) - 0.135_525).abs() < 1e-12);
        assert_eq!(slip_sinkage_m(0.09035, 0.0, 0.5), 0.09035);
    }
}
