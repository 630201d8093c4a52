//! `design`: the paper's Figs. 4–6. Mean ground pressure, largest sinkage and motion-resistance
//! coefficient against track width (at the problem's length) and against contact length (at its
//! width), with the CG at the contact mid-point (uniform pressure, e = 0) as in the paper's
//! figures.
//!
//! The figure follows the problem: its weight (`--weights` to overlay others), its variable
//! bounds of B and L when it has them, and the upper limits of its own constraints on
//! `ground_pressure_kpa` and `max_sinkage_m` (no line when it has none). The paper's own design
//! (Table 6 on `sepang-undrained-design`) is drawn as the paper draws it: at the paper's four
//! weights, with the paper's 17 kPa bearing capacity and 100 mm mat thickness, and the numbers of
//! the paper's text as markers; those markers are drawn for no other design.
//!
//! A design whose CG is not at the mid-point (an optimum usually moves it) is also drawn at its
//! own CG offset: its weight's sinkage and R_tm/W against B and L at its own e (in the next series
//! colour, when one is left after the weights), and the design itself as a black circle, so that the figure shows what the design does, not only the
//! paper's uniform-pressure view.
//!
//! The curves are computed before this module sees them ([`crate::sweep::size::size_scan`]).

use super::figure::{Axis, Cell, Figure, LegendEntry, Marker, Panel, Series, LIMIT_COLOUR, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::Performance;
use crate::problem::Problem;
use crate::sweep::size::{SizeScan, LENGTH_RANGE};
use crate::table::{fix, num};

/// Bearing capacity of undrained Sepang peat, kPa.
pub const PRESSURE_LIMIT_KPA: f64 = 17.0;
/// Surface-mat thickness (critical sinkage), m.
pub const SINKAGE_LIMIT_M: f64 = 0.100;
/// Sinkages the paper's text gives for a 0.30 × 2.00 m track: (W kN, sinkage mm).
const PAPER_SINKAGE_MM: [(f64, f64); 4] = [(11.77, 61.0), (17.65, 81.8), (19.62, 90.0), (21.52, 110.0)];
/// Motion-resistance coefficient the paper's text gives for the 19.62 kN vehicle on 0.30 × 2.00 m: (W kN, %).
const PAPER_RESISTANCE_PCT: [(f64, f64); 1] = [(19.62, 5.4)];

/// An upper limit of the problem's constraints on `metric`, if any.
fn limit_of(problem: &Problem, metric: &str) -> Option<f64> {
    problem.raw.constraints.as_ref().and_then(|c| c.get(metric)).and_then(|b| b.max)
}

/// A tick step of about a fifth of the span, 1, 2 or 5 × a power of ten.
fn tick_step(lo: f64, hi: f64) -> f64 {
    let raw = (hi - lo) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p)
}

/// A limit line drawn: its value (the metric's unit) and what it is.
type Limit = (f64, &'static str);

/// A quantity of the figure: its panel name, its y label and how to read it (in the y unit).
type Quantity = (&'static str, &'static str, fn(&Performance) -> f64);

/// The three quantities, one per column (Figs. 4, 5 and 6).
const QUANTITIES: [Quantity; 3] = [
    ("Mean ground pressure", "mean ground pressure σ, kPa", |p| p.ground_pressure_kpa),
    ("Largest sinkage", "largest sinkage, mm", |p| 1000.0 * p.max_sinkage_m),
    ("Motion-resistance coeff.", "motion-resistance coeff. R_tm/W, %", |p| 100.0 * p.motion_resistance_coeff),
];

/// The scan drawn, with the limits drawn over it.
struct SizeFigure<'a> {
    problem: &'a Problem,
    scan: &'a SizeScan,
    pressure_limit: Option<Limit>,
    sinkage_limit: Option<Limit>,
}

