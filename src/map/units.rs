//! Terrain units: a units file's rows, each unit's terrain distribution, the common uniforms
//! and P(GO) per unit.

use std::collections::HashMap;
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

use super::*;
use crate::error::{excerpt, Error, Result};
use crate::model::{Terrain, TerrainField, Variant};
use crate::stats::{PreparedTruncatedNormal, TruncatedNormal};
use crate::uncertainty::TerrainDist;

/// One row of a units file.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitSpec {
    pub unit: String,
    pub area_ha: Option<f64>,
    /// The unit's mean of each terrain field, where the file gives it.
    pub mean: [Option<f64>; 6],
    /// Its standard deviation, where the file gives it.
    pub sd: [Option<f64>; 6],
    /// The file line of the row (a GeoJSON feature's 1-based index; a frame's row position, from 0).
    pub line: usize,
    /// The CSV's other columns (`fid`, `WKT`, anything else), as (column, cell), passed through
    /// to the CSV output.
    pub extra: Vec<(String, String)>,
}

/// Reads a units file ([`parse_units`]).
pub fn read_units(path: &Path) -> Result<Vec<UnitSpec>> {
    parse_units(&crate::io::read_text(path)?, path)
}

/// Parses a units CSV: a header with a `unit` column, an optional `area_ha`, any of the six
/// terrain fields and their `FIELD_sd` columns (and `note`/`notes`/`comment` text, ignored); `#`
/// lines are comments. An empty cell takes the problem's value. Errors name the row (the file
/// line) and the column.
pub fn parse_units(text: &str, file: &Path) -> Result<Vec<UnitSpec>> {
    let err = |row: Option<usize>, column: Option<&str>, message: String| Error::Data {
        file: file.to_path_buf(),
        row,
        column: column.map(excerpt),
        message,
    };
    let csv = crate::data::CommentFreeCsv::new(text);
    let file_line = |csv_line: u64| csv.file_line(csv_line);
    let (mut rdr, header) = csv.reader().map_err(|m| err(None, None, m))?;
    if !header.iter().any(|h| h == "unit") {
        return Err(err(
            None,
            Some("unit"),
            format!("missing column `unit` (the name of each terrain unit); columns are: {}", header.join(", ")),
        ));
    }
    #[derive(Clone, Copy)]
    enum Col {
        Unit,
        Value(UnitColumn),
        Text,
        /// Passed through to the output.
        Extra,
    }
    let mut cols = Vec::with_capacity(header.len());
    for h in &header {
        let c = match h.as_str() {
            "unit" => Col::Unit,
            "note" | "notes" | "comment" => Col::Text,
            other => match UnitColumn::of(other) {
                Some(v) => Col::Value(v),
                // One or two letters from a terrain field: a typo, not a column to pass through.
                None => match near_miss(other) {
                    Some(known) => {
                        return Err(err(
                            Some(csv.header_line()),
                            Some(other),
                            format!(
                                "unknown column `{}`: did you mean `{known}`? (other columns are passed through)",
                                excerpt(other)
                            ),
                        ));
                    }
                    None => Col::Extra,
                },
            },
        };
        cols.push(c);
    }
    let mut seen_cols: HashMap<&str, ()> = HashMap::with_capacity(header.len());
    for h in &header {
        if seen_cols.insert(h.as_str(), ()).is_some() {
            return Err(err(Some(csv.header_line()), Some(h), format!("column `{}` given twice", excerpt(h))));
        }
    }
    let n_extra = cols.iter().filter(|c| matches!(c, Col::Extra)).count();
    let has_area = header.iter().any(|h| h == "area_ha");
    let mut units: Vec<UnitSpec> = Vec::new();
    // Each name's row: the duplicate check in constant time per row.
    let mut rows_of: HashMap<String, usize> = HashMap::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| err(e.position().map(|p| file_line(p.line())), None, e.to_string()))?;
        let line = rec.position().map_or(0, |p| file_line(p.line()));
        if units.len() >= MAX_UNITS {
            return Err(err(Some(line), None, format!("more than {MAX_UNITS} terrain units")));
        }
        let mut u = UnitSpec {
            unit: String::new(),
            area_ha: None,
            mean: [None; 6],
            sd: [None; 6],
            line,
            extra: Vec::with_capacity(n_extra),
        };
        for (k, c) in cols.iter().enumerate() {
            let cell = rec.get(k).unwrap_or("");
            let name = header[k].as_str();
            let number =
                || -> Result<Option<f64>> {
                    if cell.is_empty() {
                        return Ok(None);
                    }
                    cell.parse::<f64>().ok().filter(|v| v.is_finite()).map(Some).ok_or_else(|| {
                        err(Some(line), Some(name), format!("`{}` is not a finite number", excerpt(cell)))
                    })
                };
            match *c {
                Col::Unit => u.unit = cell.to_string(),
                Col::Text => {}
                Col::Extra => u.extra.push((header[k].clone(), cell.to_string())),
                Col::Value(UnitColumn::Area) => {
                    let v = number()?.ok_or_else(|| {
                        err(
                            Some(line),
                            Some(name),
                            "empty cell: give every unit an area (or leave the column out)".into(),
                        )
                    })?;
                    u.set(UnitColumn::Area, name, v).map_err(|m| err(Some(line), Some(name), m))?;
                }
                Col::Value(c) => {
                    if let Some(v) = number()? {
                        u.set(c, name, v).map_err(|m| err(Some(line), Some(name), m))?;
                    }
                }
            }
        }
        if u.unit.is_empty() {
            return Err(err(Some(line), Some("unit"), "empty cell: every unit needs a name".into()));
        }
        if let Some(first) = rows_of.insert(u.unit.clone(), line) {
            return Err(err(Some(line), Some("unit"), format!("unit `{}` is also on row {first}", excerpt(&u.unit))));
        }
        debug_assert!(has_area == u.area_ha.is_some());
        units.push(u);
    }
    if units.is_empty() {
        return Err(err(None, None, "no terrain units (a header and at least one row)".into()));
    }
    Ok(units)
}

