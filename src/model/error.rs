//! The model's typed input errors. Every input is checked before any arithmetic; an accepted
//! input never yields NaN or infinity.

use std::fmt;

/// One end of a range: of a design variable's box, an integer's range or a fitted parameter's
/// bounds. It serialises as its [`Bound::name`] (`lower`, `upper`).
///
/// ```
/// use trackopt::model::Bound;
/// assert_eq!(Bound::Upper.to_string(), "upper");
/// assert_eq!(Bound::Lower.key(), "min");
/// assert_eq!(serde_json::to_string(&Bound::Lower).unwrap(), r#""lower""#);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Bound {
    Lower,
    Upper,
}

impl Bound {
    /// Its word in reports and JSON: `lower` or `upper`.
    pub const fn name(self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }

    /// The key of this end in a problem file's bounds (`{"min": …, "max": …}`): `min` or `max`.
    pub const fn key(self) -> &'static str {
        match self {
            Bound::Lower => "min",
            Bound::Upper => "max",
        }
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An interval of accepted values, with open or closed ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    pub lo_open: bool,
    pub hi_open: bool,
}

impl Range {
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Range { lo, hi, lo_open: false, hi_open: false }
    }
    pub const fn open(lo: f64, hi: f64) -> Self {
        Range { lo, hi, lo_open: true, hi_open: true }
    }
    pub const fn open_closed(lo: f64, hi: f64) -> Self {
        Range { lo, hi, lo_open: true, hi_open: false }
    }
    pub const fn closed_open(lo: f64, hi: f64) -> Self {
        Range { lo, hi, lo_open: false, hi_open: true }
    }

    /// True when `v` is finite and inside the interval.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.lo_open { v > self.lo } else { v >= self.lo })
            && (if self.hi_open { v < self.hi } else { v <= self.hi })
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.lo_open { "(" } else { "[" },
            self.lo,
            self.hi,
            if self.hi_open { ")" } else { "]" }
        )
    }
}

/// A number for a message: plain decimals for ordinary sizes, scientific notation below 1e-4 or
/// from 1e9 on, so that 1e-300 prints as `1e-300` and not as 300 digits.
pub fn compact(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() < 1e-4 || v.abs() >= 1e9) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The hint on a value in metres that looks like millimetres.
pub const METRES_HINT: &str = "; did you mean millimetres? the field is in metres";

/// [`METRES_HINT`] for a value over 10 given to a field in metres (a name ending in `_m`), else
/// nothing: for the range errors of length fields (`track_width_m = 300`).
pub fn metres_hint(field: &str, value: f64) -> &'static str {
    if field.ends_with("_m") && value > 10.0 {
        METRES_HINT
    } else {
        ""
    }
}

/// Why the model refuses an input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A number outside its accepted range (or not finite).
    #[error("{section}.{field} = {} is outside the allowed range {range}{}", compact(*.value), metres_hint(field, *value))]
    OutOfRange { section: &'static str, field: &'static str, value: f64, range: Range },
    /// A whole number outside its accepted range.
    #[error("{section}.{field} = {value} is outside the allowed range [{lo}, {hi}]")]
    IntegerOutOfRange { section: &'static str, field: &'static str, value: i64, lo: i64, hi: i64 },
    /// The grouser is too tall for the width: α = π/2 − H/B must stay positive (Eq. 17).
    #[error("design.grouser_height_m = {grouser_height_m} must be below track_width_m·π/2 = {limit_m:.4} (Eq. 17: α = π/2 − H/B > 0)")]
    GrouserTooTall { grouser_height_m: f64, limit_m: f64 },
    /// The CG is so far off the contact mid-point that one end of the track lifts off.
    #[error("design.cg_offset_m = {cg_offset_m} lifts one end of the track off: |6e/L| = {ratio:.4} must be ≤ 1 (allowed cg_offset_m range [{lo:.4}, {hi:.4}] for contact_length_m = {contact_length_m})")]
    LiftOff { cg_offset_m: f64, contact_length_m: f64, ratio: f64, lo: f64, hi: f64 },
    /// The track pitch is not shorter than the sprocket pitch diameter (Eq. 34 needs T_p < D_rs).
    #[error("design.track_pitch_m = {track_pitch_m} must be smaller than sprocket_pitch_diameter_m = {sprocket_pitch_diameter_m} (Eq. 34)")]
    PitchTooLong { track_pitch_m: f64, sprocket_pitch_diameter_m: f64 },
    /// The computed sinkage buries the idler or the sprocket (sinkage ≥ its radius).
    #[error(
        "the {wheel} is buried: sinkage {sinkage_m:.4} m ≥ its radius {radius_m:.4} m (Eq. 1–2, 6); a larger design.{} \
         clears it, or a smaller sinkage: a lower design.weight_kn, a larger design.track_width_m or \
         design.contact_length_m, or a design.cg_offset_m nearer 0",
        buried_field(wheel)
    )]
    Buried { wheel: &'static str, sinkage_m: f64, radius_m: f64 },
    /// The sinkage puts a wheel's axle below the surface along the trimmed track: z ≥ R·cos θ_ti,
    /// so Eq. 6 gives an entry (or exit) angle of 90° or more and the track would meet the surface
    /// above the axle. With θ_ti = 0 this is the [`ModelError::Buried`] limit z ≥ R.
    #[error("the {wheel} is buried past its axle on the trimmed track: sinkage {sinkage_m:.4} m ≥ R·cos θ_ti = {limit_m:.4} m (trim {trim_deg:.2}°; Eq. 5–6 give a contact angle ≥ 90°); a larger design.{field} (the wheel's diameter) clears it, or a smaller sinkage: a lower design.weight_kn, a larger design.track_width_m or design.contact_length_m, or a design.cg_offset_m nearer 0")]
    SunkPastAxle { wheel: &'static str, field: &'static str, sinkage_m: f64, limit_m: f64, trim_deg: f64 },
    /// The sinkage difference between sprocket and idler is not below the contact length, so Eq. 5's
    /// trim angle asin((z_rs − z_fi)/L) does not exist (a track this short cannot tilt that far).
    #[error("design.contact_length_m = {contact_length_m} is too short for the sinkage difference |z_rs − z_fi| = {sinkage_difference_m:.4} m: Eq. 5's trim asin((z_rs − z_fi)/L) needs |z_rs − z_fi| < L (a longer track or a CG nearer the mid-point)")]
    TrimTooSteep { sinkage_difference_m: f64, contact_length_m: f64 },
    /// The vertical component of the thrust on the trimmed track exceeds the weight, so the normal
    /// reaction F_n = (W − F_tt sin θ_ti)/cos θ_ti (with Eq. 29) would be negative: the rigid-track
    /// model no longer holds the vehicle on the ground.
    #[error("design.cg_offset_m = {cg_offset_m}: at trim {trim_deg:.3}° the thrust {thrust_kn:.4} kN lifts the track (F_tt·sin θ_ti > W = {weight_kn} kN, so the normal reaction F_n = (W − F_tt sin θ_ti)/cos θ_ti would be negative); move the CG toward the mid-point or add weight")]
    ThrustLiftsTrack { cg_offset_m: f64, thrust_kn: f64, weight_kn: f64, trim_deg: f64 },
    /// The supporting rollers do not fit side by side between the idler and the sprocket.
    #[error("design.support_rollers = {rollers} do not fit: n_s·D_s = {needed_m:.4} m > L − (D_rs + D_fi)/2 = {room_m:.4} m, the top run between idler and sprocket")]
    SupportRollersDoNotFit { rollers: u32, needed_m: f64, room_m: f64 },
    /// The operating slip is outside (0, 1).
    #[error("operating.slip = {slip} is outside the allowed range (0, 1)")]
    Slip { slip: f64 },
}

