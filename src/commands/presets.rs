//! `trackopt presets`: the terrain presets with their values and SDs.

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::model::{presets, TERRAIN_FIELDS};
use crate::table::{sig, Csv, Table};

#[derive(Serialize)]
struct PresetOut {
    name: &'static str,
    description: &'static str,
    terrain: crate::model::Terrain,
    sd: std::collections::BTreeMap<&'static str, f64>,
}

/// Runs `presets`.
pub fn run(format: Format) -> Result<String> {
    let all = presets();
    match format {
        Format::Json => Ok(to_json(
            &all.iter()
                .map(|p| PresetOut {
                    name: p.name,
                    description: p.description,
                    terrain: p.terrain,
                    sd: TERRAIN_FIELDS.iter().copied().zip(p.sd).collect(),
                })
                .collect::<Vec<_>>(),
        )),
        Format::Csv => {
            let mut csv = Csv::new(&["preset", "parameter", "value", "sd"]);
            for p in &all {
                for ((name, v), sd) in TERRAIN_FIELDS.iter().zip(p.terrain.values()).zip(p.sd) {
                    csv.row([p.name.to_string(), name.to_string(), v.to_string(), sd.to_string()]);
                }
            }
            Ok(csv.finish())
        }
        Format::Text => {
            let mut out =
                String::from("## Terrain presets (the paper's Table 1, Sepang peat; source: Ataur et al. 2004)\n\n");
            let mut header = vec!["parameter".to_string()];
            for p in &all {
                header.push(format!("{} (SD)", p.name));
            }
            let mut t = Table::new(&header);
            for (k, name) in TERRAIN_FIELDS.iter().enumerate() {
                let mut row = vec![format!("`{name}`")];
                row.extend(all.iter().map(|p| format!("{} ({})", sig(p.terrain.values()[k], 5), sig(p.sd[k], 3))));
                t.row(row);
            }
            let mut row = vec!["`shear_law`".to_string()];
            row.extend(all.iter().map(|p| p.terrain.shear_law.name().to_string()));
            t.row(row);
            out.push_str(&t.render());
            out.push('\n');
            for p in &all {
                out.push_str(&format!("- `{}`: {}\n", p.name, p.description));
            }
            Ok(out)
        }
    }
    .map_err(|e: Error| e)
}
