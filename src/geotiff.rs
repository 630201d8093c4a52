//! Single-band GeoTIFF rasters in and out, in pure Rust (the image-rs `tiff` crate; no GDAL).
//!
//! # Reading ([`read`])
//!
//! - **Pixels:** 8-, 16-, 32- and 64-bit integers (signed or not) and 32- or 64-bit floats, in
//!   strips or tiles, uncompressed, Deflate, LZW or PackBits, chunky or planar; every value as an
//!   f64. A file of more than one band needs a band (`--band N`, counted from 1).
//! - **Grid:** the georeferencing of GeoTIFF 1.1: `ModelPixelScale` with one `ModelTiepoint`, or a
//!   `ModelTransformation` (rotation terms allowed). A TIFF without them is not a GeoTIFF and is
//!   refused.
//! - **CRS:** the `GeoKeyDirectory` (with its `GeoDoubleParams` and `GeoAsciiParams`), kept as it
//!   is and written back unchanged; its EPSG code (`ProjectedCSType`, else `GeographicType`)
//!   names it in messages and compares grids.
//! - **Nodata:** GDAL's `GDAL_NODATA` tag (ASCII, as GDAL and rasterio write it). A cell equal to
//!   it (compared in the file's own sample type), and every NaN of a float raster, is nodata: NaN
//!   in [`Raster::values`].
//!
//! # Writing ([`write_f32`])
//!
//! A Float32 band on the same grid and CRS as an input (the same georeferencing tags and
//! GeoKeys), Deflate-compressed strips, the nodata value as `GDAL_NODATA`, the band's name and
//! the run's settings as `GDAL_METADATA` items (rasterio's `descriptions` and `tags()`). The file is
//! written whole to a temporary file and renamed into place ([`crate::io::write_atomic_bytes`]);
//! an existing target that is not a regular file (a symbolic link, a device, a folder) is
//! refused.

use std::io::{BufReader, Cursor};
use std::path::{Path, PathBuf};

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::encoder::{colortype, Compression, DeflateLevel, TiffEncoder};
use tiff::tags::Tag;

use crate::error::{Error, Result};

/// The largest raster read or written, in cells (10⁸: a 10,000 × 10,000 grid).
pub const MAX_RASTER_CELLS: u64 = 100_000_000;

/// GeoKey ids of GeoTIFF 1.1 that trackopt reads.
const GT_MODEL_TYPE: u16 = 1024;
const GEOGRAPHIC_TYPE: u16 = 2048;
const PROJECTED_CS_TYPE: u16 = 3072;
/// GDAL's metadata tag (XML), where rasterio reads band descriptions and tags.
const GDAL_METADATA: u16 = 42112;

/// How a grid is placed: GeoTIFF's pixel scale and tie point, or a full transformation matrix.
#[derive(Clone, Debug, PartialEq)]
pub enum Georef {
    /// `ModelPixelScale` (sx, sy, sz) and one `ModelTiepoint` (i, j, k, x, y, z).
    ScaleTiepoint { scale: [f64; 3], tiepoint: [f64; 6] },
    /// `ModelTransformation`, a 4 × 4 matrix by rows.
    Transformation([f64; 16]),
}

impl Georef {
    /// The affine transform from (column, row) to model coordinates in rasterio's order
    /// (a, b, c, d, e, f): x = a·col + b·row + c, y = d·col + e·row + f.
    pub fn affine(&self) -> [f64; 6] {
        match self {
            Georef::ScaleTiepoint { scale, tiepoint } => {
                let [sx, sy, _] = *scale;
                let [i, j, _, x, y, _] = *tiepoint;
                [sx, 0.0, x - i * sx, 0.0, -sy, y + j * sy]
            }
            Georef::Transformation(m) => [m[0], m[1], m[3], m[4], m[5], m[7]],
        }
    }
}

/// The GeoKeys of a file, kept as stored.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct GeoKeys {
    /// `GeoKeyDirectory`: the header and the key entries; empty when the file has none.
    pub directory: Vec<u16>,
    pub doubles: Option<Vec<f64>>,
    pub ascii: Option<String>,
}

