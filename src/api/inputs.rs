//! Inputs as a program built on trackopt receives them, outside of files: a design given as JSON
//! already parsed (a solve's result, a problem, a bare design), JSON text with line and column in
//! its errors, and the text helpers its messages are written with.
//!
//! ```
//! use trackopt::{design_from_json, parse_json_text, Problem};
//! use std::path::Path;
//!
//! let problem = Problem::from_path("problems/sepang-table6.json")?;
//! let mut design = serde_json::to_value(&problem.design).unwrap();
//! design["track_width_m"] = 0.4.into();
//! let d = design_from_json(&serde_json::json!({ "design": design }), Path::new("<mine>"))?;
//! assert_eq!(problem.clone().with_design(&d).design.track_width_m, 0.4);
//! let e = parse_json_text::<serde_json::Value>("{\"a\": }", Path::new("<mine>")).unwrap_err();
//! assert!(e.to_string().contains("<mine>"), "{e}");
//! # Ok::<(), trackopt::Error>(())
//! ```

use std::path::Path;

use crate::error::Result;

pub use crate::error::{excerpt, tidy};
pub use crate::problem::{DesignFile, VALUE_NAME};
pub use crate::progress::StopReason;

/// Reads a design file as `--design FILE` does: a solve's `result.json` (its design, and its
/// objective's slip), a problem file (its `design`) or a bare design object.
pub fn read_design(path: &Path) -> Result<DesignFile> {
    crate::problem::read_design_file(path)
}

/// [`read_design`] of JSON already parsed; `name` names it in errors.
pub fn design_from_json(value: &serde_json::Value, name: &Path) -> Result<DesignFile> {
    crate::problem::design_from_value(value, name)
}

/// Parses JSON text into `T`; an error names `name`, the line and the column.
pub fn parse_json_text<T: serde::de::DeserializeOwned>(text: &str, name: &Path) -> Result<T> {
    crate::io::parse_json(text, name)
}

/// The JSON Schema of problem files (what `trackopt schema` prints), as a JSON value.
pub fn problem_file_schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(crate::problem::schema::ProblemFile))
        .expect("a JSON Schema serialises to JSON")
}

/// The model against the problem's field data (`trackopt validate`): the paper's Tables 2–5.
pub use crate::validate::{validation as validate, Validation};