impl ModelError {
    /// The dotted field path the error is about, when there is one.
    pub fn field(&self) -> Option<String> {
        match self {
            ModelError::OutOfRange { section, field, .. } | ModelError::IntegerOutOfRange { section, field, .. } => {
                Some(format!("{section}.{field}"))
            }
            ModelError::GrouserTooTall { .. } => Some("design.grouser_height_m".into()),
            ModelError::LiftOff { .. } => Some("design.cg_offset_m".into()),
            ModelError::PitchTooLong { .. } => Some("design.track_pitch_m".into()),
            ModelError::Slip { .. } => Some("operating.slip".into()),
            ModelError::SunkPastAxle { field, .. } => Some(format!("design.{field}")),
            ModelError::TrimTooSteep { .. } => Some("design.contact_length_m".into()),
            ModelError::ThrustLiftsTrack { .. } => Some("design.cg_offset_m".into()),
            ModelError::SupportRollersDoNotFit { .. } => Some("design.support_rollers".into()),
            ModelError::Buried { wheel, .. } => Some(format!("design.{}", buried_field(wheel))),
        }
    }
}

/// The design field of a buried wheel's diameter.
fn buried_field(wheel: &str) -> &'static str {
    if wheel == "idler" {
        "idler_diameter_m"
    } else {
        "sprocket_pitch_diameter_m"
    }
}

/// Checks `value` against `range`, naming the field on failure.
pub fn check_range(section: &'static str, field: &'static str, value: f64, range: Range) -> Result<(), ModelError> {
    if range.contains(value) {
        Ok(())
    } else {
        Err(ModelError::OutOfRange { section, field, value, range })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_display_and_contain() {
        let r = Range::open_closed(0.0, 5.0);
        assert_eq!(r.to_string(), "(0, 5]");
        assert!(!r.contains(0.0));
        assert!(r.contains(5.0));
        assert!(!r.contains(f64::NAN));
        assert!(!Range::closed(0.0, 1.0).contains(f64::INFINITY));
    }

    #[test]
    fn tiny_and_huge_values_print_compactly() {
        assert_eq!(compact(1e-300), "1e-300");
        assert_eq!(compact(5e-324), "5e-324");
        assert_eq!(compact(2.5e12), "2.5e12");
        assert_eq!(compact(0.0), "0");
        assert_eq!(compact(-1.0), "-1");
        assert_eq!(compact(0.2), "0.2");
    }

    #[test]
    fn error_names_field_value_and_range() {
        let e = check_range("design", "weight_kn", -1.0, Range::open_closed(0.0, 500.0)).unwrap_err();
        assert_eq!(e.to_string(), "design.weight_kn = -1 is outside the allowed range (0, 500]");
        assert_eq!(e.field().as_deref(), Some("design.weight_kn"));
    }
}
