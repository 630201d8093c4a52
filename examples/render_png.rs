//! Renders trackopt's SVG figures to PNG with resvg, for viewing where SVG is awkward.
//!
//! ```sh
//! cargo run --release --example render_png -- results/figures            # PNGs next to the SVGs
//! cargo run --release --example render_png -- results/figures /tmp/png   # PNGs into /tmp/png
//! ```
//!
//! Text needs fonts. The example loads every TrueType/OpenType file under `/usr/share/fonts` (and
//! `$TRACKOPT_FONT_DIR` when set) and maps `sans-serif` to DejaVu Sans when it is there (Debian:
//! `apt-get install fonts-dejavu-core`). Without fonts the figures still render, without glyphs.
//! resvg is built without its system-font feature, so the files are read here, not by fontdb.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use resvg::tiny_skia::Pixmap;
use resvg::usvg::{self, fontdb};

fn font_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            font_files(&p, out);
        } else if p.extension().is_some_and(|e| matches!(e.to_str(), Some("ttf" | "otf" | "ttc"))) {
            out.push(p);
        }
    }
}

fn fonts() -> fontdb::Database {
    let mut db = fontdb::Database::new();
    let mut files = Vec::new();
    font_files(Path::new("/usr/share/fonts"), &mut files);
    if let Some(dir) = std::env::var_os("TRACKOPT_FONT_DIR") {
        font_files(Path::new(&dir), &mut files);
    }
    for f in files {
        if let Ok(data) = std::fs::read(&f) {
            db.load_font_data(data);
        }
    }
    if db.faces().any(|f| f.families.iter().any(|(name, _)| name == "DejaVu Sans")) {
        db.set_sans_serif_family("DejaVu Sans");
    }
    db
}

fn render(svg: &Path, png: &Path, options: &usvg::Options) -> Result<(), String> {
    let text = std::fs::read_to_string(svg).map_err(|e| format!("cannot read {}: {e}", svg.display()))?;
    let tree = usvg::Tree::from_str(&text, options).map_err(|e| format!("{}: {e}", svg.display()))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        Pixmap::new(size.width(), size.height()).ok_or_else(|| format!("{}: empty image", svg.display()))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.save_png(png).map_err(|e| format!("cannot write {}: {e}", png.display()))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(input) = args.first() else {
        eprintln!("usage: render_png SVG_DIR_OR_FILE [OUT_DIR]");
        return ExitCode::from(2);
    };
    let input = PathBuf::from(input);
    let svgs: Vec<PathBuf> = if input.is_dir() {
        let mut v: Vec<PathBuf> = match std::fs::read_dir(&input) {
            Ok(r) => r.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "svg")).collect(),
            Err(e) => {
                eprintln!("error: cannot read {}: {e}", input.display());
                return ExitCode::from(2);
            }
        };
        v.sort();
        v
    } else {
        vec![input.clone()]
    };
    let out_dir = args.get(1).map(PathBuf::from);
    if let Some(d) = &out_dir {
        if let Err(e) = std::fs::create_dir_all(d) {
            eprintln!("error: cannot create {}: {e}", d.display());
            return ExitCode::from(1);
        }
    }
    let db = fonts();
    let faces = db.len();
    let options = usvg::Options { fontdb: Arc::new(db), ..usvg::Options::default() };
    let mut failed = false;
    for svg in &svgs {
        let png = match &out_dir {
            Some(d) => d.join(svg.with_extension("png").file_name().unwrap_or_default()),
            None => svg.with_extension("png"),
        };
        match render(svg, &png, &options) {
            Ok(()) => println!("wrote {} ({faces} font faces)", png.display()),
            Err(e) => {
                eprintln!("error: {e}");
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
