//! Which model to evaluate: the reading of the paper (`default` or `literal`) and three opt-in
//! structural switches that the Kubota field data support (docs/MODEL.md §3, "Opt-in model
//! variants"), each with its parameter.
//!
//! A problem file's `model` is either a string (`"default"`, `"literal"`: the reading alone, every
//! switch off) or an object
//! `{"reading": …, "internal_resistance": "eq27" | "thrust", "bulldozing": "all" | "front",
//! "slip_resistance": "none" | "linear" | "slip-sinkage", …parameters}`. A switch's parameter is
//! required when the switch selects it and refused otherwise:
//! - `running_gear_loss_fraction` c_t ∈ [0, 0.3] with `internal_resistance = "thrust"`,
//! - `slip_resistance_coeff` f_s ∈ [0, 0.3] with `slip_resistance = "linear"`,
//! - `slip_sinkage_coeff` k_s ∈ [0, 3] with `slip_resistance = "slip-sinkage"`.
//!
//! With every switch off the model is exactly the reading's, and the variant serialises as the
//! reading's string, so files and results written before the switches existed are unchanged.

use std::sync::OnceLock;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use super::error::{check_range, ModelError, Range};

/// Which reading of the paper's printed equations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Reading {
    /// docs/MODEL.md's fixed reading.
    #[default]
    Default,
    /// The paper as printed: Wong's peak shear law whatever the terrain says, and
    /// i_mp = (i_fi + i_rs)/2 (Eq. 15). Everything else as `default`.
    Literal,
}

impl Reading {
    pub fn name(self) -> &'static str {
        match self {
            Reading::Default => "default",
            Reading::Literal => "literal",
        }
    }
}

/// The running-gear (internal) resistance R_in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum InternalResistance {
    /// Eq. 27: Bekker's and Wong's 222 + 3v N per tonne, fixed by weight and speed.
    #[default]
    Eq27,
    /// R_in = c_t·F_tt: a running-gear loss proportional to the thrust the track transmits.
    Thrust,
}

/// Which segments carry bulldozing resistance (Eq. 24–26).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Bulldozing {
    /// Eq. 28 as printed: idler, main part and sprocket, each at its own sinkage.
    #[default]
    All,
    /// The front (idler) segment only, where the track meets undisturbed soil (Bekker's and
    /// Wong's usual assumption).
    Front,
}

/// A motion resistance that grows with slip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SlipResistance {
    /// None: Eq. 21–28 do not depend on slip.
    #[default]
    None,
    /// An external resistance R_s = f_s·i·W added to R_tm.
    Linear,
    /// The sinkage used in compaction and bulldozing grows with slip, z·(1 + k_s·i).
    SlipSinkage,
}

/// Accepted c_t, the running-gear loss fraction.
pub const RUNNING_GEAR_LOSS_RANGE: Range = Range::closed(0.0, 0.3);
/// Accepted f_s, the slip-resistance coefficient.
pub const SLIP_RESISTANCE_RANGE: Range = Range::closed(0.0, 0.3);
/// Accepted k_s, the slip-sinkage coefficient.
pub const SLIP_SINKAGE_RANGE: Range = Range::closed(0.0, 3.0);

/// The model parameters a variant may carry, in the order of [`Variant::parameter`]: name,
/// symbol, range and the switch setting that uses it.
pub const VARIANT_PARAMETERS: [(&str, &str, Range, &str); 3] = [
    ("running_gear_loss_fraction", "c_t", RUNNING_GEAR_LOSS_RANGE, "internal_resistance = \"thrust\""),
    ("slip_resistance_coeff", "f_s", SLIP_RESISTANCE_RANGE, "slip_resistance = \"linear\""),
    ("slip_sinkage_coeff", "k_s", SLIP_SINKAGE_RANGE, "slip_resistance = \"slip-sinkage\""),
];

/// The model to evaluate: a reading and the structural switches, with their parameters. A
/// parameter whose switch is off is 0 and unused.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Variant {
    pub reading: Reading,
    pub internal_resistance: InternalResistance,
    pub bulldozing: Bulldozing,
    pub slip_resistance: SlipResistance,
    /// c_t: R_in = c_t·F_tt with `internal_resistance = thrust`, fraction in [0, 0.3].
    pub running_gear_loss_fraction: f64,
    /// f_s: R_s = f_s·i·W with `slip_resistance = linear`, in [0, 0.3].
    pub slip_resistance_coeff: f64,
    /// k_s: z·(1 + k_s·i) in compaction and bulldozing with `slip_resistance = slip-sinkage`, in [0, 3].
    pub slip_sinkage_coeff: f64,
}

