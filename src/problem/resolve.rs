//! From a problem file's design and terrain blocks to the model's values, and back.
//!
//! The design block is the serde form of the model's [`Design`] ([`DesignSpec`], declared beside
//! it in [`crate::model::design`]), converted field by field there; here its refusal is tied to
//! its file ([`SpecError`]). The terrain block ([`TerrainFields`], in [`super::schema`]) lays its
//! given fields over a preset's or a terrain file's [`Terrain`], field by field
//! ([`TerrainFields::over`]). Nothing crosses through JSON text, and nothing can panic.
//!
//! The file form's own rules (one sprocket field, the tooth range, a terrain field that nothing
//! gives) and the model's domain ([`Design::check`]) are checked once, in [`Design::try_from`]. A
//! terrain is checked once its preset or file and its overrides are merged
//! ([`TerrainFields::over`], then [`Terrain::check`] in [`super::Problem::from_raw`]).

use std::path::Path;

use super::schema::{DesignSpec, TerrainFields};
use crate::error::Error;
use crate::model::design::{Design, DesignError};
use crate::model::terrain::{Terrain, TerrainField};
use crate::model::ModelError;

/// Why a design or terrain block is refused, before the refusal is tied to its file
/// ([`SpecError::in_file`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A rule of the file form, named by the field's path: both sprocket fields or neither, a
    /// tooth count outside its range, or a terrain field that neither the overrides nor a preset
    /// or file give.
    #[error("{field}: {message}")]
    Field { field: String, message: String },
    /// A value outside the model's domain. It names the field, the value and the allowed range.
    #[error(transparent)]
    Model(#[from] ModelError),
}

impl SpecError {
    fn field(field: impl Into<String>, message: impl Into<String>) -> SpecError {
        SpecError::Field { field: field.into(), message: message.into() }
    }

    /// The crate's error for this refusal in `file` (exit code 2).
    pub fn in_file(self, file: &Path) -> Error {
        match self {
            SpecError::Field { field, message } => Error::input(file, field, message),
            SpecError::Model(e) => Error::model(file, e),
        }
    }
}

impl From<DesignError> for SpecError {
    fn from(e: DesignError) -> SpecError {
        match e {
            DesignError::Field { field, message } => SpecError::Field { field, message },
            DesignError::Model(e) => SpecError::Model(e),
        }
    }
}

impl TryFrom<&DesignSpec> for Design {
    type Error = SpecError;

    /// The design a problem file's block gives, checked ([`Design::try_from`] of the block).
    fn try_from(spec: &DesignSpec) -> Result<Design, SpecError> {
        Design::try_from(*spec).map_err(SpecError::from)
    }
}

