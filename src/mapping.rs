//! A whole map run, as [`crate::api::map`] and `trackopt map` make it: the inputs checked into
//! a [`Plan`] before any model run (the designs, the two axes, the terrain units read from their
//! file, the draws), then the grid and each unit's P(GO) for every design ([`MapData`]), and the
//! map's typed, versioned result ([`result`], [`MapResult`]). The model of a cell and of a unit
//! is [`crate::map`]'s; the units' file is read by [`crate::gis`].

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::gis::{check_units, layer_terrains, read_units_layer, UnitsLayer};
use crate::map::{self, Axis, AxisSpec, GoRule, MapCell, MapDesign, MapField, Summary, UnitResult};
use crate::map::{GoLimit, GoRuleResult, MapDesignResult, MapLayerResult, MapResult};
use crate::model::TerrainField;
use crate::problem::Problem;

/// Options of a map ([`crate::api::map`]): what to map and over what. Every field has a default
/// (`MapOptions::default()`): the problem's own design, `mat_stiffness_kn_m3` against
/// `peat_stiffness_kn_m3` on their default ranges, no terrain units.
#[derive(Clone, Debug, Default)]
pub struct MapOptions {
    /// The designs to map, each with its label and slip; none: the problem's own design at the
    /// problem's slip.
    pub designs: Vec<MapDesign>,
    /// The grid's first axis; `None`: `mat_stiffness_kn_m3` on its default range.
    pub x: Option<AxisSpec>,
    /// The grid's second axis; `None`: `peat_stiffness_kn_m3` on its default range.
    pub y: Option<AxisSpec>,
    /// The terrain units, a GeoJSON or CSV file (docs/gis.md); none: the grid alone.
    pub units: Option<PathBuf>,
    /// The GeoJSON property that names a unit (default `unit`, then the feature's `id`, then its
    /// index).
    pub unit_field: Option<String>,
    /// `EPSG:NNNN`, the CRS of a units CSV's `WKT` column (a CSV names none).
    pub crs: Option<String>,
    /// Draws per unit, in [1, [`map::MAX_SAMPLES`]] (default [`map::DEFAULT_SAMPLES`]).
    pub samples: Option<usize>,
    /// Seed of the draws (default [`map::DEFAULT_SEED`]).
    pub seed: Option<u64>,
    /// The P(GO) a unit needs to count as reliably GO, in (0, 1] (default
    /// [`map::DEFAULT_CONFIDENCE`]).
    pub confidence: Option<f64>,
}

/// One design's results.
#[derive(Clone, Debug)]
pub struct Layer {
    pub design: MapDesign,
    pub cells: Vec<MapCell>,
    pub units: Vec<UnitResult>,
    pub summary: Summary,
}

/// Everything a map computed.
#[derive(Clone, Debug)]
pub struct MapData {
    pub name: String,
    pub model: &'static str,
    pub rule: GoRule,
    pub terrain: crate::model::Terrain,
    /// The problem's terrain preset, or "as given".
    pub terrain_name: String,
    pub x: Axis,
    pub y: Axis,
    pub layers: Vec<Layer>,
    pub samples: usize,
    pub seed: u64,
    pub confidence: f64,
    /// The units as read (`None` without units).
    pub units_layer: Option<UnitsLayer>,
    /// The terrain fields whose default axis is centred on the problem's terrain override
    /// rather than the preset's distribution mean.
    pub axes_on_override: Vec<&'static str>,
}

/// A map's checked inputs, before any model run ([`plan`]); [`Plan::run`] computes it.
#[derive(Clone, Debug)]
pub struct Plan {
    problem: Problem,
    rule: GoRule,
    pub designs: Vec<MapDesign>,
    pub x: Axis,
    pub y: Axis,
    units: Vec<map::UnitTerrain>,
    /// The units as read from [`MapOptions::units`].
    pub units_layer: Option<UnitsLayer>,
    axes_on_override: Vec<&'static str>,
    pub samples: usize,
    pub seed: u64,
    pub confidence: f64,
}