impl GeoKeys {
    /// The value of a key stored in the directory itself (location 0).
    pub fn key(&self, id: u16) -> Option<u16> {
        self.directory.get(4..)?.chunks_exact(4).find(|e| e[0] == id && e[1] == 0 && e[2] == 1).map(|e| e[3])
    }

    /// The CRS's EPSG code: `ProjectedCSType`, else `GeographicType`; `None` for a user-defined
    /// CRS (32767) or none.
    pub fn epsg(&self) -> Option<u16> {
        let ok = |v: u16| (v != 0 && v != 32767).then_some(v);
        match self.key(GT_MODEL_TYPE) {
            Some(1) => self.key(PROJECTED_CS_TYPE).and_then(ok),
            Some(2) => self.key(GEOGRAPHIC_TYPE).and_then(ok),
            _ => self.key(PROJECTED_CS_TYPE).or(self.key(GEOGRAPHIC_TYPE)).and_then(ok),
        }
    }

    /// The CRS as messages name it: `EPSG:32647`, "a user-defined CRS" or "no CRS".
    pub fn describe(&self) -> String {
        match (self.epsg(), self.directory.is_empty()) {
            (Some(c), _) => format!("EPSG:{c}"),
            (None, true) => "no CRS".into(),
            (None, false) => "a user-defined CRS".into(),
        }
    }

    /// Whether two files have the same CRS: the same EPSG code and model type when both have
    /// one, else the same keys and parameters.
    pub fn same_crs(&self, other: &GeoKeys) -> bool {
        match (self.epsg(), other.epsg()) {
            (Some(a), Some(b)) => a == b && self.key(GT_MODEL_TYPE) == other.key(GT_MODEL_TYPE),
            (None, None) => self == other,
            _ => false,
        }
    }
}

/// A raster's grid: its size, placement and CRS.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub width: u32,
    pub height: u32,
    pub georef: Georef,
    pub geokeys: GeoKeys,
}

