//! Go/no-go mobility maps: where a design can go, over a grid of terrains and as the probability
//! of going on each terrain unit of a plantation (docs/MODEL.md §5, "Go/no-go maps").
//!
//! # What "go" means
//!
//! A terrain is GO for a design when, at the design's slip (a `result.json`'s objective slip, else
//! the problem's `operating.slip`, as `eval` uses):
//!
//! 1. every terrain-dependent limit of the problem holds (within the solver's feasibility
//!    tolerance): the constrained metrics that move with the terrain, found by the same
//!    perturbation test as the `reliability` section ([`crate::opt::reliability::terrain_dependence`]);
//!    a problem without such a limit (or without an objective to build the optimisation problem
//!    from) uses `max_sinkage_m` ≤ 0.1 m, the paper's limit;
//! 2. the drawbar pull is not negative (`drawbar_pull_kn` ≥ 0, within the same feasibility
//!    tolerance as the limits, [`crate::tol::within_limits`]);
//! 3. the model does not refuse the design there: a buried idler or sprocket (`buried_idler`,
//!    `buried_sprocket`), a trim steeper than the track allows (`trim_too_steep`) or a thrust that
//!    lifts the track (`thrust_lifts_track`) is NO-GO, named so.
//!
//! Limits that do not depend on the terrain (geometry, mean pressure, wheel fit) are the design's
//! own and are not judged here. Each NO-GO terrain names every rule it breaks.
//!
//! # Terrain units
//!
//! Each unit has a mean terrain (its CSV values over the problem's terrain) and standard
//! deviations (its `FIELD_sd` columns over the problem's terrain distributions,
//! [`crate::uncertainty::distributions`]); its six parameters are independent truncated normals
//! with the distributions' physical bounds, as in `sensitivity`. The uniforms behind the draws are
//! common to every unit and design (one seeded set of `samples` × 6, [`common_uniforms`]): unit A
//! and unit B, design 1 and design 2 are compared on the same random numbers. P(GO) is the share
//! of draws that are GO, with standard error √(p(1 − p)/N). The truncated normals are inverted
//! with Wichura's AS 241 quantile ([`crate::stats::normal_inv_cdf_as241`]), equal to the
//! `sensitivity` sampler's within about 1e-13 relative and faster (no evaluation of Φ).

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{excerpt, Error, Result};
use crate::model::{evaluate_unchecked, metric, Design, MetricInfo, ModelError, Range, Terrain, TerrainField, Variant};
use crate::opt::spec::OptSpec;
use crate::problem::Problem;
use crate::tol::within_limits;
use crate::uncertainty::{TerrainDist, PHYSICAL};

/// Cells along an axis by default.
pub const DEFAULT_CELLS: usize = 41;
/// The largest map, in cells (x × y).
pub const MAX_CELLS: usize = 1_000_000;
/// Draws per terrain unit by default.
pub const DEFAULT_SAMPLES: usize = 4096;
/// The most draws per unit.
pub const MAX_SAMPLES: usize = 1 << 20;
/// The most terrain units in a file.
pub const MAX_UNITS: usize = 100_000;
/// Seed of the draws by default.
pub const DEFAULT_SEED: u64 = 1;
/// The P(GO) a unit needs to count as reliably GO, by default.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;
/// The limit of a problem without a terrain-dependent one: the paper's 100 mm sinkage.
pub const DEFAULT_MAX_SINKAGE_M: f64 = 0.1;
/// The level of P(GO)'s interval.
pub const P_GO_LEVEL: f64 = 0.95;
/// Random stream of the common uniforms (the other analyses use streams 0–11).
const STREAM: u64 = 22;

// ---------------------------------------------------------------------------
// Axes

/// What an axis of the map varies: a terrain field or the vehicle's weight.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapField {
    /// A numeric terrain field.
    Terrain(TerrainField),
    Weight,
}

impl MapField {
    /// The field of a name: a [`TerrainField`]'s or `weight_kn`.
    pub fn parse(name: &str) -> Option<MapField> {
        if name == "weight_kn" {
            return Some(MapField::Weight);
        }
        TerrainField::by_name(name).map(MapField::Terrain)
    }

