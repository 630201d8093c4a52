//! The track-size curves of the `design` figure (the paper's Figs. 4–6): the model over track
//! width B (at the problem's contact length) and over contact length L (at its width), at each
//! weight with the CG at the contact mid-point (e = 0, uniform pressure, as the paper draws them),
//! and at the design's own CG offset when it is not 0. [`crate::plot::design`] draws them.

use serde::Serialize;

use super::curves::MAX_OVERLAID;
use super::linspace;
use crate::error::{Error, Result};
use crate::model::{evaluate, Design, Operating, Performance};
use crate::problem::Problem;

/// The weights of the paper's Figs. 4–6, kN.
pub const DEFAULT_WEIGHTS: [f64; 4] = [13.73, 17.65, 19.62, 21.58];
/// Track widths swept, m (the paper's 0.2–0.4 m).
pub const WIDTH_RANGE: (f64, f64) = (0.20, 0.40);
/// Contact lengths swept, m (the paper's 1.3–2.2 m).
pub const LENGTH_RANGE: (f64, f64) = (1.30, 2.20);
/// Points of the width and of the length grid.
pub const WIDTH_POINTS: usize = 41;
pub const LENGTH_POINTS: usize = 37;

/// The design swept at its own CG offset e (when it is not 0): its weight's curves against B and
/// L at that offset, and the design itself.
#[derive(Clone, Debug, Serialize)]
pub struct OwnOffset {
    /// The design's CG offset e, m.
    pub e: f64,
    /// Performance against B (at L = `l0`) and against L (at B = `b0`); `None` where the model
    /// refuses the design.
    pub by_width: Vec<Option<Performance>>,
    pub by_length: Vec<Option<Performance>>,
    /// The design itself (`None` when the model refuses it).
    pub design: Option<Performance>,
}

/// The model over track width and contact length, per weight.
#[derive(Clone, Debug, Serialize)]
pub struct SizeScan {
    /// The weights swept, kN.
    pub weights: Vec<f64>,
    /// Whether the problem is the paper's own: the Table 6 design on the paper's design terrain.
    pub paper_design: bool,
    /// The problem's track width B and contact length L, m.
    pub b0: f64,
    pub l0: f64,
    /// The ranges of B and L swept, m, and their grids.
    pub width_range: (f64, f64),
    pub length_range: (f64, f64),
    pub widths: Vec<f64>,
    pub lengths: Vec<f64>,
    /// Performance by weight and point against B (at L = `l0`) and against L (at B = `b0`), CG
    /// at the mid-point; `None` where the model refuses the design.
    pub by_width: Vec<Vec<Option<Performance>>>,
    pub by_length: Vec<Vec<Option<Performance>>>,
    /// Designs of `by_width` and `by_length` that the model refuses.
    pub refused: usize,
    /// At the design's own CG offset, when it is not 0.
    pub own: Option<OwnOffset>,
}

/// The design at weight `w`, CG at the mid-point.
fn at(problem: &Problem, w: f64) -> Design {
    Design { weight_kn: w, cg_offset_m: 0.0, ..problem.design }
}

/// Whether the problem is the paper's own: the Table 6 design on the paper's design terrain.
pub fn is_paper_design(problem: &Problem) -> bool {
    let t6 = Design::table6();
    let paper_terrain = crate::model::terrain::preset("sepang-undrained-design").map(|p| p.terrain);
    problem.design.with_sprocket_resolved() == Design { sprocket_teeth: problem.design.sprocket_teeth, ..t6 }
        && Some(problem.terrain) == paper_terrain
}

/// The range of B or L swept: the problem's variable bounds when it has them, else the paper's
/// range, widened to hold the design's value with a 20 % margin when it lies outside.
fn range_of(problem: &Problem, field: &str, paper: (f64, f64), value: f64) -> (f64, f64) {
    let bounds = problem.raw.variables.as_ref().and_then(|v| v.get(field)).and_then(|b| b.min.zip(b.max));
    match bounds {
        Some((lo, hi)) if lo < hi => (lo, hi),
        _ if (paper.0..=paper.1).contains(&value) => paper,
        _ => (paper.0.min(0.8 * value), paper.1.max(1.2 * value)),
    }
}

/// The weights swept (kN): `weights`, else the paper's four for its design, else the problem's.
fn chosen_weights(problem: &Problem, weights: &[f64], paper_design: bool) -> Result<Vec<f64>> {
    let weights: Vec<f64> = match (weights.is_empty(), paper_design) {
        (false, _) => weights.to_vec(),
        (true, true) => DEFAULT_WEIGHTS.to_vec(),
        (true, false) => vec![problem.design.weight_kn],
    };
    if weights.len() > MAX_OVERLAID {
        return Err(Error::Argument(format!("--weights: at most {MAX_OVERLAID} values, got {}", weights.len())));
    }
    for &w in &weights {
        at(problem, w).check().map_err(|e| Error::Argument(format!("--weights {w}: {e}")))?;
    }
    Ok(weights)
}

/// The track-size scan of `problem` at `weights` (kN; empty: the problem's weight, or the
/// paper's four for the paper's own design), at the problem's slip.
pub fn size_scan(problem: &Problem, weights: &[f64]) -> Result<SizeScan> {
    let paper_design = is_paper_design(problem);
    let weights = chosen_weights(problem, weights, paper_design)?;
    let (b0, l0) = (problem.design.track_width_m, problem.design.contact_length_m);
    let op = Operating { slip: problem.operating.slip };
    let width_range = range_of(problem, "track_width_m", WIDTH_RANGE, b0);
    let length_range = range_of(problem, "contact_length_m", LENGTH_RANGE, l0);
    let widths = linspace(width_range.0, width_range.1, WIDTH_POINTS);
    let lengths = linspace(length_range.0, length_range.1, LENGTH_POINTS);
    let mut refused = 0usize;
    let mut eval = |w: f64, b: f64, l: f64| -> Option<Performance> {
        let d = Design { track_width_m: b, contact_length_m: l, ..at(problem, w) };
        let r = evaluate(&d, &problem.terrain, &op, problem.variant).ok();
        refused += usize::from(r.is_none());
        r
    };
    let by_width: Vec<Vec<Option<Performance>>> =
        weights.iter().map(|&w| widths.iter().map(|&b| eval(w, b, l0)).collect()).collect();
    let by_length: Vec<Vec<Option<Performance>>> =
        weights.iter().map(|&w| lengths.iter().map(|&l| eval(w, b0, l)).collect()).collect();
    let e = problem.design.cg_offset_m;
    let own = (e != 0.0).then(|| {
        let at_e = |b: f64, l: f64| {
            let d = Design { track_width_m: b, contact_length_m: l, ..problem.design };
            evaluate(&d, &problem.terrain, &op, problem.variant).ok()
        };
        OwnOffset {
            e,
            by_width: widths.iter().map(|&b| at_e(b, l0)).collect(),
            by_length: lengths.iter().map(|&l| at_e(b0, l)).collect(),
            design: at_e(b0, l0),
        }
    });
    Ok(SizeScan {
        weights,
        paper_design,
        b0,
        l0,
        width_range,
        length_range,
        widths,
        lengths,
        by_width,
        by_length,
        refused,
        own,
    })
}
