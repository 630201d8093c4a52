//! The version of the JSON the library and the command line write: `schema_version` in every
//! result (README, "Versioned results").
//!
//! The scheme is `"MAJOR.MINOR"`. A minor step adds fields or values a reader may ignore; a
//! major step removes, renames or changes the meaning of one. A reader of this crate reads every
//! result whose major is at most [`SCHEMA_MAJOR`], and a result written before versioning (no
//! `schema_version`); a newer major is refused with an error naming both versions.

use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Major of the results' JSON: a reader refuses a larger one.
pub const SCHEMA_MAJOR: u32 = 1;
/// Minor of the results' JSON: fields added without breaking a reader of the same major.
pub const SCHEMA_MINOR: u32 = 1;
/// `schema_version` as this crate writes it.
pub const SCHEMA_VERSION: &str = "1.1";

/// The `schema_version` field of a result. It always serialises as [`SCHEMA_VERSION`] (a result
/// is written by this crate); it deserialises from any version this crate reads, and refuses a
/// newer major or a malformed version. A result without the field (written before versioning)
/// reads as [`SchemaVersion::UNVERSIONED`] through `#[serde(default)]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SchemaVersion {
    pub major: u32,
    pub minor: u32,
}

impl SchemaVersion {
    /// This crate's version, [`SCHEMA_VERSION`].
    pub const CURRENT: SchemaVersion = SchemaVersion { major: SCHEMA_MAJOR, minor: SCHEMA_MINOR };
    /// A result written before `schema_version` existed (read as 0.0).
    pub const UNVERSIONED: SchemaVersion = SchemaVersion { major: 0, minor: 0 };

    /// Parses `"MAJOR.MINOR"` and checks that this crate reads it.
    pub fn parse(text: &str) -> Result<SchemaVersion, String> {
        let malformed =
            || format!("schema_version \"{text}\" is not of the form \"MAJOR.MINOR\" (e.g. \"{SCHEMA_VERSION}\")");
        let (major, minor) = text.split_once('.').ok_or_else(malformed)?;
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !digits(major) || !digits(minor) {
            return Err(malformed());
        }
        let v = SchemaVersion {
            major: major.parse().map_err(|_| malformed())?,
            minor: minor.parse().map_err(|_| malformed())?,
        };
        if v.major > SCHEMA_MAJOR {
            return Err(format!(
                "schema_version \"{text}\" is newer than this trackopt reads (major {SCHEMA_MAJOR}, \
                 \"{SCHEMA_VERSION}\"): upgrade trackopt {} to read it",
                env!("CARGO_PKG_VERSION")
            ));
        }
        Ok(v)
    }

    /// Checks the `schema_version` of a JSON object, if it has one (a result written before
    /// versioning has none, and passes).
    pub fn check_value(value: &serde_json::Value) -> Result<(), String> {
        match value.get("schema_version") {
            None => Ok(()),
            Some(serde_json::Value::String(s)) => SchemaVersion::parse(s).map(|_| ()),
            Some(other) => Err(format!("schema_version {other} is not a string \"MAJOR.MINOR\"")),
        }
    }
}

impl Default for SchemaVersion {
    /// A result without `schema_version`: written before versioning.
    fn default() -> Self {
        SchemaVersion::UNVERSIONED
    }
}

impl fmt::Display for SchemaVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.major, self.minor)
    }
}

impl Serialize for SchemaVersion {
    /// Always [`SCHEMA_VERSION`]: what this crate writes is of its own version.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(SCHEMA_VERSION)
    }
}

impl<'de> Deserialize<'de> for SchemaVersion {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        SchemaVersion::parse(&text).map_err(serde::de::Error::custom)
    }
}

impl schemars::JsonSchema for SchemaVersion {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "SchemaVersion".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "string",
            "pattern": "^[0-9]+\\.[0-9]+$",
            "description": format!(
                "The version of this JSON, \"MAJOR.MINOR\"; this trackopt writes \"{SCHEMA_VERSION}\" and reads \
                 every major up to {SCHEMA_MAJOR} (and results without the field, written before versioning)."
            ),
            "examples": [SCHEMA_VERSION],
        })
    }
}

/// A name a result holds (a metric, parameter or field name). An alias, not a new type, so that
/// serde's derive does not take it for borrowed text: its fields are read through [`de`].
pub type Name = &'static str;

/// Deserialisers for the names a result holds as `&'static str` (metric, parameter and field
/// names): each distinct name read is interned once for the life of the process, so reading many
/// results costs the memory of their distinct names, not of each copy.
pub mod de {
    use std::collections::{BTreeMap, HashSet};
    use std::sync::{Mutex, OnceLock};

