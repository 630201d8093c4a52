//! The vehicle design: docs/MODEL.md §1, one vehicle with two identical tracks.

use serde::{Deserialize, Serialize};

use super::error::{check_range, ModelError, Range};

/// A design at the model's boundary units. When the sprocket is given by its teeth,
/// `sprocket_pitch_diameter_m` may be stale (a design whose `track_pitch_m` or teeth were changed
/// after it was set, as the optimiser does). A reader that needs the diameter resolves it first
/// with [`Design::with_sprocket_resolved`], which makes it T_p / sin(π/z) (see
/// [`sprocket_diameter_from_teeth`]), as [`Design::check`] and the model's evaluation do.
///
/// Its serde form is the problem file's design block, [`DesignSpec`]: one sprocket field (the
/// teeth when the sprocket is given by its teeth, else the pitch diameter), the supporting rollers
/// only when there are any. It reads through [`Design::try_from`], which resolves the sprocket,
/// fills what a file may leave out (μ_l = 0.39, no supporting rollers; the only place these
/// defaults live) and checks the design once ([`Design::check`]), so a design read from JSON is a
/// checked one.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DesignSpec", into = "DesignSpec")]
pub struct Design {
    /// W, total weight including payload, kN.
    pub weight_kn: f64,
    /// v_t, theoretical speed, km/h.
    pub speed_kmh: f64,
    /// μ_t, transmission efficiency, fraction.
    pub transmission_efficiency: f64,
    /// B, width of one track, m.
    pub track_width_m: f64,
    /// L, ground-contact length, m.
    pub contact_length_m: f64,
    /// H, grouser height, m.
    pub grouser_height_m: f64,
    /// D_fi = 2R_fi, idler diameter, m.
    pub idler_diameter_m: f64,
    /// D_rs = 2R_rs, sprocket pitch diameter, m.
    pub sprocket_pitch_diameter_m: f64,
    /// T_p, track pitch, m.
    pub track_pitch_m: f64,
    /// n, road wheels per side.
    pub road_wheels: u32,
    /// D_r, road-wheel diameter, m.
    pub road_wheel_diameter_m: f64,
    /// G, gap between consecutive road wheels, m (Eq. 35).
    pub road_wheel_gap_m: f64,
    /// e, CG offset from the contact mid-point, + toward the rear sprocket, m.
    pub cg_offset_m: f64,
    /// h_cg, CG height, m.
    pub cg_height_m: f64,
    /// z, sprocket teeth, when the sprocket is given by its teeth.
    pub sprocket_teeth: Option<u32>,
    /// T, tread (centre distance of the two tracks), m; needed only for steerability.
    pub tread_m: Option<f64>,
    /// μ_l, lateral resistance coefficient for the turning moment (Wong); default 0.39, what the
    /// paper's 3800 N·m at L = 2 m implies.
    pub lateral_resistance_coeff: f64,
    /// n_s, supporting (return) rollers per side that carry the top run (Table 6: 3). They do not
    /// touch the ground model; 0 (the default) when the problem does not give them.
    pub support_rollers: u32,
    /// D_s, supporting-roller diameter, m (Table 6: 0.20); only checked when `support_rollers` > 0.
    pub support_roller_diameter_m: f64,
}

/// Default μ_l (docs/MODEL.md §3, steering).
pub const DEFAULT_LATERAL_RESISTANCE_COEFF: f64 = 0.39;

