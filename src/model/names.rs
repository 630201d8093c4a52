//! Serde and JSON Schema for the model's names (metrics, terrain fields): each is written as its
//! name and read back from it.

/// `Deserialize` and `JsonSchema` for a type written as one of a fixed set of names (its
/// `Serialize` writes the name): `by_name!(Type, "what", parse, names)`, where `parse(&str)` gives
/// `Option<Type>` and `names` is every name, in order. An unknown name is an error that lists them.
macro_rules! by_name {
    ($ty:ident, $what:literal, $parse:expr, $names:expr) => {
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
                let name = <String as serde::Deserialize>::deserialize(d)?;
                let names: Vec<&str> = $names;
                ($parse)(name.as_str()).ok_or_else(|| {
                    serde::de::Error::custom(format!(
                        "unknown {} `{}`; expected one of: {}",
                        $what,
                        crate::model::names::excerpt(&name),
                        names.join(", ")
                    ))
                })
            }
        }
        impl schemars::JsonSchema for $ty {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                stringify!($ty).into()
            }
            fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
                let names: Vec<&str> = $names;
                schemars::json_schema!({ "type": "string", "enum": names, "description": concat!("A ", $what, ", by name.") })
            }
        }
    };
}
pub(crate) use by_name;

/// At most 40 characters of a name read from a file, for an error message, control characters
/// escaped (an echoed name never carries an ESC sequence to the terminal).
pub fn excerpt(text: &str) -> String {
    let shown: String = text.chars().take(40).flat_map(char::escape_debug).collect();
    if text.chars().nth(40).is_some() {
        format!("{shown}…")
    } else {
        shown
    }
}
