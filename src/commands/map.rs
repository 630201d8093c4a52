//! `trackopt map`: where a design can go — a go/no-go map over two terrain axes (or one and the
//! weight), and the probability of GO on each terrain unit of a plantation ([`crate::map`]).

use std::path::{Path, PathBuf};

use super::{to_json, Format};
use crate::error::{Error, Result};
pub use crate::gis::MAX_AREA_HA;
use crate::gis::{self, check_units, layer_terrains, read_units_layer, AreaSource, UnitsLayer};
use crate::map::{self, Axis, GoRule, MapCell, MapDesign, Summary, UnitResult};
use crate::map::{GoLimit, GoRuleResult, MapDesignResult, MapLayerResult, MapResult};
use crate::model::{Design, TerrainField};
use crate::plot::png::ImageFormat;
use crate::problem::{read_design_file, Problem};
use crate::table::{num, pct, sig, Csv, Table};

/// Options of `map`.
#[derive(Clone, Debug, Default)]
pub struct MapOptions {
    /// Designs to map (`--design`, each a result.json, a problem or a design); none: the
    /// problem's own design.
    pub designs: Vec<PathBuf>,
    /// `--x` and `--y`: `FIELD` or `FIELD=MIN:MAX:N`.
    pub x: Option<String>,
    pub y: Option<String>,
    pub units: Option<PathBuf>,
    pub samples: Option<usize>,
    pub seed: Option<u64>,
    pub confidence: Option<f64>,
    pub format: Format,
    /// The figure: `.svg` or `.png`.
    pub out: Option<PathBuf>,
    /// Also write the figure as DIR/map.svg.
    pub plots: Option<PathBuf>,
    /// `--unit-field`: the GeoJSON property that names a unit (default `unit`, then the
    /// feature's `id`, then its index).
    pub unit_field: Option<String>,
    /// `--crs EPSG:NNNN`: the CRS of a units CSV's `WKT` column (a CSV names none).
    pub crs: Option<String>,
    /// `--format geojson`: print the GeoJSON output (units from a GeoJSON) instead of `format`.
    pub geojson_stdout: bool,
}

/// What an output path asks for, by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum OutKind {
    Figure,
    GeoJson,
    Page,
}

fn out_kind(path: &Path) -> OutKind {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("geojson") => OutKind::GeoJson,
        Some("html") | Some("htm") => OutKind::Page,
        _ => OutKind::Figure,
    }
}

/// One design's results.
#[derive(Clone, Debug)]
pub struct Layer {
    pub design: MapDesign,
    pub cells: Vec<MapCell>,
    pub units: Vec<UnitResult>,
    pub summary: Summary,
}

/// Everything `map` computed.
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
    /// The units as read (`None` without `--units`).
    pub units_layer: Option<UnitsLayer>,
    /// The terrain fields whose default axis is centred on the problem's terrain override
    /// rather than the preset's distribution mean.
    pub axes_on_override: Vec<&'static str>,
}

/// The checked inputs, before any model run.
struct Inputs {
    designs: Vec<MapDesign>,
    x: Axis,
    y: Axis,
    units: Vec<map::UnitTerrain>,
    units_layer: Option<UnitsLayer>,
    axes_on_override: Vec<&'static str>,
    samples: usize,
    seed: u64,
    confidence: f64,
}

/// A design's label: its file's path, any control character in it escaped (it is printed in the
/// figure and on the terminal).
fn label_of(path: &Path) -> String {
    crate::error::printable(&path.display().to_string()).into_owned()
}

/// The most model evaluations one `map` makes: designs × (cells + units × samples). Issue 35's
/// campaign timed 1,000 units × 1,048,576 samples (1.05·10⁹ evaluations) at 18 minutes, about
/// 1 µs an evaluation: the limit is a run of a few minutes.
pub const MAX_MAP_WORK: f64 = 2e8;

/// Refuses a map whose work, designs × (cells + units × samples) model evaluations, is above
/// [`MAX_MAP_WORK`], naming each factor and the limit (as the solver's budget does).
pub fn check_work(designs: usize, cells: usize, units: usize, samples: usize) -> Result<()> {
    let work = designs as f64 * (cells as f64 + units as f64 * samples as f64);
    if work <= MAX_MAP_WORK {
        return Ok(());
    }
    let knob =
        if units > 0 && (units * samples) > cells { "--samples (or fewer --units rows)" } else { "--x or --y N" };
    Err(Error::Argument(format!(
        "the map would take about {work:.3e} model evaluations ({designs} designs × ({cells} cells + {units} units × \
         --samples {samples})), more than the limit of {MAX_MAP_WORK:.0e}; lower {knob}"
    )))
}

