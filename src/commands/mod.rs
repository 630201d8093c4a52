//! The commands, as library functions that return their output. `main.rs` only parses the
//! command line, calls these and prints.

pub mod calibrate;
pub mod eval;
pub mod map;
pub mod map_raster;
pub mod metrics;
pub mod plot;
pub mod presets;
pub mod reproduce;
pub mod schema;
pub mod sensitivity;
pub mod solve;
pub mod sweep;
pub mod validate;

use serde::{Deserialize, Serialize};

/// Output format of a command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Format {
    /// A readable report (Markdown tables).
    #[default]
    Text,
    /// JSON.
    Json,
    /// Comma-separated values (tabular commands only).
    Csv,
}

/// Pretty JSON with a trailing newline.
pub fn to_json<T: Serialize>(value: &T) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("report types serialise");
    s.push('\n');
    s
}
