//! Design warnings (issue 10 item 4): what an engineer wants to know about a design even when the
//! problem does not constrain it. Shown for the optimum and for the given design.

use serde::Serialize;

use super::spec::OptSpec;
use crate::model::{Bound, Metric, Performance};
use crate::table::sig;
use crate::tol::within_limits;

/// More empty road-wheel slots than this is a warning: a further wheel fits but is not fitted.
pub const SPARE_SLOTS_MAX: f64 = 1.0;
/// |6e/L| above this puts the centre of gravity within 10 % of lift-off (|6e/L| = 1, Eq. 3–4).
pub const LIFT_OFF_RATIO_MAX: f64 = 0.9;
/// A mean maximum pressure (Rowland) more than this factor above the given design's is a
/// warning: trackopt's own rule (docs/MODEL.md §4, "Mean maximum pressure"), not a published
/// limit. Nothing in Eq. 1–33 sees the pressure peaks under the road wheels, so an optimiser can
/// trade wheels for them unseen; the given design is the one the user has reason to trust.
pub const MMP_RATIO_MAX: f64 = 1.25;

/// One warning: the metric it is about, its value and a sentence.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Warning {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    pub value: f64,
    pub message: String,
}

/// The warnings of a design, from its performance, judged against the problem's limits:
/// - more than one empty road-wheel slot: Eq. 36's quotient less the wheels fitted,
///   (L − (D_rs + D_fi)/2)/s_r − n > 1;
/// - a peak pressure (max(p_fi, p_rs), Eq. 3–4) above the problem's mean-pressure limit
///   (`ground_pressure_kpa` max), which limits only the mean σ = W/(2BL);
/// - the CG within 10 % of lift-off: |6e/L| > 0.9;
/// - a mean maximum pressure (Rowland) more than [`MMP_RATIO_MAX`] times the given design's.
pub fn warnings(spec: &OptSpec, p: &Performance) -> Vec<Warning> {
    let mut out = design_warnings(&spec.constraints, p);
    let given = &spec.problem.design;
    let given_mmp = crate::model::sinkage::mean_maximum_pressure_kpa(
        given.weight_kn,
        given.road_wheels,
        given.track_width_m,
        given.track_pitch_m,
        given.road_wheel_diameter_m,
    );
    // Before the CG warning, so that the pressure warnings stay together.
    if given_mmp.is_finite() && p.mean_maximum_pressure_kpa > MMP_RATIO_MAX * given_mmp {
        let at = out.iter().position(|w| w.name == "cg_offset_ratio").unwrap_or(out.len());
        out.insert(
            at,
            Warning {
                name: "mean_maximum_pressure_kpa",
                value: p.mean_maximum_pressure_kpa,
                message: format!(
                    "mean maximum pressure (Rowland) {} kPa is {} times the given design's {} kPa: the road wheels \
                     press the peat harder than the model's sinkage shows",
                    sig(p.mean_maximum_pressure_kpa, 3),
                    sig(p.mean_maximum_pressure_kpa / given_mmp, 3),
                    sig(given_mmp, 3)
                ),
            },
        );
    }
    out
}

/// The warnings that need only the problem's limits, for any design (`eval`, `sweep` and
/// [`warnings`]): more than one empty road-wheel slot, a peak pressure above the mean-pressure
/// limit, the CG within 10 % of lift-off.
pub fn design_warnings(constraints: &[super::spec::Constraint], p: &Performance) -> Vec<Warning> {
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
    let mean_limit = constraints.iter().find(|c| c.metric.id == Metric::GroundPressureKpa).and_then(|c| c.upper);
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

/// An integer design variable (road wheels, sprocket teeth) whose chosen value is at a bound of
/// its range: an integer has no dual, so the report lists it beside the priced bounds.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct IntegerAtBound {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    pub value: u32,
    /// The end of its range it sits on.
    pub bound: Bound,
}

/// The integer variables of `spec` (ranges with more than one value) at a bound in `design`.
pub fn integers_at_bound(spec: &OptSpec, design: &crate::model::Design) -> Vec<IntegerAtBound> {
    let mut out = Vec::new();
    let ranges = [
        ("road_wheels", Some(spec.road_wheels), Some(design.road_wheels)),
        ("sprocket_teeth", spec.sprocket_teeth, design.sprocket_teeth),
    ];
    for (name, range, value) in ranges {
        let (Some(r), Some(v)) = (range, value) else { continue };
        if r.lower == r.upper {
            continue;
        }
        let bound = if v == r.lower {
            Bound::Lower
        } else if v == r.upper {
            Bound::Upper
        } else {
            continue;
        };
        out.push(IntegerAtBound { name, value: v, bound });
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
    fn integers_at_their_bounds_are_listed() {
        let s = spec(); // road wheels 4–9, teeth 9–16
        let d = |n: u32, z: u32| Design { road_wheels: n, sprocket_teeth: Some(z), ..s.problem.design };
        assert_eq!(
            integers_at_bound(&s, &d(4, 12)),
            [IntegerAtBound { name: "road_wheels", value: 4, bound: Bound::Lower }]
        );
        let both = integers_at_bound(&s, &d(9, 16));
        assert_eq!(
            both.iter().map(|i| (i.name, i.bound)).collect::<Vec<_>>(),
            [("road_wheels", Bound::Upper), ("sprocket_teeth", Bound::Upper)]
        );
        assert!(integers_at_bound(&s, &d(6, 12)).is_empty());
    }

    #[test]
    fn few_small_wheels_warn_of_their_mean_maximum_pressure() {
        let s = spec();
        // Table 6: MMP 39.68 kPa. Four 0.155 m wheels: 39.68 × 7/4 × √(0.22/0.155) = 82.7 kPa.
        let d = Design { road_wheels: 4, road_wheel_diameter_m: 0.155, ..s.problem.design };
        let p = at(&d, &s);
        let w = warnings(&s, &p);
        let mmp = w.iter().find(|w| w.name == "mean_maximum_pressure_kpa").expect("an MMP warning");
        assert!((mmp.value - 39.683 * 7.0 / 4.0 * (0.22f64 / 0.155).sqrt()).abs() < 0.01, "{mmp:?}");
        assert!(mmp.message.contains("2.08 times the given design's 39.7 kPa"), "{}", mmp.message);
        // Within the factor: no warning (seven wheels of 0.18 m: 1.11 times).
        let d = Design { road_wheel_diameter_m: 0.18, ..s.problem.design };
        assert!(warnings(&s, &at(&d, &s)).iter().all(|w| w.name != "mean_maximum_pressure_kpa"));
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