fn inputs(problem: &Problem, opts: &MapOptions) -> Result<Inputs> {
    let mut designs = Vec::new();
    for p in &opts.designs {
        let d = read_design_file(p)?;
        designs.push(MapDesign {
            label: label_of(p),
            slip: d.slip.unwrap_or(problem.operating.slip),
            design: d.design,
        });
    }
    if designs.is_empty() {
        designs.push(MapDesign {
            label: "the problem's design".into(),
            slip: problem.operating.slip,
            design: problem.design.with_sprocket_resolved(),
        });
    }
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
    let spec =
        |flag: &str, given: &Option<String>, default: &str| map::parse_axis(flag, given.as_deref().unwrap_or(default));
    let xs = spec("--x", &opts.x, TerrainField::MatStiffnessKnM3.name())?;
    let ys = spec("--y", &opts.y, TerrainField::PeatStiffnessKnM3.name())?;
    let d0: Design = designs[0].design;
    let x = map::axis("--x", &xs, &axis_dists, &d0)?;
    let y = map::axis("--y", &ys, &axis_dists, &d0)?;
    axes_on_override
        .retain(|n| (xs.range.is_none() && xs.field.name() == *n) || (ys.range.is_none() && ys.field.name() == *n));
    map::check_grid(&x, &y)?;
    let samples = opts.samples.unwrap_or(map::DEFAULT_SAMPLES);
    if !(1..=map::MAX_SAMPLES).contains(&samples) {
        return Err(Error::Argument(format!(
            "--samples {samples} is outside the allowed range [1, {}]",
            map::MAX_SAMPLES
        )));
    }
    let confidence = map::check_confidence(opts.confidence.unwrap_or(map::DEFAULT_CONFIDENCE))?;
    let units_layer = match &opts.units {
        None => None,
        Some(path) => {
            let layer = read_units_layer(path, opts.unit_field.as_deref(), opts.crs.as_deref())?;
            check_units(&layer.specs, path)?;
            Some(layer)
        }
    };
    if units_layer.is_none() && (opts.unit_field.is_some() || opts.crs.is_some()) {
        return Err(Error::Argument("--unit-field and --crs describe a --units file; give one".into()));
    }
    let units = match &units_layer {
        None => Vec::new(),
        Some(l) => layer_terrains(l, problem, &dists)?,
    };
    let wants_geojson = opts.geojson_stdout || opts.out.as_deref().is_some_and(|o| out_kind(o) == OutKind::GeoJson);
    if wants_geojson && units_layer.as_ref().is_none_or(|l| l.geojson.is_none()) {
        return Err(Error::Argument(
            "a GeoJSON output (--out FILE.geojson, --format geojson) is the --units GeoJSON with P(GO) added: give --units FILE.geojson"
                .into(),
        ));
    }
    if opts.out.as_deref().is_some_and(|o| out_kind(o) == OutKind::Page) && units_layer.is_none() {
        return Err(Error::Argument("the map page (--out FILE.html) draws terrain units: give --units".into()));
    }
    check_work(designs.len(), x.values.len() * y.values.len(), units.len(), samples)?;
    // Every target checked before the work: a link or a device in the way is refused now.
    if let Some(dir) = &opts.plots {
        crate::io::check_target(dir, crate::io::TargetKind::Folder)?;
    }
    for out in [&opts.out, &opts.plots.as_ref().map(|d| d.join("map.svg"))].into_iter().flatten() {
        if out_kind(out) == OutKind::Figure {
            ImageFormat::of(out)?;
        }
        crate::io::check_target(out, crate::io::TargetKind::File)?;
    }
    Ok(Inputs {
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

/// Computes the map (every input checked first).
pub fn compute(problem: &Problem, opts: &MapOptions) -> Result<MapData> {
    compute_stopping(problem, opts, &crate::control::Stop::default())
}

fn compute_stopping(problem: &Problem, opts: &MapOptions, stop: &crate::control::Stop) -> Result<MapData> {
    let inp = inputs(problem, opts)?;
    let rule = GoRule::of(problem)?;
    let u = if inp.units.is_empty() { Vec::new() } else { map::common_uniforms(inp.samples, inp.seed)? };
    let layers = inp
        .designs
        .into_iter()
        .map(|md| {
            stop.check("the map")?;
            let cells = map::map(&rule, &md, &problem.terrain, problem.variant, &inp.x, &inp.y);
            stop.check("the map's grid")?;
            let units = map::units(&rule, &md, problem.variant, &inp.units, &u);
            stop.check("the map's terrain units")?;
            let summary = map::summary(&cells, &units, inp.confidence, &inp.x, &inp.y);
            Ok(Layer { design: md, cells, units, summary })
        })
        .collect::<Result<_>>()?;
    Ok(MapData {
        name: problem.name.clone(),
        model: problem.variant.name(),
        rule,
        terrain: problem.terrain,
        terrain_name: problem.preset.as_ref().map_or("as given".to_string(), |p| format!("preset {}", p.name)),
        x: inp.x,
        y: inp.y,
        layers,
        samples: inp.samples,
        seed: inp.seed,
        confidence: inp.confidence,
        units_layer: inp.units_layer,
        axes_on_override: inp.axes_on_override,
    })
}

/// Runs `map`: the output in the chosen format, and the data (for the figure).
pub fn run(problem: &Problem, opts: &MapOptions) -> Result<(String, MapData)> {
    run_controlled(problem, opts, &crate::progress::Quiet)
}

/// [`run`], stopped when `control` asks or at `solver.time_limit_s` ([`crate::control`]): between
/// the map's stages (each design's cells, its units).
pub fn run_controlled(
    problem: &Problem,
    opts: &MapOptions,
    control: &dyn crate::control::Control,
) -> Result<(String, MapData)> {
    let limit = crate::control::problem_time_limit(problem)?;
    let data = crate::control::watched(control, limit, |stop| compute_stopping(problem, opts, stop))?;
    if opts.geojson_stdout {
        return Ok((geojson(&data), data));
    }
    let out = match opts.format {
        Format::Text => text(&data),
        Format::Json => json(&data),
        Format::Csv => csv(&data),
    };
    Ok((out, data))
}

/// Draws the figure to `--out` and `--plots DIR/map.svg`, and says where it went.
pub fn figures(data: &MapData, opts: &MapOptions) -> Option<Result<String>> {
    let targets: Vec<PathBuf> = opts.out.iter().cloned().chain(opts.plots.iter().map(|d| d.join("map.svg"))).collect();
    if targets.is_empty() {
        return None;
    }
    Some((|| {
        let mut note = String::new();
        if let Some(dir) = &opts.plots {
            crate::io::create_folder(dir)?;
        }
        for t in targets {
            let n = match out_kind(&t) {
                OutKind::Figure => draw(data, &t)?,
                OutKind::GeoJson => {
                    crate::io::write_atomic(&t, &geojson(data))?;
                    format!(
                        "wrote {} (GeoJSON, {} features with p_go{})\n",
                        t.display(),
                        data.layers[0].units.len(),
                        if data.layers.len() > 1 { " per design: suffixes _1, _2, …" } else { "" }
                    )
                }
                OutKind::Page => {
                    crate::io::write_atomic(&t, &page(data))?;
                    format!("wrote {} (map page, {} units)\n", t.display(), data.layers[0].units.len())
                }
            };
            note.push_str(&n);
        }
        Ok(note)
    })())
}

/// Draws the figure to one file: an SVG, or a PNG for a `.png` name.
pub fn draw(data: &MapData, path: &Path) -> Result<String> {
    let fig = crate::plot::map::MapFigure {
        problem: &data.name,
        rule: &data.rule,
        x: &data.x,
        y: &data.y,
        terrain: &data.terrain,
        terrain_name: &data.terrain_name,
        layers: data
            .layers
            .iter()
            .map(|l| crate::plot::map::DesignLayer { design: &l.design, cells: &l.cells, units: &l.units })
            .collect(),
        confidence: data.confidence,
        samples: data.samples,
        seed: data.seed,
    };
    ImageFormat::of(path)?;
    Ok(crate::plot::map::draw(&fig)?.write(path)?.describe())
}

// ---------------------------------------------------------------------------
// Output

fn layer_json(l: &Layer) -> MapLayerResult {
    MapLayerResult {
        design: MapDesignResult { label: l.design.label.clone(), slip: l.design.slip, design: l.design.design },
        cells: l.cells.clone(),
        units: l.units.clone(),
        summary: l.summary.clone(),
    }
}

/// The map's result ([`MapResult`]: its JSON).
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
        first: layer_json(&d.layers[0]),
        x: d.x.clone(),
        y: d.y.clone(),
        samples: d.samples,
        seed: d.seed,
        compared: d.layers[1..].iter().map(layer_json).collect(),
    }
}

/// The JSON output.
pub fn json(d: &MapData) -> String {
    to_json(&result(d))
}

/// The map page ([`crate::report::map_page`]).
pub fn page(d: &MapData) -> String {
    use crate::report::map_page::{MapPage, PageLayer, PageUnits};
    crate::report::map_page::page(&MapPage {
        name: &d.name,
        rule: &d.rule,
        samples: d.samples,
        seed: d.seed,
        confidence: d.confidence,
        layers: d
            .layers
            .iter()
            .map(|l| PageLayer { design: &l.design, units: &l.units, summary: &l.summary })
            .collect(),
        units_layer: d.units_layer.as_ref().map(|u| PageUnits {
            path: &u.path,
            geojson: u.geojson.is_some(),
            count: u.specs.len(),
            shapes: &u.shapes,
            area_sources: &u.area_sources,
            crs: u.crs.as_ref(),
        }),
    })
}

/// The GeoJSON output ([`gis::geojson_output`]): the units' GeoJSON with P(GO) on each feature.
/// Call only with GeoJSON units ([`compute`] refuses a GeoJSON output without them).
pub fn geojson(d: &MapData) -> String {
    let g = d.units_layer.as_ref().and_then(|l| l.geojson.as_ref()).expect("GeoJSON units, checked in compute");
    let mut layer = g.clone();
    layer.units = d.units_layer.as_ref().expect("units").specs.clone();
    let results: Vec<&[UnitResult]> = d.layers.iter().map(|l| l.units.as_slice()).collect();
    gis::geojson_output(&layer, &results)
}

/// The CSV output: one row per cell, or per unit when there are units.
pub fn csv(d: &MapData) -> String {
    if d.layers[0].units.is_empty() {
        let mut c = Csv::new(&[
            "design",
            d.x.field.name(),
            d.y.field.name(),
            "go",
            "broken",
            "max_sinkage_m",
            "drawbar_pull_kn",
            "tractive_efficiency",
            "ground_pressure_kpa",
        ]);
        for l in &d.layers {
            for cell in &l.cells {
                let m =
                    |f: fn(&map::CellMetrics) -> f64| cell.metrics.as_ref().map_or(String::new(), |m| f(m).to_string());
                c.row([
                    l.design.label.clone(),
                    cell.x.to_string(),
                    cell.y.to_string(),
                    cell.go.to_string(),
                    cell.broken.join(";"),
                    m(|m| m.max_sinkage_m),
                    m(|m| m.drawbar_pull_kn),
                    m(|m| m.tractive_efficiency),
                    m(|m| m.ground_pressure_kpa),
                ]);
            }
        }
        c.finish()
    } else {
        // The units file's other columns (a CSV's `fid`, `WKT`, …) follow, as read.
        let specs: &[map::UnitSpec] = d.units_layer.as_ref().map_or(&[], |l| l.specs.as_slice());
        let extra: Vec<String> = specs.first().map_or(Vec::new(), |s| s.extra.iter().map(|(c, _)| c.clone()).collect());
        let mut header: Vec<String> = [
            "design",
            "unit",
            "area_ha",
            "area_source",
            "go_at_mean",
            "p_go",
            "p_go_se",
            "p_go_low",
            "p_go_high",
            "most_broken",
            "most_broken_share",
        ]
        .map(String::from)
        .to_vec();
        header.extend(extra.iter().cloned());
        let mut c = Csv::new(&header);
        for l in &d.layers {
            for (k, u) in l.units.iter().enumerate() {
                let mut row = vec![
                    l.design.label.clone(),
                    u.unit.clone(),
                    u.area_ha.map_or(String::new(), |a| a.to_string()),
                    d.units_layer.as_ref().map_or(String::new(), |ul| ul.area_sources[k].label()),
                    u.go_at_mean.to_string(),
                    u.p_go.to_string(),
                    u.p_go_se.to_string(),
                    u.p_go_low.to_string(),
                    u.p_go_high.to_string(),
                    u.most_broken.unwrap_or("").to_string(),
                    u.most_broken_share.to_string(),
                ];
                row.extend(specs.get(k).map_or(Vec::new(), |s| s.extra.iter().map(|(_, v)| v.clone()).collect()));
                c.row(row);
            }
        }
        c.finish()
    }
}

/// The line of the text report on the units file: its kind, CRS and where the areas came from.
fn units_source(ul: &UnitsLayer) -> String {
    let kind = if ul.geojson.is_some() { "GeoJSON" } else { "CSV" };
    let with_shapes = ul.shapes.iter().filter(|s| s.is_some()).count();
    let mut sources: Vec<String> = ul.area_sources.iter().map(AreaSource::label).collect();
    sources.sort();
    sources.dedup();
    format!(
        "Units: {} ({kind}, {} units, {with_shapes} with polygons{}); areas: {}.\n\n",
        ul.path.display(),
        ul.specs.len(),
        ul.crs.as_ref().map_or(String::new(), |c| format!(", CRS {}", c.label())),
        sources.join(", ")
    )
}

/// The text report.
pub fn text(d: &MapData) -> String {
    let (x, y) = (&d.x, &d.y);
    let range = |a: &Axis| {
        format!(
            "`{}` {} to {} ({} values)",
            a.field.name(),
            sig(a.values[0], 4),
            sig(*a.values.last().expect("two values"), 4),
            a.values.len()
        )
    };
    let mut out = format!("# trackopt map: {}\n\n", d.name);
    out.push_str(&format!(
        "GO means: {}{}. Map: {} × {}; every other input from the problem's terrain and the design.\n\n",
        d.rule.describe(),
        if d.rule.default_limit {
            " (the problem has no terrain-dependent limit: the paper's 0.1 m sinkage)"
        } else {
            ""
        },
        range(x),
        range(y)
    ));
    if !d.axes_on_override.is_empty() {
        let names: Vec<String> = d.axes_on_override.iter().map(|n| format!("`{n}`")).collect();
        out.push_str(&format!(
            "The default axis of {} is centred on the problem's terrain value, which overrides its preset's \
             (± 3 SD of the preset's distribution).\n\n",
            names.join(" and ")
        ));
    }
    if let Some(ul) = &d.units_layer {
        out.push_str(&units_source(ul));
    }
    for l in &d.layers {
        let s = &l.summary;
        let go = l.cells.iter().filter(|c| c.go).count();
        out.push_str(&format!("## {} (slip {})\n\n", l.design.label, sig(l.design.slip, 4)));
        out.push_str(&format!("- GO on {} of the map ({go} of {} cells)\n", pct(s.go_share, 1), l.cells.len()));
        for r in &s.reach {
            match (r.lowest_go, r.highest_go) {
                (Some(a), Some(b)) if r.field == "weight_kn" => out.push_str(&format!(
                    "- along `weight_kn`: GO from {} to {} (the heaviest still GO)\n",
                    sig(a, 4),
                    sig(b, 4)
                )),
                (Some(a), Some(b)) => out.push_str(&format!(
                    "- along `{}`: GO from {} (the lowest value still GO) to {}\n",
                    r.field,
                    sig(a, 4),
                    sig(b, 4)
                )),
                _ => out.push_str(&format!("- along `{}`: no cell is GO\n", r.field)),
            }
        }
        let mut counts: Vec<(&str, usize)> =
            d.rule.names.iter().map(|n| (*n, l.cells.iter().filter(|c| c.broken.contains(n)).count())).collect();
        counts.retain(|c| c.1 > 0);
        if !counts.is_empty() {
            let parts: Vec<String> = counts.iter().map(|(n, c)| format!("`{n}` {c}")).collect();
            out.push_str(&format!("- NO-GO cells by the rule they break: {}\n", parts.join(", ")));
        }
        out.push('\n');
        if !l.units.is_empty() {
            let mut t = Table::new(&[
                "unit",
                "area, ha",
                "GO at mean",
                "P(GO)",
                "95 % interval",
                "broken most often (share of draws)",
            ]);
            for u in &l.units {
                t.row([
                    u.unit.clone(),
                    u.area_ha.map_or("-".into(), num),
                    if u.go_at_mean { "GO".to_string() } else { format!("NO-GO ({})", u.broken_at_mean.join(", ")) },
                    format!("{:.4}", u.p_go),
                    format!("{:.4}–{:.4}", u.p_go_low, u.p_go_high),
                    u.most_broken.map_or("-".into(), |m| format!("`{m}` ({})", pct(u.most_broken_share, 1))),
                ]);
            }
            out.push_str(&t.render());
            out.push('\n');
            let weighted =
                if l.units.iter().any(|u| u.area_ha.is_some()) { "area-weighted" } else { "units weighted equally" };
            out.push_str(&format!(
                "- P(GO) ≥ {} on {} of the plantation ({weighted}); confidently (the 95 % interval's lower bound ≥ \
                 {}) on {}; mean P(GO) {:.4}\n",
                d.confidence,
                pct(s.area_go_share.unwrap_or(0.0), 1),
                d.confidence,
                pct(s.area_go_share_low.unwrap_or(0.0), 1),
                s.area_mean_p_go.unwrap_or(0.0)
            ));
            out.push_str(&format!(
                "- {} draws per unit (seed {}), the same random numbers for every unit and design\n\n",
                d.samples, d.seed
            ));
        }
    }
    out
}
