//! Validation: the model against field measurements (the paper's Tables 2–5), computed once for
//! the `validate` report, its figure and the calibration's scores.

use serde::Serialize;

use crate::data::DataTable;
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::stats::{error_stats, ErrorStats};
use crate::sweep::sweep;

/// One measured row with the predictions beside it. Efficiencies in percentage points.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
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
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Validation {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: crate::version::Name,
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
        schema_version: crate::version::SchemaVersion::CURRENT,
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

/// The model's curve of a validation figure: the problem's design on a 0.01 slip grid over the
/// measured slips (the measured slips alone when they span less than two grid steps).
#[derive(Clone, Debug, Serialize)]
pub struct ModelCurve {
    /// The performance at each slip of the curve (`slip` is in each row).
    pub rows: Vec<crate::model::Performance>,
}

/// The model's curve over the measured slips of `v`, a validation of `problem`.
pub fn model_curve(problem: &Problem, v: &Validation) -> Result<ModelCurve> {
    let (lo, hi) = v.rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(r.slip), b.max(r.slip)));
    let grid = crate::sweep::slip_grid(lo, hi, 0.01)?;
    let slips = if grid.len() >= 3 { grid } else { v.rows.iter().map(|r| r.slip).collect() };
    let rows = sweep(&problem.design, &problem.terrain, problem.variant, &slips)
        .map_err(|e| Error::model(&problem.file, e))?;
    Ok(ModelCurve { rows })
}
