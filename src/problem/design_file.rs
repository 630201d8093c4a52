//! Designs that feed back in: the `design` a solve writes is valid problem input as it is, and
//! `--design FILE` (of `eval`, `sweep`, `plot` and `sensitivity`) reads it back.
//!
//! FILE is a `solve` result (`result.json`), a problem file, or a bare design object: an object
//! with a `design` key gives that design, any other object is read as the design itself. The
//! design is checked like a problem file's own `design` block (one sprocket field, every value in
//! the model's domain). A result's `schema_version` is checked first: a newer major is refused,
//! and a result without one (written before versioning) is read as before.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{DesignSpec, Problem};
use crate::error::{Error, Result};
use crate::io::{parse_json, read_text};
use crate::model::Design;

/// A design read by `--design FILE`.
#[derive(Clone, Debug)]
pub struct DesignFile {
    /// The file it came from.
    pub file: PathBuf,
    /// The checked design, its sprocket resolved.
    pub design: Design,
    /// The slip of the result's objective (`objective.slip` of a `result.json`), when the file
    /// is a solve result: the slip at which that optimum was found.
    pub slip: Option<f64>,
}

#[derive(Deserialize)]
struct ResultSlip {
    #[serde(default)]
    objective: Option<ObjectiveSlip>,
}

#[derive(Deserialize)]
struct ObjectiveSlip {
    #[serde(default)]
    slip: Option<f64>,
}

/// Reads `--design FILE`: a `result.json`, a problem file or a bare design object (see the
/// module documentation). The one reader of every command's `--design`.
pub fn read_design_file(path: &Path) -> Result<DesignFile> {
    let text = read_text(path)?;
    let value: serde_json::Value = parse_json(&text, path)?;
    design_from_value(&value, path)
}

/// [`read_design_file`] on JSON already parsed (the Python package's `design=` argument):
/// `path` names it in errors.
pub fn design_from_value(value: &serde_json::Value, path: &Path) -> Result<DesignFile> {
    let Some(obj) = value.as_object() else {
        return Err(Error::input(path, "design", "expected a JSON object: a result.json, a problem file or a design"));
    };
    // A result of a newer major is refused by name; one written before versioning has none.
    crate::version::SchemaVersion::check_value(value).map_err(|e| Error::input(path, "schema_version", e))?;
    let (spec_value, prefix) = match obj.get("design") {
        Some(d) => (d.clone(), "design"),
        None => (value.clone(), ""),
    };
    let spec: DesignSpec = serde_path_to_error::deserialize(&spec_value).map_err(|e| {
        let inner = e.path().to_string();
        let path_str = match (prefix, inner.as_str()) {
            ("", p) => p.to_string(),
            (pre, "." | "") => pre.to_string(),
            (pre, p) => format!("{pre}.{p}"),
        };
        Error::Json {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            path: path_str,
            message: e.into_inner().to_string(),
        }
    })?;
    let design = Design::try_from(&spec).map_err(|e| e.in_file(path))?;
    // A solve result carries the slip its objective was optimised at.
    let slip = if prefix == "design" && obj.contains_key("status") {
        serde_json::from_value::<ResultSlip>(value.clone()).ok().and_then(|r| r.objective).and_then(|o| o.slip)
    } else {
        None
    };
    // Checked here, the one reader, so that every command names the file and its field.
    if let Some(s) = slip.filter(|&s| crate::model::Operating { slip: s }.check().is_err()) {
        return Err(Error::input(path, "objective.slip", format!("{s} is outside the allowed range (0, 1)")));
    }
    Ok(DesignFile { file: path.to_path_buf(), design: design.with_sprocket_resolved(), slip })
}

impl Problem {
    /// The problem with the design of `--design FILE` in place of its own `design` (also in its
    /// raw form, so that what is written back out carries it).
    pub fn with_design(self, d: &DesignFile) -> Problem {
        self.with_design_of(&d.design)
    }

    /// The problem with `design` in place of its own (also in its raw form, so that what is
    /// written back out carries it).
    pub fn with_design_of(mut self, design: &Design) -> Problem {
        self.design = design.with_sprocket_resolved();
        self.raw.design = DesignSpec::from(design);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_result_problem_and_bare_design() {
        let dir = tempfile::tempdir().unwrap();
        let spec = serde_json::to_value(DesignSpec::from(&Design::table6())).unwrap();
        let bare = dir.path().join("bare.json");
        std::fs::write(&bare, spec.to_string()).unwrap();
        let d = read_design_file(&bare).unwrap();
        assert_eq!((d.design, d.slip), (Design::table6(), None));
        let result = dir.path().join("result.json");
        let r = serde_json::json!({"status": "optimal", "objective": {"slip": 0.15}, "design": spec});
        std::fs::write(&result, r.to_string()).unwrap();
        let d = read_design_file(&result).unwrap();
        assert_eq!((d.design, d.slip), (Design::table6(), Some(0.15)));
        // A versioned result of this major reads; a newer major is refused by name.
        let mut versioned = r.clone();
        versioned["schema_version"] = crate::version::SCHEMA_VERSION.into();
        std::fs::write(&result, versioned.to_string()).unwrap();
        assert_eq!(read_design_file(&result).unwrap().slip, Some(0.15));
        let bad = serde_json::json!({"status": "optimal", "objective": {"slip": 1.5}, "design": spec});
        let e = design_from_value(&bad, Path::new("r.json")).unwrap_err().to_string();
        assert_eq!(e, "r.json: objective.slip: 1.5 is outside the allowed range (0, 1)");
        versioned["schema_version"] = "2.0".into();
        std::fs::write(&result, versioned.to_string()).unwrap();
        let e = read_design_file(&result).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let e = e.to_string();
        assert!(e.contains("schema_version \"2.0\" is newer than this trackopt reads"), "{e}");
        // Both sprocket fields: refused, named by path.
        let mut both = spec.clone();
        both["sprocket_teeth"] = 12.into();
        std::fs::write(&result, serde_json::json!({"design": both}).to_string()).unwrap();
        let e = read_design_file(&result).unwrap_err().to_string();
        assert!(e.contains("design.sprocket_teeth") && e.contains("not both"), "{e}");
        // A typo inside the design is named by its path.
        let mut typo = spec;
        typo.as_object_mut().unwrap().insert("track_widht_m".into(), 0.3.into());
        std::fs::write(&result, serde_json::json!({"design": typo}).to_string()).unwrap();
        let e = read_design_file(&result).unwrap_err().to_string();
        assert!(e.contains("track_widht_m") && e.contains("design"), "{e}");
        std::fs::write(&result, "[1]").unwrap();
        assert!(matches!(read_design_file(&result), Err(Error::Input { .. })));
    }
}