#[allow(non_upper_case_globals)]
impl Variant {
    /// docs/MODEL.md's reading, every switch off. (Named like the reading, as callers wrote it
    /// when the reading was the whole variant.)
    pub const Default: Variant = Variant::reading(Reading::Default);
    /// The paper as printed, every switch off.
    pub const Literal: Variant = Variant::reading(Reading::Literal);

    /// A reading with every switch off.
    pub const fn reading(reading: Reading) -> Variant {
        Variant {
            reading,
            internal_resistance: InternalResistance::Eq27,
            bulldozing: Bulldozing::All,
            slip_resistance: SlipResistance::None,
            running_gear_loss_fraction: 0.0,
            slip_resistance_coeff: 0.0,
            slip_sinkage_coeff: 0.0,
        }
    }

    /// True when no structural switch is on (the model is the reading's).
    pub fn is_reading_only(&self) -> bool {
        self.internal_resistance == InternalResistance::Eq27
            && self.bulldozing == Bulldozing::All
            && self.slip_resistance == SlipResistance::None
    }

    /// Whether parameter `k` of [`VARIANT_PARAMETERS`] is used by the switches.
    pub fn uses(&self, k: usize) -> bool {
        match k {
            0 => self.internal_resistance == InternalResistance::Thrust,
            1 => self.slip_resistance == SlipResistance::Linear,
            2 => self.slip_resistance == SlipResistance::SlipSinkage,
            _ => false,
        }
    }

    /// Parameter `k` of [`VARIANT_PARAMETERS`].
    pub fn parameter(&self, k: usize) -> f64 {
        match k {
            0 => self.running_gear_loss_fraction,
            1 => self.slip_resistance_coeff,
            _ => self.slip_sinkage_coeff,
        }
    }

    /// Mutable parameter `k` of [`VARIANT_PARAMETERS`] (for calibration).
    pub fn parameter_mut(&mut self, k: usize) -> &mut f64 {
        match k {
            0 => &mut self.running_gear_loss_fraction,
            1 => &mut self.slip_resistance_coeff,
            _ => &mut self.slip_sinkage_coeff,
        }
    }

    /// Index of a parameter name in [`VARIANT_PARAMETERS`].
    pub fn parameter_index(name: &str) -> Option<usize> {
        VARIANT_PARAMETERS.iter().position(|p| p.0 == name)
    }

    /// Checks the used parameters against their ranges, naming the field (`model.…`).
    pub fn check(&self) -> Result<(), ModelError> {
        for (k, (name, _, range, _)) in VARIANT_PARAMETERS.iter().enumerate() {
            if self.uses(k) {
                check_range("model", name, self.parameter(k), *range)?;
            }
        }
        Ok(())
    }

    /// The variant's name: the reading's (`default`, `literal`) when no switch is on, otherwise the
    /// reading followed by the switches that are on, e.g.
    /// `default+internal_resistance=thrust+bulldozing=front+slip_resistance=linear`. The
    /// parameters' values are in the serialised variant.
    pub fn name(&self) -> &'static str {
        static NAMES: OnceLock<Vec<String>> = OnceLock::new();
        let names = NAMES.get_or_init(|| {
            let mut v = Vec::with_capacity(24);
            for r in [Reading::Default, Reading::Literal] {
                for ir in ["", "+internal_resistance=thrust"] {
                    for b in ["", "+bulldozing=front"] {
                        for s in ["", "+slip_resistance=linear", "+slip_resistance=slip-sinkage"] {
                            v.push(format!("{}{ir}{b}{s}", r.name()));
                        }
                    }
                }
            }
            v
        });
        let r = usize::from(self.reading == Reading::Literal);
        let ir = usize::from(self.internal_resistance == InternalResistance::Thrust);
        let b = usize::from(self.bulldozing == Bulldozing::Front);
        let s = match self.slip_resistance {
            SlipResistance::None => 0,
            SlipResistance::Linear => 1,
            SlipResistance::SlipSinkage => 2,
        };
        &names[((r * 2 + ir) * 2 + b) * 3 + s]
    }
}

impl Variant {
    /// The switches and the used parameters in words, e.g. `reading default, internal_resistance
    /// thrust (running_gear_loss_fraction = 0.0943), bulldozing front, slip_resistance none`
    /// (full precision), for reports.
    pub fn describe(&self) -> String {
        let param = |k: usize| {
            if self.uses(k) {
                format!(" ({} = {})", VARIANT_PARAMETERS[k].0, self.parameter(k))
            } else {
                String::new()
            }
        };
        format!(
            "reading {}, internal_resistance {}{}, bulldozing {}, slip_resistance {}{}{}",
            self.reading.name(),
            word(&self.internal_resistance),
            param(0),
            word(&self.bulldozing),
            word(&self.slip_resistance),
            param(1),
            param(2)
        )
    }
}

