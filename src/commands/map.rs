//! `trackopt map`: where a design can go — a go/no-go map over two terrain axes (or one and the
//! weight), and the probability of GO on each terrain unit of a plantation ([`crate::map`]).

use std::path::{Path, PathBuf};

use super::{to_json, Format};
use crate::error::{Error, Result};
pub use crate::gis::MAX_AREA_HA;
use crate::gis::{self, AreaSource, UnitsLayer};
use crate::map::{self, Axis, AxisSpec, MapDesign, MapResult, UnitResult};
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

pub use crate::mapping::{check_work, Layer, MapData, MAX_MAP_WORK};

/// A design's label: its file's path, any control character in it escaped (it is printed in the
/// figure and on the terminal).
fn label_of(path: &Path) -> String {
    crate::error::printable(&path.display().to_string()).into_owned()
}

/// The library's options of the command line's: the `--design` files read, the axes parsed.
fn settings(problem: &Problem, opts: &MapOptions) -> Result<crate::mapping::MapOptions> {
    let mut designs = Vec::new();
    for p in &opts.designs {
        let d = read_design_file(p)?;
        designs.push(MapDesign { label: label_of(p), slip: d.slip.unwrap_or(problem.operating.slip), design: d.design });
    }
    let axis = |name: &str, given: &Option<String>| given.as_deref().map(|t| AxisSpec::parse(name, t)).transpose();
    Ok(crate::mapping::MapOptions {
        designs,
        x: axis("x", &opts.x)?,
        y: axis("y", &opts.y)?,
        units: opts.units.clone(),
        unit_field: opts.unit_field.clone(),
        crs: opts.crs.clone(),
        samples: opts.samples,
        seed: opts.seed,
        confidence: opts.confidence,
    })
}

/// The library's plan of the map, and the command line's own checks before any model run: the
/// outputs that need GeoJSON units or units at all, and every target path.
fn plan(problem: &Problem, opts: &MapOptions) -> Result<crate::mapping::Plan> {
    let plan = crate::mapping::plan(problem, &settings(problem, opts)?)?;
    let units_layer = &plan.units_layer;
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
    Ok(plan)
}

/// Computes the map (every input checked first).
pub fn compute(problem: &Problem, opts: &MapOptions) -> Result<MapData> {
    compute_stopping(problem, opts, &crate::control::Stop::default())
}

fn compute_stopping(problem: &Problem, opts: &MapOptions, stop: &crate::control::Stop) -> Result<MapData> {
    plan(problem, opts)?.run(stop)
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

/// The map's result ([`MapResult`]: its JSON).
pub fn result(d: &MapData) -> MapResult {
    crate::mapping::result(d)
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