/// The design block of a problem file (docs/MODEL.md §1 names): the serde form of [`Design`].
/// A file gives the sprocket by one field of two (the pitch diameter or the teeth) and may leave
/// μ_l and the supporting rollers out. [`Design`] reads and writes itself through it, field by
/// field ([`Design::try_from`], which checks the design once, and [`DesignSpec::from`]); a problem
/// file holds it unchecked until the problem is resolved.
// (Plain comment: the doc comments of the fields are the schema's descriptions.)
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(description = "The design block of a problem file (docs/MODEL.md §1 names).")]
pub struct DesignSpec {
    /// W, total weight including payload, kN.
    pub weight_kn: f64,
    /// v_t, theoretical speed, km/h.
    pub speed_kmh: f64,
    /// μ_t, transmission efficiency, fraction [0.1, 1].
    pub transmission_efficiency: f64,
    /// B, width of one track, m.
    pub track_width_m: f64,
    /// L, ground-contact length, m.
    pub contact_length_m: f64,
    /// H, grouser height, m.
    pub grouser_height_m: f64,
    /// D_fi, idler diameter, m.
    pub idler_diameter_m: f64,
    /// D_rs, sprocket pitch diameter, m. Give this or `sprocket_teeth`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sprocket_pitch_diameter_m: Option<f64>,
    /// z, sprocket teeth: D_rs = T_p / sin(π/z). Give this or `sprocket_pitch_diameter_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sprocket_teeth: Option<u32>,
    /// T_p, track pitch, m.
    pub track_pitch_m: f64,
    /// n, road wheels per side.
    pub road_wheels: u32,
    /// D_r, road-wheel diameter, m.
    pub road_wheel_diameter_m: f64,
    /// G, gap between road wheels, m.
    pub road_wheel_gap_m: f64,
    /// e, CG offset from the contact mid-point, + toward the rear sprocket, m.
    pub cg_offset_m: f64,
    /// h_cg, CG height, m.
    pub cg_height_m: f64,
    /// T, tread (track centre distance), m: only for `steerability_margin`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tread_m: Option<f64>,
    /// μ_l, lateral resistance coefficient (default 0.39).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_resistance_coeff: Option<f64>,
    /// n_s, supporting rollers per side, carrying the top run (Table 6: 3; default 0). Reported,
    /// checked to fit; they do not touch the ground model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_rollers: Option<u32>,
    /// D_s, supporting-roller diameter, m (Table 6: 0.20); needed when `support_rollers` > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support_roller_diameter_m: Option<f64>,
}

/// Why a design block is refused: a rule of the block (one sprocket field, the tooth range, a
/// number JSON cannot carry), named by the field's path, or a value outside the model's domain.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("{field}: {message}")]
    Field { field: String, message: String },
    #[error(transparent)]
    Model(#[from] ModelError),
}

impl DesignSpec {
    /// Every number of the block by name, in declaration order (for the finiteness check).
    fn numbers(&self) -> [(&'static str, Option<f64>); 16] {
        [
            ("weight_kn", Some(self.weight_kn)),
            ("speed_kmh", Some(self.speed_kmh)),
            ("transmission_efficiency", Some(self.transmission_efficiency)),
            ("track_width_m", Some(self.track_width_m)),
            ("contact_length_m", Some(self.contact_length_m)),
            ("grouser_height_m", Some(self.grouser_height_m)),
            ("idler_diameter_m", Some(self.idler_diameter_m)),
            ("sprocket_pitch_diameter_m", self.sprocket_pitch_diameter_m),
            ("track_pitch_m", Some(self.track_pitch_m)),
            ("road_wheel_diameter_m", Some(self.road_wheel_diameter_m)),
            ("road_wheel_gap_m", Some(self.road_wheel_gap_m)),
            ("cg_offset_m", Some(self.cg_offset_m)),
            ("cg_height_m", Some(self.cg_height_m)),
            ("tread_m", self.tread_m),
            ("lateral_resistance_coeff", self.lateral_resistance_coeff),
            ("support_roller_diameter_m", self.support_roller_diameter_m),
        ]
    }
}

impl TryFrom<DesignSpec> for Design {
    type Error = DesignError;

