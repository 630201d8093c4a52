//! Terrain: the peat parameters of the paper's Table 1, the shear law, and the presets.
//!
//! Source: Table 1 of the paper (itself from Ataur et al. 2004, J. Terramechanics 41: 25–40),
//! copied as `data/sepang_terrain.csv`. Units: kN, kPa, m; the friction angle in degrees at the
//! boundary (converted to radians inside the model).

use serde::{Deserialize, Serialize};

use super::error::{check_range, ModelError, Range};

/// The shear stress–displacement law used for thrust (docs/MODEL.md §3, step 11).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ShearLaw {
    /// Janosi–Hanamoto: τ = τ_max (1 − e^(−j/K)).
    #[default]
    JanosiHanamoto,
    /// Wong's peak law (Eq. 12): τ = τ_max (j/K) e^(1 − j/K).
    WongPeak,
}

impl ShearLaw {
    pub fn name(self) -> &'static str {
        match self {
            ShearLaw::JanosiHanamoto => "janosi-hanamoto",
            ShearLaw::WongPeak => "wong-peak",
        }
    }
}

macro_rules! terrain_fields {
    ($( $variant:ident $field:ident : $unit:literal, $range:expr, $description:literal, $doc:literal; )*) => {
        /// Terrain parameters at the model's boundary units.
        ///
        /// Its serde form has every field (a terrain file as `trackopt calibrate` writes it), and the
        /// shear law defaults to Janosi–Hanamoto. A problem file's terrain block (a preset or a file
        /// with overrides) has a form of its own, in the problem layer. The numeric fields are named
        /// by [`TerrainField`] ([`Terrain::get`], [`Terrain::get_mut`]).
        #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
        #[serde(deny_unknown_fields)]
        pub struct Terrain {
            $( #[doc = $doc] pub $field: f64, )*
            /// Shear law used for the thrust.
            #[serde(default)]
            pub shear_law: ShearLaw,
        }

        /// A numeric terrain field by its typed name, in the order of [`TerrainField::ALL`] (that of
        /// [`Terrain::values`] and of the presets' arrays). Its text form is the field's name
        /// ([`TerrainField::name`], [`std::str::FromStr`], [`Serialize`]).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[non_exhaustive]
        pub enum TerrainField {
            $( #[doc = $doc] $variant, )*
        }

        impl TerrainField {
            /// Every numeric terrain field, in the order of [`Terrain::values`].
            pub const ALL: [TerrainField; 6] = [$( TerrainField::$variant, )*];

            /// Its name in problem files, terrain files and reports (`cohesion_kpa`).
            pub const fn name(self) -> &'static str {
                match self {
                    $( TerrainField::$variant => stringify!($field), )*
                }
            }

            /// Its unit (`kN/m³`).
            pub const fn unit(self) -> &'static str {
                match self {
                    $( TerrainField::$variant => $unit, )*
                }
            }

            /// What it is, with its symbol (`cohesion c`).
            pub const fn description(self) -> &'static str {
                match self {
                    $( TerrainField::$variant => $description, )*
                }
            }

            /// Its accepted range (the model's domain; outside it an input is rejected).
            ///
            /// K and k_p are divisors (U = sℓ/K; z = p/k_p without a mat), so their lower bounds
            /// sit at 1e-6 (1 µm, 1e-6 kN/m³), the physical truncation of the sensitivity analysis:
            /// below it K gives U = ∞ and a NaN thrust (issue 12: K = 5e-324). The others may be 0.
            pub const fn range(self) -> Range {
                match self {
                    $( TerrainField::$variant => $range, )*
                }
            }
        }

        impl Terrain {
            /// The value of a numeric field.
            pub fn get(&self, field: TerrainField) -> f64 {
                match field {
                    $( TerrainField::$variant => self.$field, )*
                }
            }

            /// Mutable access to a numeric field.
            pub fn get_mut(&mut self, field: TerrainField) -> &mut f64 {
                match field {
                    $( TerrainField::$variant => &mut self.$field, )*
                }
            }

            /// The six numeric parameters in the order of [`TerrainField::ALL`].
            pub fn values(&self) -> [f64; 6] {
                [$( self.$field, )*]
            }

            /// This terrain with its numeric parameters replaced by `values`, in the order of
            /// [`TerrainField::ALL`] (a terrain draw; the shear law is kept).
            pub fn with_values(&self, values: &[f64]) -> Terrain {
                let mut t = *self;
                for (f, v) in TerrainField::ALL.into_iter().zip(values) {
                    *t.get_mut(f) = *v;
                }
                t
            }
        }
    };
}

