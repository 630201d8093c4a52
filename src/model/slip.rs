//! Slip of each track segment (Eq. 8–11; MODEL.md section 2, step 10).

/// Mean slip over a wheel arc, from integrating Eq. 8 (the result is Eq. 9):
/// i_arc = [θ − (1 − i)(sin(θ + θ_ti) − sin θ_ti)] / (θ + θ_ti).
///
/// Used for the idler arc with θ_fi and, in place of Eq. 11 (which can exceed 1), for the
/// sprocket arc with θ_rs. As θ + θ_ti → 0 the arc vanishes and its slip tends to i.
pub fn arc_slip(slip: f64, angle_rad: f64, trim_rad: f64) -> f64 {
    let span = angle_rad + trim_rad;
    if span < 1e-9 {
        return slip;
    }
    (angle_rad - (1.0 - slip) * ((angle_rad + trim_rad).sin() - trim_rad.sin())) / span
}

/// Main-part slip of the `literal` variant: the mean of the two arc slips (printed with Eq. 15).
pub fn literal_main_slip(front_slip: f64, rear_slip: f64) -> f64 {
    (front_slip + rear_slip) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_slip_of_a_level_track() {
        // θ = 56.754° = 0.990535 rad, sin θ = 0.836320; (0.990535 − 0.9·0.836320)/0.990535 = 0.24012.
        let th = 56.754f64.to_radians();
        assert!((arc_slip(0.1, th, 0.0) - 0.24012).abs() < 1e-4);
    }

    #[test]
    fn arc_slip_equals_the_integral_of_eq8() {
        // Midpoint-rule quadrature of (1/(θ+θt)) ∫_0^θ [1 − (1 − i) cos(u + θt)] du: a different
        // form of the same quantity.
        let (i, th, tt) = (0.13, 0.8, 0.05);
        let n = 20_000;
        let h = th / n as f64;
        let integral: f64 = (0..n).map(|k| 1.0 - (1.0 - i) * ((k as f64 + 0.5) * h + tt).cos()).sum::<f64>() * h;
        assert!((arc_slip(i, th, tt) - integral / (th + tt)).abs() < 1e-8);
    }

    #[test]
    fn vanishing_arc_takes_the_vehicle_slip() {
        assert_eq!(arc_slip(0.2, 0.0, 0.0), 0.2);
        assert!((arc_slip(0.2, 1e-6, 0.0) - 0.2).abs() < 1e-6);
        assert_eq!(literal_main_slip(0.1, 0.3), 0.2);
    }
}