impl Grid {
    /// The number of cells.
    pub fn cells(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// How `other` differs from this grid, if it does: the size, the transform (each term within
    /// a millionth of a cell) or the CRS.
    pub fn difference(&self, other: &Grid) -> Option<String> {
        if (self.width, self.height) != (other.width, other.height) {
            return Some(format!(
                "its size {} × {} cells (width × height) is not {} × {}",
                other.width, other.height, self.width, self.height
            ));
        }
        let (a, b) = (self.georef.affine(), other.georef.affine());
        let cell = a[0].abs().max(a[1].abs()).max(a[3].abs()).max(a[4].abs());
        if a.iter().zip(&b).any(|(x, y)| {
            !matches!(
                (x - y).abs().partial_cmp(&(1e-6 * cell)),
                Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
            )
        }) {
            let show = |t: [f64; 6]| t.map(|v| v.to_string()).join(", ");
            return Some(format!("its transform ({}) is not ({})", show(b), show(a)));
        }
        if !self.geokeys.same_crs(&other.geokeys) {
            return Some(format!("its CRS ({}) is not {}", other.geokeys.describe(), self.geokeys.describe()));
        }
        None
    }

    /// The grid as a report line: size, cell size, origin and CRS.
    pub fn describe(&self) -> String {
        let t = self.georef.affine();
        format!(
            "{} × {} cells of {} × {}, upper-left corner ({}, {}), {}",
            self.width,
            self.height,
            t[0].abs(),
            t[4].abs(),
            t[2],
            t[5],
            self.geokeys.describe()
        )
    }
}

/// One band of a GeoTIFF: its grid and its values, row by row from the top (NaN: nodata).
#[derive(Clone, Debug)]
pub struct Raster {
    pub grid: Grid,
    pub values: Vec<f64>,
    /// The file's sample type, e.g. "Int16" or "Float32".
    pub sample_type: &'static str,
    /// The file's `GDAL_NODATA`, if any.
    pub nodata: Option<f64>,
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::Input { file: path.to_path_buf(), field: String::new(), message: message.into() }
}

fn tiff_err(path: &Path, e: tiff::TiffError) -> Error {
    match e {
        tiff::TiffError::IoError(source) => Error::Read { path: path.to_path_buf(), source },
        e => bad(path, format!("not a TIFF that trackopt can read: {e}")),
    }
}

/// Reads band `band` (from 1; `None`: the only band) of a GeoTIFF (module documentation).
/// Errors name the file: not a regular file, not a TIFF, not a GeoTIFF, more than one band and
/// no band chosen, a band it does not have, more than [`MAX_RASTER_CELLS`] cells.
pub fn read(path: &Path, band: Option<u32>) -> Result<Raster> {
    let rerr = |source| Error::Read { path: path.to_path_buf(), source };
    let meta = std::fs::metadata(path).map_err(rerr)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a folder" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(rerr(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is {kind}; only regular files are read"),
        )));
    }
    let file = std::fs::File::open(path).map_err(rerr)?;
    let mut dec = Decoder::new(BufReader::new(file)).map_err(|e| tiff_err(path, e))?.with_limits(Limits::unlimited());
    let (width, height) = dec.dimensions().map_err(|e| tiff_err(path, e))?;
    let cells = u64::from(width) * u64::from(height);
    if cells == 0 || cells > MAX_RASTER_CELLS {
        return Err(bad(
            path,
            format!("{width} × {height} cells is outside the allowed range [1, {MAX_RASTER_CELLS}] cells"),
        ));
    }
    let samples: u32 = dec.find_tag_unsigned(Tag::SamplesPerPixel).map_err(|e| tiff_err(path, e))?.unwrap_or(1);
    let band = match (band, samples) {
        (None, 1) => 1,
        (None, n) => {
            return Err(bad(path, format!("the raster has {n} bands; choose one with --band N (1 to {n})")));
        }
        (Some(b), n) if b == 0 || b > n => {
            return Err(bad(path, format!("--band {b} is outside the raster's bands [1, {n}]")));
        }
        (Some(b), _) => b,
    };
    let georef = georef(&mut dec, path)?;
    let geokeys = GeoKeys {
        directory: dec
            .find_tag(Tag::GeoKeyDirectoryTag)
            .ok()
            .flatten()
            .map_or(Ok(Vec::new()), |v| v.into_u16_vec())
            .map_err(|e| tiff_err(path, e))?,
        doubles: dec
            .find_tag(Tag::GeoDoubleParamsTag)
            .ok()
            .flatten()
            .map(|v| v.into_f64_vec())
            .transpose()
            .map_err(|e| tiff_err(path, e))?,
        ascii: dec
            .find_tag(Tag::GeoAsciiParamsTag)
            .ok()
            .flatten()
            .map(|v| v.into_string())
            .transpose()
            .map_err(|e| tiff_err(path, e))?,
    };
    if !geokeys.directory.is_empty() && (geokeys.directory.len() < 4 || !geokeys.directory.len().is_multiple_of(4)) {
        return Err(bad(
            path,
            format!("a GeoKeyDirectory of {} values is not a list of keys", geokeys.directory.len()),
        ));
    }
    let nodata = match dec.find_tag(Tag::GdalNodata).ok().flatten() {
        None => None,
        Some(v) => {
            let text = v.into_string().map_err(|e| tiff_err(path, e))?;
            let t = text.trim().trim_end_matches('\0').trim();
            Some(parse_nodata(t).ok_or_else(|| bad(path, format!("GDAL_NODATA `{t}` is not a number")))?)
        }
    };
    let planar = dec.find_tag_unsigned::<u16>(Tag::PlanarConfiguration).map_err(|e| tiff_err(path, e))?.unwrap_or(1);
    let mut result = DecodingResult::U8(Vec::new());
    let layout = dec.read_image_to_buffer(&mut result).map_err(|e| tiff_err(path, e))?;
    if samples > 1 && planar == 2 && result.as_buffer(0).as_bytes().len() < layout.complete_len {
        return Err(bad(path, "the raster's bands could not all be decoded".to_string()));
    }
    let n = cells as usize;
    let (stride, offset) = match (samples, planar) {
        (1, _) => (1, 0),
        (_, 2) => (1, (band as usize - 1) * n),
        (s, _) => (s as usize, band as usize - 1),
    };
    macro_rules! take {
        ($v:expr, $name:expr, $is_nodata:expr) => {{
            let v = $v;
            if v.len() < offset + (n - 1) * stride + 1 {
                return Err(bad(path, format!("{} values decoded, fewer than the raster's {n} cells", v.len())));
            }
            let is_nodata = $is_nodata;
            let values: Vec<f64> = (0..n)
                .map(|i| v[offset + i * stride])
                .map(|x| if is_nodata(x) { f64::NAN } else { x as f64 })
                .collect();
            (values, $name)
        }};
    }
    let nd = nodata;
    let int_nodata = |x: f64| nd.is_some_and(|d| d == x);
    let (values, sample_type) = match result {
        DecodingResult::U8(v) => take!(v, "Byte", |x: u8| int_nodata(f64::from(x))),
        DecodingResult::I8(v) => take!(v, "Int8", |x: i8| int_nodata(f64::from(x))),
        DecodingResult::U16(v) => take!(v, "UInt16", |x: u16| int_nodata(f64::from(x))),
        DecodingResult::I16(v) => take!(v, "Int16", |x: i16| int_nodata(f64::from(x))),
        DecodingResult::U32(v) => take!(v, "UInt32", |x: u32| int_nodata(f64::from(x))),
        DecodingResult::I32(v) => take!(v, "Int32", |x: i32| int_nodata(f64::from(x))),
        DecodingResult::U64(v) => take!(v, "UInt64", |x: u64| int_nodata(x as f64)),
        DecodingResult::I64(v) => take!(v, "Int64", |x: i64| int_nodata(x as f64)),
        DecodingResult::F16(v) => {
            let v: Vec<f32> = v.into_iter().map(f32::from).collect();
            take!(v, "Float16", |x: f32| x.is_nan() || nd.is_some_and(|d| d as f32 == x))
        }
        DecodingResult::F32(v) => take!(v, "Float32", |x: f32| x.is_nan() || nd.is_some_and(|d| d as f32 == x)),
        DecodingResult::F64(v) => take!(v, "Float64", |x: f64| x.is_nan() || nd.is_some_and(|d| d == x)),
    };
    Ok(Raster { grid: Grid { width, height, georef, geokeys }, values, sample_type, nodata })
}

