//! `trackopt sweep`: slip curves.

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::model::{metric, Performance};
use crate::problem::Problem;
use crate::sweep::{peak_efficiency, peak_index, slip_grid, sweep};
use crate::table::{num, sig, Csv, Table};

/// Options of `sweep`.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub from: f64,
    pub to: f64,
    pub step: f64,
    pub format: Format,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions { from: 0.01, to: 0.50, step: 0.01, format: Format::Text }
    }
}

/// Columns of the sweep table and CSV.
pub const SWEEP_COLUMNS: &[&str] = &[
    "slip",
    "thrust_kn",
    "resistance_kn",
    "drawbar_pull_kn",
    "tractive_efficiency",
    "motion_resistance_coeff",
    "drawbar_pull_coeff",
    "engine_power_kw",
    "drawbar_power_kw",
    "sprocket_torque_knm",
    "slip_front",
    "slip_rear",
];

#[derive(Serialize)]
struct SweepOut<'a> {
    name: &'a str,
    model: &'static str,
    peak: Peak,
    rows: Vec<Performance>,
}

#[derive(Serialize)]
struct Peak {
    /// Grid slip of the largest η.
    grid_slip: f64,
    grid_tractive_efficiency: f64,
    /// Slip of the largest η refined by golden-section search inside the swept range.
    refined_slip: f64,
    refined_tractive_efficiency: f64,
}

/// Runs `sweep`.
pub fn run(problem: Problem, opts: &SweepOptions) -> Result<String> {
    let slips = slip_grid(opts.from, opts.to, opts.step).map_err(Error::Argument)?;
    let model_err = |e| Error::model(&problem.file, e);
    let rows = sweep(&problem.design, &problem.terrain, problem.variant, &slips).map_err(model_err)?;
    let k = peak_index(&rows).expect("a grid has at least one point");
    let (lo, hi) = (opts.from, opts.to);
    let (refined_slip, refined) = if hi > lo {
        peak_efficiency(&problem.design, &problem.terrain, problem.variant, lo, hi).map_err(model_err)?
    } else {
        (rows[k].slip, rows[k])
    };
    let peak = Peak {
        grid_slip: rows[k].slip,
        grid_tractive_efficiency: rows[k].tractive_efficiency,
        refined_slip,
        refined_tractive_efficiency: refined.tractive_efficiency,
    };
    let value = |p: &Performance, c: &str| (metric(c).expect("sweep columns are metrics").get)(p);
    Ok(match opts.format {
        Format::Json => to_json(&SweepOut { name: &problem.name, model: problem.variant.name(), peak, rows }),
        Format::Csv => {
            let mut csv = Csv::new(&[SWEEP_COLUMNS, &["peak"]].concat());
            for (i, p) in rows.iter().enumerate() {
                let cells = SWEEP_COLUMNS.iter().map(|c| value(p, c).to_string());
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
                    .map(|c| if *c == "slip" { num(p.slip) } else { sig(value(p, c), 4) })
                    .collect();
                cells.push(if i == k { "◀ peak η".into() } else { String::new() });
                t.row(cells);
            }
            out.push_str(&t.render());
            out
        }
    })
}
