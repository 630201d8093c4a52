//! [`metrics`]: every quantity a problem's `constraints` and `objective` can name, with its unit,
//! equation and description (the JSON of `trackopt metrics --format json`).
//!
//! ```
//! let m = trackopt::metrics();
//! let eta = m.metrics.iter().find(|m| m.name == "tractive_efficiency").unwrap();
//! assert_eq!((eta.unit.as_str(), eta.equation.as_str()), ("-", "Eq. 33"));
//! assert!(m.place_metrics.iter().any(|p| p.name == "go_area_share"));
//! ```

use serde::{Deserialize, Serialize};

use crate::model::{MetricInfo, METRICS};
use crate::version::SchemaVersion;

/// A metric of the model (`model::METRICS`): a quantity of one evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MetricEntry {
    pub name: String,
    /// Its unit; `-` for a fraction or ratio.
    pub unit: String,
    /// The paper's equation (or docs/MODEL.md's section) it comes from.
    pub equation: String,
    pub description: String,
}

impl From<&MetricInfo> for MetricEntry {
    fn from(m: &MetricInfo) -> MetricEntry {
        MetricEntry {
            name: m.name.into(),
            unit: m.unit.into(),
            equation: m.equation.into(),
            description: m.description.into(),
        }
    }
}

/// A metric of a place: a problem may name it only with a `place` section (docs/MODEL.md §5).
/// Each is a fraction or a probability.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PlaceMetricEntry {
    pub name: String,
    pub description: String,
}

/// Every metric a problem can name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Metrics {
    /// The version of this JSON (`crate::version`).
    #[serde(default)]
    pub schema_version: SchemaVersion,
    /// The model's metrics, in the order of `trackopt metrics`.
    pub metrics: Vec<MetricEntry>,
    /// The metrics of a place.
    #[serde(default)]
    pub place_metrics: Vec<PlaceMetricEntry>,
}

/// Every metric a problem's `constraints` and `objective` can name: the model's and a place's.
pub fn metrics() -> Metrics {
    Metrics {
        schema_version: SchemaVersion::CURRENT,
        metrics: METRICS.iter().map(MetricEntry::from).collect(),
        place_metrics: crate::problem::PLACE_METRICS
            .iter()
            .map(|(name, description)| PlaceMetricEntry { name: (*name).into(), description: (*description).into() })
            .collect(),
    }
}