    /// The design a problem file's block gives. The sprocket comes from its one sprocket field
    /// (from the teeth, D_rs = T_p / sin(π/z), Eq. 34). μ_l and the supporting rollers take the
    /// model's defaults. The whole design is then checked against the model's domain
    /// ([`Design::check`]).
    fn try_from(spec: DesignSpec) -> Result<Design, DesignError> {
        let field = |f: &str, message: String| DesignError::Field { field: format!("design.{f}"), message };
        let sprocket_pitch_diameter_m = match (spec.sprocket_pitch_diameter_m, spec.sprocket_teeth) {
            (Some(_), Some(_)) => {
                return Err(field(
                    "sprocket_teeth",
                    "give `sprocket_pitch_diameter_m` or `sprocket_teeth`, not both".into(),
                ))
            }
            (None, None) => {
                return Err(field(
                    "sprocket_pitch_diameter_m",
                    "missing: give `sprocket_pitch_diameter_m` or `sprocket_teeth`".into(),
                ))
            }
            (Some(d), None) => d,
            (None, Some(z)) => {
                let (lo, hi) = SPROCKET_TEETH_RANGE;
                if !(lo..=hi).contains(&z) {
                    return Err(field(
                        "sprocket_teeth",
                        format!("design.sprocket_teeth = {z} is outside the allowed range [{lo}, {hi}]"),
                    ));
                }
                sprocket_diameter_from_teeth(spec.track_pitch_m, z)
            }
        };
        if let Some((name, _)) = spec.numbers().into_iter().find(|(_, v)| v.is_some_and(|v| !v.is_finite())) {
            return Err(field(name, "is not a finite number".into()));
        }
        let design = Design {
            weight_kn: spec.weight_kn,
            speed_kmh: spec.speed_kmh,
            transmission_efficiency: spec.transmission_efficiency,
            track_width_m: spec.track_width_m,
            contact_length_m: spec.contact_length_m,
            grouser_height_m: spec.grouser_height_m,
            idler_diameter_m: spec.idler_diameter_m,
            sprocket_pitch_diameter_m,
            track_pitch_m: spec.track_pitch_m,
            road_wheels: spec.road_wheels,
            road_wheel_diameter_m: spec.road_wheel_diameter_m,
            road_wheel_gap_m: spec.road_wheel_gap_m,
            cg_offset_m: spec.cg_offset_m,
            cg_height_m: spec.cg_height_m,
            sprocket_teeth: spec.sprocket_teeth,
            tread_m: spec.tread_m,
            lateral_resistance_coeff: spec.lateral_resistance_coeff.unwrap_or(DEFAULT_LATERAL_RESISTANCE_COEFF),
            support_rollers: spec.support_rollers.unwrap_or(0),
            support_roller_diameter_m: spec.support_roller_diameter_m.unwrap_or(0.0),
        };
        design.check()?;
        Ok(design)
    }
}

impl From<&Design> for DesignSpec {
    /// The problem-file form of a design. It has one sprocket field: the teeth when the sprocket
    /// was given (or enumerated) by its teeth, else the pitch diameter. The supporting rollers
    /// appear only when there are any. [`Design::try_from`] gives back a resolved, checked `d` bit
    /// for bit: the diameter from the teeth is the same expression, T_p / sin(π/z) (Eq. 34), of
    /// the same track pitch.
    fn from(d: &Design) -> DesignSpec {
        DesignSpec {
            weight_kn: d.weight_kn,
            speed_kmh: d.speed_kmh,
            transmission_efficiency: d.transmission_efficiency,
            track_width_m: d.track_width_m,
            contact_length_m: d.contact_length_m,
            grouser_height_m: d.grouser_height_m,
            idler_diameter_m: d.idler_diameter_m,
            sprocket_pitch_diameter_m: d.sprocket_teeth.is_none().then_some(d.sprocket_pitch_diameter_m),
            sprocket_teeth: d.sprocket_teeth,
            track_pitch_m: d.track_pitch_m,
            road_wheels: d.road_wheels,
            road_wheel_diameter_m: d.road_wheel_diameter_m,
            road_wheel_gap_m: d.road_wheel_gap_m,
            cg_offset_m: d.cg_offset_m,
            cg_height_m: d.cg_height_m,
            tread_m: d.tread_m,
            lateral_resistance_coeff: Some(d.lateral_resistance_coeff),
            support_rollers: (d.support_rollers != 0).then_some(d.support_rollers),
            support_roller_diameter_m: (d.support_roller_diameter_m != 0.0).then_some(d.support_roller_diameter_m),
        }
    }
}

impl From<Design> for DesignSpec {
    fn from(d: Design) -> DesignSpec {
        DesignSpec::from(&d)
    }
}

impl schemars::JsonSchema for Design {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        DesignSpec::schema_name()
    }
    fn schema_id() -> std::borrow::Cow<'static, str> {
        DesignSpec::schema_id()
    }
    /// The problem file's design block: a design reads and writes itself as one.
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        DesignSpec::json_schema(generator)
    }
}

