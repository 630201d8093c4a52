//! The JSON of `trackopt map` ([`MapResult`]): the grid's cells, the units' P(GO) and their
//! summary, for one design and each compared one. It reads back (`Deserialize`) and has a JSON
//! Schema (`trackopt schema map`).

use serde::{Deserialize, Serialize};

use super::{Axis, MapCell, Summary, UnitResult};
use crate::model::Design;
use crate::version::{Name, SchemaVersion};

/// A design of the map: its label, its slip and every field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MapDesignResult {
    pub label: String,
    pub slip: f64,
    #[serde(flatten)]
    pub design: Design,
}

/// One design over the grid and the units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MapLayerResult {
    pub design: MapDesignResult,
    pub cells: Vec<MapCell>,
    pub units: Vec<UnitResult>,
    pub summary: Summary,
}

/// A limit a GO terrain keeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GoLimit {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub metric: Name,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// What GO means for the map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct GoRuleResult {
    /// The limits a GO terrain keeps, as "metric ≤ value" text.
    pub description: String,
    pub limits: Vec<GoLimit>,
    /// True when the problem has no terrain-dependent limit and `max_sinkage_m` ≤ 0.1 m is used.
    pub default_limit: bool,
    /// Every rule a cell can break, by name.
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub rules: Vec<Name>,
}

/// `trackopt map --format json`: the first design's layer at the top level, the others in
/// `compared`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MapResult {
    /// The version of this JSON (`crate::version`).
    #[serde(default)]
    pub schema_version: SchemaVersion,
    pub name: String,
    /// The model variant's name.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: Name,
    pub go_rule: GoRuleResult,
    #[serde(flatten)]
    pub first: MapLayerResult,
    pub x: Axis,
    pub y: Axis,
    pub samples: usize,
    pub seed: u64,
    /// The other designs (`--design` given more than once), each as the first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub compared: Vec<MapLayerResult>,
}
