//! `trackopt sweep`: slip curves.

use super::{to_json, Format};
use crate::api::Sweep;
use crate::error::Result;
use crate::model::Metric;
use crate::problem::Problem;
use crate::table::{num, sig, Csv, Table};

/// Options of `sweep`.
#[derive(Clone, Copy, Debug, Default)]
pub struct SweepOptions {
    /// The slip grid.
    pub grid: crate::api::SweepOptions,
    pub format: Format,
}

/// Columns of the sweep table and CSV.
pub const SWEEP_COLUMNS: &[Metric] = &[
    Metric::Slip,
    Metric::ThrustKn,
    Metric::ResistanceKn,
    Metric::DrawbarPullKn,
    Metric::TractiveEfficiency,
    Metric::MotionResistanceCoeff,
    Metric::DrawbarPullCoeff,
    Metric::EnginePowerKw,
    Metric::DrawbarPowerKw,
    Metric::SprocketTorqueKnm,
    Metric::SlipFront,
    Metric::SlipRear,
];

/// Runs `sweep`.
pub fn run(problem: &Problem, opts: &SweepOptions) -> Result<String> {
    let sw = crate::api::sweep(problem, &opts.grid)?;
    let Sweep { peak, rows, peak_row: k, .. } = &sw;
    let k = *k;
    Ok(match opts.format {
        Format::Json => to_json(&sw),
        Format::Csv => {
            let header: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.name()).chain(["peak"]).collect();
            let mut csv = Csv::new(&header);
            for (i, p) in rows.iter().enumerate() {
                let cells = SWEEP_COLUMNS.iter().map(|c| c.of(p).to_string());
                csv.row(cells.chain(std::iter::once(u8::from(i == k).to_string())));
            }
            csv.finish()
        }
        Format::Text => {
            let mut out = format!(
                "## trackopt sweep: {} (model `{}`)\n\nPeak tractive efficiency {} at slip {} on the grid; {} at slip {} refined (golden section).\n\n",
                problem.name,
                problem.variant.name(),
                sig(peak.grid_tractive_efficiency, 4),
                sig(peak.grid_slip, 3),
                sig(peak.refined_tractive_efficiency, 5),
                sig(peak.refined_slip, 4),
            );
            let mut header: Vec<String> = SWEEP_COLUMNS.iter().map(|c| c.to_string()).collect();
            header.push("peak".into());
            let mut t = Table::new(&header);
            for (i, p) in rows.iter().enumerate() {
                let mut cells: Vec<String> = SWEEP_COLUMNS
                    .iter()
                    .map(|c| if *c == Metric::Slip { num(p.slip) } else { sig(c.of(p), 4) })
                    .collect();
                cells.push(if i == k { "◀ peak η".into() } else { String::new() });
                t.row(cells);
            }
            out.push_str(&t.render());
            out
        }
    })
}
