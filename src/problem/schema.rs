//! The serde types of every section of a problem file: the JSON a user writes, shape-checked only.
//! Unknown fields are errors that list the valid names. Each subsystem interprets its own
//! section: [`crate::problem`] the design, terrain and operating point, [`crate::opt::spec`] the
//! optimisation, [`mod@crate::sensitivity`] and [`mod@crate::calibrate`] theirs.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::model::terrain::{preset_names, ShearLaw};
use crate::model::Variant;

// The design block is the serde form of `crate::model::Design`, declared once, beside it.
pub use crate::model::design::DesignSpec;

// Every field is optional here. `TerrainFields::over` lays the given ones over the preset's or the
// file's `crate::model::Terrain`.
/// The terrain block as an object: a preset with overrides, a terrain file, or all fields.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TerrainFields {
    /// A preset to start from (`trackopt presets` lists them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// A terrain JSON file to start from (e.g. written by `trackopt calibrate`), relative to the
    /// problem file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulk_density_kn_m3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion_kpa: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_angle_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mat_stiffness_kn_m3: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peat_stiffness_kn_m3: Option<f64>,
    /// `janosi-hanamoto` (default) or `wong-peak`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_law: Option<ShearLaw>,
}

/// The terrain block: a preset name, or an object ([`TerrainFields`]).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum TerrainSpec {
    Preset(String),
    Fields(TerrainFields),
}

impl<'de> Deserialize<'de> for TerrainSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = TerrainSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a preset name or an object with `preset`, `file` or terrain fields")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<TerrainSpec, E> {
                Ok(TerrainSpec::Preset(v.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<TerrainSpec, A::Error> {
                TerrainFields::deserialize(de::value::MapAccessDeserializer::new(map)).map(TerrainSpec::Fields)
            }
        }
        deserializer.deserialize_any(V)
    }
}

impl JsonSchema for TerrainSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "TerrainSpec".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let fields = generator.subschema_for::<TerrainFields>();
        schemars::json_schema!({
            "description": "A terrain preset name, or an object with `preset` or `file` plus overrides, or all fields.",
            "anyOf": [ { "type": "string", "enum": preset_names() }, fields ]
        })
    }
}

/// The operating point.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OperatingSpec {
    /// Vehicle slip, fraction in (0, 1). Default 0.10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<f64>,
}

/// Field data to validate the model against (`trackopt validate`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ValidationSpec {
    /// CSV with columns `slip`, `dp_measured_kn`, `te_measured_pct` and optionally the paper's
    /// `dp_predicted_kn`, `te_predicted_pct`; relative to the problem file. `#` lines are comments.
    pub data: String,
}

/// A lower and/or upper limit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Continuous variables only: the grid of parts you can order, in the variable's unit
    /// (metres: `0.01` for whole centimetres). `solve` then also reports the optimum rounded to
    /// multiples of it (re-evaluated and re-checked; see `solver.round`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// The objective of an optimisation: exactly one of `maximize` and `minimize`.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// A metric name to maximise (e.g. `tractive_efficiency`; `trackopt metrics` lists them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maximize: Option<String>,
    /// A metric name to minimise (e.g. `footprint_m2`, `engine_power_kw`; `trackopt metrics` lists them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minimize: Option<String>,
    /// The working slip at which the objective and every constraint are evaluated (default: `operating.slip`, itself 0.10 by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<f64>,
    /// Instead of a fixed slip: the objective `tractive_efficiency` at its peak over this slip range
    /// `[lo, hi]`; constraints are then evaluated at the peak's slip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_over_slip: Option<[f64; 2]>,
}