/// `GDAL_NODATA` text: a number, `nan`, `inf` or `-inf` in any case.
fn parse_nodata(t: &str) -> Option<f64> {
    match t.to_ascii_lowercase().as_str() {
        "nan" | "-nan" => Some(f64::NAN),
        "inf" | "+inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        s => s.parse().ok(),
    }
}

fn georef<R: std::io::Read + std::io::Seek>(dec: &mut Decoder<R>, path: &Path) -> Result<Georef> {
    let f64s = |dec: &mut Decoder<R>, tag| -> Result<Option<Vec<f64>>> {
        dec.find_tag(tag)
            .map_err(|e| tiff_err(path, e))?
            .map(|v| v.into_f64_vec())
            .transpose()
            .map_err(|e| tiff_err(path, e))
    };
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if let Some(m) = f64s(dec, Tag::ModelTransformationTag)? {
        if m.len() != 16 || !finite(&m) {
            return Err(bad(path, format!("ModelTransformation: {} values, expected 16 finite numbers", m.len())));
        }
        let g = Georef::Transformation(m.try_into().expect("16 values"));
        let t = g.affine();
        if t[0] * t[4] - t[1] * t[3] == 0.0 {
            return Err(bad(path, "ModelTransformation: the cells have no area (a singular transform)"));
        }
        return Ok(g);
    }
    match (f64s(dec, Tag::ModelPixelScaleTag)?, f64s(dec, Tag::ModelTiepointTag)?) {
        (Some(s), Some(t)) => {
            if s.len() != 3 || !finite(&s) || s[0] == 0.0 || s[1] == 0.0 {
                return Err(bad(path, "ModelPixelScale: expected three finite numbers, the first two not 0"));
            }
            if t.len() != 6 || !finite(&t) {
                return Err(bad(
                    path,
                    format!(
                        "ModelTiepoint: {} values; trackopt reads one tie point (6 finite numbers), not ground \
                         control points",
                        t.len()
                    ),
                ));
            }
            Ok(Georef::ScaleTiepoint { scale: s.try_into().expect("3"), tiepoint: t.try_into().expect("6") })
        }
        _ => Err(bad(
            path,
            "a TIFF without georeferencing (no ModelPixelScale and ModelTiepoint, no ModelTransformation): not a \
             GeoTIFF",
        )),
    }
}

