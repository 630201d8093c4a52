//! `slip`: the paper's Figs. 12–15. Tractive efficiency, drawbar pull and total motion
//! resistance against slip, with the coefficients DP/W and R_tm/W, and the slip of peak η marked
//! (golden-section search, [`crate::sweep::peak_efficiency`]). Several CG offsets (Fig. 12) or
//! weights (Figs. 13–15: with and without payload) can be overlaid. The curves are computed
//! before this module sees them ([`crate::sweep::curves::slip_curves`]).

use super::figure::{Cell, Figure, LegendEntry, Marker, Panel, Sample, Series, LIMIT_COLOUR, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::Performance;
use crate::problem::Problem;
use crate::sweep::curves::{Overlay, SlipCurve, MAX_OVERLAID};
use crate::table::{fix, num};

/// Wong's upper bound on the motion-resistance coefficient of a rigid-link track on soft ground.
pub const WONG_MAX_RESISTANCE_COEFF: f64 = 0.09;

// One series colour per overlaid curve.
const _: () = assert!(MAX_OVERLAID <= SERIES_COLOURS.len());

/// Panels (a)–(e): one quantity against slip each, a curve per design, the peak of η, Wong's bound
/// on (e) and the working slip where the grid holds it.
fn panels(curves: &[SlipCurve], slips: &[f64], working: f64, in_range: bool) -> Vec<Panel> {
    let pct = |v: f64| 100.0 * v;
    type Get = fn(&Performance) -> f64;
    let quantities: [(&str, &str, Get, bool); 5] = [
        (
            "(a) Tractive efficiency (Figs. 12, 15)",
            "tractive efficiency η, %",
            |p| 100.0 * p.tractive_efficiency,
            false,
        ),
        ("(b) Drawbar pull (Fig. 14)", "drawbar pull DP, kN", |p| p.drawbar_pull_kn, true),
        ("(c) Total motion resistance (Fig. 13)", "motion resistance R_tm, kN", |p| p.resistance_kn, true),
        ("(d) Drawbar-pull coefficient", "drawbar-pull coefficient DP/W, %", |p| 100.0 * p.drawbar_pull_coeff, true),
        (
            "(e) Motion-resistance coefficient",
            "motion-resistance coefficient R_tm/W, %",
            |p| 100.0 * p.motion_resistance_coeff,
            true,
        ),
    ];
    let every = (slips.len() / 7).max(1);
    quantities
        .iter()
        .enumerate()
        .map(|(q, (title, y_label, get, zero))| {
            let mut p = Panel::new(*title, "slip i, %", *y_label);
            if *zero {
                p.y_include.push(0.0);
            }
            for (k, c) in curves.iter().enumerate() {
                let pts = c.rows.iter().map(|r| (pct(r.slip), get(r))).collect();
                p.series.push(
                    Series::line(c.label.clone(), SERIES_COLOURS[k], pts)
                        .markers(Marker::nth(k), every, (k * 2) % every)
                        .no_legend(),
                );
                if let (0, Some(peak)) = (q, &c.peak) {
                    p.series.push(
                        Series::points(
                            format!("peak η, {}", c.label),
                            SERIES_COLOURS[k],
                            Marker::OpenCircle,
                            vec![(pct(peak.slip), get(&peak.performance))],
                        )
                        .size(6)
                        .no_legend(),
                    );
                }
            }
            if q == 4 {
                p.series.push(
                    Series::hlimit("Wong's upper bound, 9 % of W", 100.0 * WONG_MAX_RESISTANCE_COEFF).no_legend(),
                );
            }
            if in_range {
                p.series.push(Series::vref("problem's working slip", pct(working)).no_legend());
            }
            p
        })
        .collect()
}

/// The legend: each curve with its peak η, then the peak marker, Wong's bound and the working slip.
fn legend_entries(curves: &[SlipCurve], working: f64, in_range: bool) -> Vec<LegendEntry> {
    let pct = |v: f64| 100.0 * v;
    let mut entries: Vec<LegendEntry> = curves
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let peak = c.peak.as_ref().map_or(String::new(), |p| {
                format!(
                    ": peak η {} % at i = {} %",
                    fix(100.0 * p.performance.tractive_efficiency, 2),
                    fix(100.0 * p.slip, 1)
                )
            });
            LegendEntry {
                label: format!("{}{peak}", c.label),
                colour: SERIES_COLOURS[k],
                sample: Sample::Solid,
                marker: Some(Marker::nth(k)),
            }
        })
        .collect();
    if curves.iter().any(|c| c.peak.is_some()) {
        entries.push(LegendEntry {
            label: "peak η (golden-section search in the swept range)".into(),
            colour: LIMIT_COLOUR,
            sample: Sample::None,
            marker: Some(Marker::OpenCircle),
        });
    }
    entries.push(Series::hlimit("Wong's upper bound on R_tm/W, 9 % of W (panel e)", 0.0).entry());
    if in_range {
        entries.push(Series::vref(format!("problem's working slip, {} %", fix(pct(working), 1)), 0.0).entry());
    }
    entries
}

