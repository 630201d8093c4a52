//! Slip of each track segment (Eq. 8–11; docs/MODEL.md §3, step 10).

/// Mean slip over a wheel arc, from integrating Eq. 8 (the result is Eq. 9):
/// i_arc = [θ − (1 − i)(sin(θ + θ_ti) − sin θ_ti)] / (θ + θ_ti).
///
/// Used for the idler arc with θ_fi and, in place of Eq. 11 (which can exceed 1), for the
/// sprocket arc with θ_rs. See [`arc_slip_bounded`] for the edge of the domain.
pub fn arc_slip(slip: f64, angle_rad: f64, trim_rad: f64) -> f64 {
    arc_slip_bounded(slip, angle_rad, trim_rad, angle_rad.cos(), trim_rad.cos())
}

/// [`arc_slip`] with cos θ and cos θ_ti given (the model has them already).
///
/// Eq. 8's local slip at a point of the arc at angle φ from the wheel's bottom is
/// 1 − (1 − i)·cos φ, and the contact arc spans φ from −θ_ti to θ (its length is R(θ + θ_ti)).
/// A mean over the arc cannot leave the range of what it averages, [lo, hi] with
/// hi = 1 − (1 − i)·cos θ and lo = i when the arc holds the bottom point (θ_ti ≥ 0), else
/// lo = 1 − (1 − i)·cos θ_ti. Eq. 9 divides an integral over an interval of length θ by the span
/// θ + θ_ti, so with the CG ahead of the mid-point (θ_ti < 0) and a vanishing sprocket arc
/// (θ_rs + θ_ti → 0) its numerator stays finite while the span goes to zero: 15.96 at
/// e = −0.3333 on Table 6 (issue 12). Eq. 9 is kept where it lies in [lo, hi] (Table 6 and the
/// bundled optima: docs/MODEL.md §3 is unchanged) and clamped to that range elsewhere, which
/// happens well before lift-off on the arc at the lighter end (docs/MODEL.md §4, measured by
/// `tests/it/eq9_bound.rs`), so a vanishing
/// arc takes the local slip of its one point, which tends to i as θ_ti → 0. That arc has no length,
/// so it carries no thrust whatever its slip. With θ < 90° (the model refuses a wheel sunk past
/// its axle), hi < 1 and every arc slip is in [i, 1).
pub fn arc_slip_bounded(slip: f64, angle_rad: f64, trim_rad: f64, cos_angle: f64, cos_trim: f64) -> f64 {
    Arc::new(angle_rad, trim_rad, cos_angle, cos_trim).slip(slip)
}

/// One wheel arc of [`arc_slip_bounded`] with its slip-free terms (the sines of Eq. 9) computed
/// once, for many slips.
#[derive(Clone, Copy, Debug)]
pub struct Arc {
    angle_rad: f64,
    trim_rad: f64,
    cos_angle: f64,
    cos_trim: f64,
    /// sin(θ + θ_ti) − sin θ_ti.
    sine_rise: f64,
}

impl Arc {
    pub fn new(angle_rad: f64, trim_rad: f64, cos_angle: f64, cos_trim: f64) -> Arc {
        let sine_rise = (angle_rad + trim_rad).sin() - trim_rad.sin();
        Arc { angle_rad, trim_rad, cos_angle, cos_trim, sine_rise }
    }

    /// [`arc_slip_bounded`] at vehicle slip `slip`.
    pub fn slip(&self, slip: f64) -> f64 {
        let (angle_rad, trim_rad) = (self.angle_rad, self.trim_rad);
        let span = angle_rad + trim_rad;
        let hi = 1.0 - (1.0 - slip) * self.cos_angle;
        if span < 1e-9 {
            return if trim_rad >= 0.0 { slip } else { hi };
        }
        let lo = if trim_rad >= 0.0 { slip } else { 1.0 - (1.0 - slip) * self.cos_trim };
        let eq9 = (angle_rad - (1.0 - slip) * self.sine_rise) / span;
        eq9.max(lo).min(hi.max(lo))
    }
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
    fn eq9_is_kept_inside_the_local_range() {
        // Table 6 at e = +0.20 (docs/MODEL.md §3): θ_ti = 2.958°, θ_fi = 35.68°, θ_rs = 72.77°.
        let tt = 2.958_f64.to_radians();
        for (th, want) in [(35.68_f64, 0.1590), (72.77, 0.3362)] {
            let th = th.to_radians();
            let raw = (th - 0.9 * ((th + tt).sin() - tt.sin())) / (th + tt);
            assert_eq!(arc_slip(0.1, th, tt), raw);
            assert!((raw - want).abs() < 2e-4, "{raw}");
        }
    }

    #[test]
    fn vanishing_arc_with_the_cg_ahead_takes_its_local_slip() {
        // Issue 12: Table 6 with e = −0.3333 has θ_ti = −4.9483°, θ_rs = 4.9799°: Eq. 9 gives
        // 15.96. The arc spans φ in [4.9483°, 4.9799°], where 1 − 0.9 cos φ is 0.10335–0.10340.
        let (tt, th) = ((-4.948_345_f64).to_radians(), 4.979_900_f64.to_radians());
        let raw = (th - 0.9 * ((th + tt).sin() - tt.sin())) / (th + tt);
        assert!(raw > 15.0, "{raw}");
        let s = arc_slip(0.1, th, tt);
        assert!(s >= 1.0 - 0.9 * tt.cos() && s <= 1.0 - 0.9 * th.cos(), "{s}");
        assert!((s - 0.1034).abs() < 1e-4, "{s}");
        // At −0.333333 the span is 1e-6 times smaller; Eq. 9 gave 1581.
        let th2 = 4.949_158_f64.to_radians();
        let tt2 = (-4.948_841_f64).to_radians();
        assert!((arc_slip(0.1, th2, tt2) - 0.1033).abs() < 2e-4);
    }

    #[test]
    fn arc_slip_stays_in_the_local_range_everywhere() {
        // A grid over the whole domain of the model: θ in [|θ_ti|, 90°), θ_ti in (−90°, 90°).
        for a in 0..=60 {
            for b in 0..=60 {
                for i in [1e-9, 0.01, 0.1, 0.5, 0.99, 1.0 - 1e-12] {
                    let tt = (-89.0 + 178.0 * f64::from(a) / 60.0).to_radians();
                    let th = tt.abs() + (89.9_f64.to_radians() - tt.abs()) * f64::from(b) / 60.0;
                    let s = arc_slip(i, th, tt);
                    assert!(s.is_finite() && (0.0..=1.0).contains(&s), "i={i} θ={th} θt={tt}: {s}");
                    assert!(s >= i * (1.0 - 1e-12), "i={i} θ={th} θt={tt}: {s}");
                }
            }
        }
    }

    #[test]
    fn vanishing_arc_takes_the_vehicle_slip() {
        assert_eq!(arc_slip(0.2, 0.0, 0.0), 0.2);
        assert!((arc_slip(0.2, 1e-6, 0.0) - 0.2).abs() < 1e-6);
        assert_eq!(literal_main_slip(0.1, 0.3), 0.2);
    }
}