/// The most model evaluations one map makes: designs × (cells + units × samples). Issue 35's
/// campaign timed 1,000 units × 1,048,576 samples (1.05·10⁹ evaluations) at 18 minutes, about
/// 1 µs an evaluation: the limit is a run of a few minutes.
pub const MAX_MAP_WORK: f64 = 2e8;

/// Refuses a map whose work, designs × (cells + units × samples) model evaluations, is above
/// [`MAX_MAP_WORK`], naming each factor, the limit and the parameter to lower (`samples`, or the
/// cells of `x` and `y`), as the solver's budget does.
pub fn check_work(designs: usize, cells: usize, units: usize, samples: usize) -> Result<()> {
    let work = designs as f64 * (cells as f64 + units as f64 * samples as f64);
    if work <= MAX_MAP_WORK {
        return Ok(());
    }
    let what = format!(
        "the map would take about {work:.3e} model evaluations ({designs} designs × ({cells} cells + {units} units × \
         {samples} samples)), more than the limit of {MAX_MAP_WORK:.0e}"
    );
    if units > 0 && units.saturating_mul(samples) > cells {
        Err(Error::parameter("samples", samples, format!("{what}; lower it (or map fewer units)")))
    } else {
        Err(Error::parameter("x", format!("× `y`: {cells} cells"), format!("{what}; lower the N of `x` or `y`")))
    }
}

/// Checks every input of a map of `problem` (the axes, the draws, the units' file and their
/// terrains, the work) before any model run. An error names the option ([`Error::Parameter`]:
/// `x`, `y`, `samples`, `confidence`, `unit_field`, `crs`), or the units' file, row or feature.
pub fn plan(problem: &Problem, opts: &MapOptions) -> Result<Plan> {
    let rule = GoRule::of(problem)?;
    let designs = if opts.designs.is_empty() {
        vec![MapDesign {
            label: "the problem's design".into(),
            slip: problem.operating.slip,
            design: problem.design.with_sprocket_resolved(),
        }]
    } else {
        for (k, d) in opts.designs.iter().enumerate() {
            if (crate::model::Operating { slip: d.slip }).check().is_err() {
                return Err(Error::parameter(format!("designs[{k}].slip"), d.slip, "is outside the allowed range (0, 1)"));
            }
            d.design.check().map_err(|e| Error::parameter(format!("designs[{k}].design"), &d.label, e.to_string()))?;
        }
        opts.designs.iter().map(|d| MapDesign { design: d.design.with_sprocket_resolved(), ..d.clone() }).collect()
    };
    let dists = crate::uncertainty::distributions(problem)?;
    // The default axes follow the problem's terrain: a field the problem sets apart from its
    // preset (and whose distribution mean the file does not give) is centred on that value.
    let mut axis_dists = dists.clone();
    let mut axes_on_override = Vec::new();
    if let Some(preset) = &problem.preset {
        let given_means: Vec<String> = problem
            .raw
            .sensitivity
            .as_ref()
            .and_then(|s| s.distributions.as_ref())
            .map(|d| d.iter().filter(|(_, o)| o.mean.is_some()).map(|(n, _)| n.clone()).collect())
            .unwrap_or_default();
        for f in TerrainField::ALL {
            let v = problem.terrain.get(f);
            if v != preset.terrain.get(f) && !given_means.iter().any(|n| n == f.name()) {
                axis_dists[f.index()].mean = v;
                axes_on_override.push(f.name());
            }
        }
    }
    let xs = opts.x.unwrap_or(AxisSpec::field(MapField::Terrain(TerrainField::MatStiffnessKnM3)));
    let ys = opts.y.unwrap_or(AxisSpec::field(MapField::Terrain(TerrainField::PeatStiffnessKnM3)));
    let d0 = designs[0].design;
    let x = map::axis("x", &xs, &axis_dists, &d0)?;
    let y = map::axis("y", &ys, &axis_dists, &d0)?;
    axes_on_override
        .retain(|n| (xs.range.is_none() && xs.field.name() == *n) || (ys.range.is_none() && ys.field.name() == *n));
    map::check_grid(&x, &y)?;
    let samples = map::check_samples(opts.samples.unwrap_or(map::DEFAULT_SAMPLES))?;
    let confidence = map::check_confidence(opts.confidence.unwrap_or(map::DEFAULT_CONFIDENCE))?;
    let units_layer = match &opts.units {
        None => {
            let described = [("unit_field", &opts.unit_field), ("crs", &opts.crs)];
            if let Some((name, Some(v))) = described.into_iter().find(|(_, v)| v.is_some()) {
                return Err(Error::parameter(name, format!("`{v}`"), "describes a `units` file; give one"));
            }
            None
        }
        Some(path) => {
            let layer = read_units_layer(path, opts.unit_field.as_deref(), opts.crs.as_deref())?;
            check_units(&layer.specs, path)?;
            Some(layer)
        }
    };
    let units = match &units_layer {
        None => Vec::new(),
        Some(l) => layer_terrains(l, problem, &dists)?,
    };
    check_work(designs.len(), x.values.len() * y.values.len(), units.len(), samples)?;
    Ok(Plan {
        problem: problem.clone(),
        rule,
        designs,
        x,
        y,
        units,
        units_layer,
        axes_on_override,
        samples,
        seed: opts.seed.unwrap_or(map::DEFAULT_SEED),
        confidence,
    })
}