/// Sprocket pitch diameter from its teeth and the track pitch: D_rs = T_p / sin(π/z).
pub fn sprocket_diameter_from_teeth(track_pitch_m: f64, teeth: u32) -> f64 {
    track_pitch_m / (std::f64::consts::PI / f64::from(teeth)).sin()
}

/// A numeric design field: its name, its accepted range, and how to read and write it.
#[derive(Clone, Copy)]
pub struct DesignField {
    pub name: &'static str,
    pub range: Range,
    pub get: fn(&Design) -> f64,
    pub set: fn(&mut Design, f64),
}

impl std::fmt::Debug for DesignField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} in {}", self.name, self.range)
    }
}

macro_rules! field {
    ($name:ident, $range:expr) => {
        DesignField { name: stringify!($name), range: $range, get: |d| d.$name, set: |d, v| d.$name = v }
    };
}

/// The continuous design fields with their accepted ranges (the model's domain).
///
/// Every quantity the model divides by has a lower bound away from zero, at the size below which
/// the part stops being a part of a tracked vehicle (a 1 cm track, a 10 cm contact, a 2 cm wheel,
/// a 5 mm pitch, a 10 N vehicle, a 10 % transmission). Inside these ranges every formula is well
/// conditioned; see `docs/MODEL.md`, "Edges of the domain".
pub const DESIGN_FIELDS: [DesignField; 14] = [
    field!(weight_kn, Range::closed(0.01, 500.0)),
    field!(speed_kmh, Range::closed(0.01, 60.0)),
    field!(transmission_efficiency, Range::closed(0.1, 1.0)),
    field!(track_width_m, Range::closed(0.01, 3.0)),
    field!(contact_length_m, Range::closed(0.1, 10.0)),
    field!(grouser_height_m, Range::closed(0.0, 1.0)),
    field!(idler_diameter_m, Range::closed(0.02, 5.0)),
    field!(sprocket_pitch_diameter_m, Range::closed(0.02, 5.0)),
    field!(track_pitch_m, Range::closed(0.005, 1.0)),
    field!(road_wheel_diameter_m, Range::closed(0.02, 2.0)),
    field!(road_wheel_gap_m, Range::closed(0.0, 1.0)),
    field!(cg_offset_m, Range::closed(-5.0, 5.0)),
    field!(cg_height_m, Range::closed(0.0, 10.0)),
    field!(lateral_resistance_coeff, Range::closed(0.01, 2.0)),
];

/// Accepted road-wheel counts per side.
pub const ROAD_WHEELS_RANGE: (u32, u32) = (1, 50);
/// Accepted sprocket teeth (Eq. 34 with teeth needs z ≥ 3).
pub const SPROCKET_TEETH_RANGE: (u32, u32) = (3, 200);
/// Accepted tread, m.
pub const TREAD_RANGE: Range = Range::closed(0.1, 20.0);
/// Accepted supporting rollers per side.
pub const SUPPORT_ROLLERS_RANGE: (u32, u32) = (0, 20);
/// Accepted supporting-roller diameter when there are rollers, m.
pub const SUPPORT_ROLLER_DIAMETER_RANGE: Range = Range::closed(0.02, 2.0);

