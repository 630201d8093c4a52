//! Figures: the paper's curves drawn as SVG, one module per kind. A figure draws a result that
//! the analysis layers computed (the slip, track-size and wheel-size curves of
//! [`mod@crate::sweep`], the tornado of [`mod@crate::sensitivity`], the fronts and curves of
//! [`crate::opt`], the validation and calibration curves); it runs no model itself
//! (`tests/it/layering.rs` checks that `plot/` and `report/` name only result types there).
//!
//! | kind | module | paper |
//! |---|---|---|
//! | `slip` | [`slip`] | Figs. 12–15: η, drawbar pull, motion resistance and their coefficients against slip |
//! | `design` | [`design`] | Figs. 4–6: ground pressure, sinkage, motion-resistance coefficient against B and L |
//! | `idler` | [`idler`] | Figs. 7, 9, 10: entry angle, sinkage, η and torque against idler and sprocket size |
//! | `validation` | [`validation`] | Tables 2–3: Kubota RC20P measured, the paper's prediction, trackopt |
//! | `tornado` | [`mod@tornado`] | one-at-a-time sensitivity (docs/MODEL.md §5) |
//! | `tradeoff` | [`mod@tradeoff`] | best η at each footprint 2BL |
//! | `reliability` | [`mod@reliability`] | optimal objective against the reliability target (chance constraint) |
//! | (`trackopt map`) | [`mod@map`] | go/no-go map over two terrain axes, P(GO) per terrain unit |
//!
//! Every plot function draws into memory and returns a [`Drawing`]: the SVG text and a
//! [`PlotSummary`] (the panels with their axis ranges and pixel mapping and every series with its
//! data points, in the units plotted, so that tests can check the picture against the model). A
//! report embeds the SVG; [`Drawing::write`] writes it atomically (a temporary file, then a
//! rename) as SVG, or as PNG for a `.png` name. Drawing uses plotters' SVG backend without font libraries: text is
//! `<text font-family="sans-serif">`, laid out from a width estimate of DejaVu Sans (the widest
//! common sans-serif), so labels do not collide in any common font.

pub mod calibration;
pub mod coverage;
pub mod design;
pub mod figure;
pub mod idler;
pub mod map;
pub mod png;
pub mod reliability;
pub mod slip;
pub mod tornado;
pub mod tradeoff;
pub mod validation;

use std::path::PathBuf;

use serde::Serialize;

pub use figure::{Marker, OKABE_ITO, SERIES_COLOURS};
pub use tornado::{tornado, TornadoBar};
pub use tradeoff::{tradeoff, TradeoffMarker};

/// The figure kinds of `trackopt plot`. Their names are part of the interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Kind {
    /// η, drawbar pull, motion resistance and their coefficients against slip (Figs. 12–15).
    Slip,
    /// Ground pressure, sinkage and motion-resistance coefficient against track width and length (Figs. 4–6).
    Design,
    /// Entry angle and sinkage against idler diameter, η and torque against sprocket diameter,
    /// η against entry angle (Figs. 7, 9, 10).
    Idler,
    /// The model against field data (Kubota RC20P, Tables 2–3).
    Validation,
    /// One-at-a-time sensitivity of η, ±10 %.
    Tornado,
    /// Best η at each footprint 2BL.
    Tradeoff,
    /// The optimal objective against the reliability target 0.5–0.99 of a chance constraint.
    Reliability,
    /// The optimal objective against the required go_area_share of a place, 0–1.
    Coverage,
}

impl Kind {
    pub const ALL: [Kind; 8] = [
        Kind::Slip,
        Kind::Design,
        Kind::Idler,
        Kind::Validation,
        Kind::Tornado,
        Kind::Tradeoff,
        Kind::Reliability,
        Kind::Coverage,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Slip => "slip",
            Kind::Design => "design",
            Kind::Idler => "idler",
            Kind::Validation => "validation",
            Kind::Tornado => "tornado",
            Kind::Tradeoff => "tradeoff",
            Kind::Reliability => "reliability",
            Kind::Coverage => "coverage",
        }
    }
}