    pub fn name(self) -> &'static str {
        match self {
            MapField::Terrain(f) => f.name(),
            MapField::Weight => "weight_kn",
        }
    }

    /// The model's accepted range of the field.
    pub fn range(self) -> Range {
        match self {
            MapField::Terrain(f) => f.range(),
            MapField::Weight => Design::field("weight_kn").expect("a design field").range,
        }
    }

    fn set(self, d: &mut Design, t: &mut Terrain, v: f64) {
        match self {
            MapField::Terrain(f) => *t.get_mut(f) = v,
            MapField::Weight => d.weight_kn = v,
        }
    }

    /// The field's value in a design and terrain.
    pub fn get(self, d: &Design, t: &Terrain) -> f64 {
        match self {
            MapField::Terrain(f) => t.get(f),
            MapField::Weight => d.weight_kn,
        }
    }
}

/// Every name an axis accepts.
pub fn field_names() -> Vec<&'static str> {
    let mut v: Vec<&'static str> = TerrainField::ALL.map(TerrainField::name).to_vec();
    v.push("weight_kn");
    v
}

/// One axis of the map: its field and its values (evenly spaced, ends included).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Axis {
    pub field: MapField,
    pub values: Vec<f64>,
}

impl Serialize for MapField {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

crate::model::names::by_name!(MapField, "map axis field", MapField::parse, field_names());

/// An axis of the map as a caller gives it: a field, and its range (`MIN`, `MAX`, `N` cells; N
/// ≥ 2, both ends in the field's accepted range) or `None` for the default one: the problem's
/// terrain distribution mean ± 3 SD clipped to the accepted range (for `weight_kn`, 0.5 to 1.5
/// times the design's weight), 41 cells. Its text form, the command line's, is `FIELD` or
/// `FIELD=MIN:MAX:N` ([`AxisSpec::parse`], and `Display`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisSpec {
    pub field: MapField,
    pub range: Option<(f64, f64, usize)>,
}

impl AxisSpec {
    /// The field alone, on its default range.
    pub fn field(field: MapField) -> AxisSpec {
        AxisSpec { field, range: None }
    }

    /// Parses `FIELD` or `FIELD=MIN:MAX:N`, the axis given for the parameter `parameter` (`x`,
    /// `y`); an error is an [`Error::Parameter`] naming it.
    pub fn parse(parameter: &str, text: &str) -> Result<AxisSpec> {
        let bad = |allowed: String| Error::parameter(parameter, format!("`{}`", excerpt(text)), allowed);
        let (name, range) = match text.split_once('=') {
            None => (text.trim(), None),
            Some((n, r)) => (n.trim(), Some(r)),
        };
        let field = MapField::parse(name).ok_or_else(|| {
            bad(format!("unknown field `{}`; valid: {}", excerpt(name), field_names().join(", ")))
        })?;
        let Some(r) = range else { return Ok(AxisSpec { field, range: None }) };
        let parts: Vec<&str> = r.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected FIELD=MIN:MAX:N".into()));
        }
        let num = |s: &str, what: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{what} `{}` of {name} is not a finite number", excerpt(s))))
        };
        let (lo, hi) = (num(parts[0], "MIN")?, num(parts[1], "MAX")?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("N `{}` of {name} is not a whole number of cells", excerpt(parts[2]))))?;
        Ok(AxisSpec { field, range: Some((lo, hi, n)) })
    }
}

impl std::fmt::Display for AxisSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.range {
            None => write!(f, "{}", self.field.name()),
            Some((lo, hi, n)) => write!(f, "{}={lo}:{hi}:{n}", self.field.name()),
        }
    }
}

/// The finite ends of a range, an open end moved to the physical truncation of the field (the
/// values `sensitivity` draws between).
fn closed_ends(field: MapField) -> (f64, f64) {
    let r = field.range();
    match field {
        MapField::Terrain(f) => {
            let phys = PHYSICAL[f.index()];
            (if r.lo_open { phys.0 } else { r.lo }, if r.hi_open { phys.1 } else { r.hi })
        }
        MapField::Weight => (r.lo, r.hi),
    }
}