    use serde::{Deserialize, Deserializer};

    /// A number a result leaves out because JSON cannot hold it (written only when finite).
    pub fn nan() -> f64 {
        f64::NAN
    }

    /// The one `&'static str` of this text.
    pub fn intern(text: &str) -> &'static str {
        static NAMES: OnceLock<Mutex<HashSet<&'static str>>> = OnceLock::new();
        let mut names = NAMES.get_or_init(Default::default).lock().unwrap_or_else(|e| e.into_inner());
        if let Some(&name) = names.get(text) {
            return name;
        }
        let name: &'static str = Box::leak(text.to_owned().into_boxed_str());
        names.insert(name);
        name
    }

    pub fn static_str<'de, D: Deserializer<'de>>(d: D) -> Result<&'static str, D::Error> {
        Ok(intern(&String::deserialize(d)?))
    }

    pub fn opt_static_str<'de, D: Deserializer<'de>>(d: D) -> Result<Option<&'static str>, D::Error> {
        Ok(Option::<String>::deserialize(d)?.map(|s| intern(&s)))
    }

    pub fn vec_static_str<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<&'static str>, D::Error> {
        Ok(Vec::<String>::deserialize(d)?.iter().map(|s| intern(s)).collect())
    }

    pub fn map_static_str<'de, D: Deserializer<'de>, V: Deserialize<'de>>(
        d: D,
    ) -> Result<BTreeMap<&'static str, V>, D::Error> {
        Ok(BTreeMap::<String, V>::deserialize(d)?.into_iter().map(|(k, v)| (intern(&k), v)).collect())
    }

    pub fn vec_named<'de, D: Deserializer<'de>, V: Deserialize<'de>>(d: D) -> Result<Vec<(&'static str, V)>, D::Error> {
        Ok(Vec::<(String, V)>::deserialize(d)?.into_iter().map(|(k, v)| (intern(&k), v)).collect())
    }

    pub fn vec_named2<'de, D: Deserializer<'de>, V: Deserialize<'de>, W: Deserialize<'de>>(
        d: D,
    ) -> Result<Vec<(&'static str, V, W)>, D::Error> {
        Ok(Vec::<(String, V, W)>::deserialize(d)?.into_iter().map(|(k, v, w)| (intern(&k), v, w)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constant_is_its_parts() {
        assert_eq!(SchemaVersion::CURRENT.to_string(), SCHEMA_VERSION);
        assert_eq!(SchemaVersion::parse(SCHEMA_VERSION), Ok(SchemaVersion::CURRENT));
    }

    #[test]
    fn older_and_same_majors_read_a_newer_major_is_refused() {
        assert_eq!(SchemaVersion::parse("0.7"), Ok(SchemaVersion { major: 0, minor: 7 }));
        assert_eq!(SchemaVersion::parse("1.9"), Ok(SchemaVersion { major: 1, minor: 9 }));
        let e = SchemaVersion::parse("2.0").unwrap_err();
        assert!(e.starts_with("schema_version \"2.0\" is newer than this trackopt reads (major 1"), "{e}");
        for bad in ["1", "1.", ".1", "1.0.0", "v1.0", "1.x", ""] {
            let e = SchemaVersion::parse(bad).unwrap_err();
            assert!(e.contains("is not of the form"), "{bad}: {e}");
        }
        assert!(SchemaVersion::check_value(&serde_json::json!({"a": 1})).is_ok());
        assert!(SchemaVersion::check_value(&serde_json::json!({"schema_version": 1})).is_err());
    }

    #[test]
    fn a_missing_field_is_unversioned() {
        #[derive(Deserialize)]
        struct R {
            #[serde(default)]
            schema_version: SchemaVersion,
        }
        let r: R = serde_json::from_str("{}").unwrap();
        assert_eq!(r.schema_version, SchemaVersion::UNVERSIONED);
        let e = serde_json::from_str::<R>(r#"{"schema_version": "3.1"}"#).err().unwrap();
        assert!(e.to_string().contains("\"3.1\" is newer"), "{e}");
    }

    #[test]
    fn names_are_interned_once() {
        let a = de::intern(&String::from("drawbar_pull_kn"));
        let b = de::intern(&format!("drawbar_{}", "pull_kn"));
        assert!(std::ptr::eq(a, b));
        assert_eq!(a, "drawbar_pull_kn");
    }
}