/// Solver settings. Every field has a default.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Seed of the particle swarm (default 1). The same seed gives the same result.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Particles per integer branch (default 24).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles: Option<usize>,
    /// Particle-swarm iterations per integer branch (default 30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swarm_iterations: Option<u64>,
    /// Nelder–Mead iterations per integer branch (default 150).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simplex_iterations: Option<u64>,
    /// SQP iterations per polish (default 60).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sqp_iterations: Option<usize>,
    /// KKT residual at which the SQP stops (default 1e-8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kkt_tolerance: Option<f64>,
    /// Search every integer branch that a proof (δ outside its limits, wheels that cannot fit)
    /// does not rule out (default false: branches whose continuous-teeth relaxation, solved by
    /// local multistart, cannot beat the incumbent are skipped, a heuristic the report labels).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exhaustive: Option<bool>,
    /// Wall-time limit of the solve, in seconds (default none). When it is reached the solve
    /// returns the best design found so far with status `time_limit`, its margins, and the
    /// integer branches it did not search (`--time-limit` overrides it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub time_limit_s: Option<f64>,
    /// The grid step, in metres, of every continuous variable without a `step` of its own
    /// (default none: only variables with a `step` are rounded, and without any the optimum is
    /// reported as found). The rounded design is re-evaluated and re-checked; when it breaks a
    /// limit, the best grid point among its neighbours that keeps every limit is reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round: Option<f64>,
}

/// The schema of `constraints`: an object whose keys are metric names (the model's list, new
/// metrics included) and whose values are bounds.
fn metric_bounds_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let bound = generator.subschema_for::<BoundSpec>();
    // The model's metrics, and with a `place` section the place's (docs/MODEL.md §5).
    let mut names = crate::model::metric_names();
    names.extend(super::PLACE_METRICS.iter().map(|(n, _)| *n));
    schemars::json_schema!({
        "type": ["object", "null"],
        "propertyNames": { "enum": names },
        "additionalProperties": bound
    })
}

/// The JSON of a problem file, shape-checked only.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text: where the numbers come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<Notes>,
    /// `default` (docs/MODEL.md's reading) or `literal` (the paper as printed), or an object with
    /// the reading and the opt-in switches (docs/MODEL.md §3, "Opt-in model variants").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Variant>,
    pub terrain: TerrainSpec,
    pub design: DesignSpec,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operating: Option<OperatingSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationSpec>,
    /// Optimisation: design fields to vary, with bounds (`trackopt solve`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(deserialize_with = "unique::opt_map")]
    pub variables: Option<BTreeMap<String, BoundSpec>>,
    /// Limits on named metrics (`trackopt metrics` lists them with unit, equation and description):
    /// `solve` keeps them; `eval`, `sweep` and `sensitivity` check the design against them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "metric_bounds_schema")]
    #[serde(deserialize_with = "unique::opt_map")]
    pub constraints: Option<BTreeMap<String, BoundSpec>>,
    /// Optimisation: `{"maximize": NAME}` or `{"minimize": NAME}`, with `slip`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<ObjectiveSpec>,
    /// Optimisation: solver settings (`seed`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverSpec>,
    /// Sensitivity settings (`trackopt sensitivity`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivitySpec>,
    /// Calibration settings (`trackopt calibrate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibrate: Option<CalibrateSpec>,
    /// Chance-constrained design (`trackopt solve`): the terrain-dependent limits must hold on at
    /// least `target` of the uncertain terrain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<ReliabilitySpec>,
    /// Design for a place (`trackopt solve`): the terrain-dependent limits are judged on the
    /// terrain units of a plantation, as `trackopt map --units` judges them, and `constraints`
    /// and `objective` may name `go_area_share`, `expected_go_share` and `min_unit_p_go`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place: Option<PlaceSpec>,
}

/// The `place` section of a problem file: the terrain units a design must go on
/// (`crate::place`). Only `units` is required.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlaceSpec {
    /// A units file as `trackopt map --units` reads it (GeoJSON or CSV), relative to the problem
    /// file. Required.
    pub units: String,
    /// The property or column that names each unit (default `unit`; `--unit-field` of `map`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_field: Option<String>,
    /// The P(GO) a unit needs to count as GO (default 0.95), in (0, 1); a unit counts when the
    /// lower bound of its verified P(GO)'s 95 % Wilson interval is at least this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 0.95, "exclusiveMinimum" = 0, "exclusiveMaximum" = 1))]
    pub confidence: Option<f64>,
    /// Terrain draws per unit that the solver judges designs on (default 4096; at least 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 4096, "minimum" = 100))]
    pub samples: Option<usize>,
    /// Seed of the draws (default 1). The verification draws use seed + 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 1))]
    pub seed: Option<u64>,
    /// Fresh draws per unit that verify the reported design (default 16384; at least 100).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 16384, "minimum" = 100))]
    pub verify_samples: Option<usize>,
}

