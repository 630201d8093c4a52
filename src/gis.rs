//! Terrain units as GIS layers (docs/MODEL.md §5, "GIS layers"): polygons read from a GeoJSON
//! FeatureCollection or from the `WKT` column of a CSV as QGIS writes it, their CRS, their area,
//! and the GeoJSON written back with P(GO) added to each feature.
//!
//! # What is read
//!
//! - **Geometry.** `Polygon` and `MultiPolygon` only, holes included. Every ring is checked before
//!   anything else: at least four positions, closed (first = last), finite coordinates (in range
//!   for lon/lat: −180…180, −90…90); then `geo`'s validation (no self-intersection, holes inside
//!   their shell and not crossing it, parts of a MultiPolygon not overlapping).
//! - **CRS.** No `crs` member (RFC 7946): lon/lat on WGS84. A legacy `crs` member as GDAL and QGIS
//!   write it (`{"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32647"}}`, or
//!   `urn:ogc:def:crs:OGC:1.3:CRS84`, `EPSG:NNNN`, or the 2008 form `{"type": "EPSG",
//!   "properties": {"code": NNNN}}`). The coordinates are taken as x = easting or longitude,
//!   y = northing or latitude, the order GeoJSON and GDAL use.
//! - **Area.** A feature's `area_ha` when it has one; else from its geometry: geodesic on the
//!   WGS84 ellipsoid (Karney's algorithm, `geo`'s `GeodesicArea`) for lon/lat, planar for a
//!   projected CRS in metres ([`Crs::of_epsg`] lists the codes trackopt knows to be in metres).
//!   Holes are subtracted. A CRS of unknown unit gives no area: then every feature must carry
//!   `area_ha`.

use std::collections::HashMap;
use std::path::Path;

use geo::{Area, GeodesicArea, Validation};
use serde_json::Value;

use crate::error::{excerpt, Error, Result};
use crate::map::{near_miss, UnitColumn, UnitResult, UnitSpec, MAX_UNITS};

/// The default property that names a unit.
pub const DEFAULT_UNIT_FIELD: &str = "unit";

/// The properties `trackopt map` adds to each feature of a GeoJSON output (per design; suffixed
/// `_1`, `_2`, … with more than one design), besides `area_ha` and `area_source`.
pub const RESULT_FIELDS: [&str; 6] =
    ["p_go", "p_go_low", "p_go_high", "go_at_mean", "most_broken", "most_broken_share"];

/// The coordinate reference system of a layer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Crs {
    /// Longitude and latitude in degrees (WGS84, CRS84, or a geographic EPSG code).
    LonLat { name: String },
    /// A projected CRS in metres.
    Metres { epsg: u32 },
    /// A CRS whose unit trackopt cannot tell.
    Unknown { name: String },
}

/// Geographic (degree) EPSG codes taken as lon/lat: WGS84 and the GRS80 datums (ETRS89, NAD83,
/// GDM2000), whose ellipsoid differs from WGS84's by far less than an area's rounding.
const LON_LAT_EPSG: [u32; 4] = [4326, 4258, 4269, 4742];

impl Crs {
    /// The CRS of an EPSG code: lon/lat for the geographic codes above; metres for UTM on WGS84
    /// (326xx north, 327xx south), ETRS89 (258xx), NAD83 (269xx), the Malaysian RSO grids (3168
    /// Kertau, 3375 and 3376 GDM2000), the British (27700) and French (2154) national grids, the
    /// Australian (3577) and US (5070) Albers grids; anything else is of unknown unit.
    pub fn of_epsg(code: u32) -> Crs {
        let metres = matches!(code, 32601..=32660 | 32701..=32760 | 25828..=25838 | 26901..=26923)
            || [3168, 3375, 3376, 27700, 2154, 3577, 5070].contains(&code);
        if LON_LAT_EPSG.contains(&code) {
            Crs::LonLat { name: format!("EPSG:{code}") }
        } else if metres {
            Crs::Metres { epsg: code }
        } else {
            Crs::Unknown { name: format!("EPSG:{code}") }
        }
    }

    /// The CRS of a name: `EPSG:NNNN`, an OGC URN or URL naming an EPSG code, or CRS84.
    pub fn of_name(name: &str) -> Crs {
        let upper = name.to_ascii_uppercase();
        if upper.ends_with("CRS84") {
            return Crs::LonLat { name: "OGC:CRS84".into() };
        }
        if let Some(at) = upper.find("EPSG") {
            let digits: String = upper[at..].chars().rev().take_while(char::is_ascii_digit).collect();
            let digits: String = digits.chars().rev().collect();
            if let Ok(code) = digits.parse::<u32>() {
                return Crs::of_epsg(code);
            }
        }
        Crs::Unknown { name: name.to_string() }
    }