/// What [`write_f32`] writes besides the values: the nodata value and `GDAL_METADATA` items.
#[derive(Clone, Debug)]
pub struct WriteOptions {
    /// The nodata value (written as `GDAL_NODATA`); every NaN of the values is written as it.
    pub nodata: f32,
    /// The band's description (rasterio's `descriptions[0]`).
    pub band_name: String,
    /// Dataset metadata items (rasterio's `tags()`): name, value.
    pub items: Vec<(String, String)>,
}

/// XML text in 7-bit ASCII (a TIFF ASCII tag): markup characters and every non-ASCII character
/// as character references.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c if c.is_ascii() && !c.is_ascii_control() => out.push(c),
            c => out.push_str(&format!("&#{};", u32::from(c))),
        }
    }
    out
}

/// The file [`write_f32`] writes, in memory.
pub fn encode_f32(grid: &Grid, values: &[f32], opts: &WriteOptions) -> std::result::Result<Vec<u8>, String> {
    if values.len() != grid.cells() {
        return Err(format!("{} values for {} cells", values.len(), grid.cells()));
    }
    let data: Vec<f32> = values.iter().map(|v| if v.is_nan() { opts.nodata } else { *v }).collect();
    let mut buf = Cursor::new(Vec::new());
    let e = |e: tiff::TiffError| e.to_string();
    let mut enc = TiffEncoder::new(&mut buf).map_err(e)?.with_compression(Compression::Deflate(DeflateLevel::Balanced));
    let mut img = enc.new_image::<colortype::Gray32Float>(grid.width, grid.height).map_err(e)?;
    // About 64 KiB of values a strip.
    img.rows_per_strip((16_384 / grid.width.max(1)).max(1)).map_err(e)?;
    let dir = img.encoder();
    match &grid.georef {
        Georef::ScaleTiepoint { scale, tiepoint } => {
            dir.write_tag(Tag::ModelPixelScaleTag, &scale[..]).map_err(e)?;
            dir.write_tag(Tag::ModelTiepointTag, &tiepoint[..]).map_err(e)?;
        }
        Georef::Transformation(m) => dir.write_tag(Tag::ModelTransformationTag, &m[..]).map_err(e)?,
    }
    let keys = &grid.geokeys;
    if !keys.directory.is_empty() {
        dir.write_tag(Tag::GeoKeyDirectoryTag, &keys.directory[..]).map_err(e)?;
    }
    if let Some(d) = &keys.doubles {
        dir.write_tag(Tag::GeoDoubleParamsTag, &d[..]).map_err(e)?;
    }
    if let Some(a) = &keys.ascii {
        // A TIFF ASCII tag is 7-bit: any other character (never in an EPSG citation) as `?`.
        let a: String =
            a.trim_end_matches('\0').chars().map(|c| if c.is_ascii() && c != '\0' { c } else { '?' }).collect();
        dir.write_tag(Tag::GeoAsciiParamsTag, a.as_str()).map_err(e)?;
    }
    let nodata = if opts.nodata.is_nan() { "nan".to_string() } else { opts.nodata.to_string() };
    dir.write_tag(Tag::GdalNodata, nodata.as_str()).map_err(e)?;
    let mut xml = String::from("<GDALMetadata>");
    for (k, v) in &opts.items {
        xml.push_str(&format!("<Item name=\"{}\">{}</Item>", xml_escape(k), xml_escape(v)));
    }
    xml.push_str(&format!(
        "<Item name=\"DESCRIPTION\" sample=\"0\" role=\"description\">{}</Item>",
        xml_escape(&opts.band_name)
    ));
    xml.push_str("</GDALMetadata>");
    dir.write_tag(Tag::Unknown(GDAL_METADATA), xml.as_str()).map_err(e)?;
    img.write_data(&data).map_err(e)?;
    Ok(buf.into_inner())
}