impl Design {
    /// Looks a continuous field up by name.
    pub fn field(name: &str) -> Option<&'static DesignField> {
        DESIGN_FIELDS.iter().find(|f| f.name == name)
    }

    /// Checks the design against the model's domain. Errors name the field, the value and the
    /// allowed range. Called by [`crate::model::evaluate`] before any arithmetic.
    pub fn check(&self) -> Result<(), ModelError> {
        let (lo, hi) = ROAD_WHEELS_RANGE;
        if !(lo..=hi).contains(&self.road_wheels) {
            return Err(ModelError::IntegerOutOfRange {
                section: "design",
                field: "road_wheels",
                value: i64::from(self.road_wheels),
                lo: i64::from(lo),
                hi: i64::from(hi),
            });
        }
        if let Some(z) = self.sprocket_teeth {
            let (lo, hi) = SPROCKET_TEETH_RANGE;
            if !(lo..=hi).contains(&z) {
                return Err(ModelError::IntegerOutOfRange {
                    section: "design",
                    field: "sprocket_teeth",
                    value: i64::from(z),
                    lo: i64::from(lo),
                    hi: i64::from(hi),
                });
            }
        }
        // The continuous fields after the teeth, so that a bad tooth count is named as such and
        // not as the diameter it implies; the diameter is checked as the teeth resolve it.
        let resolved = self.with_sprocket_resolved();
        for f in &DESIGN_FIELDS {
            check_range("design", f.name, (f.get)(&resolved), f.range)?;
        }
        if let Some(t) = self.tread_m {
            check_range("design", "tread_m", t, TREAD_RANGE)?;
        }
        self.check_support_rollers()?;
        let limit_m = self.track_width_m * std::f64::consts::FRAC_PI_2;
        if self.grouser_height_m >= limit_m {
            return Err(ModelError::GrouserTooTall { grouser_height_m: self.grouser_height_m, limit_m });
        }
        if resolved.track_pitch_m >= resolved.sprocket_pitch_diameter_m {
            return Err(ModelError::PitchTooLong {
                track_pitch_m: resolved.track_pitch_m,
                sprocket_pitch_diameter_m: resolved.sprocket_pitch_diameter_m,
            });
        }
        let ratio = 6.0 * self.cg_offset_m / self.contact_length_m;
        if ratio.abs() > 1.0 {
            return Err(ModelError::LiftOff {
                cg_offset_m: self.cg_offset_m,
                contact_length_m: self.contact_length_m,
                ratio: ratio.abs(),
                lo: -self.contact_length_m / 6.0,
                hi: self.contact_length_m / 6.0,
            });
        }
        Ok(())
    }

    /// The supporting rollers: a count in [`SUPPORT_ROLLERS_RANGE`], a diameter in
    /// [`SUPPORT_ROLLER_DIAMETER_RANGE`] when there are any, and room for them side by side on the
    /// top run between the idler and the sprocket, n_s·D_s ≤ L − (D_rs + D_fi)/2 (the room of
    /// Eq. 36). A design without rollers may leave the diameter at 0.
    fn check_support_rollers(&self) -> Result<(), ModelError> {
        let (lo, hi) = SUPPORT_ROLLERS_RANGE;
        if !(lo..=hi).contains(&self.support_rollers) {
            return Err(ModelError::IntegerOutOfRange {
                section: "design",
                field: "support_rollers",
                value: i64::from(self.support_rollers),
                lo: i64::from(lo),
                hi: i64::from(hi),
            });
        }
        if self.support_rollers == 0 {
            return if self.support_roller_diameter_m == 0.0 {
                Ok(())
            } else {
                check_range(
                    "design",
                    "support_roller_diameter_m",
                    self.support_roller_diameter_m,
                    SUPPORT_ROLLER_DIAMETER_RANGE,
                )
            };
        }
        check_range(
            "design",
            "support_roller_diameter_m",
            self.support_roller_diameter_m,
            SUPPORT_ROLLER_DIAMETER_RANGE,
        )?;
        let d = self.with_sprocket_resolved();
        let room_m =
            super::geometry::road_wheel_room_m(d.contact_length_m, d.sprocket_pitch_diameter_m, d.idler_diameter_m);
        let needed_m = f64::from(self.support_rollers) * self.support_roller_diameter_m;
        if needed_m > room_m {
            return Err(ModelError::SupportRollersDoNotFit { rollers: self.support_rollers, needed_m, room_m });
        }
        Ok(())
    }

    /// The design with `sprocket_pitch_diameter_m` recomputed from the teeth and the track pitch,
    /// when the sprocket is given by its teeth (D = T_p / sin(π/z)); unchanged otherwise.
    pub fn with_sprocket_resolved(mut self) -> Design {
        if let Some(z) = self.sprocket_teeth {
            if (SPROCKET_TEETH_RANGE.0..=SPROCKET_TEETH_RANGE.1).contains(&z) {
                self.sprocket_pitch_diameter_m = sprocket_diameter_from_teeth(self.track_pitch_m, z);
            }
        }
        self
    }

    /// The paper's Table 6 design (docs/MODEL.md §1), with e = +0.20 m (x_cg = −0.80 m with the
    /// idler at −2.0 m and the sprocket at 0).
    pub fn table6() -> Design {
        Design {
            weight_kn: 19.62,
            speed_kmh: 10.0,
            transmission_efficiency: 1.0,
            track_width_m: 0.30,
            contact_length_m: 2.00,
            grouser_height_m: 0.06,
            idler_diameter_m: 0.40,
            sprocket_pitch_diameter_m: 0.40,
            track_pitch_m: 0.10,
            road_wheels: 7,
            road_wheel_diameter_m: 0.22,
            road_wheel_gap_m: 0.005,
            cg_offset_m: 0.20,
            cg_height_m: 0.45,
            sprocket_teeth: None,
            tread_m: None,
            lateral_resistance_coeff: DEFAULT_LATERAL_RESISTANCE_COEFF,
            support_rollers: 3,
            support_roller_diameter_m: 0.20,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table6_is_valid() {
        Design::table6().check().unwrap();
    }

    #[test]
    fn teeth_give_pitch_diameter() {
        // z = 12: sin(15°) = 0.258819, so D = 0.1 / 0.258819 = 0.386370 m (hand computed).
        assert!((sprocket_diameter_from_teeth(0.1, 12) - 0.386370).abs() < 1e-6);
    }

    #[test]
    fn each_impossible_design_is_refused() {
        let base = Design::table6();
        let cases: Vec<(Design, &str)> = vec![
            (Design { weight_kn: -1.0, ..base }, "design.weight_kn"),
            (Design { track_width_m: f64::NAN, ..base }, "design.track_width_m"),
            (Design { contact_length_m: f64::INFINITY, ..base }, "design.contact_length_m"),
            (Design { road_wheels: 0, ..base }, "design.road_wheels"),
            (Design { grouser_height_m: 0.5, ..base }, "design.grouser_height_m"),
            (Design { cg_offset_m: 0.34, ..base }, "design.cg_offset_m"),
            (Design { track_pitch_m: 0.5, ..base }, "design.track_pitch_m"),
            (Design { sprocket_teeth: Some(2), ..base }, "design.sprocket_teeth"),
            (Design { transmission_efficiency: 1.2, ..base }, "design.transmission_efficiency"),
            (Design { support_rollers: 21, ..base }, "design.support_rollers"),
            (Design { support_roller_diameter_m: 0.0, ..base }, "design.support_roller_diameter_m"),
            (Design { support_rollers: 9, ..base }, "design.support_rollers"),
            // Issue 12: tiny positive values are outside the physical ranges, named with the value.
            (Design { track_width_m: 1e-300, contact_length_m: 1e-10, ..base }, "design.track_width_m"),
            (Design { contact_length_m: 1e-10, ..base }, "design.contact_length_m"),
            (Design { weight_kn: 5e-324, ..base }, "design.weight_kn"),
            (Design { transmission_efficiency: 1e-300, ..base }, "design.transmission_efficiency"),
            (Design { track_pitch_m: 1e-300, ..base }, "design.track_pitch_m"),
            (Design { road_wheel_diameter_m: 1e-300, ..base }, "design.road_wheel_diameter_m"),
            (Design { tread_m: Some(1e-300), ..base }, "design.tread_m"),
        ];
        for (d, field) in cases {
            let e = d.check().unwrap_err();
            assert_eq!(e.field().as_deref(), Some(field), "{e}");
        }
    }

    #[test]
    fn range_errors_name_value_and_range() {
        let e = Design { track_width_m: 1e-300, ..Design::table6() }.check().unwrap_err();
        assert_eq!(e.to_string(), "design.track_width_m = 1e-300 is outside the allowed range [0.01, 3]");
        // No rollers: the diameter may stay 0 (the default of a problem file without them).
        Design { support_rollers: 0, support_roller_diameter_m: 0.0, ..Design::table6() }.check().unwrap();
    }

    #[test]
    fn lift_off_boundary_is_accepted() {
        let d = Design { cg_offset_m: 2.0 / 6.0, ..Design::table6() };
        d.check().unwrap();
    }
}