/// The notes: the problem, the flat resistance, and the paper's figures beside the model's.
fn notes(problem: &Problem, overlay: &Overlay, curves: &[SlipCurve], slips: &[f64]) -> Vec<String> {
    let working = problem.operating.slip;
    let d = problem.design;
    let mut notes = vec![
        format!(
            "{}: B × L = {} × {} m, terrain {}, model `{}`.",
            problem.name,
            num(d.track_width_m),
            num(d.contact_length_m),
            problem.preset.as_ref().map_or("as given", |p| p.name),
            problem.variant.name()
        ),
        "R_tm does not depend on slip in the model (Eq. 21–28), so panels (c) and (e) are flat; the paper's Fig. 13 \
         has it rising from 7.23 to 10.19 % of W over 5–20 % slip (docs/MODEL.md §8)."
            .to_string(),
    ];
    if matches!(overlay, Overlay::CgOffsets(_)) {
        notes.push(
            "Paper Fig. 12: peak η 70.5 % (e = 0) and 79.8 % (e = +0.30 m); the model's gain from moving the CG \
             back is far smaller (docs/MODEL.md §3, §8)."
                .into(),
        );
    }
    if let (Overlay::Weights(_), Some(light), Some(heavy)) = (
        overlay,
        curves.iter().min_by(|a, b| a.design.weight_kn.total_cmp(&b.design.weight_kn)),
        curves.iter().max_by(|a, b| a.design.weight_kn.total_cmp(&b.design.weight_kn)),
    ) {
        let k = slips.iter().position(|s| (s - working).abs() < 1e-9);
        let peak = |c: &SlipCurve| c.peak.as_ref().map_or(f64::NAN, |p| 100.0 * p.performance.tractive_efficiency);
        let dp = |c: &SlipCurve| k.map_or(f64::NAN, |k| c.rows[k].drawbar_pull_kn);
        if light.design.weight_kn < heavy.design.weight_kn {
            notes.push(format!(
                "Paper Figs. 14–15: with payload the drawbar pull is higher and η lower than without. The model, {} \
                 against {} kN: DP {} against {} kN at the working slip, peak η {} against {} %.",
                num(heavy.design.weight_kn),
                num(light.design.weight_kn),
                fix(dp(heavy), 2),
                fix(dp(light), 2),
                fix(peak(heavy), 2),
                fix(peak(light), 2)
            ));
        }
    }
    notes
}

/// Draws the slip figure of `problem`: `curves` of the `overlay` over `slips` (fractions), as
/// [`crate::sweep::curves::slip_curves`] computes them.
pub fn plot(problem: &Problem, overlay: &Overlay, curves: &[SlipCurve], slips: &[f64]) -> Result<Drawing> {
    if slips.is_empty() {
        return Err(Error::Argument("the slip grid is empty".into()));
    }
    if let Some(c) = curves.iter().find(|c| c.rows.len() != slips.len()) {
        return Err(Error::Argument(format!(
            "slip figure: {} has {} points on a grid of {}",
            c.label,
            c.rows.len(),
            slips.len()
        )));
    }
    let working = problem.operating.slip;
    let in_range = slips.first().is_some_and(|a| working >= *a) && slips.last().is_some_and(|b| working <= *b);
    let panels = panels(curves, slips, working, in_range);
    let entries = legend_entries(curves, working, in_range);
    let notes = notes(problem, overlay, curves, slips);
    let mut cells: Vec<Cell> = panels.into_iter().map(|p| Cell::Panel(Box::new(p))).collect();
    let coefficient_panels = cells.split_off(3);
    cells.push(Cell::Legend { heading: "Legend".into(), entries, notes });
    cells.extend(coefficient_panels);
    let what = match overlay {
        Overlay::Problem => String::new(),
        Overlay::CgOffsets(_) => " at several CG offsets".into(),
        Overlay::Weights(_) => " at several weights".into(),
        Overlay::Designs(_) => ": the optimum against the given design".into(),
    };
    let fig = Figure {
        kind: Kind::Slip.into(),
        title: format!("Slip curves of {}{what} (paper Figs. 12–15)", problem.name),
        cols: 3,
        cell: (470, 350),
        cells,
        legend: vec![],
        notes: vec![],
    };
    super::figure::draw(&fig)
}