    /// The CRS of a GeoJSON's `crs` member (`None`: RFC 7946 lon/lat); errors say what is wrong.
    pub fn of_member(member: Option<&Value>) -> std::result::Result<Crs, String> {
        let Some(m) = member else { return Ok(Crs::LonLat { name: "RFC 7946 (WGS84 lon/lat)".into() }) };
        if m.is_null() {
            return Ok(Crs::LonLat { name: "RFC 7946 (WGS84 lon/lat)".into() });
        }
        let props = m.get("properties");
        match m.get("type").and_then(Value::as_str) {
            Some("name") => match props.and_then(|p| p.get("name")).and_then(Value::as_str) {
                Some(n) => Ok(Crs::of_name(n)),
                None => Err("a `crs` member of type `name` needs `properties.name`".into()),
            },
            Some("EPSG") => match props.and_then(|p| p.get("code")).and_then(Value::as_u64) {
                Some(c) if c <= u64::from(u32::MAX) => Ok(Crs::of_epsg(c as u32)),
                _ => Err("a `crs` member of type `EPSG` needs a whole `properties.code`".into()),
            },
            Some(t) => Err(format!("`crs` of type `{}`: only `name` and `EPSG` are read", excerpt(t))),
            None => Err("the `crs` member has no `type`".into()),
        }
    }

    /// The parameter `crs`: `EPSG:NNNN` (or any name [`Crs::of_name`] reads).
    pub fn of_flag(text: &str) -> Result<Crs> {
        match Crs::of_name(text.trim()) {
            Crs::Unknown { .. } if !text.to_ascii_uppercase().contains("EPSG") => Err(Error::parameter(
                "crs",
                format!("`{}`", excerpt(text)),
                "give an EPSG code, e.g. EPSG:32647 (UTM 47N) or EPSG:4326 (lon/lat)",
            )),
            c => Ok(c),
        }
    }

    /// A short label: "EPSG:32647", "OGC:CRS84".
    pub fn label(&self) -> String {
        match self {
            Crs::LonLat { name } | Crs::Unknown { name } => name.clone(),
            Crs::Metres { epsg } => format!("EPSG:{epsg}"),
        }
    }

    pub fn is_lon_lat(&self) -> bool {
        matches!(self, Crs::LonLat { .. })
    }
}

/// Where a unit's area came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AreaSource {
    /// The unit's `area_ha` field.
    Given,
    /// Geodesic, on the WGS84 ellipsoid, from lon/lat polygons.
    GeodesicWgs84,
    /// Planar, in a projected CRS in metres.
    Planar { epsg: u32 },
    /// No area: the unit weighs 1 in the plantation's shares.
    None,
}

impl AreaSource {
    /// The text written as `area_source`: `area_ha`, `geodesic WGS84`, `planar EPSG:32647`, `none`.
    pub fn label(&self) -> String {
        match self {
            AreaSource::Given => "area_ha".into(),
            AreaSource::GeodesicWgs84 => "geodesic WGS84".into(),
            AreaSource::Planar { epsg } => format!("planar EPSG:{epsg}"),
            AreaSource::None => "none".into(),
        }
    }
}

/// Rings of a polygon as read (outer first), each a list of (x, y).
type RawPolygon = Vec<Vec<[f64; 2]>>;

