//! `trackopt schema` and `trackopt init`.

use std::path::Path;

use crate::error::{Error, Result};
use crate::output::write_atomic;
use crate::problem::ProblemFile;

/// The bundled starting problem: every bound with a note on where it comes from.
pub const INIT_PROBLEM: &str = include_str!("../../problems/sepang-max-te.json");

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
            if path.exists() {
                return Err(Error::Argument(format!("--out {}: the file exists; not overwritten", path.display())));
            }
            write_atomic(path, INIT_PROBLEM)?;
            Ok(format!("wrote {}\n", path.display()))
        }
    }
}
