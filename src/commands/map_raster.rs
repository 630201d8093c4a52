//! `trackopt map --raster FIELD=FILE.tif … --out P.tif`: P(GO) of a design on every cell of
//! terrain rasters ([`crate::raster`]), written as a Float32 GeoTIFF on the same grid and CRS
//! ([`crate::geotiff`]).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{excerpt, Error, Result};
use crate::geotiff::{self, Grid, Raster};
use crate::map::{self, GoRule};
use crate::model::TerrainField;
use crate::problem::{read_design_file, Problem};
use crate::progress::Progress;
use crate::raster::{self, CellFields, CellModel};
use crate::table::{pct, sig};

/// The nodata value of the P(GO) raster.
pub const NODATA: f32 = -9999.0;

/// Options of `map --raster`.
#[derive(Clone, Debug, Default)]
pub struct RasterOptions {
    /// The design (`--design`: a result.json, a problem or a design); `None`: the problem's own.
    pub design: Option<PathBuf>,
    /// `--raster FIELD=FILE` and `--raster FIELD_sd=FILE`.
    pub rasters: Vec<String>,
    /// `--band N` of every raster (from 1); `None`: each raster's only band.
    pub band: Option<u32>,
    /// The P(GO) GeoTIFF.
    pub out: PathBuf,
    pub samples: Option<usize>,
    pub seed: Option<u64>,
    pub confidence: Option<f64>,
    pub format: Format,
}

/// One `--raster` argument.
#[derive(Clone, Debug, PartialEq)]
pub struct RasterSpec {
    pub field: TerrainField,
    /// True for `FIELD_sd`.
    pub is_sd: bool,
    pub path: PathBuf,
}

impl RasterSpec {
    /// The name of what it sets: `FIELD` or `FIELD_sd`.
    pub fn name(&self) -> String {
        if self.is_sd {
            format!("{}_sd", self.field)
        } else {
            self.field.to_string()
        }
    }
}

/// Parses `FIELD=FILE` or `FIELD_sd=FILE`; errors name `--raster` and list the valid names.
pub fn parse_raster(text: &str) -> Result<RasterSpec> {
    let Some((name, path)) = text.split_once('=') else {
        return Err(Error::Argument(format!("--raster: expected FIELD=FILE.tif, got `{}`", excerpt(text))));
    };
    let name = name.trim();
    let Some((field, is_sd)) = TerrainField::by_column(name) else {
        return Err(Error::Argument(format!(
            "--raster: unknown field `{}`; valid: {}",
            excerpt(name),
            TerrainField::column_names().join(", ")
        )));
    };
    if path.is_empty() {
        return Err(Error::Argument(format!("--raster {name}=: no file given")));
    }
    Ok(RasterSpec { field, is_sd, path: PathBuf::from(path) })
}

/// Whether a path names a GeoTIFF output (`.tif` or `.tiff`, any case).
pub fn is_tiff(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
}

/// What `map --raster` computed.
#[derive(Clone, Debug)]
pub struct RasterMap {
    pub name: String,
    pub rule: GoRule,
    pub design_label: String,
    pub slip: f64,
    pub grid: Grid,
    pub inputs: Vec<(RasterSpec, &'static str)>,
    /// P(GO) of each cell, row by row from the top (NaN: nodata).
    pub p_go: Vec<f64>,
    pub samples: usize,
    pub seed: u64,
    pub confidence: f64,
}

/// The raster's cells summarised (in [`RasterResult`]).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RasterSummary {
    pub cells: usize,
    pub nodata_cells: usize,
    pub mean_p_go: Option<f64>,
    /// Share of the cells with data whose P(GO) ≥ confidence.
    pub go_share: Option<f64>,
    /// Share whose Wilson 95 % lower bound ≥ confidence.
    pub confident_go_share: Option<f64>,
}

impl RasterMap {
    fn summary(&self) -> RasterSummary {
        let data: Vec<f64> = self.p_go.iter().copied().filter(|p| !p.is_nan()).collect();
        let n = data.len();
        let share = |f: &dyn Fn(f64) -> bool| (n > 0).then(|| data.iter().filter(|p| f(**p)).count() as f64 / n as f64);
        let samples = self.samples as u64;
        let low = |p: f64| {
            let go = (p * samples as f64).round() as u64;
            crate::stats::wilson_interval(go, samples, 0.95).low
        };
        RasterSummary {
            cells: self.p_go.len(),
            nodata_cells: self.p_go.len() - n,
            mean_p_go: (n > 0).then(|| data.iter().sum::<f64>() / n as f64),
            go_share: share(&|p| p >= self.confidence),
            confident_go_share: share(&|p| low(p) >= self.confidence),
        }
    }
}