/// Draws the design figure of `problem` from its track-size scan
/// ([`crate::sweep::size::size_scan`]).
pub fn plot(problem: &Problem, scan: &SizeScan) -> Result<Drawing> {
    let sweep = SizeFigure::new(problem, scan)?;
    let cells = sweep.panels();
    let legend = sweep.legend(&cells);
    let fig = Figure {
        kind: Kind::Design.into(),
        title: match &scan.own {
            None => {
                format!(
                    "Track size: pressure, sinkage and motion resistance, CG at mid-point (e = 0), {}",
                    problem.name
                )
            }
            Some(own) => format!(
                "Track size: pressure, sinkage and motion resistance, CG at mid-point (e = 0) and at e = {} m, {}",
                num(own.e),
                problem.name
            ),
        },
        cols: 3,
        cell: (470, 340),
        cells,
        legend,
        notes: sweep.notes(),
    };
    super::figure::draw(&fig)
}

impl<'a> SizeFigure<'a> {
    /// Picks the limits drawn over `scan`: the problem's own; for the paper's design without
    /// any, the paper's.
    fn new(problem: &'a Problem, scan: &'a SizeScan) -> Result<SizeFigure<'a>> {
        let series = |rows: &Vec<Vec<Option<Performance>>>, n: usize| rows.iter().all(|r| r.len() == n);
        if scan.by_width.len() != scan.weights.len()
            || scan.by_length.len() != scan.weights.len()
            || !series(&scan.by_width, scan.widths.len())
            || !series(&scan.by_length, scan.lengths.len())
        {
            return Err(Error::Argument("design figure: the scan's curves do not match its grids".into()));
        }
        let (pressure_limit, sinkage_limit) =
            match (limit_of(problem, "ground_pressure_kpa"), limit_of(problem, "max_sinkage_m")) {
                (None, None) if scan.paper_design => {
                    (Some((PRESSURE_LIMIT_KPA, "bearing capacity")), Some((SINKAGE_LIMIT_M, "mat thickness")))
                }
                (p, z) => (p.map(|v| (v, "limit")), z.map(|v| (v, "limit"))),
            };
        Ok(SizeFigure { problem, scan, pressure_limit, sinkage_limit })
    }

    /// The six panels: the three quantities against B (first row), then against L.
    fn panels(&self) -> Vec<Cell> {
        let mut cells = Vec::new();
        for row in 0..2 {
            for q in 0..QUANTITIES.len() {
                cells.push(Cell::Panel(Box::new(self.panel(row, q))));
            }
        }
        cells
    }

    /// The panel of quantity `q` against B (`row` 0) or L (`row` 1), with its limit and references.
    fn panel(&self, row: usize, q: usize) -> Panel {
        let (b0, l0) = (self.scan.b0, self.scan.l0);
        let (xs, rows, x_label, x_ref) = if row == 0 {
            (&self.scan.widths, &self.scan.by_width, format!("track width B, m (L = {} m)", num(l0)), b0)
        } else {
            (&self.scan.lengths, &self.scan.by_length, format!("contact length L, m (B = {} m)", num(b0)), l0)
        };
        let (name, y_label, get) = &QUANTITIES[q];
        let title = format!(
            "({}) {name} vs {} ({}{})",
            ["a", "b", "c", "d", "e", "f"][row * 3 + q],
            ["width", "length"][row],
            ["Fig. 4", "Fig. 5", "Fig. 6"][q],
            ["a", "b"][row]
        );
        let mut p = Panel::new(title, x_label, *y_label);
        if q < 2 {
            p.y_include.push(0.0);
        }
        for (k, w) in self.scan.weights.iter().enumerate() {
            let pts = xs.iter().zip(&rows[k]).map(|(&x, r)| (x, r.as_ref().map_or(f64::NAN, get))).collect();
            p.series.push(
                Series::line(format!("W = {} kN", num(*w)), SERIES_COLOURS[k], pts)
                    .markers(Marker::nth(k), 8, (2 * k) % 8)
                    .no_legend(),
            );
        }
        match (q, self.pressure_limit, self.sinkage_limit) {
            (0, Some((v, what)), _) => p.series.push(Series::hlimit(format!("{what} {} kPa", num(v)), v).no_legend()),
            (1, _, Some((v, what))) => {
                p.series.push(Series::hlimit(format!("{what} {} mm", num(1000.0 * v)), 1000.0 * v).no_legend());
            }
            _ => {}
        }
        // The numbers the paper's text gives for a 0.30 × 2.00 m track, at the plotted weights.
        let paper: &[(f64, f64)] = match q {
            1 => &PAPER_SINKAGE_MM,
            2 => &PAPER_RESISTANCE_PCT,
            _ => &[],
        };
        if self.scan.paper_design && (b0 - 0.30).abs() < 1e-9 && (l0 - 2.00).abs() < 1e-9 {
            let pts: Vec<(f64, f64)> = paper
                .iter()
                .filter(|(pw, _)| self.scan.weights.iter().any(|w| (w - pw).abs() < 0.005))
                .map(|(_, v)| ([0.30, 2.00][row], *v))
                .collect();
            if !pts.is_empty() {
                p.series.push(
                    Series::points("paper's text (0.30 × 2.00 m)", LIMIT_COLOUR, Marker::OpenDiamond, pts)
                        .size(5)
                        .no_legend(),
                );
            }
        }
        if row == 1 {
            let (lo, hi) = self.scan.length_range;
            p.x = Some(if self.scan.length_range == LENGTH_RANGE {
                Axis::fixed(lo, hi, 0.1)
            } else {
                Axis::fixed(lo, hi, tick_step(lo, hi))
            });
        }
        // The design at its own CG offset (σ = W/(2BL) does not depend on e: pressure panels
        // have no such curve).
        if let (Some(own), true) = (&self.scan.own, q > 0) {
            let rows = if row == 0 { &own.by_width } else { &own.by_length };
            let pts = xs.iter().zip(rows).map(|(&x, r)| (x, r.as_ref().map_or(f64::NAN, get))).collect();
            if let Some(&colour) = self.own_colour() {
                p.series.push(Series::line(self.own_label(), colour, pts).no_legend());
            }
            if let Some(d) = &own.design {
                p.series.push(
                    Series::points(self.own_point_label(), LIMIT_COLOUR, Marker::Circle, vec![(x_ref, get(d))])
                        .size(5)
                        .no_legend(),
                );
            }
        }
        p.series.push(Series::vref("the problem's B and L", x_ref).no_legend());
        p
    }

    /// The colour of the curve at the design's own CG offset: the first series colour the weights
    /// leave (none when `--weights` uses all of them: then only the design's point is drawn).
    fn own_colour(&self) -> Option<&'static plotters::style::RGBColor> {
        SERIES_COLOURS.get(self.scan.weights.len())
    }

    /// The name of the curve at the design's own CG offset.
    fn own_label(&self) -> String {
        let e = self.scan.own.as_ref().map_or(0.0, |o| o.e);
        format!("W = {} kN at the design's own CG offset e = {} m", num(self.problem.design.weight_kn), num(e))
    }

    /// The name of the design's own point.
    fn own_point_label(&self) -> String {
        "the design itself (its own B, L and e)".to_string()
    }

    /// The legend: weights, limits, the paper's numbers if `cells` show them, the problem's B and L.
    fn legend(&self, cells: &[Cell]) -> Vec<LegendEntry> {
        let problem = self.problem;
        let mut legend: Vec<LegendEntry> = self
            .scan
            .weights
            .iter()
            .enumerate()
            .map(|(k, w)| LegendEntry {
                label: format!("W = {} kN", num(*w)),
                colour: SERIES_COLOURS[k],
                sample: super::figure::Sample::Solid,
                marker: Some(Marker::nth(k)),
            })
            .collect();
        let limits: Vec<String> = [
            self.pressure_limit.map(|(v, what)| format!("{what} {} kPa", num(v))),
            self.sinkage_limit.map(|(v, what)| format!("{what} {} mm", num(1000.0 * v))),
        ]
        .into_iter()
        .flatten()
        .collect();
        if !limits.is_empty() {
            let whose = if self.scan.paper_design
                && limit_of(problem, "ground_pressure_kpa").is_none()
                && limit_of(problem, "max_sinkage_m").is_none()
            {
                "the paper's limits"
            } else {
                "the problem's limits"
            };
            legend.push(Series::hlimit(format!("{whose}: {}", limits.join(", ")), 0.0).entry());
        }
        if cells.iter().any(|c| matches!(c, Cell::Panel(p) if p.series.iter().any(|s| s.name.starts_with("paper")))) {
            legend.push(
                Series::points(
                    "paper's text for a 0.30 × 2.00 m track (sinkage; R_tm/W 5.4 % at 19.62 kN)",
                    LIMIT_COLOUR,
                    Marker::OpenDiamond,
                    vec![],
                )
                .entry(),
            );
        }
        if self.scan.own.is_some() {
            if let Some(&colour) = self.own_colour() {
                legend.push(Series::line(self.own_label(), colour, vec![]).entry());
            }
            legend.push(Series::points(self.own_point_label(), LIMIT_COLOUR, Marker::Circle, vec![]).entry());
        }
        legend.push(
            Series::vref(format!("the problem's B = {} m and L = {} m", num(self.scan.b0), num(self.scan.l0)), 0.0).entry(),
        );
        legend
    }

    /// The notes: what is held fixed, the model's Fig. 6 trends, and the designs the model refuses.
    fn notes(&self) -> Vec<String> {
        let problem = self.problem;
        let change = |rows: &Vec<Option<Performance>>| match (rows.first(), rows.last()) {
            (Some(Some(a)), Some(Some(b))) => {
                format!("{:+.1} %", 100.0 * (b.motion_resistance_coeff / a.motion_resistance_coeff - 1.0))
                    .replace('-', "−")
            }
            _ => "–".into(),
        };
        let list = |rows: &Vec<Vec<Option<Performance>>>| {
            self.scan.weights
                .iter()
                .zip(rows)
                .map(|(w, r)| format!("{} kN {}", num(*w), change(r)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut notes = vec![
            format!(
                "Uniform pressure: CG at the contact mid-point (e = 0), as in the paper's Figs. 4–6; every other field \
                 from {} (terrain {}, model `{}`). Slip does not enter these quantities.",
                problem.name,
                problem.preset.as_ref().map_or("as given", |p| p.name),
                problem.variant.name()
            ),
            format!(
                "R_tm/W from B = {} to {} m: {}. The paper's Fig. 6a has it rising 17–24 %; the model's falls \
                 (docs/MODEL.md §8).",
                fix(self.scan.width_range.0, 2),
                fix(self.scan.width_range.1, 2),
                list(&self.scan.by_width)
            ),
            format!(
                "R_tm/W from L = {} to {} m: {}. The paper's Fig. 6b has it falling 21–25 %.",
                fix(self.scan.length_range.0, 2),
                fix(self.scan.length_range.1, 2),
                list(&self.scan.by_length)
            ),
        ];
        if let Some(own) = &self.scan.own {
            let at = |f: fn(&Performance) -> f64| {
                own.design.as_ref().map_or("refused by the model".into(), |d| fix(f(d), 1))
            };
            let refused = own.by_width.iter().chain(&own.by_length).filter(|r| r.is_none()).count();
            let gaps = if refused > 0 {
                format!(
                    " At that offset the model refuses {refused} of the curves' designs (a buried idler or sprocket): \
                     the curves stop there."
                )
            } else {
                String::new()
            };
            notes.push(format!(
                "The design's own CG offset is e = {} m, not 0: the curves so labelled and the black circle are at that offset \
                 (largest sinkage {} mm, R_tm/W {} % at the design itself); the mean pressure does not depend on e.{gaps}",
                num(own.e),
                at(|p| 1000.0 * p.max_sinkage_m),
                at(|p| 100.0 * p.motion_resistance_coeff),
            ));
        }
        if self.scan.refused > 0 {
            notes.push(format!(
                "{refused} designs the model refuses (a buried idler or sprocket) are left out.",
                refused = self.scan.refused
            ));
        }
        notes
    }
}
