//! The map page of `trackopt map --units … --out FILE.html`: one self-contained HTML page with
//! the plantation drawn from its polygons (inline SVG in the layer's own coordinates, north up, a
//! scale bar), each unit coloured by P(GO) on a legend, each unit's P(GO), interval and most broken
//! rule on hover (`<title>`) and in a table, the GO rules, and two designs side by side.
//!
//! Written with maud like [`super::html`]: every string from the input (unit names, labels, the
//! problem's name) is escaped, the style sheet is inline, nothing loads (the same
//! Content-Security-Policy), a narrow window gets one column and a print style sheet is included.

use geo::{BoundingRect, InteriorPoint};
use maud::{html, Markup, DOCTYPE};

use std::path::Path;

use crate::gis::{AreaSource, Crs};
use crate::map::{GoRule, MapDesign, Summary, UnitResult};
use crate::table::{num, pct};

/// The P(GO) classes of the legend: lower bounds, and their colours (ColorBrewer RdYlBu, safe for
/// colour-blind readers and in grey print: red is NO-GO, blue GO).
pub const CLASSES: [(f64, &str); 5] =
    [(0.0, "#d73027"), (0.5, "#fc8d59"), (0.8, "#fee090"), (0.9, "#91bfdb"), (0.95, "#4575b4")];

/// The colour of a P(GO).
pub fn colour(p: f64) -> &'static str {
    CLASSES.iter().rev().find(|(lo, _)| p >= *lo).map_or(CLASSES[0].1, |c| c.1)
}

