//! `trackopt calibrate`: fit terrain (and unknown vehicle) parameters to field measurements
//! ([`mod@crate::calibrate`]), print the report and optionally write it with the calibrated terrain.

use std::path::{Path, PathBuf};

use super::{to_json, Format};
use crate::calibrate::Calibration;
use crate::plot::calibration as plot;
use crate::report::calibration as report;
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::progress::Progress;
use crate::report::{Figure, HtmlOptions};

/// Files `--out DIR` writes, in order.
pub const OUTPUT_FILES: [&str; 5] = ["report.md", "result.json", "calibrated.json", "fit.svg", "report.html"];
/// The file `--out DIR --png` adds: fit.svg rasterised (as `trackopt plot --out FILE.png`).
pub const PNG_FILE: &str = "fit.png";

/// What `trackopt calibrate` prints and writes.
#[derive(Clone, Debug, Default)]
pub struct CalibrateRunOptions {
    pub format: Format,
    /// `--out DIR`: the files of [`OUTPUT_FILES`]; without it nothing is written.
    pub out: Option<PathBuf>,
    /// `--png`: with `out`, the figure as [`PNG_FILE`] too.
    pub png: bool,
}

/// The calibrated terrain as a terrain file: the model's form of a terrain, all six fields and the
/// shear law, which a problem's `terrain.file` reads back.
pub fn terrain_file(c: &Calibration) -> String {
    to_json(&c.terrain)
}

/// The contents of the files of `--out`, named as in [`OUTPUT_FILES`].
/// `problem` is the calibrated problem, embedded in report.html (its paths rebased to `dir`).
pub fn outputs(problem: &Problem, c: &Calibration, dir: &Path) -> Result<Vec<(&'static str, String)>> {
    let svg = plot::svg(c, &crate::calibrate::fit_curves(c))?;
    let json = to_json(c);
    let mut doc = report::doc(c);
    doc.section("Figures");
    doc.figure(Figure {
        title: format!("Calibrated fit of {}", c.name),
        caption: "Measured points, the calibrated model, its leave-one-out predictions and the start terrain \
                  against slip."
            .into(),
        svg: svg.clone(),
        file: Some(OUTPUT_FILES[3].to_string()),
    });
    let html = doc.html(&HtmlOptions {
        problem: Some(to_json(&super::solve::rebased(problem, dir))),
        result: Some(json.clone()),
        rerun: Some("trackopt calibrate report.html".into()),
        provenance: super::solve::provenance(problem),
    });
    Ok(vec![
        (OUTPUT_FILES[0], doc.markdown()),
        (OUTPUT_FILES[1], json),
        (OUTPUT_FILES[2], terrain_file(c)),
        (OUTPUT_FILES[3], svg),
        (OUTPUT_FILES[4], html),
    ])
}

/// What `calibrate` without `--out` adds to its text report: nothing was written, and how to.
pub const NOT_WRITTEN: &str = "\nNothing was written: run with `--out DIR` to write the calibrated terrain as \
DIR/calibrated.json, with report.md, report.html, result.json and fit.svg.\n";

/// What `calibrate` produced: the printed report, and what it tells on standard error (that a
/// PNG was rasterised without any font, [`crate::plot::NO_FONTS_NOTE`]).
pub struct CalibrateRun {
    pub output: String,
    pub note: String,
}

/// Runs `calibrate`, reporting its stages to `progress`. Every file is made before any is
/// written, and the set is written whole or not at all.
pub fn run(problem: &Problem, opts: &CalibrateRunOptions, progress: &dyn Progress) -> Result<CalibrateRun> {
    let (format, out) = (opts.format, opts.out.as_deref());
    if format == Format::Csv {
        return Err(Error::Argument("--format csv: calibrate prints `text` or `json`".into()));
    }
    if opts.png && out.is_none() {
        return Err(Error::Argument("--png: give --out DIR, the folder fit.png is written into".into()));
    }
    let c = crate::api::calibrate(problem, &crate::api::CalibrateOptions::default(), progress)?;
    let mut note = String::new();
    if let Some(dir) = out {
        let mut files: Vec<(&str, Vec<u8>)> =
            outputs(problem, &c, dir)?.into_iter().map(|(name, text)| (name, text.into_bytes())).collect();
        if opts.png {
            let svg = std::str::from_utf8(&files[3].1).map_err(|e| Error::Runtime(format!("fit.svg: {e}")))?;
            let png = crate::plot::png::svg_to_png(svg)?;
            if png.fonts == 0 {
                note.push_str(crate::plot::NO_FONTS_NOTE);
            }
            files.push((PNG_FILE, png.png));
        }
        crate::io::write_set(dir, &files)?;
    }
    let output = match format {
        Format::Json => to_json(&c),
        _ if out.is_none() => format!("{}{NOT_WRITTEN}", report::render(&c)),
        _ => report::render(&c),
    };
    Ok(CalibrateRun { output, note })
}
