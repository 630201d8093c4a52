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

/// cos θ of the entry (or exit) angle of Eq. 6, cos θ_ti − z/R, clamped to [−1, 1]: the
/// argument of [`contact_angle_rad`]'s acos, for a caller that has cos θ_ti already.
pub fn contact_angle_cos(cos_trim: f64, sinkage_m: f64, radius_m: f64) -> f64 {
    (cos_trim - sinkage_m / radius_m).clamp(-1.0, 1.0)
}

/// Arc contact length under a wheel, R(θ + θ_ti), m (with Eq. 9, 11, 14, 16). θ ≥ |θ_ti| by
/// Eq. 6, so the span is never negative; the floor at 0 only absorbs rounding at a vanishing arc.
pub fn arc_length_m(radius_m: f64, angle_rad: f64, trim_rad: f64) -> f64 {
    (radius_m * (angle_rad + trim_rad)).max(0.0)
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

/// Spare road-wheel slots: Eq. 36's real quotient less the wheels fitted, q − n. Below 1 no
/// further wheel fits, so the track is filled as the paper fills it (Table 6: 7.111 − 7 = 0.111).
pub fn road_wheel_spare_slots(quotient: f64, road_wheels: u32) -> f64 {
    quotient - f64::from(road_wheels)
}

/// Height of the idler centre above the sprocket centre, y_cfi = R_fi − R_rs, m.
///
/// Table 6's frame: origin at the sprocket centre, x positive to the rear, y positive up. The
/// model lets both the idler and the sprocket meet the ground line (both sink and carry an arc
/// of the contact, Eq. 5–7), so on level ground their lowest points are at one height and the
/// idler centre sits R_fi − R_rs above the sprocket centre (Table 6: 0.20 − 0.20 = 0, as printed).
/// Its height above the ground line is R_fi.
pub fn idler_center_y_m(idler_diameter_m: f64, sprocket_pitch_diameter_m: f64) -> f64 {
    (idler_diameter_m - sprocket_pitch_diameter_m) / 2.0
}

/// Total track length per side L_c, along the track's pitch line, m.
///
/// The geometry (documented in `docs/MODEL.md`, "Track geometry and total track length"): the
/// track is a closed belt around the sprocket (centre at the origin, pitch radius R_rs) and the
/// idler (centre L ahead, y_cfi = R_fi − R_rs above, radius R_fi). The bottom run is the common
/// lower tangent, the ground line, carried by the road wheels standing on it; the top run is the
/// common upper tangent, carried by the supporting rollers whose tops lie on it. Neither the
/// road wheels nor the rollers bend it, so they do not change its length. For a belt around two
/// circles with centre distance C = √(L² + ΔR²), ΔR = R_fi − R_rs, both straight runs have
/// length √(C² − ΔR²) = L, and the wraps are π ± 2β with sin β = ΔR/C:
/// L_c = 2L + π(R_fi + R_rs) + 2ΔR·asin(ΔR/C). Table 6: 4 + 0.4π = 5.257 m (the paper: 5.90).
pub fn track_length_m(contact_length_m: f64, idler_diameter_m: f64, sprocket_pitch_diameter_m: f64) -> f64 {
    let (r_fi, r_rs) = (idler_diameter_m / 2.0, sprocket_pitch_diameter_m / 2.0);
    let dr = r_fi - r_rs;
    let wraps = 2.0 * contact_length_m + std::f64::consts::PI * (r_fi + r_rs);
    if dr == 0.0 {
        return wraps;
    }
    // The lengths are bounded by the design ranges, so L² + ΔR² cannot overflow.
    let c = (contact_length_m * contact_length_m + dr * dr).sqrt();
    wraps + 2.0 * dr * (dr / c).asin()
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
    fn table6_track_length_and_idler_height() {
        // Hand: 2·2.0 + π·(0.2 + 0.2) = 4 + 1.256637 = 5.256637 m; y_cfi = 0.2 − 0.2 = 0.
        assert!((track_length_m(2.0, 0.4, 0.4) - 5.256_637).abs() < 1e-6);
        assert_eq!(idler_center_y_m(0.4, 0.4), 0.0);
        assert!((idler_center_y_m(0.5, 0.4) - 0.05).abs() < 1e-15);
    }

    /// The belt length by another route: the perimeter of the convex hull of the two circles,
    /// summed from a fine polygon of points on both circles (gift wrapping).
    fn hull_perimeter(l: f64, r_fi: f64, r_rs: f64) -> f64 {
        let y = r_fi - r_rs;
        let n = 20_000;
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity(2 * n);
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            pts.push((r_rs * a.cos(), r_rs * a.sin()));
            pts.push((-l + r_fi * a.cos(), y + r_fi * a.sin()));
        }
        pts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
        let mut hull: Vec<(f64, f64)> = Vec::new();
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &(f64, f64)>> =
                if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
            for &p in iter {
                while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        (0..hull.len())
            .map(|k| {
                let (a, b) = (hull[k], hull[(k + 1) % hull.len()]);
                (a.0 - b.0).hypot(a.1 - b.1)
            })
            .sum()
    }

    #[test]
    fn track_length_is_the_hull_perimeter() {
        for (l, dfi, drs) in [(2.0, 0.4, 0.4), (1.3, 0.3, 0.55), (2.2, 0.8, 0.2), (0.5, 1.0, 0.3)] {
            let a = track_length_m(l, dfi, drs);
            let b = hull_perimeter(l, dfi / 2.0, drs / 2.0);
            assert!((a - b).abs() < 1e-6 * a, "{l} {dfi} {drs}: {a} vs {b}");
        }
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