terrain_fields! {
    BulkDensityKnM3 bulk_density_kn_m3: "kN/m³", Range::closed(0.0, 30.0),
        "bulk density γ_d", "γ_d, bulk density (dry basis), kN/m³ (Eq. 24–26).";
    CohesionKpa cohesion_kpa: "kPa", Range::closed(0.0, 200.0),
        "cohesion c", "c, cohesion, kPa.";
    FrictionAngleDeg friction_angle_deg: "°", Range::closed_open(0.0, 60.0),
        "internal friction angle φ", "φ, internal friction angle, degrees.";
    ShearModulusM shear_modulus_m: "m", Range::closed(1.0e-6, 2.0),
        "shear deformation modulus K", "K, shear deformation modulus, m.";
    MatStiffnessKnM3 mat_stiffness_kn_m3: "kN/m³", Range::closed(0.0, 1.0e5),
        "surface-mat stiffness m_m", "m_m, surface-mat stiffness, kN/m³ (Eq. 1–2).";
    PeatStiffnessKnM3 peat_stiffness_kn_m3: "kN/m³", Range::closed(1.0e-6, 1.0e6),
        "underlying-peat stiffness k_p", "k_p, underlying-peat stiffness, kN/m³ (Eq. 1–2).";
}

impl TerrainField {
    /// Its position in [`TerrainField::ALL`] (and in [`Terrain::values`], the presets' arrays).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The field of a name, if it is one.
    pub fn by_name(name: &str) -> Option<TerrainField> {
        TerrainField::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The field of a terrain column (a units file's column or property, a raster, a
    /// `trackopt.p_go` key): `FIELD`, its mean, or `FIELD_sd`, its standard deviation (`true`).
    pub fn by_column(name: &str) -> Option<(TerrainField, bool)> {
        match (TerrainField::by_name(name), name.strip_suffix("_sd").and_then(TerrainField::by_name)) {
            (Some(f), _) => Some((f, false)),
            (None, Some(f)) => Some((f, true)),
            _ => None,
        }
    }

    /// Every name [`TerrainField::by_column`] accepts, each field's mean then its SD.
    pub fn column_names() -> Vec<String> {
        TerrainField::ALL.iter().flat_map(|f| [f.to_string(), format!("{f}_sd")]).collect()
    }
}

impl Serialize for TerrainField {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

super::names::by_name!(
    TerrainField,
    "terrain field",
    TerrainField::by_name,
    TerrainField::ALL.map(TerrainField::name).to_vec()
);

impl std::fmt::Display for TerrainField {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is no numeric terrain field: its message says so, suggests the closest name (edit
/// distance at most [`super::SUGGEST_MAX_EDITS`]) and lists the valid ones.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", unknown_terrain_field_message(name))]
pub struct UnknownTerrainField {
    pub name: String,
}

impl std::str::FromStr for TerrainField {
    type Err = UnknownTerrainField;
    fn from_str(name: &str) -> Result<TerrainField, UnknownTerrainField> {
        TerrainField::by_name(name).ok_or_else(|| UnknownTerrainField { name: name.to_string() })
    }
}

/// The message for an unknown terrain field: "did you mean `X`?" when a field is within
/// [`super::SUGGEST_MAX_EDITS`] edits, then every valid name.
pub fn unknown_terrain_field_message(name: &str) -> String {
    let names = TerrainField::ALL.map(TerrainField::name);
    let hint = super::suggest_name(name, names).map_or(String::new(), |m| format!(" did you mean `{m}`?"));
    format!("`{name}` is not a terrain parameter;{hint} valid: {}", names.join(", "))
}

impl Terrain {
    /// Checks every parameter against its [`TerrainField::range`].
    pub fn check(&self) -> Result<(), ModelError> {
        for f in TerrainField::ALL {
            check_range("terrain", f.name(), self.get(f), f.range())?;
        }
        Ok(())
    }
}

/// A terrain preset: the values used by the model plus Table 1's standard deviations.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Preset {
    pub name: &'static str,
    pub description: &'static str,
    pub terrain: Terrain,
    /// Standard deviations of the six numeric parameters (order of [`TerrainField::ALL`]), for
    /// uncertainty work. These are Table 1's SDs; for K of the design preset, Table 1's relative
    /// SD (8.4 %) applied to the preset's K (docs/MODEL.md §5).
    pub sd: [f64; 6],
    /// Means of the uncertainty distribution (Table 1's means; for K the preset's value).
    pub uncertainty_mean: [f64; 6],
}

/// Table 1, undrained means.
const UNDRAINED_MEAN: [f64; 6] = [1.53, 1.36, 23.78, 0.0119, 27.07, 224.38];
/// Table 1, undrained SDs.
const UNDRAINED_SD: [f64; 6] = [0.59, 0.21, 4.56, 0.0010, 13.47, 52.84];
/// Table 1, drained means.
const DRAINED_MEAN: [f64; 6] = [1.82, 2.73, 27.22, 0.0112, 41.79, 356.8];
/// Table 1, drained SDs.
const DRAINED_SD: [f64; 6] = [0.78, 0.39, 2.19, 0.0017, 13.37, 74.27];

/// Effective shear modulus of the design preset, m.
///
/// Why not Table 1's K = 1.19 cm: with it the thrust of a 2 m track saturates (Janosi) or
/// collapses (Wong's peak law) below 2 % slip, which contradicts Tables 2–3 and every slip curve
/// of the paper. K = 0.077 m is what Table 2's predicted drawbar-pull curve implies (rms 0.18 kN);
/// the paper's own design figures at 5 % and 20 % slip imply 0.070 m (docs/MODEL.md §2).
pub const DESIGN_SHEAR_MODULUS_M: f64 = 0.077;

fn terrain_from(values: [f64; 6], shear_law: ShearLaw) -> Terrain {
    Terrain {
        bulk_density_kn_m3: values[0],
        cohesion_kpa: values[1],
        friction_angle_deg: values[2],
        shear_modulus_m: values[3],
        mat_stiffness_kn_m3: values[4],
        peat_stiffness_kn_m3: values[5],
        shear_law,
    }
}

/// The presets the tool ships. Their names are part of the interface.
pub fn presets() -> [Preset; 3] {
    use TerrainField::{MatStiffnessKnM3, PeatStiffnessKnM3, ShearModulusM};
    let (k, m_m, k_p) = (ShearModulusM.index(), MatStiffnessKnM3.index(), PeatStiffnessKnM3.index());
    let k_rel_sd = UNDRAINED_SD[k] / UNDRAINED_MEAN[k];
    let mut design = UNDRAINED_MEAN;
    // The paper's "worst condition": stiffnesses at mean − 1 SD, which reproduces its 90 mm sinkage.
    design[m_m] = UNDRAINED_MEAN[m_m] - UNDRAINED_SD[m_m];
    design[k_p] = UNDRAINED_MEAN[k_p] - UNDRAINED_SD[k_p];
    design[k] = DESIGN_SHEAR_MODULUS_M;
    let mut design_sd = UNDRAINED_SD;
    design_sd[k] = DESIGN_SHEAR_MODULUS_M * k_rel_sd;
    let mut design_mean = UNDRAINED_MEAN;
    design_mean[k] = DESIGN_SHEAR_MODULUS_M;
    [
        Preset {
            name: "sepang-undrained",
            description: "Table 1 undrained means as printed (K = 1.19 cm), Janosi-Hanamoto shear law",
            terrain: terrain_from(UNDRAINED_MEAN, ShearLaw::JanosiHanamoto),
            sd: UNDRAINED_SD,
            uncertainty_mean: UNDRAINED_MEAN,
        },
        Preset {
            name: "sepang-drained",
            description: "Table 1 drained means as printed (K = 1.12 cm), Janosi-Hanamoto shear law",
            terrain: terrain_from(DRAINED_MEAN, ShearLaw::JanosiHanamoto),
            sd: DRAINED_SD,
            uncertainty_mean: DRAINED_MEAN,
        },
        Preset {
            name: "sepang-undrained-design",
            description: "the paper's worst condition: undrained means, m_m and k_p at mean - 1 SD \
                          (13.60, 171.54 kN/m3), K = 0.077 m (implied by Table 2), Janosi-Hanamoto",
            terrain: terrain_from(design, ShearLaw::JanosiHanamoto),
            sd: design_sd,
            uncertainty_mean: design_mean,
        },
    ]
}

/// Looks a preset up by name.
pub fn preset(name: &str) -> Option<Preset> {
    presets().into_iter().find(|p| p.name == name)
}

/// Names of all presets.
pub fn preset_names() -> Vec<&'static str> {
    presets().iter().map(|p| p.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_preset_is_mean_minus_one_sd() {
        let p = preset("sepang-undrained-design").unwrap();
        assert!((p.terrain.mat_stiffness_kn_m3 - 13.60).abs() < 1e-12);
        assert!((p.terrain.peat_stiffness_kn_m3 - 171.54).abs() < 1e-12);
        assert_eq!(p.terrain.shear_modulus_m, 0.077);
        // 8.4 % relative SD of K (0.0010 / 0.0119) applied to 0.077 m gives 0.0065 m.
        assert!((p.sd[3] - 0.00647).abs() < 1e-5);
    }

    #[test]
    fn presets_are_valid_and_named() {
        for p in presets() {
            p.terrain.check().unwrap();
        }
        assert_eq!(preset_names(), ["sepang-undrained", "sepang-drained", "sepang-undrained-design"]);
        assert!(preset("clay").is_none());
    }

    /// The names and ranges the fields had as the tables `TERRAIN_FIELDS` and `TERRAIN_RANGES`.
    const OLD_NAMES: [&str; 6] = [
        "bulk_density_kn_m3",
        "cohesion_kpa",
        "friction_angle_deg",
        "shear_modulus_m",
        "mat_stiffness_kn_m3",
        "peat_stiffness_kn_m3",
    ];
    const OLD_RANGES: [Range; 6] = [
        Range::closed(0.0, 30.0),
        Range::closed(0.0, 200.0),
        Range::closed_open(0.0, 60.0),
        Range::closed(1.0e-6, 2.0),
        Range::closed(0.0, 1.0e5),
        Range::closed(1.0e-6, 1.0e6),
    ];

    #[test]
    fn field_names_parse_to_their_variant_and_back() {
        for (k, f) in TerrainField::ALL.into_iter().enumerate() {
            assert_eq!(f.index(), k);
            assert_eq!(f.name(), OLD_NAMES[k]);
            assert_eq!(f.name().parse::<TerrainField>(), Ok(f));
            assert_eq!(f.to_string(), f.name());
            assert_eq!(serde_json::to_string(&f).unwrap(), format!("\"{}\"", f.name()));
            assert!(!f.unit().is_empty() && !f.description().is_empty());
        }
        assert!("shear_law".parse::<TerrainField>().is_err(), "not a numeric field");
    }

    #[test]
    fn ranges_are_the_old_table() {
        assert_eq!(TerrainField::ALL.map(TerrainField::range), OLD_RANGES);
    }

    #[test]
    fn get_reads_the_field_and_its_serde_key() {
        let t = preset("sepang-undrained-design").unwrap().terrain;
        let json = serde_json::to_value(t).unwrap();
        for f in TerrainField::ALL {
            assert_eq!(t.get(f), t.values()[f.index()]);
            assert_eq!(json[f.name()].as_f64(), Some(t.get(f)), "{f}");
            let mut u = t;
            *u.get_mut(f) = -1.0;
            for g in TerrainField::ALL {
                assert_eq!(u.get(g), if g == f { -1.0 } else { t.get(g) }, "{f} set, {g} read");
            }
        }
    }

    #[test]
    fn an_unknown_field_suggests_the_closest_name() {
        let valid = OLD_NAMES.join(", ");
        let e = "cohesion_kp".parse::<TerrainField>().unwrap_err().to_string();
        assert_eq!(e, format!("`cohesion_kp` is not a terrain parameter; did you mean `cohesion_kpa`? valid: {valid}"));
        let e = "peat_stifness_kn_m".parse::<TerrainField>().unwrap_err().to_string();
        assert!(e.contains("did you mean `peat_stiffness_kn_m3`?"), "{e}");
        // Beyond an edit distance of 2: the message as before the suggestion.
        let e = "clay".parse::<TerrainField>().unwrap_err().to_string();
        assert_eq!(e, format!("`clay` is not a terrain parameter; valid: {valid}"));
    }

    #[test]
    fn vanishing_divisors_are_refused_by_name() {
        // Issue 12: Wong's peak law with K = 5e-324 gave a null thrust; now a range error.
        let mut t = preset("sepang-undrained-design").unwrap().terrain;
        t.shear_law = ShearLaw::WongPeak;
        t.shear_modulus_m = 5e-324;
        let e = t.check().unwrap_err();
        assert_eq!(e.field().as_deref(), Some("terrain.shear_modulus_m"));
        assert_eq!(e.to_string(), "terrain.shear_modulus_m = 5e-324 is outside the allowed range [0.000001, 2]");
        t.shear_modulus_m = 0.077;
        t.peat_stiffness_kn_m3 = 1e-300;
        assert_eq!(t.check().unwrap_err().field().as_deref(), Some("terrain.peat_stiffness_kn_m3"));
    }
}