impl TerrainFields {
    /// The terrain that these fields give over `base` (a preset's or a terrain file's). Each field
    /// given here replaces the base's. A numeric field that neither gives is missing, named by its
    /// path. The shear law defaults to Janosi–Hanamoto. The result is not yet checked against the
    /// model's domain, because an outer override may replace an out-of-range value of a terrain
    /// file.
    pub fn over(&self, base: Option<&Terrain>) -> Result<Terrain, SpecError> {
        use TerrainField::*;
        let given = [
            self.bulk_density_kn_m3,
            self.cohesion_kpa,
            self.friction_angle_deg,
            self.shear_modulus_m,
            self.mat_stiffness_kn_m3,
            self.peat_stiffness_kn_m3,
        ];
        let fields =
            [BulkDensityKnM3, CohesionKpa, FrictionAngleDeg, ShearModulusM, MatStiffnessKnM3, PeatStiffnessKnM3];
        if let Some((f, _)) = fields.iter().zip(given).find(|(_, v)| v.is_some_and(|v| !v.is_finite())) {
            return Err(SpecError::field(format!("terrain.{f}"), "is not a finite number"));
        }
        let shear_law = self.shear_law.or(base.map(|b| b.shear_law)).unwrap_or_default();
        let mut terrain = Terrain {
            bulk_density_kn_m3: 0.0,
            cohesion_kpa: 0.0,
            friction_angle_deg: 0.0,
            shear_modulus_m: 0.0,
            mat_stiffness_kn_m3: 0.0,
            peat_stiffness_kn_m3: 0.0,
            shear_law,
        };
        // Each field: the override, else the base's; one that neither gives is missing.
        for (f, v) in fields.into_iter().zip(given) {
            let Some(v) = v.or(base.map(|b| b.get(f))) else {
                let names = TerrainField::ALL.map(TerrainField::name);
                return Err(SpecError::field(
                    format!("terrain.{f}"),
                    format!("missing: give a `preset`, a `file`, or all six terrain fields ({})", names.join(", ")),
                ));
            };
            *terrain.get_mut(f) = v;
        }
        Ok(terrain)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::terrain::{preset, ShearLaw};

    #[test]
    fn design_round_trips_bit_for_bit() {
        let mut d = Design::table6();
        d.sprocket_teeth = Some(12);
        d.track_pitch_m = 0.080_000_000_000_000_86;
        let d = d.with_sprocket_resolved();
        let spec = DesignSpec::from(&d);
        assert_eq!((spec.sprocket_pitch_diameter_m, spec.sprocket_teeth), (None, Some(12)));
        assert_eq!(Design::try_from(&spec).unwrap(), d);
        let plain = Design::table6();
        let spec = DesignSpec::from(&plain);
        assert_eq!((spec.sprocket_pitch_diameter_m, spec.sprocket_teeth), (Some(0.40), None));
        assert_eq!(Design::try_from(&spec).unwrap(), plain);
        // No rollers: the file form leaves both roller fields out, and they come back as 0.
        let bare = Design { support_rollers: 0, support_roller_diameter_m: 0.0, tread_m: Some(1.5), ..plain };
        let spec = DesignSpec::from(&bare);
        assert_eq!((spec.support_rollers, spec.support_roller_diameter_m, spec.tread_m), (None, None, Some(1.5)));
        assert_eq!(Design::try_from(&spec).unwrap(), bare);
    }

    #[test]
    fn a_design_reads_and_writes_itself_as_the_block() {
        let mut d = Design::table6();
        d.sprocket_teeth = Some(12);
        let d = d.with_sprocket_resolved();
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(json, serde_json::to_value(DesignSpec::from(&d)).unwrap());
        assert!(json.get("sprocket_pitch_diameter_m").is_none(), "{json}");
        assert_eq!(serde_json::from_value::<Design>(json.clone()).unwrap(), d);
        // Read from JSON, a design is checked, with the block's own messages.
        let mut bad = json;
        bad["weight_kn"] = (-19.62).into();
        let e = serde_json::from_value::<Design>(bad).unwrap_err().to_string();
        assert_eq!(e, "design.weight_kn = -19.62 is outside the allowed range [0.01, 500]");
        let e = serde_json::from_value::<Design>(serde_json::json!({"weight_kn": 1})).unwrap_err().to_string();
        assert!(e.starts_with("missing field"), "{e}");
    }

    #[test]
    fn the_model_defaults_fill_what_the_file_leaves_out() {
        let spec = DesignSpec {
            lateral_resistance_coeff: None,
            support_rollers: None,
            support_roller_diameter_m: None,
            ..DesignSpec::from(&Design::table6())
        };
        let d = Design::try_from(&spec).unwrap();
        assert_eq!((d.lateral_resistance_coeff, d.support_rollers, d.support_roller_diameter_m), (0.39, 0, 0.0));
    }

    #[test]
    fn design_refusals_name_the_field() {
        let spec = DesignSpec::from(&Design::table6());
        let e = Design::try_from(&DesignSpec { sprocket_teeth: Some(12), ..spec }).unwrap_err();
        assert_eq!(
            e.to_string(),
            "design.sprocket_teeth: give `sprocket_pitch_diameter_m` or `sprocket_teeth`, not both"
        );
        let e = Design::try_from(&DesignSpec { sprocket_pitch_diameter_m: None, sprocket_teeth: Some(2), ..spec })
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "design.sprocket_teeth: design.sprocket_teeth = 2 is outside the allowed range [3, 200]"
        );
        let e = Design::try_from(&DesignSpec { weight_kn: -19.62, ..spec }).unwrap_err();
        assert_eq!(e.to_string(), "design.weight_kn = -19.62 is outside the allowed range [0.01, 500]");
        assert_eq!(e.in_file(Path::new("p.json")).exit_code(), 2);
        // A number JSON cannot carry is refused by name, not dropped.
        let e = Design::try_from(&DesignSpec { tread_m: Some(f64::NAN), ..spec }).unwrap_err();
        assert_eq!(e.to_string(), "design.tread_m: is not a finite number");
    }

    #[test]
    fn terrain_overrides_replace_the_base() {
        let base = preset("sepang-drained").unwrap().terrain;
        let fields =
            TerrainFields { shear_modulus_m: Some(0.07), shear_law: Some(ShearLaw::WongPeak), ..Default::default() };
        let t = fields.over(Some(&base)).unwrap();
        assert_eq!(t, Terrain { shear_modulus_m: 0.07, shear_law: ShearLaw::WongPeak, ..base });
        // All six given, no law: Janosi–Hanamoto. The file form of a terrain is the model's.
        let all: TerrainFields = serde_json::from_value(serde_json::to_value(base).unwrap()).unwrap();
        let all = TerrainFields { shear_law: None, ..all };
        assert_eq!(all.over(None).unwrap(), base);
        let e = TerrainFields { cohesion_kpa: Some(1.0), ..Default::default() }.over(None).unwrap_err();
        assert!(e.to_string().starts_with("terrain.bulk_density_kn_m3: missing"), "{e}");
        let e = TerrainFields { cohesion_kpa: Some(f64::INFINITY), ..all.clone() }.over(None).unwrap_err();
        assert_eq!(e.to_string(), "terrain.cohesion_kpa: is not a finite number");
        let e = TerrainFields { peat_stiffness_kn_m3: None, ..all }.over(None).unwrap_err();
        assert!(e.to_string().starts_with("terrain.peat_stiffness_kn_m3: missing"), "{e}");
    }
}
