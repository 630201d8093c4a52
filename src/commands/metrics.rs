//! `trackopt metrics`: every metric a problem can constrain or optimise, with its unit, equation
//! and description (the table of [`crate::model::METRICS`]).

use super::{to_json, Format};
use crate::api::{MetricEntry, Metrics};
use crate::error::{Error, Result};
use crate::model::{metric, unknown_metric_message, MetricInfo, METRICS};
use crate::report::{Doc, Table, TextOptions};

/// Runs `metrics`: every metric, or only `name` (an unknown name is an argument error that
/// suggests the nearest metric, then lists them all).
pub fn run(name: Option<&str>, format: Format) -> Result<String> {
    let chosen: Vec<&MetricInfo> = match name {
        None => METRICS.iter().collect(),
        Some(n) => vec![metric(n).ok_or_else(|| Error::Argument(unknown_metric_message(n)))?],
    };
    Ok(match format {
        // Every metric ([`crate::api::metrics`]), or the one named (and no place metric).
        Format::Json => to_json(&match name {
            None => crate::api::metrics(),
            Some(_) => Metrics {
                metrics: chosen.iter().map(|m| MetricEntry::from(*m)).collect(),
                place_metrics: Vec::new(),
                ..crate::api::metrics()
            },
        }),
        Format::Csv => return Err(Error::Argument("metrics has no CSV output; use --format text or json".into())),
        Format::Text => {
            let mut doc = Doc::new("trackopt metrics");
            doc.paragraph(
                "Every quantity a problem's `constraints` and `objective` can name (docs/MODEL.md §4); `-` is a \
                 fraction or ratio.",
            );
            let mut t = Table::plain(&["metric", "unit", "equation", "description"]);
            for m in &chosen {
                t.row([format!("`{}`", m.name), m.unit.to_string(), m.equation.to_string(), m.description.to_string()]);
            }
            doc.table(t);
            if name.is_none() {
                doc.paragraph(
                    "With a `place` section (the terrain units a design must go on), `constraints` and `objective` \
                     may also name the metrics of a place (docs/MODEL.md §5, \"Design for a place\"):",
                );
                let mut p = Table::plain(&["metric", "unit", "description"]);
                for (n, what) in crate::problem::PLACE_METRICS {
                    p.row([format!("`{n}`"), "-".to_string(), what.to_string()]);
                }
                doc.table(p);
            }
            doc.text(&TextOptions::full())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_every_metric_in_text_and_json() {
        let text = run(None, Format::Text).unwrap();
        let json: serde_json::Value = serde_json::from_str(&run(None, Format::Json).unwrap()).unwrap();
        assert_eq!(json["schema_version"], crate::version::SCHEMA_VERSION);
        let rows = json["metrics"].as_array().unwrap();
        assert_eq!(rows.len(), METRICS.len());
        for (m, r) in METRICS.iter().zip(rows) {
            assert!(text.contains(&format!("`{}`", m.name)), "{}", m.name);
            assert_eq!(r["name"], m.name);
            assert_eq!(r["unit"], m.unit);
            assert_eq!(r["equation"], m.equation);
            assert_eq!(r["description"], m.description);
        }
        let place = json["place_metrics"].as_array().unwrap();
        assert_eq!(place.len(), crate::problem::PLACE_METRICS.len());
        assert!(place.iter().all(|p| text.contains(&format!("`{}`", p["name"].as_str().unwrap()))), "{text}");
        let one = run(Some("drawbar_pull_kn"), Format::Json).unwrap();
        assert_eq!(serde_json::from_str::<serde_json::Value>(&one).unwrap()["metrics"][0]["unit"], "kN");
    }

    #[test]
    fn an_unknown_name_gets_a_suggestion_before_the_list() {
        let e = run(Some("drawbar_pul_kn"), Format::Text).unwrap_err().message();
        assert!(e.contains("did you mean `drawbar_pull_kn`?"), "{e}");
        assert!(e.find("did you mean").unwrap() < e.find("valid names").unwrap(), "{e}");
        assert_eq!(e.matches("`thrust_kn`").count(), 0, "names are listed bare: {e}");
        assert!(e.contains("thrust_kn"), "{e}");
    }
}