/// A column of a units file that holds a number of the unit: `area_ha`, a terrain field's mean
/// (`FIELD`) or its standard deviation (`FIELD_sd`). The same in a units CSV, a GeoJSON's
/// properties and a frame's columns (`trackopt.map_units`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitColumn {
    Area,
    Mean(TerrainField),
    Sd(TerrainField),
}

impl UnitColumn {
    /// The column of a name, or `None` for any other name.
    pub fn of(name: &str) -> Option<UnitColumn> {
        if name == "area_ha" {
            return Some(UnitColumn::Area);
        }
        match TerrainField::by_column(name) {
            Some((f, false)) => Some(UnitColumn::Mean(f)),
            Some((f, true)) => Some(UnitColumn::Sd(f)),
            None => None,
        }
    }
}

impl UnitSpec {
    /// Checks a finite value of column `c` (named `name`) and stores it: an area above 0, a mean
    /// in its field's accepted range, an SD not negative. The error is the message of a units
    /// file's cell (without its row and column).
    pub fn set(&mut self, c: UnitColumn, name: &str, v: f64) -> std::result::Result<(), String> {
        match c {
            UnitColumn::Area => {
                if v <= 0.0 {
                    return Err(format!("area_ha = {v} must be above 0"));
                }
                self.area_ha = Some(v);
            }
            UnitColumn::Mean(f) => {
                let r = f.range();
                if !r.contains(v) {
                    return Err(format!("{name} = {v} is outside the allowed range {r}"));
                }
                self.mean[f.index()] = Some(v);
            }
            UnitColumn::Sd(f) => {
                if v < 0.0 {
                    return Err(format!("{name} = {v} must not be negative"));
                }
                self.sd[f.index()] = Some(v);
            }
        }
        Ok(())
    }
}

/// Whether a column or property name is one letter or two away from a terrain field or its
/// `_sd` (a typo, refused rather than passed through unread).
pub fn near_miss(name: &str) -> Option<String> {
    TerrainField::column_names().into_iter().find(|known| known != name && strsim::levenshtein(known, name) <= 2)
}

/// A unit's terrain: its mean and its six distributions.
#[derive(Clone, Debug)]
pub struct UnitTerrain {
    pub unit: String,
    pub area_ha: Option<f64>,
    pub mean: Terrain,
    pub dists: [TruncatedNormal; 6],
}

/// The units' terrains: each field's mean from the file or the problem's terrain, its SD from the
/// file or the problem's terrain distribution, truncated to the distribution's bounds.
pub fn unit_terrains(
    units: &[UnitSpec],
    terrain: &Terrain,
    dists: &[TerrainDist],
    file: &Path,
) -> Result<Vec<UnitTerrain>> {
    units
        .iter()
        .map(|u| {
            let mut mean = *terrain;
            let mut tn = Vec::with_capacity(6);
            for f in TerrainField::ALL {
                let k = f.index();
                let m = u.mean[k].unwrap_or(terrain.get(f));
                *mean.get_mut(f) = m;
                let sd = u.sd[k].unwrap_or(dists[k].sd);
                let column = if u.sd[k].is_some() { format!("{f}_sd") } else { f.to_string() };
                let t = TruncatedNormal::new(m, sd, dists[k].lower, dists[k].upper).map_err(|e| Error::Data {
                    file: file.to_path_buf(),
                    row: Some(u.line),
                    column: Some(column),
                    message: e,
                })?;
                tn.push(t);
            }
            Ok(UnitTerrain {
                unit: u.unit.clone(),
                area_ha: u.area_ha,
                mean,
                dists: tn.try_into().expect("six fields"),
            })
        })
        .collect()
}

/// The common uniforms: `samples` × 6 values in (0, 1), seeded ([`crate::gsa::draw`] of six
/// uniform inputs, so the same seed gives the same numbers on any thread count).
pub fn common_uniforms(samples: usize, seed: u64) -> Result<Vec<[f64; 6]>> {
    super::check_samples(samples)?;
    let inputs: Vec<crate::gsa::Input> =
        TerrainField::ALL.iter().map(|f| crate::gsa::Input::uniform(f.name(), 0.0, 1.0)).collect();
    let draws = crate::gsa::draw(&inputs, samples, seed, STREAM).map_err(|e| Error::Runtime(e.to_string()))?;
    Ok(draws.into_iter().map(|x| [x[0], x[1], x[2], x[3], x[4], x[5]]).collect())
}

