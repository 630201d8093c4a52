//! The measured-against-fitted curves of a calibration as one SVG: a panel per measured
//! quantity against slip, with the fitted curve, the starting curve, the leave-one-out
//! predictions and, when the data have them, the reference predictions.

use plotters::prelude::*;

use super::spec::Quantity;
use super::{Calibration, Evaluator};
use crate::error::{Error, Result};
use crate::model::Performance;
use crate::sweep::sweep;

const WIDTH: u32 = 760;
const PANEL_HEIGHT: u32 = 380;

fn plot_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Runtime(format!("cannot draw the calibration plot: {e}"))
}

/// The fitted and the starting model on a slip grid spanning the data.
fn curves(c: &Calibration) -> (Vec<f64>, Option<Vec<Performance>>, Option<Vec<Performance>>) {
    let hi = c.points.iter().map(|p| p.slip).fold(0.0, f64::max);
    let top = (hi * 1.05).clamp(0.02, 0.99);
    let n = 200;
    let grid: Vec<f64> = (1..=n).map(|k| top * k as f64 / n as f64).collect();
    let ev = Evaluator { design: c.design, terrain: c.terrain, variant: c.variant, parameters: &[] };
    let fitted = ev.performance(&[], &grid);
    let start = sweep(&c.start_design, &c.start_terrain, c.variant, &grid).ok();
    (grid, fitted, start)
}

/// Renders the SVG.
pub fn svg(c: &Calibration) -> Result<String> {
    let (grid, fitted, start) = curves(c);
    let names: Vec<(&'static str, &'static str, f64)> = c
        .quantities
        .iter()
        .filter_map(|q| {
            super::spec::QUANTITIES
                .iter()
                .find(|x| x.name() == q.name)
                .map(|x| (q.name, x.report_unit(), x.report_scale()))
        })
        .collect();
    let mut out = String::new();
    {
        let height = PANEL_HEIGHT * names.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut out, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let panels = root.split_evenly((names.len().max(1), 1));
        for (area, (name, unit, scale)) in panels.iter().zip(&names) {
            let q =
                super::spec::QUANTITIES.iter().copied().find(|x| x.name() == *name).ok_or_else(|| plot_err(name))?;
            let pts: Vec<&super::PointValue> =
                c.points.iter().flat_map(|p| p.values.iter().filter(|v| v.name == *name)).collect();
            let slips: Vec<f64> =
                c.points.iter().filter(|p| p.values.iter().any(|v| v.name == *name)).map(|p| p.slip).collect();
            let line = |perf: &Option<Vec<Performance>>| -> Vec<(f64, f64)> {
                perf.as_ref()
                    .map(|v| grid.iter().zip(v).map(|(s, p)| (*s, scale * q.get(p))).collect())
                    .unwrap_or_default()
            };
            let fit_line = line(&fitted);
            let start_line = line(&start);
            let mut ys: Vec<f64> =
                pts.iter().flat_map(|v| [Some(v.measured), Some(v.loo), v.reference]).flatten().collect();
            ys.extend(fit_line.iter().map(|p| p.1));
            // The starting curve can be far off; keep the axes on the data and the fit.
            let (mut y0, mut y1) =
                ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
            if !(y0.is_finite() && y1.is_finite()) {
                (y0, y1) = (0.0, 1.0);
            }
            let pad = 0.08 * (y1 - y0).max(1e-9);
            let (y0, y1) = (y0 - pad, y1 + pad);
            let x1 = grid.last().copied().unwrap_or(1.0);
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{name}: measured and fitted ({unit})"), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..x1, y0..y1)
                .map_err(plot_err)?;
            chart.configure_mesh().x_desc("slip").y_desc(format!("{name} ({unit})")).draw().map_err(plot_err)?;
            let clip = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
                v.iter().copied().filter(|p| p.1 >= y0 && p.1 <= y1).collect()
            };
            let grey = RGBColor(150, 150, 150);
            chart
                .draw_series(LineSeries::new(clip(&start_line), grey.stroke_width(2)))
                .map_err(plot_err)?
                .label("start (problem terrain)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(2)));
            chart
                .draw_series(LineSeries::new(fit_line, BLUE.stroke_width(2)))
                .map_err(plot_err)?
                .label("fitted")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
            let green = RGBColor(0, 140, 0);
            let refs: Vec<(f64, f64)> =
                slips.iter().zip(&pts).filter_map(|(s, v)| v.reference.map(|r| (*s, r))).collect();
            if !refs.is_empty() {
                chart
                    .draw_series(refs.iter().map(|&p| TriangleMarker::new(p, 5, green.filled())))
                    .map_err(plot_err)?
                    .label("reference")
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 5, green.filled()));
            }
            chart
                .draw_series(slips.iter().zip(&pts).map(|(s, v)| Cross::new((*s, v.loo), 5, RED.stroke_width(2))))
                .map_err(plot_err)?
                .label("leave-one-out prediction")
                .legend(|(x, y)| Cross::new((x + 10, y), 5, RED.stroke_width(2)));
            chart
                .draw_series(slips.iter().zip(&pts).map(|(s, v)| Circle::new((*s, v.measured), 4, BLACK.filled())))
                .map_err(plot_err)?
                .label("measured")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
            chart
                .configure_series_labels()
                .position(match q {
                    Quantity::DrawbarPullKn => SeriesLabelPosition::UpperLeft,
                    Quantity::TractiveEfficiency => SeriesLabelPosition::LowerMiddle,
                    Quantity::MaxSinkageM => SeriesLabelPosition::UpperRight,
                })
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(plot_err)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(out)
}
