//! The trade-off between an objective and the track's size: the optimum under a sweep of
//! footprint limits (2BL ≤ F), each a full `solve` ([`footprint_front`]); and, for a problem
//! without an objective, the best η at each footprint by a plain grid search ([`grid_front`]).

use serde::Serialize;

use super::optimise as solve;
use super::solve::Status;
use super::spec::{Constraint, OptSpec};
use crate::error::{Error, Result};
use crate::model::{evaluate_unchecked, Design, Metric, ModelError, Performance};
use crate::problem::Problem;

/// One point of the front.
#[derive(Clone, Debug, Serialize, PartialEq, serde::Deserialize, schemars::JsonSchema)]
pub struct FrontPoint {
    /// The footprint limit F, m².
    pub footprint_limit_m2: f64,
    /// The optimum's footprint (≤ F), m².
    pub footprint_m2: f64,
    /// The optimal objective under the limit.
    pub objective: f64,
    pub track_width_m: f64,
    pub contact_length_m: f64,
}

/// Solves `spec` once per footprint limit (an extra `footprint_m2 ≤ F` constraint, on top of any
/// the problem has). Limits with no feasible design are left out.
pub fn footprint_front(spec: &OptSpec, limits_m2: &[f64]) -> Vec<FrontPoint> {
    let footprint = Metric::FootprintM2.info();
    let mut out = Vec::new();
    for &f in limits_m2 {
        let mut s = spec.clone();
        // The problem's own footprint limits stay: the sweep only tightens the upper one.
        let own = s.constraints.iter().position(|c| c.metric.id == Metric::FootprintM2);
        let (lower, upper) = own.map_or((None, Some(f)), |k| {
            let c = s.constraints.remove(k);
            (c.lower, Some(c.upper.map_or(f, |u| u.min(f))))
        });
        s.constraints.push(Constraint { metric: footprint, lower, upper });
        // The front needs the optima, not their shadow prices.
        s.settings.verify_shadow_prices = false;
        // A limit no integer branch can even evaluate has no point on the front, like one with
        // no feasible design.
        let Ok(sol) = solve(&s, &|| {}) else { continue };
        if sol.status != Status::Infeasible {
            out.push(FrontPoint {
                footprint_limit_m2: f,
                footprint_m2: sol.performance.footprint_m2,
                objective: sol.objective,
                track_width_m: sol.design.track_width_m,
                contact_length_m: sol.design.contact_length_m,
            });
        }
    }
    out
}

/// Footprint limits of the front: 17 points from W/p (the ground-pressure limit `max_pressure_kpa`,
/// 17 kPa in docs/MODEL.md §6) to the box's largest 2BL.
pub fn footprint_limits(spec: &OptSpec, max_pressure_kpa: f64) -> Vec<f64> {
    let range = |name: &str| {
        spec.variables.iter().find(|v| v.field.name == name).map(|v| (v.lower, v.upper)).unwrap_or_else(|| {
            let f = crate::model::Design::field(name).expect("known field");
            ((f.get)(&spec.base), (f.get)(&spec.base))
        })
    };
    let (b, l) = (range("track_width_m"), range("contact_length_m"));
    let lo = (2.0 * b.0 * l.0).max(spec.base.weight_kn / max_pressure_kpa);
    let hi = 2.0 * b.1 * l.1;
    if hi <= lo {
        return vec![hi];
    }
    let n = 16;
    (0..=n).map(|k| ((lo + (hi - lo) * k as f64 / n as f64) * 1e9).round() / 1e9).collect()
}

/// Limits of the grid search (docs/MODEL.md §6).
pub const MAX_SINKAGE_M: f64 = 0.10;
pub const MAX_GROUND_PRESSURE_KPA: f64 = 17.0;
/// The grid: B and L over the paper's ranges, e over ±0.30 m.
pub const WIDTHS: (f64, f64, usize) = (0.20, 0.40, 21);
pub const LENGTHS: (f64, f64, usize) = (1.30, 2.20, 37);
pub const OFFSETS: (f64, f64, usize) = (-0.30, 0.30, 61);
/// Footprint limits of the front, m², every 0.02.
pub const FOOTPRINT_STEP_M2: f64 = 0.02;