/// Checks rings as read and builds the checked geometry; the error text names the part and ring.
pub fn check_polygons(parts: &[RawPolygon], crs: Option<&Crs>) -> std::result::Result<geo::MultiPolygon<f64>, String> {
    if parts.is_empty() {
        return Err("an empty geometry (no polygon)".into());
    }
    let lon_lat = crs.is_some_and(Crs::is_lon_lat);
    let mut polys = Vec::with_capacity(parts.len());
    for (p, rings) in parts.iter().enumerate() {
        let part = if parts.len() > 1 { format!("polygon {}, ", p + 1) } else { String::new() };
        if rings.is_empty() {
            return Err(format!("{part}a polygon without a ring"));
        }
        let mut ls = Vec::with_capacity(rings.len());
        for (r, ring) in rings.iter().enumerate() {
            let which = if r == 0 { "the outer ring".to_string() } else { format!("hole {r}") };
            if ring.len() < 4 {
                return Err(format!("{part}{which} has {} positions: a ring needs at least 4", ring.len()));
            }
            for (k, c) in ring.iter().enumerate() {
                if !(c[0].is_finite() && c[1].is_finite()) {
                    return Err(format!("{part}{which}, position {}: coordinate {:?} is not finite", k + 1, c));
                }
                if lon_lat && !((-180.0..=180.0).contains(&c[0]) && (-90.0..=90.0).contains(&c[1])) {
                    return Err(format!(
                        "{part}{which}, position {}: ({}, {}) is outside lon −180…180, lat −90…90 (the layer is lon/lat)",
                        k + 1,
                        c[0],
                        c[1]
                    ));
                }
            }
            if ring[0] != ring[ring.len() - 1] {
                return Err(format!(
                    "{part}{which} is not closed: it starts at ({}, {}) and ends at ({}, {})",
                    ring[0][0],
                    ring[0][1],
                    ring[ring.len() - 1][0],
                    ring[ring.len() - 1][1]
                ));
            }
            ls.push(geo::LineString::from(ring.iter().map(|c| (c[0], c[1])).collect::<Vec<_>>()));
        }
        let exterior = ls.remove(0);
        let poly = geo::Polygon::new(exterior, ls);
        if let Err(e) = poly.check_validation() {
            return Err(format!("{part}{e}"));
        }
        polys.push(poly);
    }
    let mp = geo::MultiPolygon::new(polys);
    if let Err(e) = mp.check_validation() {
        return Err(e.to_string());
    }
    Ok(mp)
}

/// The area of checked polygons in hectares, and its source; `None` for a CRS of unknown unit.
pub fn area_ha(shape: &geo::MultiPolygon<f64>, crs: &Crs) -> Option<(f64, AreaSource)> {
    match crs {
        Crs::LonLat { .. } => Some((shape.geodesic_area_unsigned() / 1e4, AreaSource::GeodesicWgs84)),
        Crs::Metres { epsg } => Some((shape.unsigned_area() / 1e4, AreaSource::Planar { epsg: *epsg })),
        Crs::Unknown { .. } => None,
    }
}

/// The rings of a WKT `POLYGON` or `MULTIPOLYGON`.
pub fn wkt_polygons(text: &str) -> std::result::Result<Vec<RawPolygon>, String> {
    use std::str::FromStr;
    let w = wkt::Wkt::<f64>::from_str(text.trim()).map_err(|e| format!("not WKT: {e}"))?;
    let rings = |p: &wkt::types::Polygon<f64>| -> RawPolygon {
        p.rings().iter().map(|r| r.coords().iter().map(|c| [c.x, c.y]).collect()).collect()
    };
    match &w {
        wkt::Wkt::Polygon(p) => Ok(vec![rings(p)]),
        wkt::Wkt::MultiPolygon(m) => Ok(m.polygons().iter().map(rings).collect()),
        other => Err(format!("a {} geometry: only POLYGON and MULTIPOLYGON are terrain units", wkt_type(other))),
    }
}

/// The polygons of a units CSV's `WKT` column (or a plain frame's, `trackopt.map_units`), each
/// checked in `crs` (`None`: the CSV names none), and where each unit's area comes from: its
/// `area_ha`, else its polygon's area in `crs`; no area without a polygon or a CRS. Areas from
/// polygons are all or nothing (a row without its polygon would weigh 1 ha). A unit's area from
/// its polygon is stored in its `area_ha`. Errors name `file`, the unit's row and the column
/// `WKT`; `crs_flag` names where the CRS came from (`--crs`).
#[allow(clippy::type_complexity)]
pub fn wkt_shapes(
    specs: &mut [UnitSpec],
    crs: Option<&Crs>,
    crs_flag: &str,
    file: &Path,
) -> Result<(Vec<Option<geo::MultiPolygon<f64>>>, Vec<AreaSource>)> {
    let data_err = |row: usize, message: String| Error::Data {
        file: file.to_path_buf(),
        row: Some(row),
        column: Some("WKT".into()),
        message,
    };
    let mut shapes = Vec::with_capacity(specs.len());
    let mut sources = Vec::with_capacity(specs.len());
    for u in specs.iter_mut() {
        let cell = u.extra.iter().find(|(c, _)| c.eq_ignore_ascii_case("wkt")).map(|(_, v)| v.trim());
        let shape = match cell {
            Some(text) if !text.is_empty() => {
                let parts = wkt_polygons(text).map_err(|m| data_err(u.line, m))?;
                Some(check_polygons(&parts, crs).map_err(|m| data_err(u.line, m))?)
            }
            _ => None,
        };
        let source = match (u.area_ha, &shape, crs) {
            (Some(_), _, _) => AreaSource::Given,
            (None, Some(sh), Some(c)) => match area_ha(sh, c) {
                Some((a, src)) => {
                    u.area_ha = Some(a);
                    src
                }
                None => {
                    return Err(data_err(
                        u.line,
                        format!(
                            "{crs_flag} {} is of a unit trackopt cannot tell: give an `area_ha` column, or a CRS in metres or lon/lat",
                            c.label()
                        ),
                    ))
                }
            },
            _ => AreaSource::None,
        };
        shapes.push(shape);
        sources.push(source);
    }
    if sources.iter().any(|s| matches!(s, AreaSource::GeodesicWgs84 | AreaSource::Planar { .. })) {
        if let Some(k) = sources.iter().position(|s| *s == AreaSource::None) {
            return Err(data_err(
                specs[k].line,
                "empty cell: the other rows' areas come from their WKT polygons, so every row needs one (or give an area_ha column)"
                    .into(),
            ));
        }
    }
    Ok((shapes, sources))
}

