//! `trackopt calibrate`: fit terrain (and unknown vehicle) parameters to field measurements
//! ([`crate::calibrate`]), print the report and optionally write it with the calibrated terrain.

use std::path::Path;

use super::{to_json, Format};
use crate::calibrate::{plot, report, Calibration};
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::progress::Progress;

/// Files `--out DIR` writes, in order.
pub const OUTPUT_FILES: [&str; 4] = ["report.md", "result.json", "calibrated.json", "fit.svg"];

/// The calibrated terrain as a terrain file: the model's form of a terrain, all six fields and the
/// shear law, which a problem's `terrain.file` reads back.
pub fn terrain_file(c: &Calibration) -> String {
    to_json(&c.terrain)
}

/// The contents of the files of `--out`, named as in [`OUTPUT_FILES`].
pub fn outputs(c: &Calibration) -> Result<Vec<(&'static str, String)>> {
    Ok(vec![
        (OUTPUT_FILES[0], report::render(c)),
        (OUTPUT_FILES[1], to_json(c)),
        (OUTPUT_FILES[2], terrain_file(c)),
        (OUTPUT_FILES[3], plot::svg(c)?),
    ])
}

/// What `calibrate` without `--out` adds to its text report: nothing was written, and how to.
pub const NOT_WRITTEN: &str = "\nNothing was written: run with `--out DIR` to write the calibrated terrain as \
DIR/calibrated.json, with report.md, result.json and fit.svg.\n";

/// Runs `calibrate`, reporting its stages to `progress`.
pub fn run(problem: &Problem, format: Format, out: Option<&Path>, progress: &dyn Progress) -> Result<String> {
    if format == Format::Csv {
        return Err(Error::Argument("--format csv: calibrate prints `text` or `json`".into()));
    }
    let c = crate::api::calibrate(problem, &crate::api::CalibrateOptions::default(), progress)?;
    let files = outputs(&c)?;
    if let Some(dir) = out {
        crate::io::write_set(dir, &files)?;
    }
    Ok(match format {
        Format::Json => files[1].1.clone(),
        _ if out.is_none() => format!("{}{NOT_WRITTEN}", files[0].1),
        _ => files[0].1.clone(),
    })
}
