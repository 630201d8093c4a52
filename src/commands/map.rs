//! `trackopt map`: where a design can go — a go/no-go map over two terrain axes (or one and the
//! weight), and the probability of GO on each terrain unit of a plantation ([`crate::map`]).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::map::{self, Axis, GoRule, MapCell, MapDesign, Summary, UnitResult};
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
}

/// The checked inputs, before any model run.
struct Inputs {
    designs: Vec<MapDesign>,
    x: Axis,
    y: Axis,
    units: Vec<map::UnitTerrain>,
    samples: usize,
    seed: u64,
    confidence: f64,
}

/// A design's label: its file's path, any control character in it escaped (it is printed in the
/// figure and on the terminal).
fn label_of(path: &Path) -> String {
    crate::error::printable(&path.display().to_string()).into_owned()
}

/// The largest `area_ha` of a terrain unit: 10⁸ ha (1,000,000 km²), far beyond any estate; it
/// keeps every sum and share of areas finite.
pub const MAX_AREA_HA: f64 = 1e8;

/// The most model evaluations one `map` makes: designs × (cells + units × samples). Issue 35's
/// campaign timed 1,000 units × 1,048,576 samples (1.05·10⁹ evaluations) at 18 minutes, about
/// 1 µs an evaluation: the limit is a run of a few minutes.
pub const MAX_MAP_WORK: f64 = 2e8;

/// Checks what the units reader leaves open: a unit name with a control character (it reaches
/// the figure, an SVG, and the terminal), an `area_ha` above [`MAX_AREA_HA`], and an SD wider
/// than its field's physical range ([`crate::uncertainty::PHYSICAL`]: a larger one says nothing
/// more and only flattens the distribution). Errors name the file, row and column.
pub fn check_units(units: &[map::UnitSpec], file: &Path) -> Result<()> {
    let err = |row: usize, column: String, message: String| Error::Data {
        file: file.to_path_buf(),
        row: Some(row),
        column: Some(column),
        message,
    };
    for u in units {
        if let Some(c) = crate::error::control_char(&u.unit) {
            return Err(err(
                u.line,
                "unit".into(),
                format!(
                    "unit `{}` contains the control character U+{:04X}; names are printed in figures and on the \
                     terminal: remove it",
                    crate::error::excerpt(&u.unit),
                    c as u32
                ),
            ));
        }
        if let Some(a) = u.area_ha.filter(|&a| a > MAX_AREA_HA) {
            return Err(err(
                u.line,
                "area_ha".into(),
                format!("area_ha = {a} is above the largest unit area of {MAX_AREA_HA:e} ha (1,000,000 km²)"),
            ));
        }
        for f in TerrainField::ALL {
            let k = f.index();
            let (lo, hi) = crate::uncertainty::PHYSICAL[k];
            let width = hi - lo;
            if let Some(sd) = u.sd[k].filter(|&sd| sd > width) {
                return Err(err(
                    u.line,
                    format!("{f}_sd"),
                    format!(
                        "{f}_sd = {sd} is above {}, the width of {f}'s physical range [{lo}, {hi}]",
                        crate::table::num(width)
                    ),
                ));
            }
        }
    }
    Ok(())
}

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
    let spec =
        |flag: &str, given: &Option<String>, default: &str| map::parse_axis(flag, given.as_deref().unwrap_or(default));
    let xs = spec("--x", &opts.x, TerrainField::MatStiffnessKnM3.name())?;
    let ys = spec("--y", &opts.y, TerrainField::PeatStiffnessKnM3.name())?;
    let d0: Design = designs[0].design;
    let x = map::axis("--x", &xs, &dists, &d0)?;
    let y = map::axis("--y", &ys, &dists, &d0)?;
    map::check_grid(&x, &y)?;
    let samples = opts.samples.unwrap_or(map::DEFAULT_SAMPLES);
    if !(1..=map::MAX_SAMPLES).contains(&samples) {
        return Err(Error::Argument(format!(
            "--samples {samples} is outside the allowed range [1, {}]",
            map::MAX_SAMPLES
        )));
    }
    let confidence = map::check_confidence(opts.confidence.unwrap_or(map::DEFAULT_CONFIDENCE))?;
    let units = match &opts.units {
        None => Vec::new(),
        Some(path) => {
            let specs = map::read_units(path)?;
            check_units(&specs, path)?;
            map::unit_terrains(&specs, &problem.terrain, &dists, path)?
        }
    };
    check_work(designs.len(), x.values.len() * y.values.len(), units.len(), samples)?;
    // Every target checked before the work: a link or a device in the way is refused now.
    if let Some(dir) = &opts.plots {
        crate::io::check_target(dir, crate::io::TargetKind::Folder)?;
    }
    for out in [&opts.out, &opts.plots.as_ref().map(|d| d.join("map.svg"))].into_iter().flatten() {
        ImageFormat::of(out)?;
        crate::io::check_target(out, crate::io::TargetKind::File)?;
    }
    Ok(Inputs { designs, x, y, units, samples, seed: opts.seed.unwrap_or(map::DEFAULT_SEED), confidence })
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
            note.push_str(&draw(data, &t)?);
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