/// The rings of a WKB `Polygon` or `MultiPolygon` (ISO or extended WKB, either byte order; Z and
/// M dropped), as shapely's `to_wkb` writes a GeoDataFrame's geometry: the coordinates bit for bit.
pub fn wkb_polygons(bytes: &[u8]) -> std::result::Result<Vec<RawPolygon>, String> {
    use geo_traits::{CoordTrait, GeometryTrait, GeometryType, LineStringTrait, MultiPolygonTrait, PolygonTrait};
    fn ring<L: LineStringTrait<T = f64>>(r: L) -> Vec<[f64; 2]> {
        r.coords().map(|c| [c.x(), c.y()]).collect()
    }
    fn rings<P: PolygonTrait<T = f64>>(p: &P) -> RawPolygon {
        p.exterior().into_iter().map(ring).chain(p.interiors().map(ring)).collect()
    }
    let g = wkb::reader::read_wkb(bytes).map_err(|e| format!("not WKB: {e}"))?;
    let other = |t: &str| Err(format!("a {t}: a terrain unit is a Polygon or MultiPolygon"));
    match g.as_type() {
        GeometryType::Polygon(p) => Ok(vec![rings(p)]),
        GeometryType::MultiPolygon(m) => Ok(m.polygons().map(|p| rings(&p)).collect()),
        GeometryType::Point(_) => other("Point"),
        GeometryType::LineString(_) => other("LineString"),
        GeometryType::MultiPoint(_) => other("MultiPoint"),
        GeometryType::MultiLineString(_) => other("MultiLineString"),
        GeometryType::GeometryCollection(_) => other("GeometryCollection"),
        _ => other("geometry of another type"),
    }
}

fn wkt_type(w: &wkt::Wkt<f64>) -> &'static str {
    match w {
        wkt::Wkt::Point(_) => "POINT",
        wkt::Wkt::LineString(_) => "LINESTRING",
        wkt::Wkt::Polygon(_) => "POLYGON",
        wkt::Wkt::MultiPoint(_) => "MULTIPOINT",
        wkt::Wkt::MultiLineString(_) => "MULTILINESTRING",
        wkt::Wkt::MultiPolygon(_) => "MULTIPOLYGON",
        wkt::Wkt::GeometryCollection(_) => "GEOMETRYCOLLECTION",
    }
}

// ---------------------------------------------------------------------------
// GeoJSON

/// A GeoJSON layer of terrain units: the file as read (written back with results added), its CRS,
/// and each feature's unit, polygons and area source, in file order.
#[derive(Clone, Debug)]
pub struct GeoLayer {
    pub doc: Value,
    pub crs: Crs,
    pub units: Vec<UnitSpec>,
    pub shapes: Vec<geo::MultiPolygon<f64>>,
    pub area_sources: Vec<AreaSource>,
}

/// Reads a GeoJSON layer of terrain units ([`parse_geojson`]).
pub fn read_geojson(path: &Path, unit_field: Option<&str>) -> Result<GeoLayer> {
    parse_geojson(&crate::io::read_text(path)?, path, unit_field)
}

/// The error of feature `index` (0-based) named `name`, in field `field`.
fn feature_err(file: &Path, index: usize, name: Option<&str>, field: &str, message: String) -> Error {
    Error::Feature {
        file: file.to_path_buf(),
        index: index + 1,
        name: name.map(excerpt),
        field: excerpt(field),
        message,
    }
}