/// Reads and checks every input (the output path first), computes P(GO) of every cell and
/// writes the GeoTIFF. Errors name the file: a raster that is not a GeoTIFF, a grid that differs
/// from the first raster's, a value outside its field's range (with its row and column).
pub fn compute(problem: &Problem, opts: &RasterOptions, progress: &dyn Progress) -> Result<RasterMap> {
    if !is_tiff(&opts.out) {
        return Err(Error::Argument(format!(
            "--out {}: with --raster the output is a GeoTIFF (.tif or .tiff)",
            opts.out.display()
        )));
    }
    crate::io::check_target(&opts.out, crate::io::TargetKind::File)?;
    let specs = opts.rasters.iter().map(|r| parse_raster(r)).collect::<Result<Vec<_>>>()?;
    for (k, s) in specs.iter().enumerate() {
        if let Some(first) = specs[..k].iter().find(|o| o.field == s.field && o.is_sd == s.is_sd) {
            return Err(Error::Argument(format!(
                "--raster {} is given twice ({} and {})",
                s.name(),
                first.path.display(),
                s.path.display()
            )));
        }
    }
    if specs.is_empty() {
        return Err(Error::Argument("--raster: give at least one FIELD=FILE.tif".into()));
    }
    let (design_label, slip, design) = match &opts.design {
        Some(p) => {
            let d = read_design_file(p)?;
            d.design.check().map_err(|e| Error::model(p, e))?;
            (p.display().to_string(), d.slip.unwrap_or(problem.operating.slip), d.design)
        }
        None => ("the problem's design".to_string(), problem.operating.slip, problem.design.with_sprocket_resolved()),
    };
    let samples = map::check_samples(opts.samples.unwrap_or(map::DEFAULT_SAMPLES))?;
    let confidence = map::check_confidence(opts.confidence.unwrap_or(map::DEFAULT_CONFIDENCE))?;
    let seed = opts.seed.unwrap_or(map::DEFAULT_SEED);
    let dists = crate::uncertainty::distributions(problem)?;
    let rule = GoRule::of(problem)?;

    let mut rasters: Vec<Raster> = Vec::with_capacity(specs.len());
    for s in &specs {
        let r = geotiff::read(&s.path, opts.band)?;
        if let Some(first) = rasters.first() {
            if let Some(diff) = first.grid.difference(&r.grid) {
                return Err(Error::Input {
                    file: s.path.clone(),
                    field: String::new(),
                    message: format!(
                        "its grid differs from that of {} (the first --raster): {diff}; every raster must share \
                         one grid (size, transform and CRS)",
                        specs[0].path.display()
                    ),
                });
            }
        }
        let w = r.grid.width as usize;
        if let Some((i, m)) =
            r.values.iter().enumerate().find_map(|(i, &v)| raster::check_value(s.field, s.is_sd, v).map(|m| (i, m)))
        {
            return Err(Error::Input {
                file: s.path.clone(),
                field: s.name(),
                message: format!(
                    "row {}, column {} (from 0): {m}{}",
                    i / w,
                    i % w,
                    if r.nodata.is_none() { " (the file has no GDAL_NODATA value)" } else { "" }
                ),
            });
        }
        rasters.push(r);
    }
    let grid = rasters[0].grid.clone();
    let mut fields = CellFields::default();
    for (s, r) in specs.iter().zip(&rasters) {
        let slot = if s.is_sd { &mut fields.sd[s.field.index()] } else { &mut fields.mean[s.field.index()] };
        *slot = Some(&r.values);
    }
    let model = CellModel {
        rule: &rule,
        design: &design,
        slip,
        variant: problem.variant,
        terrain: &problem.terrain,
        dists: &dists,
    };
    let indices: Vec<u64> = (0..grid.cells() as u64).collect();
    let limit = crate::control::problem_time_limit(problem)?;
    let p_go = crate::control::watched(progress, limit, |stop| {
        raster::p_go_cells(&model, &fields, samples, seed, &indices, progress, stop)
    })?;
    let inputs = specs.into_iter().zip(rasters.iter().map(|r| r.sample_type)).collect();
    let out = RasterMap {
        name: problem.name.clone(),
        rule,
        design_label,
        slip,
        grid,
        inputs,
        p_go,
        samples,
        seed,
        confidence,
    };
    let values: Vec<f32> = out.p_go.iter().map(|&p| p as f32).collect();
    let items = vec![
        ("TRACKOPT_PROBLEM".to_string(), out.name.clone()),
        ("TRACKOPT_DESIGN".to_string(), out.design_label.clone()),
        ("TRACKOPT_GO_RULE".to_string(), out.rule.describe().replace('`', "")),
        ("TRACKOPT_SAMPLES".to_string(), samples.to_string()),
        ("TRACKOPT_SEED".to_string(), seed.to_string()),
    ];
    geotiff::write_f32(
        &opts.out,
        &out.grid,
        &values,
        &geotiff::WriteOptions { nodata: NODATA, band_name: "p_go".into(), items },
    )?;
    Ok(out)
}