/// The `reliability` section of a problem file: a chance-constrained optimum
/// (`crate::opt::reliability`). Only `target` is required.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReliabilitySpec {
    /// Probability in (0, 1) with which every terrain-dependent limit must hold jointly when the
    /// terrain is drawn from the `sensitivity` distributions (a draw the model refuses counts as a
    /// violation). Required.
    #[schemars(extend("exclusiveMinimum" = 0, "exclusiveMaximum" = 1))]
    pub target: f64,
    /// Terrain draws N of the sample-average approximation (default 20000). Needs
    /// N·(1 − target) ≥ 20 expected failures; at most 2097152.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 20000))]
    pub samples: Option<usize>,
    /// Seed of the N draws (default 1). The verification draws use seed + 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 1))]
    pub seed: Option<u64>,
    /// Fresh Monte Carlo draws that verify the returned design (default 200000). Needs
    /// verify_samples·(1 − target) ≥ 20; at most 16777216.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 200000))]
    pub verify_samples: Option<usize>,
    /// Two-sided confidence level of the Wilson interval of the verified probability (default
    /// 0.95): the target is met when the interval's lower bound is at least the target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = 0.95, "exclusiveMinimum" = 0, "exclusiveMaximum" = 1))]
    pub confidence: Option<f64>,
}

/// Notes: one string or a list of lines.
#[derive(Clone, Debug, Serialize, JsonSchema)]
#[serde(untagged)]
pub enum Notes {
    Text(String),
    Lines(Vec<String>),
}

/// By hand, so that a wrong shape says what is expected ("a string or an array of strings")
/// instead of serde's "did not match any variant of untagged enum".
impl<'de> Deserialize<'de> for Notes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Notes, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Notes;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a string or an array of strings")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Notes, E> {
                Ok(Notes::Text(v.to_owned()))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<Notes, A::Error> {
                let mut lines = Vec::new();
                while let Some(l) = seq.next_element::<NoteLine>()? {
                    lines.push(l.0);
                }
                Ok(Notes::Lines(lines))
            }
        }
        /// One line of the notes: a string, or the same expected-shape message.
        struct NoteLine(String);
        impl<'de> Deserialize<'de> for NoteLine {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<NoteLine, D::Error> {
                struct L;
                impl Visitor<'_> for L {
                    type Value = NoteLine;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a string (notes is a string or an array of strings)")
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<NoteLine, E> {
                        Ok(NoteLine(v.to_owned()))
                    }
                }
                d.deserialize_str(L)
            }
        }
        d.deserialize_any(V)
    }
}

/// Deserializers for the maps of a problem file (`variables`, `constraints`,
/// `sensitivity.distributions`, `calibrate.fit`, `calibrate.weights`, `calibrate.columns`): a
/// repeated key is an error naming the key (serde_json adds its line and column), where a plain
/// map would keep the last value without a word.
pub(crate) mod unique {
    use std::collections::BTreeMap;
    use std::marker::PhantomData;

    use serde::de::{self, MapAccess, Visitor};
    use serde::{Deserialize, Deserializer};

    struct Unique<V>(BTreeMap<String, V>);