/// What a [`figure::Figure`] shows: a kind of `trackopt plot`, or a figure another command draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum FigureKind {
    /// A figure of `trackopt plot KIND`.
    Plot(Kind),
    /// `calibrate`'s `fit.svg`: measured against fitted.
    Calibration,
    /// `trackopt map`'s figure: the go/no-go map and P(GO) per terrain unit.
    Map,
}

impl FigureKind {
    /// The name in the figure's summary (`kind`): the plot kind's name, `calibration` or `map`.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Plot(k) => k.name(),
            FigureKind::Calibration => "calibration",
            FigureKind::Map => "map",
        }
    }
}

impl From<Kind> for FigureKind {
    fn from(k: Kind) -> FigureKind {
        FigureKind::Plot(k)
    }
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeriesStyle {
    /// A solid polyline through every point (one `<polyline>` per unbroken run), with markers on
    /// some points ([`SeriesSummary::marker_points`]).
    Line,
    /// A marker at every point, no line.
    Points,
    /// A dashed limit line (many short `<polyline>`s) across the panel; `points` are its ends.
    Limit,
    /// A dotted reference line (the problem's design value); `points` are its ends.
    Reference,
    /// Horizontal bars (`<rect>`), one per point: from the panel's baseline to `x`, centred at `y`.
    Bars,
    /// Filled rectangles (a shaded map); `points` are their centres.
    Tiles,
}

/// One drawn series, in the units of its panel's axes.
#[derive(Clone, Debug, Serialize)]
pub struct SeriesSummary {
    pub name: String,
    /// Stroke or fill colour, `#RRGGBB` as it appears in the SVG.
    pub colour: String,
    pub style: SeriesStyle,
    pub marker: Option<Marker>,
    /// The data points, (x, y) in axis units.
    pub points: Vec<(f64, f64)>,
    /// Indices into `points` that carry a marker.
    pub marker_points: Vec<usize>,
    /// Whether the series has a legend entry.
    pub in_legend: bool,
}

/// One panel (subplot): its axes, the pixel mapping of their ranges, and its series.
#[derive(Clone, Debug, Serialize)]
pub struct PanelSummary {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Axis ranges (lo, hi) in axis units.
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// SVG x pixel of `x_range.0` and of `x_range.1`.
    pub pixel_x: (i32, i32),
    /// SVG y pixel of `y_range.0` (the bottom) and of `y_range.1` (the top).
    pub pixel_y: (i32, i32),
    /// Tick positions, in axis units.
    pub x_ticks: Vec<f64>,
    pub y_ticks: Vec<f64>,
    pub series: Vec<SeriesSummary>,
}

impl PanelSummary {
    /// The series with this name.
    pub fn series(&self, name: &str) -> Option<&SeriesSummary> {
        self.series.iter().find(|s| s.name == name)
    }

    /// Pixel (x, y) of a point in axis units: plotters' mapping (floor on x, ceil on y, 1e-3 nudge).
    pub fn to_pixel(&self, x: f64, y: f64) -> (i32, i32) {
        let map = |v: f64, (lo, hi): (f64, f64), (p0, p1): (i32, i32)| {
            let t = (v - lo) / (hi - lo);
            let len = f64::from(p1 - p0);
            if len >= 0.0 {
                p0 + (len * t + 1e-3).floor() as i32
            } else {
                p0 + (len * t - 1e-3).ceil() as i32
            }
        };
        (map(x, self.x_range, self.pixel_x), map(y, self.y_range, self.pixel_y))
    }