/// Parses a GeoJSON FeatureCollection of terrain units. Each feature's properties are those of a
/// units CSV (`FIELD`, `FIELD_sd`, `area_ha`, numbers or null); its name is the `unit_field`
/// property (default `unit`; without that property, the feature's `id`, else its 1-based index);
/// every other property is kept and passed through. Errors name the file, the feature (1-based
/// index and name) and the field.
pub fn parse_geojson(text: &str, file: &Path, unit_field: Option<&str>) -> Result<GeoLayer> {
    let doc: Value = serde_json::from_str(text).map_err(|e| Error::Json {
        file: file.to_path_buf(),
        line: e.line(),
        column: e.column(),
        path: String::new(),
        message: format!("not JSON: {e}"),
    })?;
    let whole = |message: String| Error::Data { file: file.to_path_buf(), row: None, column: None, message };
    match doc.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => {}
        Some(t) => {
            return Err(whole(format!("a GeoJSON `{}`: the units must be a FeatureCollection", excerpt(t))));
        }
        None => return Err(whole("not GeoJSON: no `type` member (a FeatureCollection is expected)".into())),
    }
    let crs = Crs::of_member(doc.get("crs")).map_err(|m| Error::Data {
        file: file.to_path_buf(),
        row: None,
        column: Some("crs".into()),
        message: m,
    })?;
    let Some(features) = doc.get("features").and_then(Value::as_array) else {
        return Err(whole("the FeatureCollection has no `features` array".into()));
    };
    if features.is_empty() {
        return Err(whole("no terrain units (the FeatureCollection has no feature)".into()));
    }
    if features.len() > MAX_UNITS {
        return Err(whole(format!("{} features: more than {MAX_UNITS} terrain units", features.len())));
    }
    let field = unit_field.unwrap_or(DEFAULT_UNIT_FIELD);
    let mut units = Vec::with_capacity(features.len());
    let mut shapes = Vec::with_capacity(features.len());
    let mut sources = Vec::with_capacity(features.len());
    let mut seen: HashMap<String, usize> = HashMap::with_capacity(features.len());
    for (i, f) in features.iter().enumerate() {
        let err = |name: Option<&str>, fld: &str, m: String| feature_err(file, i, name, fld, m);
        if f.get("type").and_then(Value::as_str) != Some("Feature") {
            return Err(err(None, "type", "not a Feature".into()));
        }
        let props = match f.get("properties") {
            None | Some(Value::Null) => serde_json::Map::new(),
            Some(Value::Object(m)) => m.clone(),
            Some(_) => return Err(err(None, "properties", "`properties` must be an object or null".into())),
        };
        // The name: the unit field, else the id, else the index.
        let name = match props.get(field) {
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(Value::Number(n)) => n.to_string(),
            Some(Value::Null) | None if unit_field.is_none() => match f.get("id") {
                Some(Value::String(s)) => s.clone(),
                Some(Value::Number(n)) => n.to_string(),
                _ => (i + 1).to_string(),
            },
            None | Some(Value::Null) => {
                return Err(err(None, field, format!("no `{}` property (--unit-field names the unit)", excerpt(field))))
            }
            Some(v) => {
                return Err(err(None, field, format!("a unit's name must be a string or a number, not {}", kind(v))))
            }
        };
        let nm = Some(name.as_str());
        if let Some(first) = seen.insert(name.clone(), i + 1) {
            return Err(err(nm, field, format!("unit `{}` is also feature {first}", excerpt(&name))));
        }
        let mut u = UnitSpec {
            unit: name.clone(),
            area_ha: None,
            mean: [None; 6],
            sd: [None; 6],
            line: i + 1,
            extra: Vec::new(),
        };
        for (k, v) in &props {
            if k == field {
                continue;
            }
            let number = || -> Result<Option<f64>> {
                match v {
                    Value::Null => Ok(None),
                    Value::Number(n) => n
                        .as_f64()
                        .filter(|x| x.is_finite())
                        .map(Some)
                        .ok_or_else(|| err(nm, k, format!("{n} is not a finite number"))),
                    other => Err(err(nm, k, format!("must be a number or null, not {}", kind(other)))),
                }
            };
            if let Some(c) = UnitColumn::of(k) {
                if let Some(x) = number()? {
                    u.set(c, k, x).map_err(|m| err(nm, k, m))?;
                }
            } else if let Some(known) = near_miss(k) {
                return Err(err(
                    nm,
                    k,
                    format!(
                        "unknown property `{}`: did you mean `{known}`? (other properties are passed through)",
                        excerpt(k)
                    ),
                ));
            }
        }
        // Geometry.
        let parts = raw_geometry(f.get("geometry")).map_err(|m| err(nm, "geometry", m))?;
        let shape = check_polygons(&parts, Some(&crs)).map_err(|m| err(nm, "geometry", m))?;
        let source = match (u.area_ha, area_ha(&shape, &crs)) {
            (Some(_), _) => AreaSource::Given,
            (None, Some((a, s))) => {
                u.area_ha = Some(a);
                s
            }
            (None, None) => {
                return Err(err(
                    nm,
                    "area_ha",
                    format!(
                        "no area_ha, and the layer's CRS {} is of a unit trackopt cannot tell: give every feature \
                         `area_ha`, or write the layer in lon/lat or a CRS in metres (e.g. UTM)",
                        excerpt(&crs.label())
                    ),
                ))
            }
        };
        units.push(u);
        shapes.push(shape);
        sources.push(source);
    }
    Ok(GeoLayer { doc, crs, units, shapes, area_sources: sources })
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// The rings of a GeoJSON geometry member, read with the `geojson` crate.
fn raw_geometry(g: Option<&Value>) -> std::result::Result<Vec<RawPolygon>, String> {
    let g = match g {
        None | Some(Value::Null) => return Err("no geometry: a terrain unit is a Polygon or MultiPolygon".into()),
        Some(g) => g,
    };
    let geom =
        serde_json::from_value::<geojson::Geometry>(g.clone()).map_err(|e| format!("not a GeoJSON geometry: {e}"))?;
    let ring = |r: &Vec<geojson::Position>| -> std::result::Result<Vec<[f64; 2]>, String> {
        r.iter()
            .map(|p| {
                let s = p.as_slice();
                if s.len() < 2 {
                    Err(format!("a position with {} coordinate(s): two are needed", s.len()))
                } else {
                    Ok([s[0], s[1]])
                }
            })
            .collect()
    };
    let poly = |rings: &Vec<Vec<geojson::Position>>| rings.iter().map(ring).collect::<std::result::Result<Vec<_>, _>>();
    match &geom.value {
        geojson::GeometryValue::Polygon { coordinates } => Ok(vec![poly(&coordinates.to_vec())?]),
        geojson::GeometryValue::MultiPolygon { coordinates } => coordinates.iter().map(poly).collect(),
        other => Err(format!("a {}: a terrain unit is a Polygon or MultiPolygon", other.type_name())),
    }
}