    impl<'de, V: Deserialize<'de>> Deserialize<'de> for Unique<V> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Unique<V>, D::Error> {
            struct M<V>(PhantomData<V>);
            impl<'de, V: Deserialize<'de>> Visitor<'de> for M<V> {
                type Value = Unique<V>;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("an object whose keys are all different")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Unique<V>, A::Error> {
                    let mut out = BTreeMap::new();
                    while let Some(k) = map.next_key::<String>()? {
                        // Checked before the value is read, so the position is the repeated key's.
                        if out.contains_key(&k) {
                            return Err(de::Error::custom(format!(
                                "duplicate key `{}`: each key may appear once (the earlier value would be dropped)",
                                crate::error::excerpt(&k)
                            )));
                        }
                        let v = map.next_value::<V>()?;
                        out.insert(k, v);
                    }
                    Ok(Unique(out))
                }
            }
            d.deserialize_map(M(PhantomData))
        }
    }

    pub fn map<'de, D: Deserializer<'de>, V: Deserialize<'de>>(d: D) -> Result<BTreeMap<String, V>, D::Error> {
        Unique::deserialize(d).map(|u| u.0)
    }

    pub fn opt_map<'de, D: Deserializer<'de>, V: Deserialize<'de>>(
        d: D,
    ) -> Result<Option<BTreeMap<String, V>>, D::Error> {
        Option::<Unique<V>>::deserialize(d).map(|o| o.map(|u| u.0))
    }
}

impl Notes {
    pub fn text(&self) -> String {
        match self {
            Notes::Text(s) => s.clone(),
            Notes::Lines(l) => l.join("\n"),
        }
    }
}

/// One distribution override in the problem file's `sensitivity.distributions`.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DistSpec {
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// The `sensitivity` section of a problem file. Every field has a default.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    /// Saltelli base samples N (a power of two; default 4096): N·(k + 2) model runs.
    pub samples: Option<usize>,
    /// Seed of all sampling (default 1).
    pub seed: Option<u64>,
    /// Morris trajectories (default 50, on an 8-level grid).
    pub morris_trajectories: Option<usize>,
    /// Monte Carlo samples for the reliability (default 20000).
    pub reliability_samples: Option<usize>,
    /// Bootstrap resamples for the Sobol intervals (default 200).
    pub bootstrap: Option<usize>,
    /// Per-parameter overrides of the terrain distributions (truncated normals).
    #[serde(default, deserialize_with = "unique::opt_map")]
    pub distributions: Option<BTreeMap<String, DistSpec>>,
}

/// The `calibrate` section as written.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CalibrateSpec {
    /// CSV of measurements, relative to the problem file.
    pub data: String,
    /// Parameters to fit, each with `{"min": …, "max": …}`.
    #[serde(deserialize_with = "unique::map")]
    pub fit: BTreeMap<String, FitBounds>,
    /// Weight per measured quantity (default 1): the weighted residual is
    /// weight × row weight × (predicted − measured), in the quantity's own unit.
    #[serde(default, deserialize_with = "unique::map")]
    pub weights: BTreeMap<String, f64>,
    /// Where each column the tool reads is in the CSV when the names differ, with an optional
    /// factor (`{"column": "te_measured_pct", "scale": 0.01}`). With a mapping, CSV columns the
    /// tool does not read are ignored; without one they are an error (catches typos).
    #[serde(default, deserialize_with = "unique::map")]
    pub columns: BTreeMap<String, ColumnSpec>,
    /// Number of starting points (default 12).
    #[serde(default)]
    pub starts: Option<usize>,
    /// What the `reference_*` columns are (e.g. "the paper's prediction, Tables 2–3").
    #[serde(default)]
    pub reference: Option<String>,
    /// Refit with other weights of one quantity to map the trade-off between the quantities.
    #[serde(default)]
    pub tradeoff: Option<TradeoffSpec>,
    /// Candidate model variants for the selection-aware cross-validation: in each leave-one-out
    /// fold the candidate with the smallest AICc on the training rows predicts the left-out row.
    /// Each candidate fits the terrain and design parameters of `fit` and its own model
    /// parameters (in `fit`'s box when given, else their whole range); its parameter values are
    /// the starts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub select: Option<Vec<Variant>>,
}

/// A sweep over the weight of one quantity: each weight gets its own multi-start fit, scored
/// in-sample.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TradeoffSpec {
    pub quantity: String,
    pub weights: Vec<f64>,
}

/// Bounds of one fitted parameter.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FitBounds {
    pub min: f64,
    pub max: f64,
}

/// A CSV column and a factor applied to its values.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ColumnSpec {
    pub column: String,
    #[serde(default = "one")]
    pub scale: f64,
}

fn one() -> f64 {
    1.0
}
