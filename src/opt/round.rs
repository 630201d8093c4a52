//! A design you can order: the optimum rounded to the grid of each continuous variable's `step`
//! (or `solver.round`), re-evaluated and re-checked. When the nearest grid point breaks a limit,
//! every neighbouring grid point (each rounded variable down or up) is evaluated and the best one
//! that keeps every limit is reported.

use std::sync::atomic::AtomicUsize;

use serde::Serialize;

use super::given::{broken_limits, Broken};
use super::nlp::Evaluator;
use super::solution::Optimum;
use super::spec::OptSpec;
use crate::model::{Design, Performance};
use crate::tol::FEASIBILITY_TOL;

/// The most rounded variables whose neighbours are all tried (2^k grid points).
const MAX_NEIGHBOUR_VARIABLES: usize = 10;

/// Which grid point the rounded design is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum GridPoint {
    /// Every variable at the grid value nearest to the optimum's: it keeps every limit.
    Nearest,
    /// The nearest point breaks a limit; this is the best neighbouring point that keeps them.
    BestNeighbour,
    /// No neighbouring point keeps every limit: the nearest point, with the limits it breaks.
    NearestBreaksLimits,
}

/// The optimum rounded to the parts grid.
#[derive(Clone, Debug)]
pub struct Rounded {
    pub design: Design,
    pub performance: Performance,
    pub objective: f64,
    pub grid_point: GridPoint,
    /// What rounding gives up: the objective's change toward worse (≥ 0 when rounding costs), in
    /// the objective's unit.
    pub cost: f64,
    /// The limits the reported point breaks (empty unless `NearestBreaksLimits`).
    pub broken: Vec<Broken>,
    /// Grid points evaluated.
    pub evaluated: usize,
    /// Under a chance constraint: the rounded design's own verified probability (the same
    /// fresh Monte Carlo as the unrounded optimum's).
    pub reliability: Option<RoundedReliability>,
}

/// The chance constraint verified at the rounded design.
#[derive(Clone, Copy, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RoundedReliability {
    pub achieved: f64,
    pub achieved_se: f64,
    pub confidence: f64,
    pub achieved_interval: crate::stats::Interval,
    /// The interval's lower bound is at least the target.
    pub meets_target: bool,
}

/// Verifies the rounded design of a chance-constrained spec by the fresh Monte Carlo of its
/// `reliability` section (`None` without one).
pub fn verify_rounded(spec: &OptSpec, rounded: &Rounded) -> crate::error::Result<Option<RoundedReliability>> {
    let Some(chance) = &spec.chance else { return Ok(None) };
    let set = chance.model.settings;
    let p = chance.verifier()?.probability(spec, &rounded.design);
    let interval = super::reliability::verified_interval(p, set.verify_samples, set.confidence);
    Ok(Some(RoundedReliability {
        achieved: p.p,
        achieved_se: p.se,
        confidence: set.confidence,
        achieved_interval: interval,
        meets_target: interval.low >= set.target,
    }))
}

/// The two grid values around x (the same one twice on the grid), kept inside [lower, upper]:
/// a bound off the grid is replaced by the nearest grid value inside the range.
fn around(x: f64, step: f64, lower: f64, upper: f64) -> [f64; 2] {
    let inside = |v: f64| {
        if v < lower - 1e-12 * step.max(1.0) {
            (lower / step).ceil() * step
        } else if v > upper + 1e-12 * step.max(1.0) {
            (upper / step).floor() * step
        } else {
            v
        }
    };
    // A point within rounding error of a grid value is on it (0.39999999999999636 is 0.4).
    let k = x / step;
    let k = if (k - k.round()).abs() < 1e-9 { k.round() } else { k };
    // Grid values as the user would write them: k / 100 for a step of 0.01 (k × 0.01 can end in
    // …0000000004).
    let per_unit = 1.0 / step;
    let value = |k: f64| if (per_unit - per_unit.round()).abs() < 1e-9 { k / per_unit.round() } else { k * step };
    let (down, up) = (value(k.floor()), value(k.ceil()));
    [inside(down), inside(up)]
}

