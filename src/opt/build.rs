//! What to build: the solve's design in orderable units (millimetres, whole teeth, whole wheels),
//! taken from the design rounded to the parts grid when the problem sets one (`step`,
//! `solver.round`), and, when the problem has a terrain distribution, that design's verified
//! reliability on it: the share of fresh Monte Carlo terrains on which it keeps every limit
//! ([`crate::gsa::reliability`]), with its Wilson interval ([`crate::stats::wilson_interval`]).

use serde::Serialize;

use super::round::Rounded;
use super::solution::Optimum;
use super::spec::OptSpec;
use crate::error::{Error, Result};
use crate::model::{evaluate, Design, Operating};

/// Fresh terrain draws of the build line's reliability.
pub const BUILD_SAMPLES: usize = 10_000;

/// The reliability below which the build line points to a chance-constrained problem.
pub const BUILD_TARGET: f64 = 0.95;

/// The build line's stream of draws: its seed is `solver.seed` plus this, apart from the
/// chance constraint's (`reliability.seed` and `+ 1`) and the sensitivity's.
pub const BUILD_SEED_OFFSET: u64 = 0x62_7569_6c64; // "build" in ASCII

/// One length of the design in millimetres.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct LengthMm {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub field: crate::version::Name,
    pub mm: f64,
}

/// The share of draws on which one limit holds.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct LimitShare {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub metric: crate::version::Name,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub unit: crate::version::Name,
    pub share: f64,
}

/// The verified reliability of the design to build.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct BuildReliability {
    /// The share of draws on which every limit holds at once, and its 95 % Wilson interval.
    pub share: f64,
    pub low: f64,
    pub high: f64,
    pub samples: usize,
    pub seed: u64,
    /// Each limit's own share.
    pub limits: Vec<LimitShare>,
}

/// The design to build.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Build {
    /// Whether it is the design rounded to the parts grid (else the continuous optimum).
    pub rounded: bool,
    /// Every length of the design (the fields in metres), in millimetres.
    pub lengths_mm: Vec<LengthMm>,
    pub road_wheels: u32,
    pub sprocket_teeth: Option<u32>,
    pub support_rollers: u32,
    /// `None` when the problem has no terrain distribution or no limit.
    pub reliability: Option<BuildReliability>,
    /// The same for the continuous optimum, when the design to build is the rounded one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimum_reliability: Option<BuildReliability>,
    /// The design itself, in memory only: `None` when the build is read back from JSON.
    #[serde(skip)]
    pub design: Option<Design>,
}

/// Whether the problem has a terrain distribution: a preset terrain (the presets carry Table 1's
/// SDs), a `sensitivity.distributions` section or a `reliability` section.
pub fn has_distribution(spec: &OptSpec) -> bool {
    let raw = &spec.problem.raw;
    spec.problem.preset.is_some()
        || raw.sensitivity.as_ref().is_some_and(|s| s.distributions.is_some())
        || raw.reliability.is_some()
}

/// The design to build of a solve: the rounded design when there is one, else the optimum.
pub fn build(spec: &OptSpec, optimum: &Optimum, rounded: Option<&Rounded>) -> Result<Build> {
    let design = rounded.map_or(optimum.design, |r| r.design);
    let mut lengths_mm: Vec<LengthMm> = crate::model::design::DESIGN_FIELDS
        .iter()
        .filter(|f| f.name.ends_with("_m"))
        .map(|f| LengthMm { field: f.name, mm: (f.get)(&design) * 1000.0 })
        .collect();
    if design.support_rollers > 0 {
        lengths_mm.push(LengthMm { field: "support_roller_diameter_m", mm: design.support_roller_diameter_m * 1000.0 });
    }
    if let Some(t) = design.tread_m {
        lengths_mm.push(LengthMm { field: "tread_m", mm: t * 1000.0 });
    }
    let measured = has_distribution(spec) && !spec.constraints.is_empty();
    let reliability = if measured { Some(measure(spec, &design, optimum.slip)?) } else { None };
    let optimum_reliability =
        if measured && rounded.is_some() { Some(measure(spec, &optimum.design, optimum.slip)?) } else { None };
    Ok(Build {
        rounded: rounded.is_some(),
        lengths_mm,
        road_wheels: design.road_wheels,
        sprocket_teeth: design.sprocket_teeth,
        support_rollers: design.support_rollers,
        reliability,
        optimum_reliability,
        design: Some(design),
    })
}

/// The share of [`BUILD_SAMPLES`] fresh terrains (the problem's distribution) on which `design`
/// keeps every limit, at the objective's slip; a limit holds within the solver's tolerance.
fn measure(spec: &OptSpec, design: &Design, slip: f64) -> Result<BuildReliability> {
    let problem = &spec.problem;
    let dists = crate::uncertainty::distributions(problem)?;
    let inputs = crate::uncertainty::inputs(&dists, &problem.file)?;
    let limits: Vec<(Option<f64>, Option<f64>)> =
        spec.constraints.iter().map(|c| crate::tol::with_tolerance((c.lower, c.upper))).collect();
    let seed = spec.settings.seed.wrapping_add(BUILD_SEED_OFFSET);
    let model = |x: &[f64]| {
        let t = problem.terrain.with_values(x);
        evaluate(design, &t, &Operating { slip }, problem.variant)
            .ok()
            .map(|p| spec.constraints.iter().map(|c| c.metric.id.of(&p)).collect::<Vec<f64>>())
    };
    let cfg = crate::gsa::ReliabilityConfig { samples: BUILD_SAMPLES, seed };
    let r = crate::gsa::reliability(&inputs, &limits, model, &cfg, &|_| {})
        .map_err(|e| Error::Runtime(format!("the build line's reliability: {e}")))?;
    let kept = (r.all.p * BUILD_SAMPLES as f64).round() as u64;
    let ci = crate::stats::wilson_interval(kept, BUILD_SAMPLES as u64, 0.95);
    Ok(BuildReliability {
        share: r.all.p,
        low: ci.low,
        high: ci.high,
        samples: BUILD_SAMPLES,
        seed,
        limits: spec
            .constraints
            .iter()
            .zip(&r.constraints)
            .map(|(c, p)| LimitShare {
                metric: c.metric.name,
                lower: c.lower,
                upper: c.upper,
                unit: c.metric.unit,
                share: p.p,
            })
            .collect(),
    })
}

/// A length in millimetres as it is ordered: whole when it is within 0.01 mm of a whole number,
/// else to 0.1 mm.
pub fn mm_text(mm: f64) -> String {
    if (mm - mm.round()).abs() < 0.01 {
        format!("{:.0}", mm.round())
    } else {
        format!("{:.1}", mm)
    }
}