    /// The point in axis units at an SVG pixel (the inverse of [`PanelSummary::to_pixel`] up to a pixel).
    pub fn at_pixel(&self, px: f64, py: f64) -> (f64, f64) {
        let inv = |p: f64, (lo, hi): (f64, f64), (p0, p1): (i32, i32)| {
            lo + (p - f64::from(p0)) / f64::from(p1 - p0) * (hi - lo)
        };
        (inv(px, self.x_range, self.pixel_x), inv(py, self.y_range, self.pixel_y))
    }
}

/// What a plot function drew.
#[derive(Clone, Debug, Serialize)]
pub struct PlotSummary {
    pub kind: String,
    pub path: PathBuf,
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub panels: Vec<PanelSummary>,
    /// Every legend label, in drawing order.
    pub legend: Vec<String>,
    /// The notes printed on the figure (assumptions, refused points, departures from the paper).
    pub notes: Vec<String>,
}

impl PlotSummary {
    /// The first panel whose title starts with `prefix`.
    pub fn panel(&self, prefix: &str) -> Option<&PanelSummary> {
        self.panels.iter().find(|p| p.title.starts_with(prefix))
    }

    /// One line for the command line: where the figure went and what it holds.
    pub fn describe(&self) -> String {
        let series: usize = self.panels.iter().map(|p| p.series.len()).sum();
        format!(
            "wrote {} ({}: {} panel{}, {} series)\n",
            self.path.display(),
            self.kind,
            self.panels.len(),
            if self.panels.len() == 1 { "" } else { "s" },
            series
        )
    }
}

/// A figure drawn into memory: its SVG and what it holds.
#[derive(Clone, Debug)]
pub struct Drawing {
    pub svg: String,
    pub summary: PlotSummary,
}

/// What a command says when it rasterised a figure without any font.
pub const NO_FONTS_NOTE: &str =
    "note: no fonts found in the system font folders: the PNG has no text; use an .svg name\n";

/// What [`Drawing::write`] wrote.
#[derive(Clone, Debug)]
pub struct Written {
    pub summary: PlotSummary,
    pub format: png::ImageFormat,
    /// For a PNG: how many system fonts the rasteriser found (0: the PNG has no text).
    pub fonts: usize,
}

impl Written {
    /// One line for the command line: where the figure went and what it holds (and a note when
    /// a PNG could find no font for its text).
    pub fn describe(&self) -> String {
        match self.format {
            png::ImageFormat::Svg => self.summary.describe(),
            png::ImageFormat::Png => {
                let mut out = self.summary.describe().replacen(" (", " (PNG, ", 1);
                if self.fonts == 0 {
                    out.push_str(NO_FONTS_NOTE);
                }
                out
            }
        }
    }
}

impl Drawing {
    /// Writes the figure atomically to `path`: a PNG (the SVG rasterised, [`png`]) for a `.png`
    /// name, an SVG for `.svg` or no extension; any other extension is refused before anything
    /// is written.
    pub fn write(&self, path: &std::path::Path) -> crate::error::Result<Written> {
        let format = png::ImageFormat::of(path)?;
        let mut summary = self.summary.clone();
        summary.path = path.to_path_buf();
        let fonts = match format {
            png::ImageFormat::Svg => {
                crate::io::write_atomic(path, &self.svg)?;
                0
            }
            png::ImageFormat::Png => {
                let r = png::svg_to_png(&self.svg)?;
                crate::io::write_atomic_bytes(path, &r.png)?;
                r.fonts
            }
        };
        Ok(Written { summary, format, fonts })
    }

    /// The figure for a report: its title, caption and SVG.
    pub fn figure(&self, caption: impl Into<String>) -> crate::report::Figure {
        crate::report::Figure {
            title: self.summary.title.clone(),
            caption: caption.into().into(),
            svg: self.svg.clone(),
            file: None,
        }
    }
}

pub use crate::table::{short, signed};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.20, 2), "0.2");
        assert_eq!(short(17.0, 1), "17");
        assert_eq!(short(-0.3, 2), "−0.3");
        assert_eq!(short(-0.0001, 2), "0");
        assert_eq!(signed(0.2, 2), "+0.2");
        assert_eq!(signed(0.0, 2), "0");
    }
}