/// The grid-search front (the `tradeoff` figure of a problem without an objective).
#[derive(Clone, Debug, Serialize)]
pub struct GridFront {
    /// (footprint limit 2BL, m²; best η, fraction) for each limit that some design meets.
    pub points: Vec<(f64, f64)>,
    /// The best design at each point.
    pub designs: Vec<Design>,
    pub evaluated: usize,
    pub feasible: usize,
    /// Designs the model refuses because the track lifts off (|6e/L| > 1).
    pub lift_off: usize,
    /// Designs the model refuses otherwise (a buried idler or sprocket).
    pub refused: usize,
}

/// Whether a performance keeps the grid search's limits.
pub fn keeps_limits(p: &Performance) -> bool {
    p.max_sinkage_m <= MAX_SINKAGE_M + 1e-12 && p.ground_pressure_kpa <= MAX_GROUND_PRESSURE_KPA + 1e-12
}

/// The best η at the problem's slip for each footprint limit 2BL ≤ F, by grid search over B × L × e.
pub fn grid_front(problem: &Problem) -> Result<GridFront> {
    problem.terrain.check().map_err(|e| Error::model(&problem.file, e))?;
    let slip = problem.operating.slip;
    let mut candidates: Vec<(f64, f64, Design)> = Vec::new();
    let (mut evaluated, mut lift_off, mut refused) = (0, 0, 0);
    for b in linspace(WIDTHS) {
        for l in linspace(LENGTHS) {
            for e in linspace(OFFSETS) {
                evaluated += 1;
                let d = Design { track_width_m: b, contact_length_m: l, cg_offset_m: e, ..problem.design };
                match d.check() {
                    Ok(()) => {}
                    Err(ModelError::LiftOff { .. }) => {
                        lift_off += 1;
                        continue;
                    }
                    Err(_) => {
                        refused += 1;
                        continue;
                    }
                }
                match evaluate_unchecked(&d, &problem.terrain, slip, problem.variant) {
                    Ok(p) if keeps_limits(&p) => candidates.push((p.footprint_m2, p.tractive_efficiency, d)),
                    Ok(_) => {}
                    Err(_) => refused += 1,
                }
            }
        }
    }
    let feasible = candidates.len();
    let lo = 2.0 * WIDTHS.0 * LENGTHS.0;
    let hi = 2.0 * WIDTHS.1 * LENGTHS.1;
    let n = ((hi - lo) / FOOTPRINT_STEP_M2 + 1e-9).floor() as usize;
    let (mut points, mut designs) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let f = ((lo + k as f64 * FOOTPRINT_STEP_M2) * 1e9).round() / 1e9;
        let best =
            candidates.iter().filter(|c| c.0 <= f + 1e-9).fold(
                None,
                |best: Option<&(f64, f64, Design)>, c| match best {
                    Some(b) if b.1 >= c.1 => Some(b),
                    _ => Some(c),
                },
            );
        if let Some(b) = best {
            points.push((f, b.1));
            designs.push(b.2);
        }
    }
    Ok(GridFront { points, designs, evaluated, feasible, lift_off, refused })
}

/// `n` values from `lo` to `hi`, rounded to 12 decimals (as the figures' axes are).
fn linspace((lo, hi, n): (f64, f64, usize)) -> Vec<f64> {
    if n < 2 {
        return vec![lo];
    }
    (0..n).map(|k| ((lo + (hi - lo) * k as f64 / (n - 1) as f64) * 1e12).round() / 1e12).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Problem;
    use std::path::Path;

    #[test]
    fn the_front_rises_with_the_allowed_footprint() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let p = Problem::from_file(&root.join("problems/sepang-max-te.json")).unwrap();
        let spec = OptSpec::from_problem(p).unwrap();
        let front = footprint_front(&spec, &[1.0, 1.2, 1.4, 1.76]);
        // Below W/17 = 1.154 m² the 17 kPa limit cannot hold.
        assert_eq!(front.len(), 3);
        assert!(front.windows(2).all(|w| w[1].objective >= w[0].objective - 1e-9));
        assert!(front.iter().all(|p| p.footprint_m2 <= p.footprint_limit_m2 + 1e-6));
    }
}
