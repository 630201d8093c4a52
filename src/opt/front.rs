//! The trade-off between an objective and the track's size: the optimum under a sweep of
//! footprint limits (2BL ≤ F), each a full `solve`.

use serde::Serialize;

use super::optimise as solve;
use super::solve::Status;
use super::spec::{Constraint, OptSpec};
use crate::model::Metric;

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