/// The axis of a spec given for the parameter `parameter` (`x`, `y`): its own range (checked:
/// MIN < MAX, N ≥ 2, both ends in the field's accepted range), or by default the problem's
/// terrain distribution mean ± 3 SD clipped to the accepted range (for `weight_kn`: 0.5 to 1.5
/// times the design's weight), [`DEFAULT_CELLS`] cells. An error names the parameter.
pub fn axis(parameter: &str, spec: &AxisSpec, dists: &[TerrainDist], design: &Design) -> Result<Axis> {
    let f = spec.field;
    let bad = |allowed: String| Error::parameter(parameter, format!("`{spec}`"), allowed);
    let (lo, hi, n) = match spec.range {
        Some((lo, hi, n)) => {
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(bad(format!("MIN = {lo} must be below MAX = {hi} ({})", f.name())));
            }
            if n < 2 {
                return Err(bad(format!("N = {n} must be at least 2 ({})", f.name())));
            }
            if n > MAX_CELLS {
                return Err(bad(format!("N = {n} is above the largest map of {MAX_CELLS} cells")));
            }
            for (what, v) in [("MIN", lo), ("MAX", hi)] {
                if !f.range().contains(v) {
                    return Err(bad(format!("{what} {} = {v} is outside the allowed range {}", f.name(), f.range())));
                }
            }
            (lo, hi, n)
        }
        None => {
            let (a, b) = closed_ends(f);
            let (lo, hi) = match f {
                MapField::Terrain(f) => {
                    let d = &dists[f.index()];
                    ((d.mean - 3.0 * d.sd).max(a), (d.mean + 3.0 * d.sd).min(b))
                }
                MapField::Weight => ((0.5 * design.weight_kn).max(a), (1.5 * design.weight_kn).min(b)),
            };
            if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
                return Err(bad(format!(
                    "{} has no spread in the problem's terrain distribution (SD 0); give {}=MIN:MAX:N",
                    f.name(),
                    f.name()
                )));
            }
            (lo, hi, DEFAULT_CELLS)
        }
    };
    let values = (0..n).map(|k| if k + 1 == n { hi } else { lo + (hi - lo) * k as f64 / (n - 1) as f64 }).collect();
    Ok(Axis { field: f, values })
}

/// Checks that a map of these axes (the parameters `x` and `y`) has at most [`MAX_CELLS`] cells
/// and two distinct fields.
pub fn check_grid(x: &Axis, y: &Axis) -> Result<()> {
    if x.field == y.field {
        return Err(Error::parameter(
            "y",
            format!("`{}`", y.field.name()),
            "is the field of `x` too; give two different fields",
        ));
    }
    let cells = x.values.len().saturating_mul(y.values.len());
    if cells > MAX_CELLS {
        return Err(Error::parameter(
            "y",
            format!("`{}` of {} cells", y.field.name(), y.values.len()),
            format!(
                "`x` × `y` = {} × {} = {cells} cells is above the largest map of {MAX_CELLS} cells",
                x.values.len(),
                y.values.len()
            ),
        ));
    }
    Ok(())
}

/// Checks the parameter `samples`, the draws per terrain unit: in [1, [`MAX_SAMPLES`]].
pub fn check_samples(samples: usize) -> Result<usize> {
    if (1..=MAX_SAMPLES).contains(&samples) {
        Ok(samples)
    } else {
        Err(Error::parameter("samples", samples, format!("is outside the allowed range [1, {MAX_SAMPLES}]")))
    }
}

// ---------------------------------------------------------------------------
// The rule

/// One terrain-dependent limit of the GO rule.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    pub metric: &'static MetricInfo,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

