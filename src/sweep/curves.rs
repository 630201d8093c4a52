//! The slip curves of the `slip` figure (the paper's Figs. 12–15): each overlaid design swept over
//! a slip grid, with the slip of its peak efficiency in the swept range. [`crate::plot::slip`]
//! draws them.

use serde::Serialize;

use super::{peak_efficiency, sweep};
use crate::error::{Error, Result};
use crate::model::{Design, Performance};
use crate::problem::Problem;
use crate::table::{num, signed};

/// The most curves one slip figure overlays (one series colour each).
pub const MAX_OVERLAID: usize = 7;

/// What the slip figure overlays.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Overlay {
    /// The problem's design alone.
    #[default]
    Problem,
    /// The problem's design at each CG offset e, m (paper Fig. 12: mid-point and behind).
    CgOffsets(Vec<f64>),
    /// The problem's design at each total weight W, kN (paper Figs. 13–15: with and without payload).
    Weights(Vec<f64>),
    /// Whole designs, each with its label (a solve's optimum against the given design).
    Designs(Vec<(String, Design)>),
}

/// The slip of peak efficiency in the swept range, and the performance there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SlipPeak {
    pub slip: f64,
    pub performance: Performance,
}

/// One curve of the slip figure: a design swept over slip.
#[derive(Clone, Debug, Serialize)]
pub struct SlipCurve {
    /// What the curve is ("e = +0.2 m (CG behind the mid-point)").
    pub label: String,
    pub design: Design,
    /// The performance at each slip of the grid.
    pub rows: Vec<Performance>,
    /// Slip of peak η in the swept range (golden-section search); `None` on a one-slip grid.
    pub peak: Option<SlipPeak>,
}

/// The designs to sweep, each with its label; a value the model refuses is an argument error
/// naming the option and the field.
pub fn overlaid_designs(problem: &Problem, overlay: &Overlay) -> Result<Vec<(String, Design)>> {
    let base = problem.design;
    let (option, values, set): (&str, &[f64], fn(&mut Design, f64)) = match overlay {
        Overlay::Problem => {
            return Ok(vec![(
                format!("{} (e = {} m, W = {} kN)", problem.name, signed(base.cg_offset_m, 3), num(base.weight_kn)),
                base,
            )])
        }
        Overlay::Designs(v) => {
            for (label, d) in v {
                d.check().map_err(|e| Error::Argument(format!("{label}: {e}")))?;
            }
            return Ok(v.clone());
        }
        Overlay::CgOffsets(v) => ("--cg-offsets", v, |d, x| d.cg_offset_m = x),
        Overlay::Weights(v) => ("--weights", v, |d, x| d.weight_kn = x),
    };
    if values.is_empty() {
        return Err(Error::Argument(format!("{option}: give at least one value")));
    }
    if values.len() > MAX_OVERLAID {
        return Err(Error::Argument(format!(
            "{option}: at most {MAX_OVERLAID} values (one colour each), got {}",
            values.len()
        )));
    }
    values
        .iter()
        .map(|&x| {
            let mut d = base;
            set(&mut d, x);
            d.check().map_err(|e| Error::Argument(format!("{option} {x}: {e}")))?;
            let label = match overlay {
                Overlay::CgOffsets(_) if x == 0.0 => "e = 0 (CG at the contact mid-point)".to_string(),
                Overlay::CgOffsets(_) => format!(
                    "e = {} m ({})",
                    signed(x, 3),
                    if x > 0.0 { "CG behind the mid-point" } else { "CG ahead of the mid-point" }
                ),
                _ => format!("W = {} kN", num(x)),
            };
            let mine = (x - if matches!(overlay, Overlay::CgOffsets(_)) { base.cg_offset_m } else { base.weight_kn })
                .abs()
                < 1e-12;
            Ok((if mine { format!("{label}, as the problem") } else { label }, d))
        })
        .collect()
}

/// Sweeps each overlaid design over `slips` and finds its peak η in the swept range.
pub fn slip_curves(problem: &Problem, overlay: &Overlay, slips: &[f64]) -> Result<Vec<SlipCurve>> {
    if slips.is_empty() {
        return Err(Error::Argument("the slip grid is empty".into()));
    }
    let (lo, hi) = slips.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| (a.min(s), b.max(s)));
    overlaid_designs(problem, overlay)?
        .into_iter()
        .map(|(label, design)| {
            let refused = |e| match overlay {
                Overlay::Problem => Error::model(&problem.file, e),
                _ => Error::Argument(format!("{label}: {e}")),
            };
            let rows = sweep(&design, &problem.terrain, problem.variant, slips).map_err(refused)?;
            let peak = if hi > lo {
                let (slip, performance) =
                    peak_efficiency(&design, &problem.terrain, problem.variant, lo, hi).map_err(refused)?;
                Some(SlipPeak { slip, performance })
            } else {
                None
            };
            Ok(SlipCurve { label, design, rows, peak })
        })
        .collect()
}