/// The serde name of a switch setting, for [`Variant::describe`].
fn word<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
}

impl Serialize for Variant {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.is_reading_only() {
            return self.reading.serialize(s);
        }
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("reading", &self.reading)?;
        m.serialize_entry("internal_resistance", &self.internal_resistance)?;
        m.serialize_entry("bulldozing", &self.bulldozing)?;
        m.serialize_entry("slip_resistance", &self.slip_resistance)?;
        for (k, (name, ..)) in VARIANT_PARAMETERS.iter().enumerate() {
            if self.uses(k) {
                m.serialize_entry(name, &self.parameter(k))?;
            }
        }
        m.end()
    }
}

/// The object form of `model`, shape only.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VariantObject {
    #[serde(default)]
    reading: Reading,
    #[serde(default)]
    internal_resistance: InternalResistance,
    #[serde(default)]
    bulldozing: Bulldozing,
    #[serde(default)]
    slip_resistance: SlipResistance,
    running_gear_loss_fraction: Option<f64>,
    slip_resistance_coeff: Option<f64>,
    slip_sinkage_coeff: Option<f64>,
}

impl VariantObject {
    fn into_variant(self) -> Result<Variant, String> {
        let mut v = Variant {
            internal_resistance: self.internal_resistance,
            bulldozing: self.bulldozing,
            slip_resistance: self.slip_resistance,
            ..Variant::reading(self.reading)
        };
        let given = [self.running_gear_loss_fraction, self.slip_resistance_coeff, self.slip_sinkage_coeff];
        for (k, (name, symbol, range, switch)) in VARIANT_PARAMETERS.iter().enumerate() {
            match (v.uses(k), given[k]) {
                (true, Some(x)) => *v.parameter_mut(k) = x,
                (true, None) => {
                    return Err(format!("`{name}` ({symbol}, range {range}) is required with {switch}"));
                }
                (false, Some(_)) => {
                    return Err(format!(
                        "`{name}` ({symbol}) is used only with {switch}; remove it or set that switch"
                    ));
                }
                (false, None) => {}
            }
        }
        v.check().map_err(|e| e.to_string())?;
        Ok(v)
    }
}

/// By hand: a string is the reading, an object the reading with switches.
impl<'de> Deserialize<'de> for Variant {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Variant, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Variant;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "\"default\", \"literal\" or an object {\"reading\", \"internal_resistance\", \"bulldozing\", \
                     \"slip_resistance\", …parameters}",
                )
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<Variant, E> {
                Reading::deserialize(de::value::StrDeserializer::<E>::new(s)).map(Variant::reading)
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Variant, A::Error> {
                let o = VariantObject::deserialize(de::value::MapAccessDeserializer::new(map))?;
                o.into_variant().map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V)
    }
}