#[derive(Serialize)]
struct DesignJson<'a> {
    label: &'a str,
    slip: f64,
    #[serde(flatten)]
    design: &'a Design,
}

#[derive(Serialize)]
struct LayerJson<'a> {
    design: DesignJson<'a>,
    cells: &'a [MapCell],
    units: &'a [UnitResult],
    summary: &'a Summary,
}

#[derive(Serialize)]
struct RuleJson {
    /// The limits a GO terrain keeps, as "metric ≤ value" text.
    description: String,
    limits: Vec<LimitJson>,
    /// True when the problem has no terrain-dependent limit and `max_sinkage_m` ≤ 0.1 m is used.
    default_limit: bool,
    /// Every rule a cell can break, by name.
    rules: Vec<&'static str>,
}

#[derive(Serialize)]
struct LimitJson {
    metric: &'static str,
    min: Option<f64>,
    max: Option<f64>,
}

#[derive(Serialize)]
struct MapJson<'a> {
    name: &'a str,
    model: &'static str,
    go_rule: RuleJson,
    #[serde(flatten)]
    first: LayerJson<'a>,
    x: &'a Axis,
    y: &'a Axis,
    samples: usize,
    seed: u64,
    /// The other designs (`--design` given more than once), each as the first.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    compared: Vec<LayerJson<'a>>,
}

fn layer_json(l: &Layer) -> LayerJson<'_> {
    LayerJson {
        design: DesignJson { label: &l.design.label, slip: l.design.slip, design: &l.design.design },
        cells: &l.cells,
        units: &l.units,
        summary: &l.summary,
    }
}

/// The JSON output.
pub fn json(d: &MapData) -> String {
    to_json(&MapJson {
        name: &d.name,
        model: d.model,
        go_rule: RuleJson {
            description: d.rule.describe().replace('`', ""),
            limits: d
                .rule
                .limits
                .iter()
                .map(|l| LimitJson { metric: l.metric.name, min: l.lower, max: l.upper })
                .collect(),
            default_limit: d.rule.default_limit,
            rules: d.rule.names.clone(),
        },
        first: layer_json(&d.layers[0]),
        x: &d.x,
        y: &d.y,
        samples: d.samples,
        seed: d.seed,
        compared: d.layers[1..].iter().map(layer_json).collect(),
    })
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
        let mut c = Csv::new(&[
            "design",
            "unit",
            "area_ha",
            "go_at_mean",
            "p_go",
            "p_go_se",
            "p_go_low",
            "p_go_high",
            "most_broken",
        ]);
        for l in &d.layers {
            for u in &l.units {
                c.row([
                    l.design.label.clone(),
                    u.unit.clone(),
                    u.area_ha.map_or(String::new(), |a| a.to_string()),
                    u.go_at_mean.to_string(),
                    u.p_go.to_string(),
                    u.p_go_se.to_string(),
                    u.p_go_low.to_string(),
                    u.p_go_high.to_string(),
                    u.most_broken.unwrap_or("").to_string(),
                ]);
            }
        }
        c.finish()
    }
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
                    format!("[{:.4}, {:.4}]", u.p_go_low, u.p_go_high),
                    u.most_broken.map_or("-".into(), |m| format!("`{m}` ({})", pct(u.most_broken_share, 1))),
                ]);
            }
            out.push_str(&t.render());
            out.push('\n');
            let weighted =
                if l.units.iter().any(|u| u.area_ha.is_some()) { "area-weighted" } else { "units weighted equally" };
            out.push_str(&format!(
                "- P(GO) ≥ {} on {} of the plantation ({weighted}); mean P(GO) {:.4}\n",
                d.confidence,
                pct(s.area_go_share.unwrap_or(0.0), 1),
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
