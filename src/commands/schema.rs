//! `trackopt schema` and `trackopt init`.

use std::path::Path;

use crate::error::{Error, Result};
use crate::problem::ProblemFile;

/// The bundled starting problem: `sepang-buildable`, the formulation an engineer would build to
/// (the paper's `sepang-max-te` plus a filled track and the peak-pressure limit), with notes on
/// its two added limits.
pub const INIT_PROBLEM: &str = include_str!("../../problems/sepang-buildable.json");

/// The JSON Schema of a problem file.
pub fn schema() -> String {
    let s = schemars::schema_for!(ProblemFile);
    super::to_json(&s)
}

/// What `trackopt schema KIND` describes: the problem file (the default), or the JSON one
/// command writes. Each output carries `schema_version` ([`crate::version`]).
pub const KINDS: [(&str, &str); 12] = [
    ("problem", "a problem file (the input of every command)"),
    ("result", "`solve --format json` and `solve --out DIR`'s result.json"),
    ("eval", "`eval --format json`"),
    ("sweep", "`sweep --format json`"),
    ("sensitivity", "`sensitivity --format json` and its result.json"),
    ("calibrate", "`calibrate --format json` and its result.json"),
    ("validate", "`validate --format json`"),
    ("map", "`map --format json`"),
    ("map-raster", "`map --raster … --format json`"),
    ("coverage", "`plot coverage --out FILE.json` (the coverage front)"),
    ("metrics", "`metrics --format json`"),
    ("reproduce", "`reproduce --format json`"),
];

/// The JSON Schema (draft 2020-12) of `kind` ([`KINDS`]); an unknown kind is an argument error
/// that lists them.
pub fn schema_of(kind: &str) -> Result<String> {
    use schemars::schema_for;
    let s = match kind {
        "problem" => schema_for!(ProblemFile),
        "result" => schema_for!(crate::api::SolveResult),
        "eval" => schema_for!(crate::api::Evaluation),
        "sweep" => schema_for!(crate::api::Sweep),
        "sensitivity" => schema_for!(crate::sensitivity::Sensitivity),
        "calibrate" => schema_for!(crate::calibrate::Calibration),
        "validate" => schema_for!(crate::validate::Validation),
        "map" => schema_for!(crate::map::MapResult),
        "map-raster" => schema_for!(super::map_raster::RasterResult),
        "coverage" => schema_for!(crate::place::CoverageFront),
        "metrics" => schema_for!(crate::api::Metrics),
        "reproduce" => schema_for!(crate::reproduce::Reproduction),
        other => {
            let names: Vec<&str> = KINDS.iter().map(|(k, _)| *k).collect();
            return Err(Error::Argument(format!(
                "schema: unknown kind `{}`; expected one of: {}",
                crate::error::excerpt(other),
                names.join(", ")
            )));
        }
    };
    Ok(super::to_json(&s))
}

/// Writes the starting problem to `out` (never over an existing file), or returns it.
pub fn init(out: Option<&Path>) -> Result<String> {
    match out {
        None => Ok(INIT_PROBLEM.to_string()),
        Some(path) => {
            // create_new: the check and the creation are one step, so an existing file is never
            // overwritten.
            use std::io::Write;
            let mut f = match std::fs::OpenOptions::new().write(true).create_new(true).open(path) {
                Ok(f) => f,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    return Err(Error::Argument(format!("--out {}: the file exists; not overwritten", path.display())))
                }
                Err(source) => return Err(Error::Write { path: path.to_path_buf(), source }),
            };
            if let Err(source) = f.write_all(INIT_PROBLEM.as_bytes()).and_then(|_| f.sync_all()) {
                let _ = std::fs::remove_file(path);
                return Err(Error::Write { path: path.to_path_buf(), source });
            }
            Ok(format!("wrote {}\n", path.display()))
        }
    }
}