impl Plan {
    /// Computes the map: each design's grid and units, stopped between these stages when `stop`
    /// asks ([`crate::control`]).
    pub fn run(self, stop: &crate::control::Stop) -> Result<MapData> {
        let problem = &self.problem;
        let u = if self.units.is_empty() { Vec::new() } else { map::common_uniforms(self.samples, self.seed)? };
        let layers = self
            .designs
            .into_iter()
            .map(|md| {
                stop.check("the map")?;
                let cells = map::map(&self.rule, &md, &problem.terrain, problem.variant, &self.x, &self.y);
                stop.check("the map's grid")?;
                let units = map::units(&self.rule, &md, problem.variant, &self.units, &u);
                stop.check("the map's terrain units")?;
                let summary = map::summary(&cells, &units, self.confidence, &self.x, &self.y);
                Ok(Layer { design: md, cells, units, summary })
            })
            .collect::<Result<_>>()?;
        Ok(MapData {
            name: problem.name.clone(),
            model: problem.variant.name(),
            rule: self.rule,
            terrain: problem.terrain,
            terrain_name: problem.preset.as_ref().map_or("as given".to_string(), |p| format!("preset {}", p.name)),
            x: self.x,
            y: self.y,
            layers,
            samples: self.samples,
            seed: self.seed,
            confidence: self.confidence,
            units_layer: self.units_layer,
            axes_on_override: self.axes_on_override,
        })
    }
}

fn layer_result(l: &Layer) -> MapLayerResult {
    MapLayerResult {
        design: MapDesignResult { label: l.design.label.clone(), slip: l.design.slip, design: l.design.design },
        cells: l.cells.clone(),
        units: l.units.clone(),
        summary: l.summary.clone(),
    }
}

/// The map's result ([`MapResult`]: the JSON of `trackopt map --format json`).
pub fn result(d: &MapData) -> MapResult {
    MapResult {
        schema_version: crate::version::SchemaVersion::CURRENT,
        name: d.name.clone(),
        model: d.model,
        go_rule: GoRuleResult {
            description: d.rule.describe().replace('`', ""),
            limits: d
                .rule
                .limits
                .iter()
                .map(|l| GoLimit { metric: l.metric.name, min: l.lower, max: l.upper })
                .collect(),
            default_limit: d.rule.default_limit,
            rules: d.rule.names.clone(),
        },
        first: layer_result(&d.layers[0]),
        x: d.x.clone(),
        y: d.y.clone(),
        samples: d.samples,
        seed: d.seed,
        compared: d.layers[1..].iter().map(layer_result).collect(),
    }
}
