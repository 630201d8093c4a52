//! Designs that feed back in: the `design` a solve writes is valid problem input as it is, and
//! `--design FILE` (of `eval`, `sweep`, `plot` and `sensitivity`) reads it back.
//!
//! FILE is a `solve` result (`result.json`), a problem file, or a bare design object: an object
//! with a `design` key gives that design, any other object is read as the design itself. The
//! design is checked like a problem file's own `design` block (one sprocket field, every value in
//! the model's domain).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{resolve_design, DesignSpec, Problem};
use crate::error::{Error, Result};
use crate::io::{parse_json, read_text};
use crate::model::Design;

impl DesignSpec {
    /// The problem-file form of a resolved design, with one sprocket field: the teeth when the
    /// sprocket was given (or enumerated) by its teeth, else the pitch diameter. Resolving it
    /// again ([`resolve_design`]) gives back `d` bit for bit: the diameter from the teeth is the
    /// same expression, T_p / sin(π/z) (Eq. 34), of the same track pitch.
    pub fn from_design(d: &Design) -> DesignSpec {
        let teeth = d.sprocket_teeth;
        DesignSpec {
            weight_kn: d.weight_kn,
            speed_kmh: d.speed_kmh,
            transmission_efficiency: d.transmission_efficiency,
            track_width_m: d.track_width_m,
            contact_length_m: d.contact_length_m,
            grouser_height_m: d.grouser_height_m,
            idler_diameter_m: d.idler_diameter_m,
            sprocket_pitch_diameter_m: if teeth.is_some() { None } else { Some(d.sprocket_pitch_diameter_m) },
            sprocket_teeth: teeth,
            track_pitch_m: d.track_pitch_m,
            road_wheels: d.road_wheels,
            road_wheel_diameter_m: d.road_wheel_diameter_m,
            road_wheel_gap_m: d.road_wheel_gap_m,
            cg_offset_m: d.cg_offset_m,
            cg_height_m: d.cg_height_m,
            tread_m: d.tread_m,
            lateral_resistance_coeff: Some(d.lateral_resistance_coeff),
            // Absent fields resolve to no rollers of no diameter: written only when set.
            support_rollers: (d.support_rollers != 0).then_some(d.support_rollers),
            support_roller_diameter_m: (d.support_roller_diameter_m != 0.0).then_some(d.support_roller_diameter_m),
        }
    }
}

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
    let Some(obj) = value.as_object() else {
        return Err(Error::input(path, "design", "expected a JSON object: a result.json, a problem file or a design"));
    };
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
    let design = resolve_design(&spec, path)?;
    design.check().map_err(|e| Error::model(path, e))?;
    // A solve result carries the slip its objective was optimised at.
    let slip = if prefix == "design" && obj.contains_key("status") {
        serde_json::from_value::<ResultSlip>(value.clone()).ok().and_then(|r| r.objective).and_then(|o| o.slip)
    } else {
        None
    };
    Ok(DesignFile { file: path.to_path_buf(), design: design.with_sprocket_resolved(), slip })
}

impl Problem {
    /// The problem with the design of `--design FILE` in place of its own `design` (also in its
    /// raw form, so that what is written back out carries it).
    pub fn with_design(mut self, d: &DesignFile) -> Problem {
        self.design = d.design;
        self.raw.design = DesignSpec::from_design(&d.design);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_spec_round_trips_bit_for_bit() {
        let mut d = Design::table6();
        d.sprocket_teeth = Some(12);
        d.track_pitch_m = 0.080_000_000_000_000_86;
        let d = d.with_sprocket_resolved();
        let spec = DesignSpec::from_design(&d);
        assert_eq!(spec.sprocket_pitch_diameter_m, None);
        let back = resolve_design(&spec, Path::new("x.json")).unwrap();
        assert_eq!(back, d);
        let plain = Design::table6();
        let spec = DesignSpec::from_design(&plain);
        assert_eq!((spec.sprocket_pitch_diameter_m, spec.sprocket_teeth), (Some(0.40), None));
        assert_eq!(resolve_design(&spec, Path::new("x.json")).unwrap(), plain);
    }

    #[test]
    fn reads_result_problem_and_bare_design() {
        let dir = tempfile::tempdir().unwrap();
        let spec = serde_json::to_value(DesignSpec::from_design(&Design::table6())).unwrap();
        let bare = dir.path().join("bare.json");
        std::fs::write(&bare, spec.to_string()).unwrap();
        let d = read_design_file(&bare).unwrap();
        assert_eq!((d.design, d.slip), (Design::table6(), None));
        let result = dir.path().join("result.json");
        let r = serde_json::json!({"status": "optimal", "objective": {"slip": 0.15}, "design": spec});
        std::fs::write(&result, r.to_string()).unwrap();
        let d = read_design_file(&result).unwrap();
        assert_eq!((d.design, d.slip), (Design::table6(), Some(0.15)));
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
