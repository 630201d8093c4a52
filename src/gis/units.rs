//! A units file as `map --units` and a problem's `place` read it: GeoJSON or CSV, areas from
//! the geometry, checked, and the units' terrains.

use std::path::{Path, PathBuf};

use super::*;
use crate::error::{Error, Result};
use crate::map;
use crate::model::TerrainField;
use crate::problem::Problem;

/// The terrain units as read, with what the outputs need besides the terrains: their polygons,
/// the CRS, where each area came from, and the GeoJSON file itself.
#[derive(Clone, Debug)]
pub struct UnitsLayer {
    pub path: PathBuf,
    pub specs: Vec<map::UnitSpec>,
    /// Each unit's polygons (a CSV row without a `WKT` cell has none).
    pub shapes: Vec<Option<geo::MultiPolygon<f64>>>,
    pub area_sources: Vec<AreaSource>,
    /// The layer's CRS: a GeoJSON's, or `--crs` for a CSV (`None`: a CSV without it).
    pub crs: Option<Crs>,
    /// The GeoJSON as read (`None` for a CSV).
    pub geojson: Option<GeoLayer>,
}

/// Whether a units file is GeoJSON (by its extension: `.geojson`, `.json`).
pub fn is_geojson(path: &Path) -> bool {
    matches!(
        path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(),
        Some("geojson" | "json")
    )
}

/// Reads a units file: a GeoJSON layer (`unit_field` names its units), or a CSV (its `WKT` column, if
/// any, read as polygons in the CRS `crs_flag`), the areas from the geometry where `area_ha` is missing.
pub fn read_units_layer(path: &Path, unit_field: Option<&str>, crs_flag: Option<&str>) -> Result<UnitsLayer> {
    if is_geojson(path) {
        if crs_flag.is_some() {
            return Err(Error::parameter(
                "crs",
                crs_flag.unwrap_or_default(),
                format!("is for a units CSV; {} names its own CRS (a \"crs\" member, or none: lon/lat)", path.display()),
            ));
        }
        let g = read_geojson(path, unit_field)?;
        return Ok(UnitsLayer {
            path: path.to_path_buf(),
            specs: g.units.clone(),
            shapes: g.shapes.iter().cloned().map(Some).collect(),
            area_sources: g.area_sources.clone(),
            crs: Some(g.crs.clone()),
            geojson: Some(g),
        });
    }
    if unit_field.is_some() {
        return Err(Error::parameter(
            "unit_field",
            unit_field.unwrap_or_default(),
            "is for a GeoJSON; a units CSV names units in its `unit` column",
        ));
    }
    let crs = crs_flag.map(Crs::of_flag).transpose()?;
    let mut specs = map::read_units(path)?;
    let has_wkt = specs.first().is_some_and(|u| u.extra.iter().any(|(c, _)| c.eq_ignore_ascii_case("wkt")));
    if crs.is_some() && !has_wkt {
        return Err(Error::parameter(
            "crs",
            crs_flag.unwrap_or_default(),
            format!("names the CRS of a `WKT` column; {} has none", path.display()),
        ));
    }
    let (shapes, sources) = wkt_shapes(&mut specs, crs.as_ref(), "--crs", path)?;
    Ok(UnitsLayer { path: path.to_path_buf(), specs, shapes, area_sources: sources, crs, geojson: None })
}

/// The largest `area_ha` of a terrain unit: 10⁸ ha (1,000,000 km²), far beyond any estate; it
/// keeps every sum and share of areas finite.
pub const MAX_AREA_HA: f64 = 1e8;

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

/// The units' terrains ([`map::unit_terrains`]), an error in a GeoJSON naming its feature.
pub fn layer_terrains(
    l: &UnitsLayer,
    problem: &Problem,
    dists: &[crate::uncertainty::TerrainDist],
) -> Result<Vec<map::UnitTerrain>> {
    if l.geojson.is_none() {
        return map::unit_terrains(&l.specs, &problem.terrain, dists, &l.path);
    }
    l.specs
        .iter()
        .map(|u| {
            map::unit_terrains(std::slice::from_ref(u), &problem.terrain, dists, &l.path)
                .map(|mut v| v.remove(0))
                .map_err(|e| match e {
                    Error::Data { column, message, .. } => Error::Feature {
                        file: l.path.clone(),
                        index: u.line,
                        name: Some(u.unit.clone()),
                        field: column.unwrap_or_default(),
                        message,
                    },
                    e => e,
                })
        })
        .collect()
}