/// What GO means for a problem (module documentation): its limits, and the names of every rule a
/// terrain can break, in the order of the bits of a verdict.
#[derive(Clone, Debug)]
pub struct GoRule {
    pub limits: Vec<Limit>,
    /// True when the problem has no terrain-dependent limit and `max_sinkage_m` ≤ 0.1 m is used.
    pub default_limit: bool,
    /// Every rule's name: the limits' metrics, then [`REFUSALS`] and `drawbar_pull_kn` (once).
    pub names: Vec<&'static str>,
    /// Bit of each limit in `names`.
    limit_bits: Vec<u32>,
    dp_bit: u32,
}

/// The model's refusals that make a terrain NO-GO, by name.
pub const REFUSALS: [&str; 5] = ["buried_idler", "buried_sprocket", "trim_too_steep", "thrust_lifts_track", "refused"];

impl GoRule {
    /// A rule of these limits (the drawbar-pull rule and the refusals added).
    pub fn new(limits: Vec<Limit>, default_limit: bool) -> GoRule {
        let mut names: Vec<&'static str> = Vec::new();
        let bit = |names: &mut Vec<&'static str>, n: &'static str| -> u32 {
            match names.iter().position(|m| *m == n) {
                Some(i) => i as u32,
                None => {
                    names.push(n);
                    (names.len() - 1) as u32
                }
            }
        };
        let limit_bits = limits.iter().map(|l| bit(&mut names, l.metric.name)).collect();
        let dp_bit = bit(&mut names, "drawbar_pull_kn");
        for r in REFUSALS {
            bit(&mut names, r);
        }
        GoRule { limits, default_limit, names, limit_bits, dp_bit }
    }

    /// The rule of a problem (module documentation).
    pub fn of(problem: &Problem) -> Result<GoRule> {
        let has_limits = problem.raw.constraints.as_ref().is_some_and(|c| !c.is_empty());
        if problem.raw.objective.is_some() && has_limits {
            let spec = OptSpec::from_problem(problem.clone())?;
            let dep = crate::opt::reliability::terrain_dependence(&spec);
            return Ok(GoRule::of_spec(&spec, &dep));
        }
        Ok(GoRule::of_spec_limits(Vec::new()))
    }

    /// The rule of an optimisation problem whose terrain-dependent limits are flagged by
    /// `dependent` ([`crate::opt::reliability::terrain_dependence`], one flag per constraint).
    pub fn of_spec(spec: &OptSpec, dependent: &[bool]) -> GoRule {
        let limits = spec
            .constraints
            .iter()
            .zip(dependent)
            .filter(|(_, d)| **d)
            .map(|(c, _)| Limit { metric: c.metric, lower: c.lower, upper: c.upper })
            .collect();
        GoRule::of_spec_limits(limits)
    }

    /// The rule of these terrain-dependent limits; none: `max_sinkage_m` ≤ 0.1 m.
    fn of_spec_limits(limits: Vec<Limit>) -> GoRule {
        if !limits.is_empty() {
            return GoRule::new(limits, false);
        }
        let m = metric("max_sinkage_m").expect("a metric");
        GoRule::new(vec![Limit { metric: m, lower: None, upper: Some(DEFAULT_MAX_SINKAGE_M) }], true)
    }