/// What a unit gives for one design.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct UnitResult {
    pub unit: String,
    pub area_ha: Option<f64>,
    pub go_at_mean: bool,
    /// The rules broken at the unit's mean terrain.
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub broken_at_mean: Vec<crate::version::Name>,
    pub p_go: f64,
    pub p_go_se: f64,
    /// The Wilson score interval of P(GO) at 95 % (`crate::stats::wilson_interval`).
    pub p_go_low: f64,
    pub p_go_high: f64,
    /// The rule broken on most draws (`None`: never broken).
    #[serde(default, deserialize_with = "crate::version::de::opt_static_str")]
    pub most_broken: Option<crate::version::Name>,
    /// The share of draws that break `most_broken`.
    pub most_broken_share: f64,
}

/// A unit's terrain draws over the common uniforms `u`: the terrains [`unit_result`] judges, in
/// the same order (`crate::place` judges designs on them).
pub fn unit_draws(ut: &UnitTerrain, u: &[[f64; 6]]) -> Vec<Terrain> {
    let s = UnitSampler::new(ut);
    u.iter().map(|x| s.draw(x)).collect()
}

/// A unit's terrain from one row of the common uniforms: its truncated normals prepared once.
struct UnitSampler {
    prepared: [PreparedTruncatedNormal; 6],
    /// The fields with a spread (the others stay at their mean: no quantile to compute).
    varying: Vec<TerrainField>,
    fixed: Terrain,
}

impl UnitSampler {
    fn new(ut: &UnitTerrain) -> UnitSampler {
        let prepared: [PreparedTruncatedNormal; 6] = std::array::from_fn(|k| ut.dists[k].prepare());
        let varying = TerrainField::ALL.into_iter().filter(|f| ut.dists[f.index()].sd > 0.0).collect();
        let mut fixed = ut.mean;
        for (f, (d, q)) in TerrainField::ALL.into_iter().zip(ut.dists.iter().zip(&prepared)) {
            if d.sd == 0.0 {
                *fixed.get_mut(f) = q.inverse_cdf(0.5);
            }
        }
        UnitSampler { prepared, varying, fixed }
    }

    fn draw(&self, x: &[f64; 6]) -> Terrain {
        let mut t = self.fixed;
        for &f in &self.varying {
            *t.get_mut(f) = self.prepared[f.index()].inverse_cdf_fast(x[f.index()]);
        }
        t
    }
}

/// P(GO) of one unit for a checked design, over the common uniforms `u`.
pub fn unit_result(rule: &GoRule, md: &MapDesign, variant: Variant, ut: &UnitTerrain, u: &[[f64; 6]]) -> UnitResult {
    let sampler = UnitSampler::new(ut);
    let nbits = rule.names.len();
    let (go, counts) = u
        .par_chunks(256)
        .map(|chunk| {
            let mut go = 0usize;
            let mut counts = vec![0usize; nbits];
            for x in chunk {
                let t = sampler.draw(x);
                let (bits, _) = rule.verdict(&md.design, &t, md.slip, variant);
                if bits == 0 {
                    go += 1;
                } else {
                    for (j, c) in counts.iter_mut().enumerate() {
                        *c += ((bits >> j) & 1) as usize;
                    }
                }
            }
            (go, counts)
        })
        .reduce(
            || (0, vec![0; nbits]),
            |(a, mut ca), (b, cb)| {
                for (x, y) in ca.iter_mut().zip(cb) {
                    *x += y;
                }
                (a + b, ca)
            },
        );
    let n = u.len() as f64;
    let p = go as f64 / n;
    let (best, most) =
        counts.iter().enumerate().fold((0usize, 0usize), |acc, (j, &c)| if c > acc.1 { (j, c) } else { acc });
    let (bits, _) = rule.verdict(&md.design, &ut.mean, md.slip, variant);
    let ci = crate::stats::wilson_interval(go as u64, u.len() as u64, P_GO_LEVEL);
    UnitResult {
        unit: ut.unit.clone(),
        area_ha: ut.area_ha,
        go_at_mean: bits == 0,
        broken_at_mean: rule.broken(bits),
        p_go: p,
        p_go_se: (p * (1.0 - p) / n).sqrt(),
        p_go_low: ci.low,
        p_go_high: ci.high,
        most_broken: (most > 0).then(|| rule.names[best]),
        most_broken_share: most as f64 / n,
    }
}

/// [`unit_result`] for every unit, in file order.
pub fn units(rule: &GoRule, md: &MapDesign, variant: Variant, uts: &[UnitTerrain], u: &[[f64; 6]]) -> Vec<UnitResult> {
    uts.par_iter().map(|ut| unit_result(rule, md, variant, ut, u)).collect()
}