impl schemars::JsonSchema for Variant {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Variant".into()
    }
    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let reading = generator.subschema_for::<Reading>();
        let ir = generator.subschema_for::<InternalResistance>();
        let b = generator.subschema_for::<Bulldozing>();
        let s = generator.subschema_for::<SlipResistance>();
        let param = |(name, symbol, range, switch): (&str, &str, Range, &str)| {
            (
                name.to_string(),
                serde_json::json!({
                    "type": "number", "minimum": range.lo, "maximum": range.hi,
                    "description": format!("{symbol}; required with {switch}, refused otherwise")
                }),
            )
        };
        let params: serde_json::Map<String, serde_json::Value> = VARIANT_PARAMETERS.into_iter().map(param).collect();
        let mut props = serde_json::Map::new();
        props.insert("reading".into(), reading.to_value());
        props.insert("internal_resistance".into(), ir.to_value());
        props.insert("bulldozing".into(), b.to_value());
        props.insert("slip_resistance".into(), s.to_value());
        props.extend(params);
        schemars::json_schema!({
            "description": "The model: a reading (`default`, docs/MODEL.md's; `literal`, the paper as printed), or an \
                            object with the reading and the opt-in switches of docs/MODEL.md §3 and their parameters.",
            "oneOf": [
                generator.subschema_for::<Reading>(),
                { "type": "object", "additionalProperties": false, "properties": props }
            ]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Variant, String> {
        serde_json::from_str::<Variant>(s).map_err(|e| e.to_string())
    }

    #[test]
    fn strings_are_the_readings_and_serialise_back() {
        assert_eq!(parse("\"default\"").unwrap(), Variant::Default);
        assert_eq!(parse("\"literal\"").unwrap(), Variant::Literal);
        assert_eq!(serde_json::to_string(&Variant::Default).unwrap(), "\"default\"");
        assert_eq!(serde_json::to_string(&Variant::Literal).unwrap(), "\"literal\"");
        assert_eq!(parse("{}").unwrap(), Variant::Default);
        assert_eq!(parse(r#"{"reading": "literal"}"#).unwrap(), Variant::Literal);
        assert!(parse("\"printed\"").is_err());
    }

    #[test]
    fn objects_with_switches_round_trip() {
        let text = r#"{"internal_resistance": "thrust", "running_gear_loss_fraction": 0.2,
                       "bulldozing": "front", "slip_resistance": "linear", "slip_resistance_coeff": 0.05}"#;
        let v = parse(text).unwrap();
        assert_eq!(v.internal_resistance, InternalResistance::Thrust);
        assert_eq!(v.bulldozing, Bulldozing::Front);
        assert_eq!(v.slip_resistance, SlipResistance::Linear);
        assert_eq!((v.running_gear_loss_fraction, v.slip_resistance_coeff, v.slip_sinkage_coeff), (0.2, 0.05, 0.0));
        assert_eq!(v.name(), "default+internal_resistance=thrust+bulldozing=front+slip_resistance=linear");
        assert_eq!(
            v.describe(),
            "reading default, internal_resistance thrust (running_gear_loss_fraction = 0.2), bulldozing front, \
             slip_resistance linear (slip_resistance_coeff = 0.05)"
        );
        let back = serde_json::to_string(&v).unwrap();
        assert_eq!(parse(&back).unwrap(), v);
        let k = parse(r#"{"reading": "literal", "slip_resistance": "slip-sinkage", "slip_sinkage_coeff": 3}"#).unwrap();
        assert_eq!(k.name(), "literal+slip_resistance=slip-sinkage");
        assert_eq!(k.slip_sinkage_coeff, 3.0);
    }

    #[test]
    fn parameters_are_required_refused_and_range_checked() {
        let e = parse(r#"{"internal_resistance": "thrust"}"#).unwrap_err();
        assert!(e.contains("`running_gear_loss_fraction` (c_t, range [0, 0.3]) is required"), "{e}");
        let e = parse(r#"{"slip_resistance_coeff": 0.1}"#).unwrap_err();
        assert!(e.contains("used only with slip_resistance = \"linear\""), "{e}");
        let e = parse(r#"{"slip_resistance": "linear", "slip_resistance_coeff": 0.31}"#).unwrap_err();
        assert!(e.contains("model.slip_resistance_coeff = 0.31 is outside the allowed range [0, 0.3]"), "{e}");
        let e = parse(r#"{"slip_resistance": "slip-sinkage", "slip_sinkage_coeff": -1}"#).unwrap_err();
        assert!(e.contains("model.slip_sinkage_coeff = -1 is outside the allowed range [0, 3]"), "{e}");
        let e = parse(r#"{"bulldozing": "rear"}"#).unwrap_err();
        assert!(e.contains("unknown variant `rear`"), "{e}");
        let e = parse(r#"{"bulldozer": "front"}"#).unwrap_err();
        assert!(e.contains("unknown field `bulldozer`"), "{e}");
        let v = Variant { running_gear_loss_fraction: f64::NAN, ..Variant::Default };
        assert!(v.check().is_ok(), "an unused parameter is not checked");
        let v = Variant { internal_resistance: InternalResistance::Thrust, running_gear_loss_fraction: f64::NAN, ..v };
        assert_eq!(v.check().unwrap_err().field().as_deref(), Some("model.running_gear_loss_fraction"));
    }

    #[test]
    fn every_combination_has_its_own_name() {
        let mut names = std::collections::BTreeSet::new();
        for reading in [Reading::Default, Reading::Literal] {
            for internal_resistance in [InternalResistance::Eq27, InternalResistance::Thrust] {
                for bulldozing in [Bulldozing::All, Bulldozing::Front] {
                    for slip_resistance in [SlipResistance::None, SlipResistance::Linear, SlipResistance::SlipSinkage] {
                        let v =
                            Variant { internal_resistance, bulldozing, slip_resistance, ..Variant::reading(reading) };
                        names.insert(v.name());
                    }
                }
            }
        }
        assert_eq!(names.len(), 24);
        assert!(names.contains("default") && names.contains("literal"));
    }
}