    /// The names of the rules in a verdict's bits.
    pub fn broken(&self, bits: u32) -> Vec<&'static str> {
        self.names.iter().enumerate().filter(|(k, _)| bits & (1 << k) != 0).map(|(_, n)| *n).collect()
    }

    fn refusal_bit(&self, e: &ModelError) -> u32 {
        let name = match e {
            ModelError::Buried { wheel, .. } | ModelError::SunkPastAxle { wheel, .. } => {
                if *wheel == "idler" {
                    "buried_idler"
                } else {
                    "buried_sprocket"
                }
            }
            ModelError::TrimTooSteep { .. } => "trim_too_steep",
            ModelError::ThrustLiftsTrack { .. } => "thrust_lifts_track",
            _ => "refused",
        };
        self.names.iter().position(|n| *n == name).unwrap_or(self.names.len() - 1) as u32
    }

    /// The verdict on one terrain for a checked design: the bits of the rules it breaks (0: GO),
    /// and the model's performance when it evaluates.
    pub fn verdict(
        &self,
        d: &Design,
        t: &Terrain,
        slip: f64,
        variant: Variant,
    ) -> (u32, Option<crate::model::Performance>) {
        if let Err(e) = t.check() {
            return (1 << self.refusal_bit(&e), None);
        }
        match evaluate_unchecked(d, t, slip, variant) {
            Err(e) => (1 << self.refusal_bit(&e), None),
            Ok(p) => {
                let mut bits = 0u32;
                for (l, &b) in self.limits.iter().zip(&self.limit_bits) {
                    if Self::breaks(l, (l.metric.get)(&p)) {
                        bits |= 1 << b;
                    }
                }
                if self.breaks_drawbar_pull(p.drawbar_pull_kn) {
                    bits |= 1 << self.dp_bit;
                }
                (bits, Some(p))
            }
        }
    }

    /// Whether a metric's value breaks a limit of the rule (NaN breaks it), as [`GoRule::verdict`]
    /// judges it (and [`crate::raster`]'s fast path).
    pub fn breaks(l: &Limit, v: f64) -> bool {
        v.is_nan() || !within_limits(v, l.lower, l.upper)
    }

    /// Whether a drawbar pull breaks the rule's `drawbar_pull_kn` > 0 (within the limits'
    /// tolerance), as [`GoRule::verdict`] judges it (and [`crate::raster`]'s fast path).
    pub fn breaks_drawbar_pull(&self, dp_kn: f64) -> bool {
        // The same feasibility tolerance as the limits ([`crate::tol`]): a pull of 0 within it is
        // GO, as the solver judges a zero limit.
        dp_kn.is_nan() || !within_limits(dp_kn, Some(0.0), None)
    }

    /// A description of the rule, for reports: "max_sinkage_m ≤ 0.1, drawbar_pull_kn > 0, no burial".
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> = self
            .limits
            .iter()
            .map(|l| match (l.lower, l.upper) {
                (Some(a), Some(b)) => format!("{a} ≤ `{}` ≤ {b}", l.metric.name),
                (Some(a), None) => format!("`{}` ≥ {a}", l.metric.name),
                (None, Some(b)) => format!("`{}` ≤ {b}", l.metric.name),
                (None, None) => format!("`{}`", l.metric.name),
            })
            .collect();
        parts.push("`drawbar_pull_kn` ≥ 0".into());
        parts.push("the model does not refuse the design (no buried idler or sprocket)".into());
        parts.join(", ")
    }
}

// ---------------------------------------------------------------------------
// The map

/// A design on the map: what it is called, the design and its slip.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct MapDesign {
    pub label: String,
    pub slip: f64,
    pub design: Design,
}

/// The four metrics a cell reports.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct CellMetrics {
    pub max_sinkage_m: f64,
    pub drawbar_pull_kn: f64,
    pub tractive_efficiency: f64,
    pub ground_pressure_kpa: f64,
}

impl CellMetrics {
    fn of(p: &crate::model::Performance) -> CellMetrics {
        CellMetrics {
            max_sinkage_m: p.max_sinkage_m,
            drawbar_pull_kn: p.drawbar_pull_kn,
            tractive_efficiency: p.tractive_efficiency,
            ground_pressure_kpa: p.ground_pressure_kpa,
        }
    }
}

/// One cell of the map.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct MapCell {
    pub x: f64,
    pub y: f64,
    pub go: bool,
    /// The rules the terrain breaks (empty when GO).
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub broken: Vec<crate::version::Name>,
    /// `None` when the model refuses the design there.
    pub metrics: Option<CellMetrics>,
}

