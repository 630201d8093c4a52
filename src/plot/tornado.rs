//! `tornado`: a one-at-a-time sensitivity chart (docs/MODEL.md §5).
//!
//! [`tornado`] draws any table of low/high results as plain data. [`draw`] and [`plot`] draw a
//! [`Tornado`] of the analysis layer ([`crate::sensitivity::tornado`]: the solve's, the
//! sensitivity command's, or a problem's own at ±10 %), computed before this module sees it.

use super::figure::{text_width, Annotation, Axis, Cell, Figure, Panel, Series, Side, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::{Metric, TerrainField};
use crate::problem::Problem;
use crate::sensitivity::{Tornado, TornadoEnd};
use crate::table::{fix, sig};

/// Three significant figures without trailing zeros: 0.054, 0.36, 189.
fn trimmed(v: f64) -> String {
    let s = sig(v, 3);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One parameter's row of a one-at-a-time table: the result with the parameter moved down
/// (`low`) and up (`high`). `None`: the model refuses that input (the label says why).
#[derive(Clone, Debug, PartialEq)]
pub struct TornadoBar {
    /// The parameter, as it should read on the chart ("track width B").
    pub name: String,
    /// The lowered input value ("0.27 m").
    pub low_label: String,
    /// The raised input value ("0.33 m").
    pub high_label: String,
    pub low: Option<f64>,
    pub high: Option<f64>,
}

impl TornadoBar {
    /// The larger of |low − baseline| and |high − baseline| (0 when both are refused).
    pub fn effect(&self, baseline: f64) -> f64 {
        [self.low, self.high].iter().flatten().map(|v| (v - baseline).abs()).fold(0.0, f64::max)
    }
}

/// Chart names and units of the design fields a tornado moves.
pub const DESIGN_PARAMETERS: [(&str, &str, &str); 8] = [
    ("track_width_m", "track width B", "m"),
    ("contact_length_m", "contact length L", "m"),
    ("grouser_height_m", "grouser height H", "m"),
    ("idler_diameter_m", "idler diameter D_fi", "m"),
    ("sprocket_pitch_diameter_m", "sprocket diameter D_rs", "m"),
    ("track_pitch_m", "track pitch T_p", "m"),
    ("road_wheel_diameter_m", "road-wheel diameter D_r", "m"),
    ("cg_offset_m", "CG offset e", "m"),
];

/// Chart name and unit of a terrain field.
pub fn terrain_parameter(field: TerrainField) -> (&'static str, &'static str) {
    match field {
        TerrainField::BulkDensityKnM3 => ("bulk density γ_d", "kN/m³"),
        TerrainField::CohesionKpa => ("cohesion c", "kPa"),
        TerrainField::FrictionAngleDeg => ("friction angle φ", "°"),
        TerrainField::ShearModulusM => ("shear modulus K", "m"),
        TerrainField::MatStiffnessKnM3 => ("mat stiffness m_m", "kN/m³"),
        TerrainField::PeatStiffnessKnM3 => ("peat stiffness k_p", "kN/m³"),
    }
}

/// Colours of the lowered and raised bars.
const LOW_COLOUR: usize = 0;
const HIGH_COLOUR: usize = 1;

/// Draws a tornado chart: one row per bar, ranked by effect (largest on top), the lowered input's
/// result as an upper half-bar and the raised input's as a lower half-bar, both from `baseline`,
/// each labelled with its input value. Refused inputs have no bar and say "refused".
pub fn tornado(title: &str, metric_label: &str, baseline: f64, bars: &[TornadoBar]) -> Result<Drawing> {
    if !baseline.is_finite() {
        return Err(Error::Argument(format!("tornado: baseline {baseline} is not finite")));
    }
    if let Some(b) = bars.iter().find(|b| [b.low, b.high].iter().flatten().any(|v| !v.is_finite())) {
        return Err(Error::Argument(format!("tornado: {} has a non-finite result", b.name)));
    }
    let mut ranked: Vec<&TornadoBar> = bars.iter().collect();
    // Stable: equal effects keep their given order.
    ranked.sort_by(|a, b| b.effect(baseline).total_cmp(&a.effect(baseline)));
    let n = ranked.len();
    let row = |rank: usize| (n - 1 - rank) as f64;
    let half = 0.17;
    let names: Vec<String> = (0..n).map(|k| ranked[n - 1 - k].name.clone()).collect();

    // x range: the results and the baseline, widened so that the bar-end labels fit.
    let values: Vec<f64> = ranked.iter().flat_map(|b| [b.low, b.high]).flatten().chain([baseline]).collect();
    let (vmin, vmax) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let name_w = names.iter().map(|s| text_width(s, 12.5)).fold(0.0, f64::max);
    let plot_px = (900.0 - name_w - 80.0).max(300.0);
    // Solve for the range whose labels fit: lo ≤ v − w·s for labels left of their bar end and
    // v + w·s ≤ hi for labels right of it, with s = (hi − lo)/plot_px data units per pixel.
    let labels: Vec<(f64, f64, bool)> = ranked
        .iter()
        .flat_map(|b| [(b.low, &b.low_label), (b.high, &b.high_label)])
        .map(|(v, l)| {
            let v0 = v.unwrap_or(baseline);
            (v0, text_width(l, 12.5) + 10.0, v0 < baseline)
        })
        .collect();
    let mut s = (vmax - vmin).max(1e-6 * baseline.abs().max(1.0)) / plot_px;
    let (mut lo, mut hi) = (vmin, vmax);
    for _ in 0..20 {
        lo = labels.iter().filter(|l| l.2).map(|l| l.0 - l.1 * s).fold(vmin, f64::min);
        hi = labels.iter().filter(|l| !l.2).map(|l| l.0 + l.1 * s).fold(vmax, f64::max);
        s = (hi - lo) / plot_px;
    }
    let x = Axis::nice(&[lo, hi], 0.01);
    let pad = 0.006 * (x.hi - x.lo);

    let mut p = Panel::new("Inputs ranked by effect, largest first", metric_label, "");
    p.x = Some(x);
    p.y = Some(Axis::categories(names));
    let mut refused = 0;
    for (which, colour, offset) in [(true, LOW_COLOUR, half + 0.02), (false, HIGH_COLOUR, -half - 0.02)] {
        let mut pts = Vec::new();
        for (rank, b) in ranked.iter().enumerate() {
            let (v, text) = if which { (b.low, &b.low_label) } else { (b.high, &b.high_label) };
            let y = row(rank) + offset;
            match v {
                Some(v) => {
                    pts.push((v, y));
                    let left = v < baseline;
                    p.annotations.push(Annotation {
                        x: if left { v - pad } else { v + pad },
                        y,
                        text: text.clone(),
                        side: if left { Side::Left } else { Side::Right },
                    });
                }
                None => {
                    refused += 1;
                    p.annotations.push(Annotation { x: baseline + pad, y, text: text.clone(), side: Side::Right });
                }
            }
        }
        let name = if which { "lowered input (upper bar)" } else { "raised input (lower bar)" };
        p.series.push(Series::bars(name, SERIES_COLOURS[colour], baseline, half, pts));
    }
    p.series.push(Series::vref(format!("baseline {}", fix(baseline, 2)), baseline));
    p.legend = true;
    let mut notes =
        vec!["Ranked by the larger of the two changes. Each bar starts at the baseline; its label is the input value."
            .to_string()];
    if refused > 0 {
        notes.push(format!("{refused} perturbations the model refuses have no bar (marked \"refused\")."));
    }
    let fig = Figure {
        kind: Kind::Tornado.into(),
        title: title.to_string(),
        cols: 1,
        cell: (900, (n as u32 * 34 + 130).max(260)),
        cells: vec![Cell::Panel(Box::new(p))],
        legend: vec![],
        notes,
    };
    super::figure::draw(&fig)
}

/// The `tornado` kind of a problem without an objective: its tornado at its own design
/// ([`crate::sensitivity::tornado_of_problem`]), η in %.
pub fn plot(problem: &Problem, t: &Tornado) -> Result<Drawing> {
    tornado(
        &format!(
            "One-at-a-time sensitivity of η at slip {} %, each input ±10 %: {}",
            fix(100.0 * problem.operating.slip, 1),
            problem.name
        ),
        "tractive efficiency η, %",
        100.0 * t.baseline,
        &bars(t, 100.0),
    )
}

/// Draws a tornado of `name`'s metric (η in %), `at` saying where ("at the optimum").
pub fn draw(t: &Tornado, name: &str, at: &str) -> Result<Drawing> {
    let metric = t.metric.info();
    let scale = if metric.id == Metric::TractiveEfficiency { 100.0 } else { 1.0 };
    let unit = if scale == 100.0 { "%" } else { metric.unit };
    tornado(
        &format!(
            "One at a time ±10 %: {} {at} of {name}",
            if metric.id == Metric::TractiveEfficiency { "η" } else { metric.name }
        ),
        &format!("{}, {unit}", metric.description),
        scale * t.baseline,
        &bars(t, scale),
    )
}

/// The chart's bars of a [`Tornado`]: each row's chart name, its lowered and raised inputs as
/// labels (with their unit; "refused" where the model refuses them) and the metric there,
/// scaled by `scale` (100 to plot a fraction in %).
pub fn bars(t: &Tornado, scale: f64) -> Vec<TornadoBar> {
    let unit = |name: &str| {
        DESIGN_PARAMETERS
            .iter()
            .find(|p| p.0 == name)
            .map(|p| (p.1.to_string(), p.2))
            .or_else(|| {
                TerrainField::by_name(name).map(terrain_parameter).map(|(chart, unit)| (chart.to_string(), unit))
            })
            .unwrap_or_else(|| (name.to_string(), ""))
    };
    t.rows
        .iter()
        .map(|r| {
            let (name, u) = unit(r.parameter);
            let label = |e: &TornadoEnd| {
                let v = format!("{} {u}", trimmed(e.input)).replace('-', "−");
                if e.output.is_some() {
                    v
                } else {
                    format!("{v}: refused")
                }
            };
            TornadoBar {
                name,
                low_label: label(&r.low),
                high_label: label(&r.high),
                low: r.low.output.map(|v| scale * v),
                high: r.high.output.map(|v| scale * v),
            }
        })
        .collect()
}
