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
