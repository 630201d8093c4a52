//! `trackopt sweep`: slip curves.

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::model::{metric, Performance};
use crate::opt::given::check_limits;
use crate::opt::spec::problem_limits;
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
    /// The problem's `constraints` over the sweep (empty without them).
    limits: Vec<SweepLimit>,
}

/// One limit of the problem over the sweep: the slips of the grid where it is broken.
#[derive(Serialize)]
struct SweepLimit {
    name: &'static str,
    lower: Option<f64>,
    upper: Option<f64>,
    /// Smallest and largest value over the grid.
    min_value: f64,
    max_value: f64,
    broken_at: Vec<f64>,
}

/// The grid slips as ranges of consecutive points: "0.01–0.04, 0.5".
fn slip_ranges(slips: &[f64], broken: &[bool]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < slips.len() {
        if broken[k] {
            let start = k;
            while k + 1 < slips.len() && broken[k + 1] {
                k += 1;
            }
            parts.push(if k == start {
                num(slips[start])
            } else {
                format!("{}–{}", num(slips[start]), num(slips[k]))
            });
        }
        k += 1;
    }
    parts.join(", ")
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
    let constraints = problem_limits(&problem)?;
    let checks: Vec<Vec<crate::opt::given::LimitCheck>> = rows.iter().map(|p| check_limits(&constraints, p)).collect();
    let limits: Vec<SweepLimit> = constraints
        .iter()
        .enumerate()
        .map(|(j, c)| {
            let values = checks.iter().map(|r| r[j].value);
            SweepLimit {
                name: c.metric.name,
                lower: c.lower,
                upper: c.upper,
                min_value: values.clone().fold(f64::INFINITY, f64::min),
                max_value: values.fold(f64::NEG_INFINITY, f64::max),
                broken_at: rows.iter().zip(&checks).filter(|(_, r)| !r[j].holds).map(|(p, _)| p.slip).collect(),
            }
        })
        .collect();
    let value = |p: &Performance, c: &str| (metric(c).expect("sweep columns are metrics").get)(p);
    Ok(match opts.format {
        Format::Json => to_json(&SweepOut { name: &problem.name, model: problem.variant.name(), peak, rows, limits }),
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
            if !limits.is_empty() {
                let broken: Vec<&SweepLimit> = limits.iter().filter(|l| !l.broken_at.is_empty()).collect();
                if broken.is_empty() {
                    out.push_str(&format!(
                        "The design keeps every limit of the problem ({}) at every slip of the sweep.\n\n",
                        limits.len()
                    ));
                } else {
                    out.push_str(&format!(
                        "**The design breaks {} of the problem's {} limits** at some slips of the sweep (table at the end).\n\n",
                        broken.len(),
                        limits.len()
                    ));
                }
            }
            out.push_str(&t.render());
            if !limits.is_empty() {
                out.push_str("\n### Limits of the problem over the sweep\n\n");
                let mut lt = Table::new(&["limit", "min", "max", "lowest value", "highest value", "broken at slips"]);
                for (j, l) in limits.iter().enumerate() {
                    let flags: Vec<bool> = checks.iter().map(|r| !r[j].holds).collect();
                    lt.row([
                        format!("`{}`", l.name),
                        l.lower.map_or("–".into(), num),
                        l.upper.map_or("–".into(), num),
                        sig(l.min_value, 5),
                        sig(l.max_value, 5),
                        if l.broken_at.is_empty() {
                            "none ✓".into()
                        } else {
                            format!("✗ {}", slip_ranges(&slips, &flags))
                        },
                    ]);
                }
                out.push_str(&lt.render());
            }
            out
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_checks_the_problems_limits() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut p = Problem::from_file(&root.join("problems/sepang-max-te.json")).unwrap();
        // A drawbar-pull floor of 3 kN: Table 6 reaches it only from some slip on.
        p.raw
            .constraints
            .as_mut()
            .unwrap()
            .insert("drawbar_pull_kn".into(), crate::problem::BoundSpec { min: Some(3.0), max: None });
        let opts = SweepOptions { from: 0.01, to: 0.10, step: 0.01, format: Format::Json };
        let json: serde_json::Value = serde_json::from_str(&run(p.clone(), &opts).unwrap()).unwrap();
        let limits = json["limits"].as_array().unwrap();
        assert_eq!(limits.len(), 6);
        let rows = json["rows"].as_array().unwrap();
        let dp = limits.iter().find(|l| l["name"] == "drawbar_pull_kn").unwrap();
        let expected: Vec<f64> = rows
            .iter()
            .filter(|r| r["drawbar_pull_kn"].as_f64().unwrap() < 3.0)
            .map(|r| r["slip"].as_f64().unwrap())
            .collect();
        assert!(!expected.is_empty() && expected.len() < rows.len(), "{expected:?}");
        let got: Vec<f64> = dp["broken_at"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(got, expected);
        // The sinkage limit (slip-independent) is broken at every slip.
        let z = limits.iter().find(|l| l["name"] == "max_sinkage_m").unwrap();
        assert_eq!(z["broken_at"].as_array().unwrap().len(), rows.len());
        let text = run(p, &SweepOptions { format: Format::Text, ..opts }).unwrap();
        assert!(text.contains("**The design breaks 2 of the problem's 6 limits**"), "{text}");
        assert!(text.contains("✗ 0.01–0.1"), "{text}");
    }

    #[test]
    fn slip_ranges_join_runs() {
        let s = [0.01, 0.02, 0.03, 0.04, 0.05];
        assert_eq!(slip_ranges(&s, &[true, true, false, true, false]), "0.01–0.02, 0.04");
        assert_eq!(slip_ranges(&s, &[false; 5]), "");
    }
}
