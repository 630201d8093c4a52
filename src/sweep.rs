//! Slip curves: the model evaluated over a grid of slips, and the slip of peak efficiency; and
//! the curves the figures draw ([`curves`]: slip, [`size`]: track width and length, [`diameters`]:
//! idler and sprocket), computed here so that [`crate::plot`] only draws them.

pub mod curves;
pub mod diameters;
pub mod size;

use crate::error::Error;
use crate::model::{evaluate_unchecked, Design, ModelError, Operating, Performance, Terrain, Variant};

/// `n` evenly spaced values from `lo` to `hi` inclusive, rounded to 12 decimals.
pub fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![lo];
    }
    (0..n).map(|k| ((lo + (hi - lo) * k as f64 / (n - 1) as f64) * 1e12).round() / 1e12).collect()
}

/// Largest grid a sweep accepts.
pub const MAX_POINTS: usize = 100_000;

/// The slips from `from` to `to` (inclusive, within rounding) in steps of `step`.
///
/// ```
/// let g = trackopt::sweep::slip_grid(0.05, 0.20, 0.05).unwrap();
/// assert_eq!(g, vec![0.05, 0.10, 0.15, 0.20]);
/// ```
///
/// A refusal names the parameter as [`crate::SweepOptions`] does (`from`, `to`, `step`): an
/// [`Error::Parameter`] that each face renames to its terms.
pub fn slip_grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, Error> {
    let ok = |s: f64| s.is_finite() && s > 0.0 && s < 1.0;
    for (name, v) in [("from", from), ("to", to)] {
        if !ok(v) {
            return Err(Error::parameter(name, v, "a slip must be in (0, 1)"));
        }
    }
    if to < from {
        return Err(Error::parameter("to", to, format!("must not be below `from` = {from}")));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(Error::parameter("step", step, "must be positive"));
    }
    // The quotient is checked as a float, before any cast, so a tiny step cannot overflow.
    let q = (to - from) / step + 1e-9;
    if q.is_nan() || q >= MAX_POINTS as f64 {
        return Err(Error::parameter(
            "step",
            step,
            format!("gives more than {MAX_POINTS} points from `from` = {from} to `to` = {to}"),
        ));
    }
    let n = q.floor() as usize + 1;
    // Round to 12 decimals so 0.1 + 2·0.05 prints as 0.2, unless rounding would leave (0, 1).
    Ok((0..n)
        .map(|k| {
            let v = from + k as f64 * step;
            let r = (v * 1e12).round() / 1e12;
            if ok(r) {
                r
            } else {
                v
            }
        })
        .collect())
}

/// Evaluates a checked design over the given slips.
pub fn sweep(
    design: &Design,
    terrain: &Terrain,
    variant: Variant,
    slips: &[f64],
) -> Result<Vec<Performance>, ModelError> {
    design.check()?;
    terrain.check()?;
    slips
        .iter()
        .map(|&s| {
            Operating { slip: s }.check()?;
            evaluate_unchecked(design, terrain, s, variant)
        })
        .collect()
}

/// Index of the largest tractive efficiency in a sweep (the first on ties).
pub fn peak_index(rows: &[Performance]) -> Option<usize> {
    rows.iter()
        .enumerate()
        .fold(None, |best: Option<(usize, f64)>, (k, p)| match best {
            Some((_, v)) if v >= p.tractive_efficiency => best,
            _ => Some((k, p.tractive_efficiency)),
        })
        .map(|(k, _)| k)
}

/// Slip of peak efficiency in [lo, hi] by golden-section search on a checked design, refined to
/// 1e-9 in slip; η is unimodal in slip for the model's shear laws. Returns (slip, performance).
pub fn peak_efficiency(
    design: &Design,
    terrain: &Terrain,
    variant: Variant,
    lo: f64,
    hi: f64,
) -> Result<(f64, Performance), ModelError> {
    let eta = |s: f64| evaluate_unchecked(design, terrain, s, variant).map(|p| p.tractive_efficiency);
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (eta(c)?, eta(d)?);
    while b - a > 1e-9 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = eta(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = eta(d)?;
        }
    }
    let s = (a + b) / 2.0;
    Ok((s, evaluate_unchecked(design, terrain, s, variant)?))
}

/// Where the objective is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SlipPoint {
    /// At a fixed working slip.
    Fixed(f64),
    /// At the slip of peak tractive efficiency inside `[lo, hi]`.
    PeakOver(f64, f64),
}

impl SlipPoint {
    /// A checked design's performance at this slip point, and the slip used.
    pub fn evaluate(
        &self,
        d: &Design,
        t: &crate::model::Terrain,
        variant: crate::model::Variant,
    ) -> Result<(crate::model::Performance, f64), crate::model::ModelError> {
        match *self {
            SlipPoint::Fixed(s) => crate::model::evaluate_unchecked(d, t, s, variant).map(|p| (p, s)),
            SlipPoint::PeakOver(lo, hi) => peak_efficiency(d, t, variant, lo, hi).map(|(s, p)| (p, s)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::preset;

    #[test]
    fn linspace_ends() {
        assert_eq!(linspace(0.2, 0.4, 3), vec![0.2, 0.3, 0.4]);
        assert_eq!(linspace(1.0, 2.0, 1), vec![1.0]);
    }

    #[test]
    fn grid_edges() {
        assert_eq!(slip_grid(0.01, 0.50, 0.01).unwrap().len(), 50);
        assert_eq!(slip_grid(0.1, 0.1, 0.01).unwrap(), vec![0.1]);
        assert!(slip_grid(0.0, 0.5, 0.01).is_err());
        assert!(slip_grid(0.3, 0.2, 0.01).is_err());
        assert!(slip_grid(0.01, 0.5, 0.0).is_err());
        assert!(slip_grid(0.01, 0.5, 1e-12).is_err());
        assert!(slip_grid(0.01, 0.5, 1e-300).is_err());
        assert_eq!(slip_grid(0.9999999999999, 0.9999999999999, 0.01).unwrap(), vec![0.9999999999999]);
    }

    #[test]
    fn peak_of_table6_matches_model_md() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let (s, p) = peak_efficiency(&Design::table6(), &t, Variant::Default, 0.01, 0.5).unwrap();
        // docs/MODEL.md §3: 0.7528 at i ≈ 0.087.
        assert!(
            (p.tractive_efficiency - 0.7528).abs() < 5e-5 && (s - 0.087).abs() < 1e-3,
            "{s} {}",
            p.tractive_efficiency
        );
        let rows = sweep(&Design::table6(), &t, Variant::Default, &slip_grid(0.01, 0.5, 0.01).unwrap()).unwrap();
        assert_eq!(rows[peak_index(&rows).unwrap()].slip, 0.09);
    }
}