/// The suffix of design `k` (0-based) of `n`: none for one design, else `_1`, `_2`, ….
pub fn design_suffix(k: usize, n: usize) -> String {
    if n > 1 {
        format!("_{}", k + 1)
    } else {
        String::new()
    }
}

/// The GeoJSON output (one feature a line): the file as read, every member, geometry and property kept, with
/// `schema_version` as a foreign member of the collection, and on each
/// feature `area_ha`, `area_source` and, per design, [`RESULT_FIELDS`] (suffixed by
/// [`design_suffix`]). `results[d][i]` is design d's result on feature i.
pub fn geojson_output(layer: &GeoLayer, results: &[&[UnitResult]]) -> String {
    let mut doc = layer.doc.clone();
    // A foreign member of the FeatureCollection (RFC 7946 §6.1): GIS readers keep or ignore it.
    if let Some(obj) = doc.as_object_mut() {
        obj.insert("schema_version".into(), crate::version::SCHEMA_VERSION.into());
    }
    let features = doc.get_mut("features").and_then(Value::as_array_mut).expect("a checked FeatureCollection");
    for (i, f) in features.iter_mut().enumerate() {
        let obj = f.as_object_mut().expect("a checked feature");
        let props = obj.entry("properties").or_insert_with(|| Value::Object(Default::default()));
        if props.is_null() {
            *props = Value::Object(Default::default());
        }
        let p = props.as_object_mut().expect("checked properties");
        if let Some(a) = layer.units[i].area_ha {
            p.insert("area_ha".into(), a.into());
        }
        p.insert("area_source".into(), layer.area_sources[i].label().into());
        for (d, rs) in results.iter().enumerate() {
            let s = design_suffix(d, results.len());
            let r = &rs[i];
            p.insert(format!("p_go{s}"), r.p_go.into());
            p.insert(format!("p_go_low{s}"), r.p_go_low.into());
            p.insert(format!("p_go_high{s}"), r.p_go_high.into());
            p.insert(format!("go_at_mean{s}"), r.go_at_mean.into());
            p.insert(format!("most_broken{s}"), r.most_broken.map_or(Value::Null, |m| m.into()));
            p.insert(format!("most_broken_share{s}"), r.most_broken_share.into());
        }
    }
    feature_lines(&doc)
}

