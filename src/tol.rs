//! Tolerances shared by the optimiser, the sensitivity analysis and the reports: one feasibility
//! tolerance, scaled per limit, wherever a limit is judged.

/// Scaled violation below which a point counts as feasible.
pub const FEASIBILITY_TOL: f64 = 1e-7;

/// The scale of a constraint row with this limit: |limit|, or 0.01 for a zero limit. The
/// feasibility tolerance of a limit is [`FEASIBILITY_TOL`] × this scale, here and wherever a
/// limit is judged (solver, sensitivity, reports).
pub fn row_scale(limit: f64) -> f64 {
    if limit.abs() > 1e-12 {
        limit.abs()
    } else {
        1e-2
    }
}

/// Whether `v` keeps the limits (lo, hi) within the feasibility tolerance.
pub fn within_limits(v: f64, lo: Option<f64>, hi: Option<f64>) -> bool {
    lo.is_none_or(|l| v >= l - FEASIBILITY_TOL * row_scale(l))
        && hi.is_none_or(|h| v <= h + FEASIBILITY_TOL * row_scale(h))
}

/// A (min, max) limit widened by the feasibility tolerance ([`FEASIBILITY_TOL`] × the limit's
/// scale, as the solver scales its rows), so that an optimum on a limit is not judged to break it
/// by rounding.
pub fn with_tolerance((lo, hi): (Option<f64>, Option<f64>)) -> (Option<f64>, Option<f64>) {
    (lo.map(|l| l - FEASIBILITY_TOL * row_scale(l)), hi.map(|h| h + FEASIBILITY_TOL * row_scale(h)))
}
