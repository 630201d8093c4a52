//! `validation`: the model against field data (the paper's Kubota RC20P, Tables 2–3). Measured
//! drawbar pull and tractive efficiency against slip, the paper's predicted values and trackopt's
//! curve, each prediction with its RMSE against the measurements in the legend. The validation
//! and the model's curve are computed before this module sees them ([`crate::validate`]).

use super::figure::{Cell, Figure, Marker, Panel, Series, LIMIT_COLOUR, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::Result;
use crate::problem::Problem;
use crate::table::{fix, num, sig};
use crate::validate::{ModelCurve, Validation};

/// Draws the validation `v` of `problem` with the model's curve over its measured slips
/// ([`crate::validate::model_curve`]).
pub fn plot_validation(problem: &Problem, v: &Validation, model: &ModelCurve) -> Result<Drawing> {
    let curve = &model.rows;
    let pct = |s: f64| 100.0 * s;
    let every = (curve.len() / 8).max(1);

    let mut dp = Panel::new("(a) Drawbar pull vs slip (Table 2)", "slip i, %", "drawbar pull DP, kN");
    dp.y_include.push(0.0);
    dp.series.push(Series::points(
        "measured (MARDI field tests)",
        LIMIT_COLOUR,
        Marker::Circle,
        v.rows.iter().map(|r| (pct(r.slip), r.dp_measured_kn)).collect(),
    ));
    if let Some(s) = &v.drawbar_pull_paper {
        let pts = v.rows.iter().map(|r| (pct(r.slip), r.dp_paper_kn.unwrap_or(f64::NAN))).collect();
        dp.series.push(
            Series::line(format!("paper's prediction, RMSE {} kN", sig(s.rmse, 3)), OKABE_ITO_ORANGE, pts).markers(
                Marker::TriangleUp,
                1,
                0,
            ),
        );
    }
    dp.series.push(
        Series::line(
            format!("trackopt, RMSE {} kN", sig(v.drawbar_pull_trackopt.rmse, 3)),
            SERIES_COLOURS[0],
            curve.iter().map(|p| (pct(p.slip), p.drawbar_pull_kn)).collect(),
        )
        .markers(Marker::Square, every, every / 2),
    );
    dp.legend = true;

    let mut te = Panel::new("(b) Tractive efficiency vs slip (Table 3)", "slip i, %", "tractive efficiency η, %");
    te.y_include.push(0.0);
    te.series.push(Series::points(
        "measured (MARDI field tests)",
        LIMIT_COLOUR,
        Marker::Circle,
        v.rows.iter().map(|r| (pct(r.slip), r.te_measured_pct)).collect(),
    ));
    if let Some(s) = &v.tractive_efficiency_paper {
        let pts = v.rows.iter().map(|r| (pct(r.slip), r.te_paper_pct.unwrap_or(f64::NAN))).collect();
        te.series.push(
            Series::line(format!("paper's prediction, RMSE {} points", sig(s.rmse, 3)), OKABE_ITO_ORANGE, pts).markers(
                Marker::TriangleUp,
                1,
                0,
            ),
        );
    }
    te.series.push(
        Series::line(
            format!("trackopt, RMSE {} points", sig(v.tractive_efficiency_trackopt.rmse, 3)),
            SERIES_COLOURS[0],
            curve.iter().map(|p| (pct(p.slip), 100.0 * p.tractive_efficiency)).collect(),
        )
        .markers(Marker::Square, every, every / 2),
    );
    te.legend = true;

    let d = problem.design;
    let notes = vec![
        format!(
            "{}: W = {} kN, B × L = {} × {} m, e = {} m, H = {} m, D_fi = D_rs = {} m, v = {} km/h (H, D and v are \
             assumed: the paper does not give them, docs/MODEL.md §7); terrain {}, model `{}`; data {}.",
            v.name,
            num(d.weight_kn),
            num(d.track_width_m),
            num(d.contact_length_m),
            num(d.cg_offset_m),
            num(d.grouser_height_m),
            num(d.idler_diameter_m),
            num(d.speed_kmh),
            problem.preset.as_ref().map_or("as given", |p| p.name),
            v.model,
            v.data
        ),
        format!(
            "RMSE over the {} measured slips. trackopt's motion resistance is {} kN at every slip (Eq. 21–28 do not \
             depend on slip); Table 3 at low slip implies about 0.22 kN, and the paper's 1 % efficiency row (27.5 %) \
             contradicts the rest of its table (docs/MODEL.md §8).",
            v.rows.len(),
            fix(v.resistance_trackopt_kn, 2)
        ),
    ];
    let fig = Figure {
        kind: Kind::Validation.into(),
        title: format!("Validation against field data: {} on Sepang peat (paper Tables 2–5)", v.name),
        cols: 2,
        cell: (620, 420),
        cells: vec![Cell::Panel(Box::new(dp)), Cell::Panel(Box::new(te))],
        legend: vec![],
        notes,
    };
    super::figure::draw(&fig)
}

const OKABE_ITO_ORANGE: plotters::style::RGBColor = super::figure::OKABE_ITO[1];
