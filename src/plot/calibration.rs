//! `fit.svg` of a calibration, drawn with the common figure layer ([`crate::plot::figure`]) like
//! every other figure: a panel per measured quantity against slip in %, with the measured points,
//! the fitted curve, the leave-one-out predictions, the starting model (the problem's own terrain)
//! and, when the data have them, the reference predictions (the data's `reference_*` columns,
//! for the bundled Kubota data the paper's own prediction, Tables 2–3).
//!
//! The curves are computed before this module sees them ([`crate::calibrate::fit_curves`]). The
//! axes hold the data and the fit. The starting model can be far off; its curve is clipped
//! to the panel (a note says when), so it never stretches the axes.

use crate::calibrate::spec::{Quantity, QUANTITIES};
use crate::calibrate::{Calibration, FitCurves};
use crate::error::{Error, Result};
use crate::model::Performance;
use crate::plot::figure::{render, Axis, Cell, Figure, Marker, Panel, Series, LIMIT_COLOUR, SERIES_COLOURS};
use crate::plot::FigureKind;

/// The panel's quantity name and unit, and the factor from the model's unit.
fn label(q: Quantity) -> (&'static str, &'static str, f64) {
    match q {
        Quantity::DrawbarPullKn => ("Drawbar pull", "kN", 1.0),
        Quantity::TractiveEfficiency => ("Tractive efficiency", "%", 100.0),
        Quantity::MaxSinkageM => ("Largest sinkage", "mm", 1000.0),
    }
}

/// What the reference points are, for the legend.
pub fn reference_label(c: &Calibration) -> String {
    match &c.reference {
        Some(r) => format!("reference: {r}"),
        None => "reference: the data's reference_* columns".into(),
    }
}

/// Renders the SVG of `c` with its curves ([`crate::calibrate::fit_curves`]).
pub fn svg(c: &Calibration, curves: &FitCurves) -> Result<String> {
    let (grid, fitted, start) = (&curves.grid, &curves.fitted, &curves.start);
    let mut cells = Vec::new();
    let mut clipped = Vec::new();
    for qf in &c.quantities {
        let Some(q) = QUANTITIES.iter().copied().find(|x| x.name() == qf.name) else { continue };
        let (name, unit, scale) = label(q);
        // Point values are in the report unit (kN, points, mm): the same as the panel's.
        let rescale = scale / q.report_scale();
        let mut measured = Vec::new();
        let mut loo = Vec::new();
        let mut reference = Vec::new();
        for p in &c.points {
            for v in p.values.iter().filter(|v| v.name == qf.name) {
                let x = 100.0 * p.slip;
                measured.push((x, rescale * v.measured));
                loo.push((x, rescale * v.loo));
                if let Some(r) = v.reference {
                    reference.push((x, rescale * r));
                }
            }
        }
        let line = |perf: &Option<Vec<Performance>>| -> Vec<(f64, f64)> {
            perf.as_ref()
                .map(|v| grid.iter().zip(v).map(|(s, p)| (100.0 * s, scale * q.get(p))).collect())
                .unwrap_or_default()
        };
        let fit_line = line(fitted);
        // The axes: the data, the leave-one-out predictions, the references and the fit.
        let ys: Vec<f64> = measured.iter().chain(&loo).chain(&reference).chain(&fit_line).map(|p| p.1).collect();
        let y = Axis::nice(&ys, 0.05);
        let x = Axis::nice(&[0.0, 100.0 * grid.last().copied().unwrap_or(0.5)], 0.0);
        // The start curve inside the panel only: NaN breaks the line where it leaves.
        let mut start_line = line(start);
        let mut left = false;
        for p in &mut start_line {
            if p.1 < y.lo || p.1 > y.hi {
                p.1 = f64::NAN;
                left = true;
            }
        }
        if left {
            clipped.push(name);
        }
        let mut panel = Panel::new(format!("{name}: measured and fitted"), "slip, %", format!("{name}, {unit}"));
        panel.x = Some(x);
        panel.y = Some(y);
        panel.series.push(Series::line(
            "start (the problem's terrain)",
            crate::plot::figure::REFERENCE_COLOUR,
            start_line,
        ));
        panel.series.push(Series::line("fitted", SERIES_COLOURS[0], fit_line));
        if !reference.is_empty() {
            panel
                .series
                .push(Series::points(reference_label(c), SERIES_COLOURS[2], Marker::TriangleUp, reference).size(5));
        }
        panel.series.push(Series::points("leave-one-out prediction", SERIES_COLOURS[1], Marker::Diamond, loo));
        panel.series.push(Series::points("measured", LIMIT_COLOUR, Marker::Circle, measured));
        panel.legend = true;
        cells.push(Cell::Panel(Box::new(panel)));
    }
    let mut notes = vec![format!(
        "{}: {} rows of {}; model `{}`. Leave-one-out: each point predicted by a fit without it.",
        c.name, c.rows, c.data, c.model
    )];
    if !clipped.is_empty() {
        notes.push(format!(
            "The start curve leaves the panel in {} and is cut at its edges; the axes hold the data and the fit.",
            clipped.join(" and ")
        ));
    }
    let fig = Figure {
        kind: FigureKind::Calibration,
        title: format!("Calibration: {}", c.name),
        cols: cells.len().clamp(1, 2),
        cell: (620, 420),
        cells,
        legend: vec![],
        notes,
    };
    let (svg, _, _) = render(&fig).map_err(|e| Error::Runtime(format!("cannot draw the calibration plot: {e}")))?;
    Ok(svg)
}
