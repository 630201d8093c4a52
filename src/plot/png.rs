//! PNG output of `plot --out x.png`: the SVG drawn as usual, rasterised with resvg.
//!
//! resvg lays text out with the fonts of a font database. trackopt builds no font library and
//! needs no fontconfig: it loads the TrueType and OpenType files of the usual system font folders
//! (`/usr/share/fonts`, `/usr/local/share/fonts`, `~/.fonts`, `~/.local/share/fonts`, macOS's
//! `/Library/Fonts` and `/System/Library/Fonts`, Windows' `C:\Windows\Fonts`). The figures ask for
//! `sans-serif`; the database maps it to DejaVu Sans, Liberation Sans or Arial when present, else
//! to the first sans font found. On a machine without fonts the PNG is still written, with the
//! lines and markers but without text, and [`Rendered::fonts`] is 0 so the command can say so.

use std::path::{Path, PathBuf};

use resvg::usvg::{self, fontdb};

use crate::error::{Error, Result};

/// A rasterised figure.
pub struct Rendered {
    pub png: Vec<u8>,
    /// Font faces loaded for the text.
    pub fonts: usize,
}

fn font_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> =
        ["/usr/share/fonts", "/usr/local/share/fonts", "/Library/Fonts", "/System/Library/Fonts", "C:\\Windows\\Fonts"]
            .iter()
            .map(PathBuf::from)
            .collect();
    if let Some(home) = std::env::var_os("HOME") {
        let home = PathBuf::from(home);
        dirs.push(home.join(".fonts"));
        dirs.push(home.join(".local/share/fonts"));
    }
    dirs
}

/// Loads every `.ttf`, `.otf`, `.ttc` under `dir` (at most 8 folders deep) into `db`.
fn load_dir(db: &mut fontdb::Database, dir: &Path, depth: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let path = e.path();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() && depth < 8 {
            load_dir(db, &path, depth + 1);
        } else if kind.is_file() {
            let ext = path.extension().map(|x| x.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
            if matches!(ext.as_str(), "ttf" | "otf" | "ttc") {
                if let Ok(data) = std::fs::read(&path) {
                    db.load_font_data(data);
                }
            }
        }
    }
}

/// The system fonts, with `sans-serif` mapped to a common sans face that is present.
fn font_database() -> fontdb::Database {
    let mut db = fontdb::Database::new();
    for d in font_dirs() {
        load_dir(&mut db, &d, 0);
    }
    let has =
        |db: &fontdb::Database, family: &str| db.faces().any(|f| f.families.iter().any(|(name, _)| name == family));
    let sans = ["DejaVu Sans", "Liberation Sans", "Arial", "Helvetica", "Noto Sans"]
        .into_iter()
        .find(|f| has(&db, f))
        .map(str::to_string)
        .or_else(|| db.faces().flat_map(|f| f.families.iter()).map(|(n, _)| n.clone()).find(|n| n.contains("Sans")));
    if let Some(s) = sans {
        db.set_sans_serif_family(s);
    }
    db
}

/// Rasterises an SVG document to PNG at its own size.
pub fn svg_to_png(svg: &str) -> Result<Rendered> {
    let mut options = usvg::Options::default();
    let db = font_database();
    let fonts = db.len();
    options.fontdb = std::sync::Arc::new(db);
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| Error::Runtime(format!("cannot read the SVG: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| Error::Runtime(format!("cannot make a {}×{} image", size.width(), size.height())))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
    let png = pixmap.encode_png().map_err(|e| Error::Runtime(format!("cannot encode the PNG: {e}")))?;
    Ok(Rendered { png, fonts })
}

/// What an output path asks for: SVG (`.svg` or no extension) or PNG (`.png`); anything else is
/// refused, naming the two that work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Svg,
    Png,
}

impl ImageFormat {
    pub fn of(path: &Path) -> Result<ImageFormat> {
        match path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()) {
            None => Ok(ImageFormat::Svg),
            Some(e) if e == "svg" => Ok(ImageFormat::Svg),
            Some(e) if e == "png" => Ok(ImageFormat::Png),
            Some(e) => Err(Error::Argument(format!(
                "--out {}: cannot write `.{e}` figures; name the file `.svg` (SVG) or `.png` (PNG)",
                path.display()
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_from_extension() {
        assert_eq!(ImageFormat::of(Path::new("a/x.PNG")).unwrap(), ImageFormat::Png);
        assert_eq!(ImageFormat::of(Path::new("x.svg")).unwrap(), ImageFormat::Svg);
        assert_eq!(ImageFormat::of(Path::new("x")).unwrap(), ImageFormat::Svg);
        let e = ImageFormat::of(Path::new("x.pdf")).unwrap_err().to_string();
        assert!(e.contains("`.pdf`") && e.contains(".png"), "{e}");
    }

    #[test]
    fn rasterises_to_png() {
        let svg = r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect x="0" y="0" width="20" height="20" fill="#000000"/></svg>"##;
        let r = svg_to_png(svg).unwrap();
        assert!(r.png.starts_with(b"\x89PNG"));
        assert!(svg_to_png("<not svg").is_err());
    }
}
