//! The model's typed input errors. Every input is checked before any arithmetic; an accepted
//! input never yields NaN or infinity.

use std::fmt;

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

/// Why the model refuses an input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A number outside its accepted range (or not finite).
    #[error("{section}.{field} = {value} is outside the allowed range {range}")]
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
    #[error("the {wheel} is buried: sinkage {sinkage_m:.4} m ≥ its radius {radius_m:.4} m (Eq. 1–2, 6)")]
    Buried { wheel: &'static str, sinkage_m: f64, radius_m: f64 },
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
            ModelError::Buried { .. } => None,
        }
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
    fn error_names_field_value_and_range() {
        let e = check_range("design", "weight_kn", -1.0, Range::open_closed(0.0, 500.0)).unwrap_err();
        assert_eq!(e.to_string(), "design.weight_kn = -1 is outside the allowed range (0, 500]");
        assert_eq!(e.field().as_deref(), Some("design.weight_kn"));
    }
}