/// The map of one design: cells in rows of constant y (x fastest), from the lowest y up.
pub fn map(rule: &GoRule, md: &MapDesign, terrain: &Terrain, variant: Variant, x: &Axis, y: &Axis) -> Vec<MapCell> {
    let nx = x.values.len();
    (0..nx * y.values.len())
        .into_par_iter()
        .map(|k| {
            let (xv, yv) = (x.values[k % nx], y.values[k / nx]);
            let (mut d, mut t) = (md.design, *terrain);
            x.field.set(&mut d, &mut t, xv);
            y.field.set(&mut d, &mut t, yv);
            let (bits, p) = match d.check() {
                // Only a weight axis changes the design; its values are in the accepted range, so
                // this is a refusal such as a lift-off, named as one.
                Err(e) => (1 << rule.refusal_bit(&e), None),
                Ok(()) => rule.verdict(&d, &t, md.slip, variant),
            };
            MapCell { x: xv, y: yv, go: bits == 0, broken: rule.broken(bits), metrics: p.as_ref().map(CellMetrics::of) }
        })
        .collect()
}

/// How far GO reaches along an axis: the lowest and highest value of its field with a GO cell.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Reach {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub field: crate::version::Name,
    pub lowest_go: Option<f64>,
    pub highest_go: Option<f64>,
}

/// The reach of GO along each axis of a map.
pub fn reach(cells: &[MapCell], x: &Axis, y: &Axis) -> [Reach; 2] {
    let of = |f: &dyn Fn(&MapCell) -> f64, field: MapField| {
        let go: Vec<f64> = cells.iter().filter(|c| c.go).map(f).collect();
        Reach {
            field: field.name(),
            lowest_go: go.iter().copied().reduce(f64::min),
            highest_go: go.iter().copied().reduce(f64::max),
        }
    };
    [of(&|c| c.x, x.field), of(&|c| c.y, y.field)]
}

mod result;
mod units;
pub use result::*;
pub use units::*;

// ---------------------------------------------------------------------------
// Summary

/// The summary of one design's map and units.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Summary {
    /// Share of the map's cells that are GO.
    pub go_share: f64,
    /// Area-weighted share of the units with P(GO) ≥ `confidence` (units weigh equally without
    /// `area_ha`); `None` without units.
    pub area_go_share: Option<f64>,
    /// The same share with each unit's P(GO) at its interval's lower bound (`p_go_low`): the
    /// area confidently GO.
    pub area_go_share_low: Option<f64>,
    pub confidence: f64,
    /// Area-weighted mean P(GO); `None` without units.
    pub area_mean_p_go: Option<f64>,
    /// How far GO reaches along each axis.
    pub reach: [Reach; 2],
}

/// The plantation's shares of a design's units ([`Summary`]'s fields of the same names).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct UnitShares {
    pub area_go_share: Option<f64>,
    pub area_go_share_low: Option<f64>,
    pub area_mean_p_go: Option<f64>,
}

/// The area-weighted shares of units with P(GO) (and its interval's lower bound) ≥ `confidence`,
/// and the area-weighted mean P(GO); units without `area_ha` weigh 1; all `None` without units.
pub fn unit_shares(units: &[UnitResult], confidence: f64) -> UnitShares {
    if units.is_empty() {
        return UnitShares { area_go_share: None, area_go_share_low: None, area_mean_p_go: None };
    }
    let w = |u: &UnitResult| u.area_ha.unwrap_or(1.0);
    let total: f64 = units.iter().map(w).sum();
    let ok: f64 = units.iter().filter(|u| u.p_go >= confidence).map(w).sum();
    let low: f64 = units.iter().filter(|u| u.p_go_low >= confidence).map(w).sum();
    let mean: f64 = units.iter().map(|u| w(u) * u.p_go).sum();
    UnitShares {
        area_go_share: Some(ok / total),
        area_go_share_low: Some(low / total),
        area_mean_p_go: Some(mean / total),
    }
}

/// The summary of a map and its units.
pub fn summary(cells: &[MapCell], units: &[UnitResult], confidence: f64, x: &Axis, y: &Axis) -> Summary {
    let go = cells.iter().filter(|c| c.go).count();
    let UnitShares { area_go_share, area_go_share_low, area_mean_p_go } = unit_shares(units, confidence);
    Summary {
        go_share: if cells.is_empty() { 0.0 } else { go as f64 / cells.len() as f64 },
        area_go_share,
        area_go_share_low,
        confidence,
        area_mean_p_go,
        reach: reach(cells, x, y),
    }
}

