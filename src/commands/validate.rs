//! `trackopt validate`: the model against field measurements (the paper's Tables 2–5).

use serde::Serialize;

use super::{to_json, Format};
use crate::data::DataTable;
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::stats::{error_stats, ErrorStats};
use crate::sweep::sweep;
use crate::table::{num, sig, Table};

/// One measured row with the predictions beside it. Efficiencies in percentage points.
#[derive(Clone, Debug, Serialize)]
pub struct ValidationRow {
    pub slip: f64,
    pub dp_measured_kn: f64,
    pub dp_paper_kn: Option<f64>,
    pub dp_trackopt_kn: f64,
    pub te_measured_pct: f64,
    pub te_paper_pct: Option<f64>,
    pub te_trackopt_pct: f64,
}

/// Statistics of predicted − measured, like the paper's Tables 4–5 and more.
pub type Scores = ErrorStats;

/// The whole validation.
#[derive(Clone, Debug, Serialize)]
pub struct Validation {
    pub name: String,
    pub model: &'static str,
    pub data: String,
    pub rows: Vec<ValidationRow>,
    pub drawbar_pull_trackopt: Scores,
    pub drawbar_pull_paper: Option<Scores>,
    pub tractive_efficiency_trackopt: Scores,
    pub tractive_efficiency_paper: Option<Scores>,
    /// Motion resistance the model predicts (it does not depend on slip), kN.
    pub resistance_trackopt_kn: f64,
}

/// Computes the validation of a problem that has a `validation` section.
pub fn validation(problem: &Problem) -> Result<Validation> {
    let spec = problem.raw.validation.as_ref().ok_or_else(|| {
        Error::input(
            &problem.file,
            "validation",
            "missing: `validate` needs {\"validation\": {\"data\": \"file.csv\"}}",
        )
    })?;
    let path = problem.relative_path(&spec.data);
    let table = DataTable::read(&path)?;
    let slips = table.required("slip", &path)?;
    let dp_m = table.required("dp_measured_kn", &path)?;
    let te_m = table.required("te_measured_pct", &path)?;
    let dp_p = table.optional("dp_predicted_kn", &path)?;
    let te_p = table.optional("te_predicted_pct", &path)?;
    if slips.len() < 2 {
        return Err(Error::Data { file: path, row: None, column: None, message: "need at least two rows".into() });
    }
    for (k, &s) in slips.iter().enumerate() {
        if !(s > 0.0 && s < 1.0) {
            return Err(Error::Data {
                file: path.clone(),
                row: Some(table.lines[k]),
                column: Some("slip".into()),
                message: format!("slip {s} is outside (0, 1)"),
            });
        }
    }
    let perf = sweep(&problem.design, &problem.terrain, problem.variant, &slips)
        .map_err(|e| Error::model(&problem.file, e))?;
    let dp_t: Vec<f64> = perf.iter().map(|p| p.drawbar_pull_kn).collect();
    let te_t: Vec<f64> = perf.iter().map(|p| 100.0 * p.tractive_efficiency).collect();
    let rows = (0..slips.len())
        .map(|k| ValidationRow {
            slip: slips[k],
            dp_measured_kn: dp_m[k],
            dp_paper_kn: dp_p.as_ref().map(|v| v[k]),
            dp_trackopt_kn: dp_t[k],
            te_measured_pct: te_m[k],
            te_paper_pct: te_p.as_ref().map(|v| v[k]),
            te_trackopt_pct: te_t[k],
        })
        .collect();
    Ok(Validation {
        name: problem.name.clone(),
        model: problem.variant.name(),
        data: spec.data.clone(),
        rows,
        drawbar_pull_trackopt: error_stats(&dp_t, &dp_m),
        drawbar_pull_paper: dp_p.as_ref().map(|p| error_stats(p, &dp_m)),
        tractive_efficiency_trackopt: error_stats(&te_t, &te_m),
        tractive_efficiency_paper: te_p.as_ref().map(|p| error_stats(p, &te_m)),
        resistance_trackopt_kn: perf[0].resistance_kn,
    })
}

/// An empty table of prediction statistics (the columns of the paper's Tables 4–5 and more).
pub fn scores_header() -> Table {
    Table::new(&["quantity", "prediction", "n", "mean", "SD", "SE", "t", "p (two-sided)", "RMSE", "MAE", "R²"])
}

/// One row of a [`scores_header`] table.
pub fn scores_row(t: &mut Table, quantity: &str, who: &str, s: &Scores) {
    t.row([
        quantity.to_string(),
        who.to_string(),
        s.n.to_string(),
        sig(s.mean, 4),
        sig(s.sd, 4),
        sig(s.se, 4),
        sig(s.t, 4),
        sig(s.p_two_sided, 3),
        sig(s.rmse, 4),
        sig(s.mae, 4),
        sig(s.r2, 4),
    ]);
}

/// The statistics table: one row per (quantity, predictor).
pub fn scores_table(v: &Validation) -> String {
    let mut t = scores_header();
    let mut add = |q: &str, who: &str, s: &Scores| scores_row(&mut t, q, who, s);
    if let Some(s) = &v.drawbar_pull_paper {
        add("drawbar pull, kN", "paper (Table 2)", s);
    }
    add("drawbar pull, kN", "trackopt", &v.drawbar_pull_trackopt);
    if let Some(s) = &v.tractive_efficiency_paper {
        add("tractive efficiency, points", "paper (Table 3)", s);
    }
    add("tractive efficiency, points", "trackopt", &v.tractive_efficiency_trackopt);
    t.render()
}

/// Runs `validate`.
pub fn run(problem: Problem, format: Format) -> Result<String> {
    render(&validation(&problem)?, format)
}

/// Prints a computed validation in `format`.
pub fn render(v: &Validation, format: Format) -> Result<String> {
    Ok(match format {
        Format::Json => to_json(v),
        Format::Csv => {
            let mut out = String::from(
                "slip,dp_measured_kn,dp_paper_kn,dp_trackopt_kn,te_measured_pct,te_paper_pct,te_trackopt_pct\n",
            );
            let o = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
            for r in &v.rows {
                out.push_str(&format!(
                    "{},{},{},{},{},{},{}\n",
                    r.slip,
                    r.dp_measured_kn,
                    o(r.dp_paper_kn),
                    r.dp_trackopt_kn,
                    r.te_measured_pct,
                    o(r.te_paper_pct),
                    r.te_trackopt_pct
                ));
            }
            out
        }
        Format::Text => {
            let mut out = format!(
                "## trackopt validate: {} (model `{}`, data `{}`)\n\nPredicted − measured. Efficiencies in percentage points. \
                 trackopt's motion resistance is {} kN at every slip (Eq. 21–28 do not depend on slip).\n\n",
                v.name,
                v.model,
                v.data,
                sig(v.resistance_trackopt_kn, 4)
            );
            out.push_str(&scores_table(v));
            out.push_str("\n### Per slip\n\n");
            let mut t = Table::new(&[
                "slip",
                "DP measured",
                "DP paper",
                "DP trackopt",
                "TE measured",
                "TE paper",
                "TE trackopt",
            ]);
            let o = |x: Option<f64>| x.map_or("–".to_string(), |v| sig(v, 4));
            for r in &v.rows {
                t.row([
                    num(r.slip),
                    sig(r.dp_measured_kn, 4),
                    o(r.dp_paper_kn),
                    sig(r.dp_trackopt_kn, 4),
                    sig(r.te_measured_pct, 3),
                    o(r.te_paper_pct),
                    sig(r.te_trackopt_pct, 4),
                ]);
            }
            out.push_str(&t.render());
            out
        }
    })
}