/// The optimum rounded to its variables' grids, or `None` when no variable has a step.
pub fn round(spec: &OptSpec, optimum: &Optimum) -> Option<Rounded> {
    let stepped: Vec<usize> = (0..spec.variables.len()).filter(|&i| spec.variables[i].step.is_some()).collect();
    if stepped.is_empty() {
        return None;
    }
    let counter = AtomicUsize::new(0);
    let teeth = optimum.design.sprocket_teeth.filter(|_| spec.sprocket_teeth.is_some());
    let ev = Evaluator::new(spec, optimum.design.road_wheels, teeth, &counter);
    let x0: Vec<f64> = spec.variables.iter().map(|v| (v.field.get)(&optimum.design)).collect();
    let choices: Vec<[f64; 2]> = stepped
        .iter()
        .map(|&i| {
            let v = &spec.variables[i];
            around(x0[i], v.step.expect("stepped"), v.lower, v.upper)
        })
        .collect();
    let point = |pick: &dyn Fn(usize) -> usize| -> Vec<f64> {
        let mut x = x0.clone();
        for (j, &i) in stepped.iter().enumerate() {
            x[i] = choices[j][pick(j)];
        }
        x
    };
    let nearest_of =
        |j: usize| usize::from((choices[j][1] - x0[stepped[j]]).abs() < (x0[stepped[j]] - choices[j][0]).abs());
    let nearest = point(&nearest_of);
    let evaluate = |x: &[f64]| -> Option<(Performance, bool)> {
        let p = ev.performance(x)?;
        Some((p, ev.violation(x, &p) <= FEASIBILITY_TOL))
    };
    let sign = spec.objective.sense.to_minimise();
    let mut evaluated = 1;
    let at_nearest = evaluate(&nearest);
    let (x, performance, grid_point) = match at_nearest {
        Some((p, true)) => (nearest, p, GridPoint::Nearest),
        other => {
            let k = stepped.len().min(MAX_NEIGHBOUR_VARIABLES);
            let mut best: Option<(Vec<f64>, Performance)> = None;
            for mask in 0u32..(1 << k) {
                // Variables past the first MAX_NEIGHBOUR_VARIABLES stay at their nearest value.
                let x = point(&|j| if j < k { ((mask >> j) & 1) as usize } else { nearest_of(j) });
                evaluated += 1;
                if let Some((p, true)) = evaluate(&x) {
                    let f = |x: &[f64], p: &Performance| sign * ev.objective(&ev.design(x), p);
                    if best.as_ref().is_none_or(|(bx, b)| f(&x, &p) < f(bx, b)) {
                        best = Some((x, p));
                    }
                }
            }
            match (best, other) {
                (Some((x, p)), _) => (x, p, GridPoint::BestNeighbour),
                (None, Some((p, _))) => (nearest, p, GridPoint::NearestBreaksLimits),
                (None, None) => return None,
            }
        }
    };
    let objective = ev.objective(&ev.design(&x), &performance);
    let broken = broken_limits(&spec.constraints, &performance);
    Some(Rounded {
        design: ev.design(&x),
        performance,
        objective,
        grid_point,
        cost: sign * (objective - optimum.objective),
        broken,
        evaluated,
        reliability: None,
    })
}

#[cfg(test)]
mod tests {
    use super::around;

    #[test]
    fn grid_values_around_a_point_stay_in_the_range() {
        assert_eq!(around(0.39999999999999636, 0.01, 0.2, 0.4), [0.4, 0.4]);
        let [d, u] = around(0.2345, 0.01, 0.2, 0.4);
        assert!((d - 0.23).abs() < 1e-15 && (u - 0.24).abs() < 1e-15, "{d} {u}");
        // A bound off the grid: the nearest grid value inside the range.
        let [d, u] = around(0.3049, 0.01, 0.3005, 0.3205);
        assert!((d - 0.31).abs() < 1e-15 && (u - 0.31).abs() < 1e-15, "{d} {u}");
    }
}
