//! Design warnings (issue 10 item 4): what an engineer wants to know about a design even when the
//! problem does not constrain it. Shown for the optimum and for the given design.

use serde::Serialize;

use super::spec::OptSpec;
use crate::model::{Metric, Performance};
use crate::table::sig;
use crate::tol::within_limits;

/// More empty road-wheel slots than this is a warning: a further wheel fits but is not fitted.
pub const SPARE_SLOTS_MAX: f64 = 1.0;
/// |6e/L| above this puts the centre of gravity within 10 % of lift-off (|6e/L| = 1, Eq. 3–4).
pub const LIFT_OFF_RATIO_MAX: f64 = 0.9;

/// One warning: the metric it is about, its value and a sentence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    pub name: &'static str,
    pub value: f64,
    pub message: String,
}

/// The warnings of a design, from its performance, judged against the problem's limits:
/// - more than one empty road-wheel slot: Eq. 36's quotient less the wheels fitted,
///   (L − (D_rs + D_fi)/2)/s_r − n > 1;
/// - a peak pressure (max(p_fi, p_rs), Eq. 3–4) above the problem's mean-pressure limit
///   (`ground_pressure_kpa` max), which limits only the mean σ = W/(2BL);
/// - the CG within 10 % of lift-off: |6e/L| > 0.9.
pub fn warnings(spec: &OptSpec, p: &Performance) -> Vec<Warning> {
    let mut out = Vec::new();
    // Eq. 36: the real quotient less the wheels fitted.
    let spare = p.road_wheel_spare_slots;
    // Above a limit means beyond the feasibility tolerance, as for every limit (crate::tol): an
    // optimum that sits on a limit is not warned about.
    if !within_limits(spare, None, Some(SPARE_SLOTS_MAX)) {
        out.push(Warning {
            name: "road_wheel_spare_slots",
            value: spare,
            message: format!(
                "{} empty road-wheel slots (Eq. 36): {} more road wheel(s) would fit",
                sig(spare, 3),
                spare.floor()
            ),
        });
    }
    let mean_limit = spec.constraints.iter().find(|c| c.metric.id == Metric::GroundPressureKpa).and_then(|c| c.upper);
    if let Some(limit) = mean_limit {
        if !within_limits(p.peak_ground_pressure_kpa, None, Some(limit)) {
            out.push(Warning {
                name: "peak_ground_pressure_kpa",
                value: p.peak_ground_pressure_kpa,
                message: format!(
                    "peak ground pressure {} kPa is above the {} kPa limit on the mean pressure",
                    sig(p.peak_ground_pressure_kpa, 4),
                    crate::table::num(limit)
                ),
            });
        }
    }
    if p.cg_offset_ratio.abs() > LIFT_OFF_RATIO_MAX {
        out.push(Warning {
            name: "cg_offset_ratio",
            value: p.cg_offset_ratio,
            message: format!(
                "|6e/L| = {}: the centre of gravity is within 10 % of lift-off (|6e/L| = 1)",
                sig(p.cg_offset_ratio.abs(), 3)
            ),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Design;
    use crate::problem::Problem;

    fn spec() -> OptSpec {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        OptSpec::from_problem(Problem::from_file(&root.join("problems/sepang-max-te.json")).unwrap()).unwrap()
    }

    fn at(d: &Design, spec: &OptSpec) -> Performance {
        crate::model::evaluate_unchecked(d, &spec.problem.terrain, 0.1, spec.problem.variant).unwrap()
    }

    #[test]
    fn table6_warns_of_its_peak_pressure_only() {
        // Table 6: 7.111 − 7 = 0.111 spare slots, 6e/L = 0.6, peak 26.16 kPa over the 17 kPa limit.
        let s = spec();
        let d = s.problem.design;
        let w = warnings(&s, &at(&d, &s));
        assert_eq!(w.iter().map(|w| w.name).collect::<Vec<_>>(), ["peak_ground_pressure_kpa"], "{w:?}");
        assert!((w[0].value - 26.16).abs() < 0.01, "{w:?}");
    }

    #[test]
    fn few_wheels_and_a_far_cg_warn() {
        let s = spec();
        let mut d = s.problem.design;
        d.road_wheels = 4;
        d.cg_offset_m = 0.31; // 6e/L = 0.93 on L = 2 m
        let p = at(&d, &s);
        let w = warnings(&s, &p);
        let names: Vec<&str> = w.iter().map(|w| w.name).collect();
        assert!(names.contains(&"road_wheel_spare_slots") && names.contains(&"cg_offset_ratio"), "{w:?}");
        let spare = w.iter().find(|w| w.name == "road_wheel_spare_slots").unwrap().value;
        assert!((spare - (p.max_road_wheels - 4.0)).abs() < 1e-9 && spare > 3.0, "{spare}");
    }
}
