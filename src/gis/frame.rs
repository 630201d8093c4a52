//! Frames: a pandas DataFrame or geopandas GeoDataFrame handed over from Python as columns
//! (`trackopt.map_units`), read by the rules of a units CSV or a GeoJSON.

use std::path::Path;

use super::*;
use crate::error::{Error, Result};
use crate::map::UnitSpec;

/// One cell of a frame's column as handed over from Python (`trackopt.map_units`).
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// None, NaN or pandas' NA: not given.
    Missing,
    Number(f64),
    Integer(i64),
    Text(String),
    /// Anything else, by its kind ("a boolean").
    Other(String),
}

/// The cells of one of a frame's columns: float64 values (NaN: not given), or cells of any kind.
#[derive(Clone, Debug)]
pub enum Cells<'a> {
    Numbers(&'a [f64]),
    Objects(Vec<Cell>),
}

impl Cells<'_> {
    pub fn len(&self) -> usize {
        match self {
            Cells::Numbers(v) => v.len(),
            Cells::Objects(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i` as a number: `None` when not given (NaN, None, empty text); text is read as a
    /// units CSV's cell is. The error is the message of the cell.
    pub fn number(&self, i: usize) -> std::result::Result<Option<f64>, String> {
        let finite = |v: f64| {
            if v.is_nan() {
                Ok(None)
            } else if v.is_finite() {
                Ok(Some(v))
            } else {
                Err(format!("`{v}` is not a finite number"))
            }
        };
        match self {
            Cells::Numbers(v) => finite(v[i]),
            Cells::Objects(v) => match &v[i] {
                Cell::Missing => Ok(None),
                Cell::Number(x) => finite(*x),
                Cell::Integer(n) => Ok(Some(*n as f64)),
                Cell::Text(t) if t.trim().is_empty() => Ok(None),
                Cell::Text(t) => t
                    .trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .map(Some)
                    .ok_or_else(|| format!("`{}` is not a finite number", excerpt(t))),
                Cell::Other(kind) => Err(format!("must be a number, not {kind}")),
            },
        }
    }
}

/// What a frame's column is to the units reader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameColumn {
    /// The units' names.
    Unit,
    /// `area_ha`, `FIELD` or `FIELD_sd`.
    Value(UnitColumn),
    /// A plain frame's `WKT` column (any case): polygons, as a units CSV's.
    Wkt,
    /// Not read (kept in the frame as it is).
    Other,
}

/// The geometry of a frame's units.
#[derive(Clone, Debug)]
pub enum FrameShapes<'a> {
    /// A plain DataFrame: polygons from its `WKT` column, if any, in `crs` (as a units CSV with
    /// `--crs`; `None`: no area from them).
    Table { crs: Option<Crs> },
    /// A GeoDataFrame: each row's geometry as WKB (`None`: missing), its column's name, and the
    /// frame's CRS (`None`: it has none).
    Geo { wkb: Vec<Option<&'a [u8]>>, column: String, crs: Option<Crs> },
}

/// A frame of terrain units, as `trackopt.map_units` hands it over: the names of its columns (a
/// GeoDataFrame's geometry column left out), in order, and the cells of the ones read
/// ([`frame_columns`]; `None` for the others).
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    pub names: Vec<String>,
    pub cells: Vec<Option<Cells<'a>>>,
    pub rows: usize,
    /// The column that names the units (`None`: `unit`).
    pub unit_field: Option<String>,
    pub shapes: FrameShapes<'a>,
}

/// A frame's units, read: their specs (each `line` is the row's position, from 0) and where each
/// area came from.
#[derive(Clone, Debug)]
pub struct FrameUnits {
    pub specs: Vec<UnitSpec>,
    pub area_sources: Vec<AreaSource>,
}

/// The role of each column of a frame named `names` (in order): refuses what a units file
/// refuses, naming the column: no unit column (`unit_field`, default `unit`), a name given
/// twice, a name one or two letters from a terrain field. A `WKT` column is read only in a plain
/// frame (`geo` false), as in a units CSV. Errors are `Error::Data` of `file` without a row.
pub fn frame_columns(names: &[String], unit_field: Option<&str>, geo: bool, file: &Path) -> Result<Vec<FrameColumn>> {
    let err = |column: &str, message: String| Error::Data {
        file: file.to_path_buf(),
        row: None,
        column: Some(excerpt(column)),
        message,
    };
    let field = unit_field.unwrap_or(DEFAULT_UNIT_FIELD);
    if !names.iter().any(|n| n == field) {
        let hint = if unit_field.is_some() { "" } else { "; unit_field= names another column" };
        return Err(err(
            field,
            format!(
                "missing column `{}` (the name of each terrain unit){hint}; columns are: {}",
                excerpt(field),
                names.iter().map(|n| excerpt(n)).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    let mut seen: HashMap<&str, ()> = HashMap::with_capacity(names.len());
    let mut kinds = Vec::with_capacity(names.len());
    for n in names {
        if seen.insert(n.as_str(), ()).is_some() {
            return Err(err(n, format!("column `{}` given twice", excerpt(n))));
        }
        let kind = if n == field {
            FrameColumn::Unit
        } else if let Some(c) = UnitColumn::of(n) {
            FrameColumn::Value(c)
        } else if !geo && n.eq_ignore_ascii_case("wkt") {
            FrameColumn::Wkt
        } else if let Some(known) = near_miss(n) {
            return Err(err(
                n,
                format!("unknown column `{}`: did you mean `{known}`? (other columns are passed through)", excerpt(n)),
            ));
        } else {
            FrameColumn::Other
        };
        kinds.push(kind);
    }
    Ok(kinds)
}

/// The terrain units of a frame, with a units file's checks and messages (a plain frame's as a
/// units CSV's, a GeoDataFrame's as a GeoJSON's), each error `Error::Data` of `file` naming the
/// row (its position, from 0) and the column:
///
/// - a name in every row (text or a number), each unit once;
/// - `area_ha` above 0 (in a plain frame, in every row; in a GeoDataFrame, missing takes the
///   polygon's area), a mean in its field's range, an SD not negative, every number finite;
///   a missing mean or SD (NaN, None) takes the problem's, as an empty cell does;
/// - a GeoDataFrame's geometry, a Polygon or MultiPolygon checked as a GeoJSON's
///   ([`check_polygons`]), its area geodesic for lon/lat and planar for a CRS in metres
///   ([`area_ha`]); a plain frame's `WKT` column as a units CSV's ([`wkt_shapes`]).
pub fn frame_units(frame: &Frame, file: &Path) -> Result<FrameUnits> {
    let geo = matches!(frame.shapes, FrameShapes::Geo { .. });
    let kinds = frame_columns(&frame.names, frame.unit_field.as_deref(), geo, file)?;
    let err = |row: usize, column: &str, message: String| Error::Data {
        file: file.to_path_buf(),
        row: Some(row),
        column: Some(excerpt(column)),
        message,
    };
    let cells_of = |k: usize| -> Result<&Cells> {
        let c = frame.cells.get(k).and_then(Option::as_ref).ok_or_else(|| {
            Error::Runtime(format!("the cells of column `{}` were not handed over", excerpt(&frame.names[k])))
        })?;
        if c.len() != frame.rows {
            return Err(Error::Runtime(format!(
                "column `{}` has {} cells for {} rows",
                excerpt(&frame.names[k]),
                c.len(),
                frame.rows
            )));
        }
        Ok(c)
    };
    let read: Vec<(usize, FrameColumn, &Cells)> = kinds
        .iter()
        .enumerate()
        .filter(|(_, c)| **c != FrameColumn::Other)
        .map(|(k, c)| cells_of(k).map(|cells| (k, *c, cells)))
        .collect::<Result<_>>()?;
    let mut specs = Vec::with_capacity(frame.rows);
    let mut rows_of: HashMap<String, usize> = HashMap::with_capacity(frame.rows);
    for i in 0..frame.rows {
        let mut u =
            UnitSpec { unit: String::new(), area_ha: None, mean: [None; 6], sd: [None; 6], line: i, extra: Vec::new() };
        for &(k, kind, cells) in &read {
            let name = frame.names[k].as_str();
            match kind {
                FrameColumn::Unit => u.unit = unit_name(cells, i).map_err(|m| err(i, name, m))?,
                FrameColumn::Value(c) => match cells.number(i).map_err(|m| err(i, name, m))? {
                    Some(v) => u.set(c, name, v).map_err(|m| err(i, name, m))?,
                    None if c == UnitColumn::Area && !geo => {
                        return Err(err(
                            i,
                            name,
                            "empty cell: give every unit an area (or leave the column out)".into(),
                        ))
                    }
                    None => {}
                },
                FrameColumn::Wkt => {
                    let text = match &cells {
                        Cells::Objects(v) => match &v[i] {
                            Cell::Missing => String::new(),
                            Cell::Text(t) => t.clone(),
                            Cell::Number(_) | Cell::Integer(_) => {
                                return Err(err(i, name, "a number: a WKT cell is a POLYGON or MULTIPOLYGON".into()))
                            }
                            Cell::Other(kind) => return Err(err(i, name, format!("must be WKT text, not {kind}"))),
                        },
                        Cells::Numbers(v) if v[i].is_nan() => String::new(),
                        Cells::Numbers(_) => {
                            return Err(err(i, name, "a number: a WKT cell is a POLYGON or MULTIPOLYGON".into()))
                        }
                    };
                    u.extra.push((name.to_string(), text));
                }
                FrameColumn::Other => {}
            }
        }
        if let Some(first) = rows_of.insert(u.unit.clone(), i) {
            let field = frame.unit_field.as_deref().unwrap_or(DEFAULT_UNIT_FIELD);
            return Err(err(i, field, format!("unit `{}` is also on row {first}", excerpt(&u.unit))));
        }
        specs.push(u);
    }
    let area_sources = match &frame.shapes {
        FrameShapes::Table { crs } => {
            let has_wkt = kinds.contains(&FrameColumn::Wkt);
            if crs.is_some() && !has_wkt {
                return Err(Error::Argument("crs= names the CRS of a `WKT` column; the frame has none".into()));
            }
            wkt_shapes(&mut specs, crs.as_ref(), "crs", file)?.1
        }
        FrameShapes::Geo { wkb, column, crs } => {
            if wkb.len() != frame.rows {
                return Err(Error::Runtime(format!("{} geometries for {} rows", wkb.len(), frame.rows)));
            }
            let unknown = Crs::Unknown { name: "none".into() };
            let layer_crs = crs.as_ref().unwrap_or(&unknown);
            let mut sources = Vec::with_capacity(frame.rows);
            for (u, g) in specs.iter_mut().zip(wkb) {
                let i = u.line;
                let bytes =
                    g.ok_or_else(|| err(i, column, "no geometry: a terrain unit is a Polygon or MultiPolygon".into()))?;
                let parts = wkb_polygons(bytes).map_err(|m| err(i, column, m))?;
                let shape = check_polygons(&parts, Some(layer_crs)).map_err(|m| err(i, column, m))?;
                let source = match (u.area_ha, area_ha(&shape, layer_crs)) {
                    (Some(_), _) => AreaSource::Given,
                    (None, Some((a, s))) => {
                        u.area_ha = Some(a);
                        s
                    }
                    (None, None) => {
                        let why = match crs {
                            None => "the frame has no CRS (set one with set_crs)".to_string(),
                            Some(c) => {
                                format!("the frame's CRS {} is of a unit trackopt cannot tell", excerpt(&c.label()))
                            }
                        };
                        return Err(err(
                            i,
                            "area_ha",
                            format!(
                                "no area_ha, and {why}: give area_ha, or to_crs() lon/lat or a CRS in metres (e.g. UTM)"
                            ),
                        ));
                    }
                };
                sources.push(source);
            }
            sources
        }
    };
    Ok(FrameUnits { specs, area_sources })
}

/// A unit's name from a frame's cell: text (not blank) or a number. The error is the cell's message.
fn unit_name(cells: &Cells, i: usize) -> std::result::Result<String, String> {
    let empty = || "empty cell: every unit needs a name".to_string();
    match cells {
        Cells::Numbers(v) if v[i].is_nan() => Err(empty()),
        Cells::Numbers(v) => Ok(v[i].to_string()),
        Cells::Objects(v) => match &v[i] {
            Cell::Missing => Err(empty()),
            Cell::Text(t) if t.trim().is_empty() => Err(empty()),
            Cell::Text(t) => Ok(t.clone()),
            Cell::Integer(n) => Ok(n.to_string()),
            Cell::Number(x) if x.is_finite() => Ok(x.to_string()),
            Cell::Number(x) => Err(format!("a unit's name must be a string or a number, not {x}")),
            Cell::Other(kind) => Err(format!("a unit's name must be a string or a number, not {kind}")),
        },
    }
}
