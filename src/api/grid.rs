//! The checks of a slip grid (`sweep`'s `from`, `to`, `step`) as a typed error, so that each
//! caller names the parameters in its own terms: [`SweepOptions`](crate::SweepOptions)' fields
//! from Rust, `start`/`stop`/`step` from Python, the flags from the command line.
//!
//! ```
//! use trackopt::{check_slip_grid, SlipGridError, SlipGridNames};
//!
//! let e = check_slip_grid(0.3, 0.1, 0.01).unwrap_err();
//! assert_eq!(e, SlipGridError::Reversed { from: 0.3, to: 0.1 });
//! let python = SlipGridNames { from: "start", to: "stop", step: "step" };
//! assert_eq!(e.message(&python), "stop = 0.1 must not be below start = 0.3");
//! ```

use crate::sweep::MAX_POINTS;

/// Why a slip grid is refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlipGridError {
    /// `from` or `to` is not a slip in (0, 1).
    NotSlips { from: f64, to: f64 },
    /// `to` is below `from`.
    Reversed { from: f64, to: f64 },
    /// `step` is not a positive number.
    StepNotPositive { step: f64 },
    /// The grid would have more than `max` points.
    TooManyPoints { step: f64, max: usize },
}

/// The names a caller gives the grid's three parameters, for [`SlipGridError::message`].
#[derive(Clone, Copy, Debug)]
pub struct SlipGridNames<'a> {
    pub from: &'a str,
    pub to: &'a str,
    pub step: &'a str,
}

impl SlipGridNames<'static> {
    /// The names of [`SweepOptions`](crate::SweepOptions)' fields.
    pub const RUST: SlipGridNames<'static> = SlipGridNames { from: "from", to: "to", step: "step" };
}

impl SlipGridError {
    /// The parameter the error is about, in `names`' terms.
    pub fn parameter<'a>(&self, names: &SlipGridNames<'a>) -> &'a str {
        match self {
            SlipGridError::NotSlips { from, .. } if !is_slip(*from) => names.from,
            SlipGridError::NotSlips { .. } | SlipGridError::Reversed { .. } => names.to,
            SlipGridError::StepNotPositive { .. } | SlipGridError::TooManyPoints { .. } => names.step,
        }
    }

    /// The message, naming the parameters as `names` does.
    pub fn message(&self, names: &SlipGridNames<'_>) -> String {
        let SlipGridNames { from: f, to: t, step: s } = names;
        match *self {
            SlipGridError::NotSlips { from, to } => format!("{f} = {from} and {t} = {to} must be slips in (0, 1)"),
            SlipGridError::Reversed { from, to } => format!("{t} = {to} must not be below {f} = {from}"),
            SlipGridError::StepNotPositive { step } => format!("{s} = {step} must be positive"),
            SlipGridError::TooManyPoints { step, max } => format!("{s} = {step} gives more than {max} points"),
        }
    }
}

fn is_slip(s: f64) -> bool {
    s.is_finite() && s > 0.0 && s < 1.0
}

/// Checks a slip grid from `from` to `to` by `step` as [`sweep`](crate::sweep) does.
pub fn check_slip_grid(from: f64, to: f64, step: f64) -> Result<(), SlipGridError> {
    if !is_slip(from) || !is_slip(to) {
        return Err(SlipGridError::NotSlips { from, to });
    }
    if to < from {
        return Err(SlipGridError::Reversed { from, to });
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(SlipGridError::StepNotPositive { step });
    }
    let q = (to - from) / step + 1e-9;
    if q.is_nan() || q >= MAX_POINTS as f64 {
        return Err(SlipGridError::TooManyPoints { step, max: MAX_POINTS });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_exactly_what_the_sweep_refuses() {
        let values = [-0.1, 0.0, 1e-9, 0.01, 0.3, 0.5, 0.999, 1.0, 2.0, f64::NAN, f64::INFINITY];
        let steps = [-0.01, 0.0, 1e-9, 1e-5, 0.01, 0.5, f64::NAN];
        for from in values {
            for to in values {
                for step in steps {
                    let ours = check_slip_grid(from, to, step);
                    let sweep = crate::sweep::slip_grid(from, to, step);
                    assert_eq!(ours.is_err(), sweep.is_err(), "{from} {to} {step}: {ours:?} {sweep:?}");
                }
            }
        }
        let e = check_slip_grid(0.01, 0.5, 1e-9).unwrap_err();
        assert_eq!(e.parameter(&SlipGridNames::RUST), "step");
        assert_eq!(e.message(&SlipGridNames::RUST), "step = 0.000000001 gives more than 100000 points");
    }
}