/// A FeatureCollection as GDAL writes one: the collection's members, then one feature a line.
fn feature_lines(doc: &Value) -> String {
    let obj = doc.as_object().expect("a checked FeatureCollection");
    let json = |v: &Value| serde_json::to_string(v).expect("JSON values serialise");
    let mut out = String::from("{\n");
    for (k, v) in obj.iter().filter(|(k, _)| k.as_str() != "features") {
        out.push_str(&format!("{}: {},\n", json(&Value::String(k.clone())), json(v)));
    }
    out.push_str("\"features\": [\n");
    let features = obj["features"].as_array().expect("checked features");
    for (i, f) in features.iter().enumerate() {
        out.push_str(&json(f));
        out.push_str(if i + 1 < features.len() { ",\n" } else { "\n" });
    }
    out.push_str("]\n}\n");
    out
}

mod frame;
mod units;
pub use frame::*;
pub use units::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crs_members_as_gdal_writes_them() {
        let m = |s: &str| Crs::of_member(Some(&serde_json::from_str(s).unwrap()));
        assert_eq!(
            m(r#"{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32647"}}"#).unwrap(),
            Crs::Metres { epsg: 32647 }
        );
        assert!(m(r#"{"type":"name","properties":{"name":"urn:ogc:def:crs:OGC:1.3:CRS84"}}"#).unwrap().is_lon_lat());
        assert!(m(r#"{"type":"EPSG","properties":{"code":4326}}"#).unwrap().is_lon_lat());
        assert!(Crs::of_member(None).unwrap().is_lon_lat());
        assert!(matches!(m(r#"{"type":"name","properties":{"name":"EPSG:2056"}}"#).unwrap(), Crs::Unknown { .. }));
        assert!(m(r#"{"type":"link","properties":{}}"#).is_err());
        assert!(Crs::of_flag("utm47").is_err());
        assert_eq!(Crs::of_flag("EPSG:32647").unwrap(), Crs::Metres { epsg: 32647 });
    }

    #[test]
    fn a_square_hectare_with_a_hole() {
        // 200 m × 100 m = 2 ha, less a 50 m × 20 m hole = 0.1 ha.
        let outer = vec![[0.0, 0.0], [200.0, 0.0], [200.0, 100.0], [0.0, 100.0], [0.0, 0.0]];
        let hole = vec![[10.0, 10.0], [10.0, 30.0], [60.0, 30.0], [60.0, 10.0], [10.0, 10.0]];
        let crs = Crs::Metres { epsg: 32647 };
        let s = check_polygons(&[vec![outer.clone(), hole]], Some(&crs)).unwrap();
        let (a, src) = area_ha(&s, &crs).unwrap();
        assert!((a - 1.9).abs() < 1e-12, "{a}");
        assert_eq!(src, AreaSource::Planar { epsg: 32647 });
        let mut open = outer.clone();
        open.pop();
        open.push([1.0, 0.0]);
        assert!(check_polygons(&[vec![open]], Some(&crs)).unwrap_err().contains("not closed"));
        let bow = vec![[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0], [0.0, 0.0]];
        assert!(check_polygons(&[vec![bow]], Some(&crs)).unwrap_err().contains("self-intersection"));
    }

    #[test]
    fn wkt_as_qgis_writes_it() {
        let p = wkt_polygons("Polygon ((0 0, 1 0, 1 1, 0 0))").unwrap();
        assert_eq!(p[0][0].len(), 4);
        assert!(wkt_polygons("POINT (1 2)").unwrap_err().contains("POINT"));
        assert!(wkt_polygons("POLYGON ((0 0, 1").is_err());
        assert_eq!(wkt_polygons("MultiPolygon (((0 0, 1 0, 1 1, 0 0)),((5 5, 6 5, 6 6, 5 5)))").unwrap().len(), 2);
    }

    /// WKB of a polygon of one ring, little-endian (as shapely writes it).
    fn wkb_polygon(ring: &[[f64; 2]]) -> Vec<u8> {
        let mut b = vec![1u8];
        b.extend(3u32.to_le_bytes());
        b.extend(1u32.to_le_bytes());
        b.extend((ring.len() as u32).to_le_bytes());
        for c in ring {
            b.extend(c[0].to_le_bytes());
            b.extend(c[1].to_le_bytes());
        }
        b
    }

    #[test]
    fn wkb_as_shapely_writes_it() {
        let ring = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0], [0.0, 0.0]];
        let p = wkb_polygons(&wkb_polygon(&ring)).unwrap();
        assert_eq!(p, vec![vec![ring.to_vec()]]);
        // A big-endian point: refused by its type.
        let mut point = vec![0u8];
        point.extend(1u32.to_be_bytes());
        point.extend(1.0f64.to_be_bytes());
        point.extend(2.0f64.to_be_bytes());
        assert_eq!(wkb_polygons(&point).unwrap_err(), "a Point: a terrain unit is a Polygon or MultiPolygon");
        assert!(wkb_polygons(&wkb_polygon(&ring)[..20]).unwrap_err().starts_with("not WKB"));
    }

    #[test]
    fn frames_read_as_units_files() {
        let f = Path::new("units");
        let names: Vec<String> =
            ["unit", "area_ha", "cohesion_kpa", "cohesion_kpa_sd", "planted"].map(String::from).into();
        let area = [2.0, 3.0];
        let cohesion = [1.5, f64::NAN];
        let frame = |unit: Vec<Cell>, sd: Vec<Cell>| Frame {
            names: names.clone(),
            cells: vec![
                Some(Cells::Objects(unit)),
                Some(Cells::Numbers(&area)),
                Some(Cells::Numbers(&cohesion)),
                Some(Cells::Objects(sd)),
                None,
            ],
            rows: 2,
            unit_field: None,
            shapes: FrameShapes::Table { crs: None },
        };
        let ok = frame_units(
            &frame(vec![Cell::Text("A".into()), Cell::Integer(7)], vec![Cell::Missing, Cell::Text("0.5".into())]),
            f,
        )
        .unwrap();
        let c = crate::model::TerrainField::CohesionKpa.index();
        assert_eq!((ok.specs[0].unit.as_str(), ok.specs[1].unit.as_str()), ("A", "7"));
        assert_eq!((ok.specs[0].mean[c], ok.specs[1].mean[c], ok.specs[1].sd[c]), (Some(1.5), None, Some(0.5)));
        assert_eq!((ok.specs[1].area_ha, ok.specs[1].line), (Some(3.0), 1));
        assert_eq!(ok.area_sources, vec![AreaSource::Given, AreaSource::Given]);
        for (unit, sd, needle) in [
            (
                vec![Cell::Text("A".into()), Cell::Text("A".into())],
                vec![Cell::Missing; 2],
                "units:row 1, column unit: unit `A` is also on row 0",
            ),
            (
                vec![Cell::Text("A".into()), Cell::Missing],
                vec![Cell::Missing; 2],
                "units:row 1, column unit: empty cell",
            ),
            (
                vec![Cell::Text("A".into()), Cell::Text("B".into())],
                vec![Cell::Missing, Cell::Number(-1.0)],
                "row 1, column cohesion_kpa_sd: cohesion_kpa_sd = -1 must not be negative",
            ),
            (
                vec![Cell::Text("A".into()), Cell::Text("B".into())],
                vec![Cell::Missing, Cell::Other("a boolean".into())],
                "must be a number, not a boolean",
            ),
        ] {
            let e = frame_units(&frame(unit, sd), f).unwrap_err();
            assert!(e.to_string().contains(needle), "{e}");
            assert_eq!(e.exit_code(), 2);
        }
        let typo: Vec<String> = ["unit", "cohesoin_kpa"].map(String::from).into();
        assert!(frame_columns(&typo, None, false, f).unwrap_err().to_string().contains("did you mean `cohesion_kpa`"));
        assert!(frame_columns(&typo[1..], None, false, f).unwrap_err().to_string().contains("missing column `unit`"));
    }

    #[test]
    fn a_geo_frame_gets_its_areas_from_its_polygons() {
        let f = Path::new("units");
        let square = wkb_polygon(&[[0.0, 0.0], [200.0, 0.0], [200.0, 100.0], [0.0, 100.0], [0.0, 0.0]]);
        let names = vec!["unit".to_string()];
        fn frame<'a>(names: &[String], crs: Option<Crs>, wkb: Vec<Option<&'a [u8]>>) -> Frame<'a> {
            Frame {
                names: names.to_vec(),
                cells: vec![Some(Cells::Objects(vec![Cell::Text("A".into())]))],
                rows: 1,
                unit_field: None,
                shapes: FrameShapes::Geo { wkb, column: "geometry".into(), crs },
            }
        }
        let r = frame_units(&frame(&names, Some(Crs::Metres { epsg: 32647 }), vec![Some(&square)]), f).unwrap();
        assert_eq!((r.specs[0].area_ha, &r.area_sources[0]), (Some(2.0), &AreaSource::Planar { epsg: 32647 }));
        let e = frame_units(&frame(&names, None, vec![Some(&square)]), f).unwrap_err().to_string();
        assert!(e.contains("column area_ha: no area_ha, and the frame has no CRS"), "{e}");
        let e = frame_units(&frame(&names, Some(Crs::Metres { epsg: 32647 }), vec![None]), f).unwrap_err().to_string();
        assert!(e.contains("row 0, column geometry: no geometry"), "{e}");
    }
}
