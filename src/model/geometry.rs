//! Track geometry: trim, entry and exit angles and arc contact lengths (Eq. 5–7), sprocket
//! speed fluctuation (Eq. 34) and the road-wheel fit (Eq. 35–36).

/// Trim angle θ_ti = asin((z_rs − z_fi)/L), rad (Eq. 5). The argument is clamped to [−1, 1].
pub fn trim_angle_rad(front_sinkage_m: f64, rear_sinkage_m: f64, contact_length_m: f64) -> f64 {
    ((rear_sinkage_m - front_sinkage_m) / contact_length_m).clamp(-1.0, 1.0).asin()
}

/// Entry angle at the idler θ_fi = acos(cos θ_ti − z_fi/R_fi), rad (Eq. 6). The same form with the
/// sprocket's sinkage and radius gives the exit angle θ_rs (the mirror of Eq. 6; printed Eq. 7 is
/// dimensionally inconsistent). The argument is clamped to [−1, 1].
pub fn contact_angle_rad(trim_rad: f64, sinkage_m: f64, radius_m: f64) -> f64 {
    (trim_rad.cos() - sinkage_m / radius_m).clamp(-1.0, 1.0).acos()
}

/// Arc contact length under a wheel, R(θ + θ_ti), m (with Eq. 9, 11, 14, 16).
pub fn arc_length_m(radius_m: f64, angle_rad: f64, trim_rad: f64) -> f64 {
    radius_m * (angle_rad + trim_rad)
}

/// Sprocket speed fluctuation δ = 1 − √(1 − (T_p/D_rs)²), fraction (Eq. 34).
pub fn speed_fluctuation(track_pitch_m: f64, sprocket_pitch_diameter_m: f64) -> f64 {
    let r = track_pitch_m / sprocket_pitch_diameter_m;
    // 1 − √(1 − r²) = r² / (1 + √(1 − r²)): the same value without cancellation for small r.
    r * r / (1.0 + (1.0 - r * r).sqrt())
}

/// Room left for road wheels along the contact, L − (D_rs + D_fi)/2, m (Eq. 35–36).
pub fn road_wheel_room_m(contact_length_m: f64, sprocket_pitch_diameter_m: f64, idler_diameter_m: f64) -> f64 {
    contact_length_m - (sprocket_pitch_diameter_m + idler_diameter_m) / 2.0
}

/// Largest whole number of road wheels that fits, ⌊room / s_r⌋ (Eq. 36), and the real quotient.
pub fn max_road_wheels(room_m: f64, spacing_m: f64) -> (f64, u32) {
    let q = room_m / spacing_m;
    (q, if q <= 0.0 { 0 } else { q.floor() as u32 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_track_entry_angle() {
        // θ_ti = 0, z = 0.09035, R = 0.2: acos(1 − 0.45175) = acos(0.54825) = 56.7530° (calculator).
        let t = trim_angle_rad(0.09035, 0.09035, 2.0);
        assert_eq!(t, 0.0);
        let a = contact_angle_rad(t, 0.09035, 0.2).to_degrees();
        assert!((a - 56.7530).abs() < 1e-4, "{a}");
    }

    #[test]
    fn trim_of_a_tilted_track() {
        // (0.1405 − 0.03728)/2 = 0.05161; asin = 2.958° (hand, small-angle: 0.05161 rad·57.2958).
        let t = trim_angle_rad(0.03728, 0.1405, 2.0).to_degrees();
        assert!((t - 2.958).abs() < 2e-3, "{t}");
    }

    #[test]
    fn fluctuation_at_ratio_four() {
        // 1 − √(1 − 1/16) = 1 − 0.968246 = 0.031754 (Table 6: 3.17 %).
        assert!((speed_fluctuation(0.1, 0.4) - 0.031_754_163).abs() < 1e-9);
        // With teeth, D = T_p/sin(π/z), so δ = 1 − cos(π/z): z = 12 gives 1 − cos 15° = 0.0340742.
        let d = 0.1 / (std::f64::consts::PI / 12.0).sin();
        assert!((speed_fluctuation(0.1, d) - (1.0 - (15f64).to_radians().cos())).abs() < 1e-15);
    }

    #[test]
    fn table6_wheel_fit() {
        // (2.0 − 0.4)/0.225 = 7.111 → 7 (Table 6); with the 460 mm outside diameter: 1.57/0.225 = 6.98 → 6.
        let (q, n) = max_road_wheels(road_wheel_room_m(2.0, 0.4, 0.4), 0.225);
        assert!((q - 7.111_111).abs() < 1e-6);
        assert_eq!(n, 7);
        assert_eq!(max_road_wheels(road_wheel_room_m(2.0, 0.46, 0.4), 0.225).1, 6);
        assert_eq!(max_road_wheels(-0.1, 0.225).1, 0);
    }
}