/// Runs `map --raster`: the summary in the chosen format (text or JSON); the raster is written
/// to `--out`.
pub fn run(problem: &Problem, opts: &RasterOptions, progress: &dyn Progress) -> Result<String> {
    if opts.format == Format::Csv {
        return Err(Error::Argument(
            "--format csv: with --raster the cells are in the --out GeoTIFF; choose text or json".into(),
        ));
    }
    let m = compute(problem, opts, progress)?;
    Ok(match opts.format {
        Format::Json => json(&m, &opts.out),
        _ => text(&m, &opts.out),
    })
}

/// An input raster of `map --raster`.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RasterInput {
    pub field: String,
    pub file: String,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub sample_type: crate::version::Name,
}

/// `trackopt map --raster … --format json`: the P(GO) raster written, its grid and a summary.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RasterResult {
    /// The version of this JSON ([`crate::version`]).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    pub go_rule: String,
    pub design: String,
    pub slip: f64,
    pub out: String,
    pub width: u32,
    pub height: u32,
    pub transform: [f64; 6],
    pub crs: String,
    pub nodata: f32,
    pub inputs: Vec<RasterInput>,
    pub samples: usize,
    pub seed: u64,
    pub confidence: f64,
    #[serde(flatten)]
    pub summary: RasterSummary,
}

/// The JSON summary.
pub fn json(m: &RasterMap, out: &Path) -> String {
    to_json(&RasterResult {
        schema_version: crate::version::SchemaVersion::CURRENT,
        name: m.name.clone(),
        go_rule: m.rule.describe().replace('`', ""),
        design: m.design_label.clone(),
        slip: m.slip,
        out: out.display().to_string(),
        width: m.grid.width,
        height: m.grid.height,
        transform: m.grid.georef.affine(),
        crs: m.grid.geokeys.describe(),
        nodata: NODATA,
        inputs: m
            .inputs
            .iter()
            .map(|(s, t)| RasterInput { field: s.name(), file: s.path.display().to_string(), sample_type: t })
            .collect(),
        samples: m.samples,
        seed: m.seed,
        confidence: m.confidence,
        summary: m.summary(),
    })
}

/// The text summary.
pub fn text(m: &RasterMap, out: &Path) -> String {
    let s = m.summary();
    let mut t = format!("# trackopt map: {} (rasters)\n\n", m.name);
    t.push_str(&format!(
        "GO means: {}{}.\n\n",
        m.rule.describe(),
        if m.rule.default_limit {
            " (the problem has no terrain-dependent limit: the paper's 0.1 m sinkage)"
        } else {
            ""
        }
    ));
    t.push_str(&format!("- design: {} (slip {})\n", m.design_label, sig(m.slip, 4)));
    t.push_str(&format!("- grid: {}\n", m.grid.describe()));
    for (spec, ty) in &m.inputs {
        t.push_str(&format!("- `{}` from {} ({ty})\n", spec.name(), spec.path.display()));
    }
    t.push_str("- every other field: the problem's terrain value and distribution\n");
    t.push_str(&format!(
        "- P(GO) written to {} (Float32, band 1, nodata {NODATA}): {} cells, {} of them nodata\n",
        out.display(),
        s.cells,
        s.nodata_cells
    ));
    match (s.mean_p_go, s.go_share, s.confident_go_share) {
        (Some(mean), Some(go), Some(sure)) => t.push_str(&format!(
            "- mean P(GO) {mean:.4}; P(GO) ≥ {} on {} of the cells with data, and its 95 % Wilson lower bound \
             on {} (confidently GO)\n",
            m.confidence,
            pct(go, 1),
            pct(sure, 1)
        )),
        _ => t.push_str("- every cell is nodata\n"),
    }
    t.push_str(&format!(
        "- {} draws per cell (seed {}); each cell's draws depend on the seed and its index (row × width + \
         column) alone\n",
        m.samples, m.seed
    ));
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raster_arguments_parse_and_refuse() {
        let s = parse_raster("mat_stiffness_kn_m3_sd=a/b.tif").unwrap();
        assert_eq!(
            (s.field, s.is_sd, s.path.clone()),
            (TerrainField::MatStiffnessKnM3, true, PathBuf::from("a/b.tif"))
        );
        assert_eq!(s.name(), "mat_stiffness_kn_m3_sd");
        for (text, needle) in [
            ("wetness=a.tif", "unknown field `wetness`"),
            ("a.tif", "expected FIELD=FILE.tif"),
            ("cohesion_kpa=", "no file given"),
        ] {
            let e = parse_raster(text).unwrap_err();
            assert!(e.to_string().contains(needle), "{text}: {e}");
            assert_eq!(e.exit_code(), 2);
        }
        assert!(is_tiff(Path::new("x.TIF")) && is_tiff(Path::new("x.tiff")) && !is_tiff(Path::new("x.svg")));
    }
}