/// Writes a Float32 GeoTIFF of `values` (row by row from the top; NaN: nodata) on `grid`,
/// atomically, never over a link or a device ([`crate::io::write_atomic_bytes`]).
pub fn write_f32(path: &Path, grid: &Grid, values: &[f32], opts: &WriteOptions) -> Result<()> {
    let bytes = encode_f32(grid, values, opts)
        .map_err(|m| Error::Write { path: PathBuf::from(path), source: std::io::Error::other(m) })?;
    crate::io::write_atomic_bytes(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(w: u32, h: u32) -> Grid {
        Grid {
            width: w,
            height: h,
            georef: Georef::ScaleTiepoint {
                scale: [30.0, 30.0, 0.0],
                tiepoint: [0.0, 0.0, 0.0, 700_000.0, 300_000.0, 0.0],
            },
            geokeys: GeoKeys {
                directory: vec![1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 32647],
                doubles: None,
                ascii: Some("WGS 84 / UTM zone 47N|".into()),
            },
        }
    }

    #[test]
    fn a_written_raster_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let g = grid(7, 5);
        let v: Vec<f32> = (0..35).map(|i| if i == 3 { f32::NAN } else { i as f32 / 35.0 }).collect();
        let path = dir.path().join("p.tif");
        let opts =
            WriteOptions { nodata: -9999.0, band_name: "p_go".into(), items: vec![("A&B".into(), "<x> ≤ 1".into())] };
        write_f32(&path, &g, &v, &opts).unwrap();
        let r = read(&path, None).unwrap();
        assert_eq!(r.grid, g);
        assert_eq!(r.grid.geokeys.epsg(), Some(32647));
        assert_eq!((r.sample_type, r.nodata), ("Float32", Some(-9999.0)));
        for (a, b) in r.values.iter().zip(&v) {
            assert!((a.is_nan() && b.is_nan()) || *a == f64::from(*b), "{a} {b}");
        }
        assert_eq!(g.georef.affine(), [30.0, 0.0, 700_000.0, 0.0, -30.0, 300_000.0]);
        assert!(g.difference(&g).is_none());
        let mut other = g.clone();
        other.geokeys.directory[15] = 32648;
        assert!(g.difference(&other).unwrap().contains("EPSG:32648"));
        assert!(g.difference(&grid(7, 6)).unwrap().contains("7 × 6"));
        // A symbolic link is never replaced.
        #[cfg(unix)]
        {
            let link = dir.path().join("l.tif");
            std::os::unix::fs::symlink(&path, &link).unwrap();
            assert!(write_f32(&link, &g, &v, &opts).unwrap_err().to_string().contains("in the way"));
        }
    }

    #[test]
    fn geokeys_name_their_crs() {
        let geo = GeoKeys { directory: vec![1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326], ..Default::default() };
        assert_eq!(geo.describe(), "EPSG:4326");
        assert_eq!(GeoKeys::default().describe(), "no CRS");
        let user = GeoKeys { directory: vec![1, 1, 0, 1, 3072, 0, 1, 32767], ..Default::default() };
        assert_eq!(user.describe(), "a user-defined CRS");
        assert_eq!(parse_nodata("-9999"), Some(-9999.0));
        assert!(parse_nodata("NaN").unwrap().is_nan());
        assert_eq!(parse_nodata("x"), None);
    }
}