const MAP_STYLE: &str = r#"
.designs { display: grid; grid-template-columns: repeat(auto-fit, minmax(min(100%, 24rem), 1fr)); gap: 1rem 1.5rem; }
.designs section { min-width: 0; }
.designs h2 { font-size: 1.1rem; overflow-wrap: anywhere; }
svg.plantation { display: block; width: 100%; height: auto; border: 1px solid var(--rule); background: #fbfbf8; }
svg.plantation path.unit { stroke: #333; stroke-width: 0.8; }
svg.plantation path.unit:hover { stroke: #000; stroke-width: 2.2; }
svg.plantation text { font: 15px system-ui, "DejaVu Sans", sans-serif; fill: #1a1a1a; }
svg.plantation text.label { paint-order: stroke; stroke: #fff; stroke-width: 3px; stroke-linejoin: round; pointer-events: none; }
ul.legend { list-style: none; padding: 0; display: flex; flex-wrap: wrap; gap: 0.2rem 1rem; font-size: 0.9rem; }
ul.legend li { white-space: nowrap; }
.sw { display: inline-block; width: 1.1em; height: 0.9em; border: 1px solid #555; vertical-align: -0.1em; margin-right: 0.3em; print-color-adjust: exact; -webkit-print-color-adjust: exact; }
td .sw { margin-right: 0.4em; }
h1, h2, p { overflow-wrap: anywhere; }
.table th, .table td { overflow-wrap: normal; }
.table td.num, .table th.num { white-space: nowrap; }
@media print { .designs { grid-template-columns: 1fr 1fr; } svg.plantation { break-inside: avoid; } svg.plantation path.unit { print-color-adjust: exact; -webkit-print-color-adjust: exact; } }
"#;

/// What the page shows (`trackopt map`'s results, [`crate::commands::map::page`] builds it).
#[derive(Clone, Debug)]
pub struct MapPage<'a> {
    pub name: &'a str,
    pub rule: &'a GoRule,
    pub samples: usize,
    pub seed: u64,
    pub confidence: f64,
    /// One per design, in `--design` order.
    pub layers: Vec<PageLayer<'a>>,
    pub units_layer: Option<PageUnits<'a>>,
}

/// One design's results.
#[derive(Clone, Copy, Debug)]
pub struct PageLayer<'a> {
    pub design: &'a MapDesign,
    pub units: &'a [UnitResult],
    pub summary: &'a Summary,
}

/// The units file: what it is and each unit's polygons (in file order, as the results).
#[derive(Clone, Copy, Debug)]
pub struct PageUnits<'a> {
    pub path: &'a Path,
    /// A GeoJSON (else a CSV).
    pub geojson: bool,
    pub count: usize,
    pub shapes: &'a [Option<geo::MultiPolygon<f64>>],
    pub area_sources: &'a [AreaSource],
    pub crs: Option<&'a Crs>,
}

/// The page.
pub fn page(d: &MapPage<'_>) -> String {
    let version = env!("CARGO_PKG_VERSION");
    let title = format!("trackopt map: {}", d.name);
    let ul = d.units_layer.as_ref();
    let page = html! {
        (DOCTYPE)
        html lang="en" {
            (super::html::head(&title, MAP_STYLE))
            body {
                main {
                    h1 { (title) }
                    p { "Where can it go? Each terrain unit is coloured by its probability of GO, P(GO), over "
                        (d.samples) " draws of its terrain (seed " (d.seed) "; the same random numbers for every unit and design)." }
                    @if let Some(ul) = ul { p { (source_text(ul)) } }
                    (legend())
                    div.designs {
                        @for (index, l) in d.layers.iter().enumerate() { (design_section(d, Numbered { index }, l)) }
                    }
                    h2 { "Units" }
                    (units_table(d))
                    h2 { "The GO rules" }
                    (rules(d))
                    footer {
                        p { "Made by trackopt " (version) ". P(GO) intervals: Wilson score, 95 %. Shares weight each unit by its area (equally without areas)." }
                    }
                }
            }
        }
    };
    let mut s = page.into_string();
    s.push('\n');
    s
}

fn source_text(ul: &PageUnits<'_>) -> String {
    let kind = if ul.geojson { "GeoJSON" } else { "CSV" };
    let mut sources: Vec<String> = ul.area_sources.iter().map(|a| a.label()).collect();
    sources.sort();
    sources.dedup();
    format!(
        "Units: {} ({kind}, {} units{}); areas: {}.",
        ul.path.display(),
        ul.count,
        ul.crs.map_or(", no CRS".to_string(), |c| format!(", CRS {}", c.label())),
        sources.join(", ")
    )
}

fn legend() -> Markup {
    html! {
        ul.legend aria-label="P(GO) classes" {
            @for (k, (lo, c)) in CLASSES.iter().enumerate() {
                li {
                    span.sw style={ "background:" (c) } {}
                    @match CLASSES.get(k + 1) {
                        Some((hi, _)) => { "P(GO) " (num(*lo)) "–" (num(*hi)) }
                        None => { "P(GO) ≥ " (num(*lo)) }
                    }
                }
            }
        }
    }
}

fn hover(u: &UnitResult) -> String {
    format!(
        "{}: P(GO) {:.3} (95 % {:.3}–{:.3}); {}",
        u.unit,
        u.p_go,
        u.p_go_low,
        u.p_go_high,
        match u.most_broken {
            Some(m) => format!("broken most often: {m} ({} of draws)", pct(u.most_broken_share, 1)),
            None => "no rule broken on any draw".to_string(),
        }
    )
}

fn design_section(d: &MapPage<'_>, n: Numbered, l: &PageLayer<'_>) -> Markup {
    let s = l.summary;
    html! {
        section {
            h2 { @if d.layers.len() > 1 { "Design " (n.index + 1) ": " } (l.design.label) " (slip " (num(l.design.slip)) ")" }
            @if let Some(ul) = &d.units_layer { (plantation_svg(ul, l.units)) }
            p {
                "P(GO) ≥ " (d.confidence) " on " (pct(s.area_go_share.unwrap_or(0.0), 1)) " of the plantation; "
                "confidently (the interval's lower bound ≥ " (d.confidence) ") on " (pct(s.area_go_share_low.unwrap_or(0.0), 1))
                "; mean P(GO) " (format!("{:.3}", s.area_mean_p_go.unwrap_or(0.0))) "."
            }
        }
    }
}

/// Metres on the ground per unit of the drawing's y, and the factor on x (cos φ for lon/lat).
fn ground_scale(ul: &PageUnits<'_>, lat0_deg: f64) -> (Option<f64>, f64) {
    match ul.crs {
        Some(Crs::Metres { .. }) => (Some(1.0), 1.0),
        Some(Crs::LonLat { .. }) => {
            let phi = lat0_deg.to_radians();
            // The length of a degree of latitude on WGS84 at φ.
            let m_per_deg = 111_132.954 - 559.822 * (2.0 * phi).cos() + 1.175 * (4.0 * phi).cos();
            (Some(m_per_deg), phi.cos())
        }
        _ => (None, 1.0),
    }
}

/// The plantation: each unit's polygons, coloured by its P(GO), north up.
fn plantation_svg(ul: &PageUnits<'_>, units: &[UnitResult]) -> Markup {
    match plantation_drawing(ul, units) {
        None => html! { p { "The units file has no polygons to draw (a CSV without a WKT column)." } },
        Some(svg) => html! {
            figure {
                (svg)
                figcaption { "Hover over a unit for its P(GO), interval and the rule it breaks most often." }
            }
        },
    }
}

/// The plantation as one standalone SVG (a solve's report draws it): `None` without polygons.
pub fn plantation_file(ul: &PageUnits<'_>, units: &[UnitResult]) -> Option<String> {
    plantation_drawing(ul, units).map(|m| {
        let mut s = m.into_string();
        s.push('\n');
        s
    })
}

/// The plantation's `<svg>`: `None` without polygons.
fn plantation_drawing(ul: &PageUnits<'_>, units: &[UnitResult]) -> Option<Markup> {
    let rects: Vec<geo::Rect<f64>> = ul.shapes.iter().flatten().filter_map(|s| s.bounding_rect()).collect();
    if rects.is_empty() {
        return None;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for r in &rects {
        x0 = x0.min(r.min().x);
        y0 = y0.min(r.min().y);
        x1 = x1.max(r.max().x);
        y1 = y1.max(r.max().y);
    }
    let (m_per_unit, kx) = ground_scale(ul, 0.5 * (y0 + y1));
    let (w, margin, foot) = (640.0, 14.0, 36.0);
    let bw = ((x1 - x0) * kx).max(1e-12);
    let bh = (y1 - y0).max(1e-12);
    let s = ((w - 2.0 * margin) / bw).min(900.0 / bh);
    let h = bh * s + 2.0 * margin + foot;
    let px = |x: f64| margin + (x - x0) * kx * s;
    let py = |y: f64| margin + (y1 - y) * s;
    let path_of = |mp: &geo::MultiPolygon<f64>| -> String {
        let mut d = String::new();
        for poly in &mp.0 {
            for ring in std::iter::once(poly.exterior()).chain(poly.interiors()) {
                for (k, c) in ring.0.iter().enumerate() {
                    d.push_str(&format!("{}{:.1},{:.1}", if k == 0 { "M" } else { "L" }, px(c.x), py(c.y)));
                }
                d.push('Z');
            }
        }
        d
    };
    // The scale bar: a round length near a quarter of the width.
    let bar = m_per_unit.map(|mpu| {
        let target_m = 0.25 * (w - 2.0 * margin) / s * mpu;
        let p10 = 10f64.powf(target_m.log10().floor());
        let len_m = [5.0, 2.0, 1.0].iter().map(|k| k * p10).find(|l| *l <= target_m).unwrap_or(p10);
        let len_px = len_m / mpu * s;
        let label = if len_m >= 1000.0 { format!("{} km", num(len_m / 1000.0)) } else { format!("{} m", num(len_m)) };
        (len_px, label)
    });
    let ybar = h - foot + 14.0;
    Some(html! {
            svg.plantation xmlns="http://www.w3.org/2000/svg" viewBox={ "0 0 " (w) " " (format!("{h:.1}")) } role="img"
                aria-label="The plantation's terrain units coloured by P(GO)" {
                @for (k, shape) in ul.shapes.iter().enumerate() {
                    @if let (Some(mp), Some(u)) = (shape, units.get(k)) {
                        path.unit d=(path_of(mp)) fill=(colour(u.p_go)) fill-rule="evenodd" data-unit=(u.unit) data-p-go=(u.p_go) {
                            title { (hover(u)) }
                        }
                    }
                }
                @for (k, shape) in ul.shapes.iter().enumerate() {
                    @if let (Some(mp), Some(u)) = (shape, units.get(k)) {
                        @if let (Some(pt), Some(r)) = (mp.interior_point(), mp.bounding_rect()) {
                            @if (r.width() * kx * s) > 10.0 * u.unit.chars().count() as f64 && r.height() * s > 20.0 {
                                text.label x=(format!("{:.1}", px(pt.x()))) y=(format!("{:.1}", py(pt.y()) + 5.0)) text-anchor="middle" { (u.unit) }
                            }
                        }
                    }
                }
                // North arrow.
                g transform={ "translate(" (format!("{:.1}", w - margin - 10.0)) "," (margin + 2.0) ")" } {
                    path d="M0,0 L8,20 L0,15 L-8,20 Z" fill="#1a1a1a" {}
                    text x="0" y="36" text-anchor="middle" { "N" }
                }
                @match &bar {
                    Some((len_px, label)) => {
                        rect x=(margin) y=(format!("{ybar:.1}")) width=(format!("{len_px:.1}")) height="5" fill="#1a1a1a" {}
                        text x=(format!("{:.1}", margin + len_px + 6.0)) y=(format!("{:.1}", ybar + 6.0)) { (label) }
                        @if ul.crs.is_some_and(Crs::is_lon_lat) {
                            text x=(format!("{:.1}", w - margin)) y=(format!("{:.1}", ybar + 6.0)) text-anchor="end" { "lon/lat, x scaled by cos(latitude)" }
                        }
                    }
                    None => {
                        text x=(margin) y=(format!("{:.1}", ybar + 6.0)) { "no scale bar: the layer's unit is not known" }
                    }
                }
            }
    })
}

/// A design's position, for the headings.
struct Numbered {
    index: usize,
}

fn units_table(d: &MapPage<'_>) -> Markup {
    let first = &d.layers[0];
    let sources = d.units_layer.as_ref().map(|l| l.area_sources);
    let two = d.layers.len() > 1;
    html! {
        div.table {
            table {
                thead {
                    tr {
                        th { "Unit" }
                        th.num { "Area, ha" }
                        th { "Area from" }
                        @for l in d.layers.iter().enumerate().map(|(index, _)| Numbered { index }) {
                            th.num { "P(GO)" @if two { ", design " (l.index + 1) } }
                            th.num { "95 % interval" }
                            th { "Broken most often (share of draws)" }
                        }
                    }
                }
                tbody {
                    @for (k, u) in first.units.iter().enumerate() {
                        tr {
                            td { (u.unit) }
                            td.num { (u.area_ha.map_or("–".into(), |a| format!("{a:.2}"))) }
                            td { (sources.and_then(|s| s.get(k)).map_or(String::new(), |s| s.label())) }
                            @for l in &d.layers {
                                @let r = &l.units[k];
                                td.num { span.sw style={ "background:" (colour(r.p_go)) } {} (format!("{:.3}", r.p_go)) }
                                td.num { (format!("{:.3}–{:.3}", r.p_go_low, r.p_go_high)) }
                                td { (r.most_broken.map_or("–".to_string(), |m| format!("{m} ({})", pct(r.most_broken_share, 1)))) }
                            }
                        }
                    }
                }
            }
        }
    }
}

fn rules(d: &MapPage<'_>) -> Markup {
    let r = d.rule;
    html! {
        p { "A terrain is GO for a design when, at the design's slip:" }
        ul {
            @for l in &r.limits {
                li { code { (l.metric.name) } " "
                    @match (l.lower, l.upper) {
                        (Some(a), Some(b)) => { "between " (a) " and " (b) }
                        (Some(a), None) => { "≥ " (a) }
                        (None, Some(b)) => { "≤ " (b) }
                        (None, None) => { "(no limit)" }
                    }
                    @if r.default_limit { " (the problem has no terrain-dependent limit: the paper's 0.1 m sinkage)" }
                }
            }
            li { code { "drawbar_pull_kn" } " ≥ 0" }
            li { "the model does not refuse the design: no buried idler or sprocket, no trim too steep, no thrust that lifts the track" }
        }
        p { "Each limit is judged within the solver's feasibility tolerance. The rules a NO-GO draw can break: "
            @for (k, n) in r.names.iter().enumerate() { @if k > 0 { ", " } code { (n) } } "." }
    }
}