/// Checks the parameter `confidence`: a probability in (0, 1].
pub fn check_confidence(c: f64) -> Result<f64> {
    if c.is_finite() && c > 0.0 && c <= 1.0 {
        Ok(c)
    } else {
        Err(Error::parameter("confidence", c, "is outside the allowed range (0, 1]"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::preset;
    use std::path::Path;

    fn rule() -> GoRule {
        GoRule::new(vec![Limit { metric: metric("max_sinkage_m").unwrap(), lower: None, upper: Some(0.1) }], true)
    }

    #[test]
    fn axes_parse_and_refuse() {
        let a = AxisSpec::parse("x", "mat_stiffness_kn_m3=0:60:4").unwrap();
        assert_eq!(
            a,
            AxisSpec { field: MapField::Terrain(TerrainField::MatStiffnessKnM3), range: Some((0.0, 60.0, 4)) }
        );
        let t = preset("sepang-undrained-design").unwrap();
        let dists = crate::uncertainty::default_distributions(&t.terrain, Some(&t));
        let ax = axis("x", &a, &dists, &Design::table6()).unwrap();
        assert_eq!(ax.values, vec![0.0, 20.0, 40.0, 60.0]);
        // Default: mean ± 3 SD, clipped at the accepted range's 0 (27.07 − 3 × 13.47 < 0).
        let d = axis("x", &AxisSpec::parse("x", "mat_stiffness_kn_m3").unwrap(), &dists, &Design::table6()).unwrap();
        assert_eq!(d.values.len(), DEFAULT_CELLS);
        assert_eq!(d.values[0], 0.0);
        assert!((d.values[40] - (27.07 + 3.0 * 13.47)).abs() < 1e-12);
        for (text, needle) in [
            ("nope=0:1:3", "unknown field `nope`"),
            ("cohesion_kpa=2:1:3", "MIN = 2 must be below MAX = 1"),
            ("cohesion_kpa=0:1:1", "N = 1 must be at least 2"),
            ("cohesion_kpa=0:300:3", "MAX cohesion_kpa = 300 is outside the allowed range [0, 200]"),
            ("cohesion_kpa=0:1", "expected FIELD=MIN:MAX:N"),
            ("cohesion_kpa=a:1:3", "MIN `a`"),
        ] {
            let e = AxisSpec::parse("y", text).and_then(|s| axis("y", &s, &dists, &Design::table6())).unwrap_err();
            assert!(e.to_string().starts_with(&format!("y = `{text}`: ")) && e.to_string().contains(needle), "{text}: {e}");
            assert!(matches!(&e, Error::Parameter { parameter, .. } if parameter == "y"), "{e:?}");
            assert_eq!(e.exit_code(), 2);
        }
        let big = Axis { field: MapField::Terrain(TerrainField::BulkDensityKnM3), values: vec![0.0; 1001] };
        let other = Axis { field: MapField::Terrain(TerrainField::CohesionKpa), values: vec![0.0; 1000] };
        assert!(check_grid(&big, &other).unwrap_err().to_string().contains("1001000 cells"));
        assert!(check_grid(&other, &other).is_err());
        assert_eq!(check_samples(0).unwrap_err().to_string(), "samples = 0: is outside the allowed range [1, 1048576]");
        assert_eq!(check_samples(MAX_SAMPLES).unwrap(), MAX_SAMPLES);
    }

    #[test]
    fn verdict_by_hand_on_table6() {
        // Table 6 on the design terrain: sinkage 0.1405 m (README) breaks the 0.1 m limit, the
        // drawbar pull is positive.
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let r = rule();
        let (bits, p) = r.verdict(&Design::table6(), &t, 0.1, Variant::Default);
        let p = p.unwrap();
        assert!((p.max_sinkage_m - 0.1405).abs() < 5e-5, "{}", p.max_sinkage_m);
        assert_eq!(r.broken(bits), vec!["max_sinkage_m"]);
        // Drained means: stiffer peat, the sinkage holds.
        let d = preset("sepang-drained").unwrap().terrain;
        let (bits, _) = r.verdict(&Design::table6(), &d, 0.1, Variant::Default);
        assert_eq!(bits, 0);
        // Soft enough to bury the idler: named as such.
        let mut soft = t;
        soft.mat_stiffness_kn_m3 = 0.0;
        soft.peat_stiffness_kn_m3 = 20.0;
        let (bits, p) = r.verdict(&Design::table6(), &soft, 0.1, Variant::Default);
        assert!(p.is_none());
        assert!(r.broken(bits)[0].starts_with("buried_"), "{:?}", r.broken(bits));
    }

    #[test]
    fn units_file_errors_name_row_and_column() {
        let f = Path::new("u.csv");
        let ok =
            parse_units("# c\nunit,area_ha,mat_stiffness_kn_m3,mat_stiffness_kn_m3_sd\nA,2,30,\nB,3,,4\n", f).unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!((ok[0].line, ok[0].mean[4], ok[1].sd[4], ok[1].area_ha), (3, Some(30.0), Some(4.0), Some(3.0)));
        for (text, needle) in [
            ("name,area_ha\nA,1\n", "column unit: missing column `unit`"),
            ("unit,area_ha\nA,0\n", "row 2, column area_ha: area_ha = 0 must be above 0"),
            ("unit,area_ha\nA,\n", "row 2, column area_ha: empty cell"),
            (
                "unit,cohesion_kpa_sd\nA,-1\n",
                "row 2, column cohesion_kpa_sd: cohesion_kpa_sd = -1 must not be negative",
            ),
            ("unit,cohesion_kpa\nA,x\n", "row 2, column cohesion_kpa: `x` is not a finite number"),
            ("unit,cohesion_kpa\nA,1\nA,2\n", "row 3, column unit: unit `A` is also on row 2"),
            (
                "unit,cohesoin_kpa\nA,1\n",
                "column cohesoin_kpa: unknown column `cohesoin_kpa`: did you mean `cohesion_kpa`?",
            ),
            ("unit,fid,fid\n1,2,3\n", "column fid: column `fid` given twice"),
            ("unit,friction_angle_deg\nA,60\n", "outside the allowed range [0, 60)"),
            ("unit\n", "no terrain units"),
        ] {
            let e = parse_units(text, f).unwrap_err();
            assert!(e.to_string().contains(needle), "{text:?}: {e}");
            assert_eq!(e.exit_code(), 2);
        }
    }

    #[test]
    fn common_uniforms_are_seeded_and_open() {
        let a = common_uniforms(100, 7).unwrap();
        assert_eq!(a, common_uniforms(100, 7).unwrap());
        assert_ne!(a, common_uniforms(100, 8).unwrap());
        assert!(a.iter().flatten().all(|u| *u > 0.0 && *u < 1.0));
        assert!(common_uniforms(0, 1).is_err());
    }

    #[test]
    fn a_unit_without_spread_is_its_mean() {
        let t = preset("sepang-drained").unwrap().terrain;
        let dists = crate::uncertainty::default_distributions(&t, None);
        let spec = UnitSpec {
            unit: "A".into(),
            area_ha: None,
            mean: [None; 6],
            sd: [Some(0.0); 6],
            line: 2,
            extra: Vec::new(),
        };
        let uts = unit_terrains(&[spec], &t, &dists, Path::new("u.csv")).unwrap();
        let md = MapDesign { label: "t6".into(), slip: 0.1, design: Design::table6() };
        let u = common_uniforms(64, 1).unwrap();
        let r = unit_result(&rule(), &md, Variant::Default, &uts[0], &u);
        assert!(r.go_at_mean);
        assert_eq!((r.p_go, r.p_go_se, r.most_broken), (1.0, 0.0, None));
        // Never a zero-width interval at 1: 64 of 64 GO leaves about 5.7 % below.
        assert_eq!(r.p_go_high, 1.0);
        assert!(r.p_go_low < 0.95 && r.p_go_low > 0.9, "{}", r.p_go_low);
    }
}
