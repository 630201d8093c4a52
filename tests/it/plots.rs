//! The figures: well-formed SVG whose drawn points are the model's values, labels and legends
//! present as text, every SVG renders, the CLI and its bad input, atomic writes, and the committed
//! set in results/figures is what `trackopt figures` draws now.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use trackopt::commands::plot::{figures, plot, PlotOptions, FIGURE_SET};
use trackopt::model::{evaluate, preset, Design, Operating, Variant};
use trackopt::plot::figure::{hex, LIMIT_COLOUR};
use trackopt::plot::{
    tornado, tradeoff, Kind, Marker, PanelSummary, PlotSummary, SeriesStyle, SeriesSummary, TornadoBar, TradeoffMarker,
};
use trackopt::problem::Problem;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn problem(name: &str) -> Problem {
    Problem::from_file(&root().join("problems").join(name)).unwrap()
}

fn table6() -> Problem {
    problem("sepang-table6.json")
}

fn design_terrain() -> trackopt::model::Terrain {
    preset("sepang-undrained-design").unwrap().terrain
}

fn draw(p: &Problem, kind: Kind, opts: &PlotOptions, dir: &tempfile::TempDir) -> PlotSummary {
    let path = dir.path().join(format!("{}.svg", kind.name()));
    let s = plot(p, kind, opts).unwrap().write(&path).unwrap().summary;
    check_figure(&s);
    s
}

fn none() -> PlotOptions {
    PlotOptions::default()
}

// ---- reading the SVG ----

fn pairs(points: &str) -> Vec<(f64, f64)> {
    points
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn num_attr(n: &roxmltree::Node, a: &str) -> f64 {
    n.attribute(a).unwrap_or_else(|| panic!("no {a}")).parse().unwrap()
}

/// A circle, rect or polygon: its tag, fill, centre and half extent.
struct Shape {
    tag: &'static str,
    fill: String,
    c: (f64, f64),
    half: (f64, f64),
}

struct Svg {
    width: f64,
    height: f64,
    texts: Vec<String>,
    /// (text, y) of every text.
    text_y: Vec<(String, f64)>,
    /// (stroke, points) of every polyline.
    polylines: Vec<(String, Vec<(f64, f64)>)>,
    /// (tag, fill, centre, extent) of every circle, rect and polygon.
    shapes: Vec<Shape>,
}

fn read_svg(path: &Path) -> Svg {
    let text = std::fs::read_to_string(path).unwrap();
    let doc =
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{} is not well-formed: {e}", path.display()));
    let svg = doc.root_element();
    assert_eq!(svg.tag_name().name(), "svg");
    let mut out = Svg {
        width: num_attr(&svg, "width"),
        height: num_attr(&svg, "height"),
        texts: vec![],
        text_y: vec![],
        polylines: vec![],
        shapes: vec![],
    };
    for n in svg.descendants().filter(|n| n.is_element()) {
        let fill = n.attribute("fill").unwrap_or("").to_string();
        match n.tag_name().name() {
            "text" => {
                let t = n.text().unwrap_or("").trim().to_string();
                out.text_y.push((t.clone(), num_attr(&n, "y")));
                out.texts.push(t);
            }
            "polyline" => {
                out.polylines.push((n.attribute("stroke").unwrap().to_string(), pairs(n.attribute("points").unwrap())))
            }
            "circle" => {
                let r = num_attr(&n, "r");
                out.shapes.push(Shape {
                    tag: "circle",
                    fill,
                    c: (num_attr(&n, "cx"), num_attr(&n, "cy")),
                    half: (r, r),
                });
            }
            "rect" => {
                let (x, y, w, h) =
                    (num_attr(&n, "x"), num_attr(&n, "y"), num_attr(&n, "width"), num_attr(&n, "height"));
                out.shapes.push(Shape { tag: "rect", fill, c: (x + w / 2.0, y + h / 2.0), half: (w / 2.0, h / 2.0) });
            }
            "polygon" => {
                let p = pairs(n.attribute("points").unwrap());
                let c = (
                    p.iter().map(|q| q.0).sum::<f64>() / p.len() as f64,
                    p.iter().map(|q| q.1).sum::<f64>() / p.len() as f64,
                );
                out.shapes.push(Shape { tag: "polygon", fill, c, half: (0.0, 0.0) });
            }
            _ => {}
        }
    }
    out
}

fn inside(p: &PanelSummary, (x, y): (f64, f64), slack: f64) -> bool {
    let (x0, x1) = (f64::from(p.pixel_x.0), f64::from(p.pixel_x.1));
    let (yb, yt) = (f64::from(p.pixel_y.0), f64::from(p.pixel_y.1));
    x >= x0 - slack && x <= x1 + slack && y >= yt - slack && y <= yb + slack
}

fn finite(s: &SeriesSummary) -> Vec<(f64, f64)> {
    s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect()
}

/// The polyline points of a Line series, found by colour inside its panel, in drawing order.
fn line_pixels(svg: &Svg, p: &PanelSummary, s: &SeriesSummary) -> Vec<(f64, f64)> {
    svg.polylines
        .iter()
        .filter(|(c, pts)| *c == s.colour && pts.iter().all(|q| inside(p, *q, 1.0)))
        .flat_map(|(_, pts)| pts.iter().copied())
        .collect()
}

/// Checks every panel of a figure against its SVG: texts, polylines point by point, markers,
/// bars and limit lines.
fn check_figure(s: &PlotSummary) {
    let svg = read_svg(&s.path);
    assert_eq!((svg.width, svg.height), (f64::from(s.width), f64::from(s.height)));
    assert!(!s.path.with_extension("svg.tmp").exists());
    let all_text = svg.texts.join(" ");
    assert!(svg.texts.contains(&s.title), "title {:?}", s.title);
    for l in &s.legend {
        assert!(all_text.contains(l.as_str()), "legend entry {l:?} not drawn");
    }
    for n in &s.notes {
        let first = n.split_whitespace().take(3).collect::<Vec<_>>().join(" ");
        assert!(all_text.contains(&first), "note {n:?} not drawn");
    }
    for p in &s.panels {
        for t in [&p.title, &p.x_label, &p.y_label] {
            assert!(t.is_empty() || svg.texts.contains(t), "{t:?} not a <text> of {}", s.path.display());
        }
        let mut expected: HashMap<(&str, String), usize> = HashMap::new();
        for ser in &p.series {
            let pts = finite(ser);
            match ser.style {
                SeriesStyle::Line => {
                    let got = line_pixels(&svg, p, ser);
                    let want: Vec<(f64, f64)> = pts
                        .iter()
                        .map(|q| {
                            let (x, y) = p.to_pixel(q.0, q.1);
                            (f64::from(x), f64::from(y))
                        })
                        .collect();
                    assert_eq!(got, want, "{} / {} / {}: polyline points", s.kind, p.title, ser.name);
                }
                SeriesStyle::Bars => {
                    *expected.entry(("rect", ser.colour.clone())).or_default() += ser.points.len();
                }
                SeriesStyle::Limit | SeriesStyle::Reference => {
                    let (a, b) =
                        (p.to_pixel(ser.points[0].0, ser.points[0].1), p.to_pixel(ser.points[1].0, ser.points[1].1));
                    let horizontal = a.1 == b.1;
                    let dashes: Vec<_> = svg
                        .polylines
                        .iter()
                        .filter(|(c, pts)| {
                            *c == ser.colour
                                && pts.iter().all(|q| {
                                    if horizontal {
                                        q.1 == f64::from(a.1)
                                    } else {
                                        q.0 == f64::from(a.0)
                                    }
                                } && inside(p, *q, 1.0))
                        })
                        .collect();
                    assert!(dashes.len() >= 3, "{} / {} / {}: {} dashes", s.kind, p.title, ser.name, dashes.len());
                }
                SeriesStyle::Points | SeriesStyle::Tiles => {}
            }
            if let Some(m) = ser.marker {
                let n = if ser.style == SeriesStyle::Points { pts.len() } else { ser.marker_points.len() };
                *expected.entry((m.svg_element(), ser.colour.clone())).or_default() += n;
            }
        }
        for ((tag, colour), n) in expected {
            let got = svg.shapes.iter().filter(|m| m.tag == tag && m.fill == colour && inside(p, m.c, 9.0)).count();
            assert_eq!(got, n, "{} / {}: {tag} elements of {colour}", s.kind, p.title);
        }
    }
}

/// The SVG pixel of a Line series' point `k`, mapped back to axis units.
fn drawn_value(s: &PlotSummary, panel: &str, series: &str, x: f64) -> (f64, f64, f64) {
    let p = s.panel(panel).unwrap_or_else(|| panic!("no panel {panel}"));
    let ser = p.series(series).unwrap_or_else(|| {
        panic!("no series {series} in {panel}: {:?}", p.series.iter().map(|s| &s.name).collect::<Vec<_>>())
    });
    let pts = finite(ser);
    let k = pts.iter().position(|q| (q.0 - x).abs() < 1e-9).unwrap_or_else(|| panic!("no point at x = {x}"));
    let px = line_pixels(&read_svg(&s.path), p, ser)[k];
    let (_, y) = p.at_pixel(px.0, px.1);
    // One pixel in y units.
    let tol = (p.y_range.1 - p.y_range.0) / f64::from(p.pixel_y.0 - p.pixel_y.1) * 1.01;
    (pts[k].1, y, tol)
}

#[track_caller]
fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
}

fn eta(d: &Design, slip: f64) -> f64 {
    100.0 * evaluate(d, &design_terrain(), &Operating { slip }, Variant::Default).unwrap().tractive_efficiency
}

// ---- each kind against the model ----

#[test]
fn slip_figure_is_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let opts = PlotOptions { cg_offsets: Some(vec![0.0, 0.2, 0.3]), ..none() };
    let s = draw(&table6(), Kind::Slip, &opts, &dir);
    assert_eq!(s.panels.len(), 5);
    let a = s.panel("(a)").unwrap();
    assert_eq!(a.x_label, "slip i, %");
    let lines: Vec<&SeriesSummary> = a.series.iter().filter(|x| x.style == SeriesStyle::Line).collect();
    assert_eq!(lines.len(), 3);
    assert!(lines.iter().all(|l| l.points.len() == 50), "0.01 … 0.50 by 0.01");
    // η at 5, 10, 20 % slip, read back from the SVG, is the model's (docs/MODEL.md §3).
    let name = "e = +0.2 m (CG behind the mid-point), as the problem";
    for (slip, paper_model) in [(5.0, 72.90), (10.0, 75.11), (20.0, 69.36)] {
        let (v, drawn, tol) = drawn_value(&s, "(a)", name, slip);
        close(v, eta(&Design::table6(), slip / 100.0), 1e-9);
        close(v, paper_model, 0.01);
        close(drawn, v, tol);
    }
    // The peak marker: 75.28 % at i ≈ 8.7 % (docs/MODEL.md §3).
    let peak = a.series(&format!("peak η, {name}")).unwrap();
    assert_eq!(peak.points.len(), 1);
    close(peak.points[0].1, 75.28, 0.005);
    close(peak.points[0].0, 8.7, 0.1);
    assert!(s.legend.iter().any(|l| l.contains("peak η 75.28 % at i = 8.7 %")), "{:?}", s.legend);
    let e0 = Design { cg_offset_m: 0.0, ..Design::table6() };
    let (v, drawn, tol) = drawn_value(&s, "(b)", "e = 0 (CG at the contact mid-point)", 10.0);
    close(v, 6.368, 0.0005);
    close(drawn, v, tol);
    let (v, _, _) = drawn_value(&s, "(e)", "e = 0 (CG at the contact mid-point)", 30.0);
    close(
        v,
        100.0
            * evaluate(&e0, &design_terrain(), &Operating { slip: 0.3 }, Variant::Default)
                .unwrap()
                .motion_resistance_coeff,
        1e-9,
    );
    // Wong's 9 % limit is drawn on the coefficient panel.
    let lim = s.panel("(e)").unwrap().series.iter().find(|x| x.style == SeriesStyle::Limit).unwrap();
    assert_eq!(lim.points[0].1, 9.0);
    assert_eq!(lim.colour, hex(LIMIT_COLOUR));
}

#[test]
fn slip_figure_with_weights_and_alone() {
    let dir = tempfile::tempdir().unwrap();
    let s = draw(&table6(), Kind::Slip, &PlotOptions { weights: Some(vec![11.77, 19.62]), ..none() }, &dir);
    let d = Design { weight_kn: 11.77, ..Design::table6() };
    let (v, drawn, tol) = drawn_value(&s, "(a)", "W = 11.77 kN", 10.0);
    close(v, eta(&d, 0.10), 1e-9);
    close(drawn, v, tol);
    assert!(s.notes.is_empty(), "the slip figure's notes sit in its legend cell");
    let dir2 = tempfile::tempdir().unwrap();
    let s = draw(&table6(), Kind::Slip, &none(), &dir2);
    assert_eq!(s.panel("(a)").unwrap().series.iter().filter(|x| x.style == SeriesStyle::Line).count(), 1);
}

#[test]
fn design_figure_is_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let s = draw(&table6(), Kind::Design, &none(), &dir);
    assert_eq!(s.panels.len(), 6);
    assert!(s.title.contains("e = 0"), "{}", s.title);
    for w in ["13.73", "17.65", "19.62", "21.58"] {
        assert!(s.legend.contains(&format!("W = {w} kN")), "{:?}", s.legend);
    }
    let at = |b: f64, l: f64| {
        let d =
            Design { weight_kn: 19.62, cg_offset_m: 0.0, track_width_m: b, contact_length_m: l, ..Design::table6() };
        evaluate(&d, &design_terrain(), &Operating { slip: 0.1 }, Variant::Default).unwrap()
    };
    let (v, drawn, tol) = drawn_value(&s, "(b)", "W = 19.62 kN", 0.30);
    close(v, 90.35, 0.01); // docs/MODEL.md §3: uniform sinkage 90.4 mm
    close(drawn, v, tol);
    for b in [0.2, 0.4] {
        let (v, drawn, tol) = drawn_value(&s, "(c)", "W = 19.62 kN", b);
        close(v, 100.0 * at(b, 2.0).motion_resistance_coeff, 1e-9);
        close(drawn, v, tol);
    }
    let (v, _, _) = drawn_value(&s, "(d)", "W = 13.73 kN", 1.3);
    close(v, 13.73 / (2.0 * 0.3 * 1.3), 1e-9);
    // The model's R_tm/W falls with width (the paper's Fig. 6a says it rises: docs/MODEL.md §8).
    assert!(at(0.4, 2.0).motion_resistance_coeff < at(0.2, 2.0).motion_resistance_coeff);
    // Limits: 17 kPa and 100 mm.
    let limit = |panel: &str| {
        s.panel(panel).unwrap().series.iter().find(|x| x.style == SeriesStyle::Limit).unwrap().points[0].1
    };
    assert_eq!(limit("(a)"), 17.0);
    assert_eq!(limit("(e)"), 100.0);
    // The paper's text points: 81.8 and 90 mm at 17.65 and 19.62 kN.
    let paper = s.panel("(b)").unwrap().series.iter().find(|x| x.name.starts_with("paper")).unwrap();
    assert_eq!(paper.points, vec![(0.3, 81.8), (0.3, 90.0)]);
    // Issue 24 item 9: Table 6's CG is 0.20 m aft, so the design is also drawn at its own e: the
    // point is the design itself (140.5 mm of sinkage, against 90.4 mm at e = 0).
    assert!(s.title.contains("and at e = 0.2 m"), "{}", s.title);
    let own = evaluate(&Design::table6(), &design_terrain(), &Operating { slip: 0.1 }, Variant::Default).unwrap();
    let point = s.panel("(b)").unwrap().series.iter().find(|x| x.name.starts_with("the design itself")).unwrap();
    assert_eq!(point.points.len(), 1);
    close(point.points[0].0, 0.30, 1e-12);
    close(point.points[0].1, 1000.0 * own.max_sinkage_m, 1e-9);
    assert!(own.max_sinkage_m > 0.14, "{}", own.max_sinkage_m);
    let curve = s.panel("(e)").unwrap().series.iter().find(|x| x.name.contains("own CG offset e = 0.2 m")).unwrap();
    assert!(curve.points.iter().any(|p| (p.0 - 2.0).abs() < 1e-9 && (p.1 - 1000.0 * own.max_sinkage_m).abs() < 1e-9));
    assert!(s.panel("(a)").unwrap().series.iter().all(|x| !x.name.contains("own CG offset")), "σ does not depend on e");
    assert!(s.legend.iter().any(|l| l.starts_with("the design itself")), "{:?}", s.legend);
}

#[test]
fn idler_figure_is_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let s = draw(&table6(), Kind::Idler, &none(), &dir);
    assert_eq!(s.panels.len(), 5);
    let (v, drawn, tol) = drawn_value(&s, "(a)", "model: entry angle θ_fi", 0.4);
    close(v, 35.68, 0.005); // docs/MODEL.md §3
    close(drawn, v, tol);
    let (v, _, _) = drawn_value(&s, "(b)", "under the sprocket z_rs", 0.6);
    close(v, 140.5, 0.05);
    // Small sprockets are buried: refused, left out, and said so.
    let e = s.panel("(d)").unwrap().series.iter().find(|x| x.style == SeriesStyle::Line).unwrap();
    assert_eq!(e.points.len(), 61);
    assert_eq!(finite(e).len(), 52);
    let svg = read_svg(&s.path).texts.join(" ");
    assert!(svg.contains("sprocket is buried"), "{svg}");
    let (v, _, _) = drawn_value(&s, "(d)", &e.name, 0.5);
    close(v, eta(&Design { sprocket_pitch_diameter_m: 0.5, ..Design::table6() }, 0.1), 1e-9);
}

#[test]
fn validation_figure_is_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let p = problem("kubota-rc20p.json");
    let s = draw(&p, Kind::Validation, &none(), &dir);
    let v = trackopt::validate::validation(&p).unwrap();
    let dp = s.panel("(a)").unwrap();
    let measured = dp.series("measured (MARDI field tests)").unwrap();
    assert_eq!(measured.points.len(), 19);
    assert_eq!(measured.marker, Some(Marker::Circle));
    // Every measured circle sits where its value maps to.
    let svg = read_svg(&s.path);
    let circles: Vec<(f64, f64)> = svg
        .shapes
        .iter()
        .filter(|m| m.tag == "circle" && m.fill == hex(LIMIT_COLOUR) && inside(dp, m.c, 9.0))
        .map(|m| m.c)
        .collect();
    assert_eq!(circles.len(), 19);
    // Pixel centres are whole numbers: allow a pixel and a half.
    let px_x = (dp.x_range.1 - dp.x_range.0) / f64::from(dp.pixel_x.1 - dp.pixel_x.0) * 1.5;
    let px_y = (dp.y_range.1 - dp.y_range.0) / f64::from(dp.pixel_y.0 - dp.pixel_y.1) * 1.5;
    for (r, c) in v.rows.iter().zip(&circles) {
        let (x, y) = dp.at_pixel(c.0, c.1);
        close(x, 100.0 * r.slip, px_x);
        close(y, r.dp_measured_kn, px_y);
    }
    let paper = format!("paper's prediction, RMSE {} kN", trackopt::table::sig(v.drawbar_pull_paper.unwrap().rmse, 3));
    assert_eq!(paper, "paper's prediction, RMSE 0.920 kN");
    assert!(s.legend.contains(&paper), "{:?}", s.legend);
    assert!(s.legend.iter().any(|l| l.starts_with("trackopt, RMSE 2.8")), "{:?}", s.legend);
    assert!(s.legend.iter().any(|l| l.starts_with("trackopt, RMSE 15") && l.ends_with("points")), "{:?}", s.legend);
    let (val, drawn, tol) = drawn_value(&s, "(b)", &s.panel("(b)").unwrap().series[2].name.clone(), 10.0);
    close(val, v.rows.iter().find(|r| r.slip == 0.10).unwrap().te_trackopt_pct, 1e-9);
    close(drawn, val, tol);
}

#[test]
fn tornado_of_plain_data() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.svg");
    let bar = |name: &str, low: Option<f64>, high: Option<f64>| TornadoBar {
        name: name.into(),
        low_label: format!("{name} low"),
        high_label: if high.is_some() { format!("{name} high") } else { format!("{name} high: refused (buried)") },
        low,
        high,
    };
    let bars = [
        bar("small", Some(9.9), Some(10.1)),
        bar("large", Some(7.0), Some(12.5)),
        bar("refused", Some(10.5), None),
        bar("none", Some(10.0), Some(10.0)),
    ];
    let s = tornado("A tornado", "metric, units", 10.0, &bars).unwrap().write(&path).unwrap().summary;
    check_figure(&s);
    let p = &s.panels[0];
    // Ranked: large (2.5), refused (0.5), small (0.1), none (0), largest on top (highest y).
    let low = p.series("lowered input (upper bar)").unwrap();
    let high = p.series("raised input (lower bar)").unwrap();
    assert_eq!(low.points.iter().map(|q| q.0).collect::<Vec<_>>(), vec![7.0, 10.5, 9.9, 10.0]);
    assert!(low.points.windows(2).all(|w| w[0].1 > w[1].1), "{:?}", low.points);
    assert_eq!(high.points.len(), 3, "the refused one has no bar");
    let svg = read_svg(&path);
    assert!(svg.texts.iter().any(|t| t == "refused high: refused (buried)"));
    // The category labels, top to bottom, are the ranking.
    let y: Vec<f64> = ["large", "refused", "small", "none"]
        .iter()
        .map(|n| svg.text_y.iter().find(|t| t.0 == *n).unwrap().1)
        .collect();
    assert!(y.windows(2).all(|w| w[0] < w[1]), "category labels top to bottom: {y:?}");
    assert!(s.notes.iter().any(|n| n.contains("1 perturbations the model refuses")));
    // Bad data is refused before anything is drawn.
    assert!(tornado("x", "y", f64::NAN, &bars).is_err());
    assert!(tornado("x", "y", 1.0, &[bar("nan", Some(f64::INFINITY), None)]).is_err());
}

#[test]
fn tornado_kind_is_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let s = draw(&table6(), Kind::Tornado, &none(), &dir);
    let p = &s.panels[0];
    let base = p.series.iter().find(|x| x.style == SeriesStyle::Reference).unwrap();
    close(base.points[0].0, 75.11, 0.005);
    let t = trackopt::sensitivity::tornado_of_problem(&table6()).unwrap();
    let (baseline, bars) = (100.0 * t.baseline, trackopt::plot::tornado::bars(&t, 100.0));
    assert_eq!(bars.len(), 14, "8 design fields and 6 terrain fields");
    let width = bars.iter().find(|b| b.name == "track width B").unwrap();
    close(width.low.unwrap(), eta(&Design { track_width_m: 0.27, ..Design::table6() }, 0.1), 1e-9);
    assert_eq!(width.low_label, "0.27 m");
    close(baseline, base.points[0].0, 1e-12);
    // Ranked by effect: the first row drawn on top is the largest.
    let low = p.series("lowered input (upper bar)").unwrap();
    let top = low.points.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    let biggest = bars.iter().max_by(|a, b| a.effect(baseline).total_cmp(&b.effect(baseline))).unwrap();
    close(top.0, biggest.low.unwrap(), 1e-12);
    // The drawn bar ends map back to the values.
    let svg = read_svg(&s.path);
    let colour = &low.colour;
    let rects: Vec<_> =
        svg.shapes.iter().filter(|m| m.tag == "rect" && m.fill == *colour && inside(p, m.c, 1.0)).collect();
    assert_eq!(rects.len(), 14);
    for Shape { c, half, .. } in rects {
        let end = if c.0 < f64::from(p.to_pixel(baseline, 0.0).0) { c.0 - half.0 } else { c.0 + half.0 };
        let (x, _) = p.at_pixel(end, c.1);
        assert!(low.points.iter().any(|q| (q.0 - x).abs() < 0.02), "bar end {x}");
    }
}

#[test]
fn the_solve_tornado_is_the_one_in_its_json() {
    // `solve --plots` draws the tornado of result.json's `sensitivity.tornado`, bar for bar.
    let p = problem("sepang-max-te.json");
    let sol = trackopt::solve(&p, &Default::default(), &trackopt::Quiet).unwrap();
    let json = serde_json::to_value(&sol).unwrap();
    let t: trackopt::sensitivity::Tornado = serde_json::from_value(json["sensitivity"]["tornado"].clone()).unwrap();
    assert_eq!(&t, sol.tornado().unwrap());
    assert_eq!(t.baseline, sol.objective());
    // The free variables and the six terrain fields, ranked by effect.
    let free = sol.spec().variables.len();
    assert_eq!(t.rows.len(), free + 6, "{:?}", t.rows.iter().map(|r| r.parameter).collect::<Vec<_>>());
    assert!(t.rows.windows(2).all(|w| w[0].effect >= w[1].effect));
    let dir = tempfile::tempdir().unwrap();
    trackopt::commands::plot::solve_plots(&sol, dir.path()).unwrap();
    let (drawing, ..) = trackopt::commands::plot::report_figures(&sol)
        .unwrap()
        .into_iter()
        .find(|(f, ..)| *f == "tornado.svg")
        .map(|(_, d, c)| (d, c))
        .unwrap();
    assert_eq!(drawing.svg, std::fs::read_to_string(dir.path().join("tornado.svg")).unwrap());
    let panel = &drawing.summary.panels[0];
    let base = panel.series.iter().find(|x| x.style == SeriesStyle::Reference).unwrap();
    close(base.points[0].0, 100.0 * t.baseline, 1e-12);
    for (series, end) in [("lowered input (upper bar)", true), ("raised input (lower bar)", false)] {
        let drawn: Vec<f64> = panel.series(series).unwrap().points.iter().map(|q| q.0).collect();
        let json: Vec<f64> =
            t.rows.iter().filter_map(|r| if end { r.low.output } else { r.high.output }).map(|v| 100.0 * v).collect();
        assert_eq!(drawn.len(), json.len(), "{series}");
        for v in json {
            assert!(drawn.iter().any(|d| (d - v).abs() < 1e-9), "{series}: {v} not drawn in {drawn:?}");
        }
    }
}

#[test]
fn the_figures_data_are_json() {
    // The curves a figure draws are computed in the analysis layers and serialise as JSON, the
    // numbers the figure draws.
    let p = table6();
    let slips = trackopt::sweep::slip_grid(0.05, 0.20, 0.05).unwrap();
    let overlay = trackopt::sweep::curves::Overlay::CgOffsets(vec![0.0, 0.3]);
    let curves = trackopt::sweep::curves::slip_curves(&p, &overlay, &slips).unwrap();
    let json = serde_json::to_value(&curves).unwrap();
    assert_eq!(json[1]["label"], "e = +0.3 m (CG behind the mid-point)");
    let drawn = json[1]["rows"][1]["tractive_efficiency"].as_f64().unwrap();
    close(100.0 * drawn, eta(&Design { cg_offset_m: 0.3, ..p.design }, 0.10), 1e-9);
    assert!(json[0]["peak"]["slip"].as_f64().unwrap() > 0.05);

    let scan = trackopt::sweep::size::size_scan(&p, &[]).unwrap();
    let json = serde_json::to_value(&scan).unwrap();
    assert_eq!(json["weights"], serde_json::json!([13.73, 17.65, 19.62, 21.58]));
    assert_eq!(json["paper_design"], true);
    assert_eq!(json["by_width"][0].as_array().unwrap().len(), json["widths"].as_array().unwrap().len());

    let wheels = trackopt::sweep::diameters::wheel_scans(&p);
    let json = serde_json::to_value(&wheels).unwrap();
    assert_eq!(json["idler_at_slips"].as_array().unwrap().len(), 4);
    // A refused diameter carries the model's message (Table 6 buries the sprocket below 0.29 m).
    let r = &wheels.sprocket.refused[0];
    assert_eq!(wheels.sprocket.refused.len(), 9);
    assert_eq!(json["sprocket"]["refused"][0]["diameter_m"], r.diameter_m);
    assert_eq!(json["sprocket"]["refused"][0]["error"], r.error.to_string());
    assert!(r.error.to_string().contains("sprocket"), "{}", r.error);

    let kubota = problem("kubota-rc20p.json");
    let v = trackopt::validate::validation(&kubota).unwrap();
    let curve = trackopt::validate::model_curve(&kubota, &v).unwrap();
    let first = &serde_json::to_value(&curve).unwrap()["rows"][0];
    let lo = v.rows.iter().map(|r| r.slip).fold(f64::INFINITY, f64::min);
    assert_eq!(first["slip"], lo);
    assert_eq!(first["drawbar_pull_kn"], v.rows.iter().find(|r| r.slip == lo).unwrap().dp_trackopt_kn);
}

#[test]
fn tradeoff_of_plain_data_and_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.svg");
    let m = TradeoffMarker { label: "a design, INFEASIBLE".into(), footprint_m2: 1.2, eta: 0.75, feasible: false };
    let s = tradeoff("T", "front (test)", &[(1.0, 0.7), (1.1, 0.72), (1.3, 0.74)], &[m], &["a note".into()])
        .unwrap()
        .write(&path)
        .unwrap()
        .summary;
    check_figure(&s);
    assert_eq!(s.panels[0].series("front (test)").unwrap().points, vec![(1.0, 70.0), (1.1, 72.0), (1.3, 74.0)]);
    assert_eq!(s.panels[0].series("a design, INFEASIBLE").unwrap().marker, Some(Marker::OpenDiamond));
    assert!(tradeoff("T", "f", &[(f64::NAN, 0.7)], &[], &[]).is_err());

    let s = draw(&table6(), Kind::Tradeoff, &none(), &dir);
    assert!(s.notes.iter().any(|n| n.starts_with("Grid search, not the optimiser")), "{:?}", s.notes);
    let t6 = s.panels[0].series.iter().find(|x| x.name.contains("Table 6")).unwrap();
    assert!(t6.name.contains("INFEASIBLE") && t6.name.contains("at the rear"), "{}", t6.name);
    assert_eq!(t6.marker, Some(Marker::OpenDiamond));
    let front = trackopt::opt::front::grid_front(&table6()).unwrap();
    assert!(front.points.windows(2).all(|w| w[1].1 >= w[0].1), "the front never falls");
    assert!(front.points[0].0 >= 19.62 / 17.0 - 0.02, "σ ≤ 17 kPa needs 2BL ≥ W/17");
    for (pt, d) in front.points.iter().zip(&front.designs) {
        let perf = evaluate(d, &design_terrain(), &Operating { slip: 0.1 }, Variant::Default).unwrap();
        assert!(perf.max_sinkage_m <= 0.1 + 1e-12 && perf.ground_pressure_kpa <= 17.0 + 1e-12);
        assert!(perf.footprint_m2 <= pt.0 + 1e-9);
        close(perf.tractive_efficiency, pt.1, 1e-12);
    }
}

// ---- rendering ----

#[test]
fn every_committed_figure_renders_to_png() {
    // No fonts: the text has no glyphs, but every figure must parse and draw.
    let options = resvg::usvg::Options::default();
    for spec in FIGURE_SET {
        let path = root().join("results/figures").join(spec.file);
        let text = std::fs::read_to_string(&path).unwrap();
        let tree = resvg::usvg::Tree::from_str(&text, &options).unwrap();
        let size = tree.size().to_int_size();
        let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
        resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
        let png = pixmap.encode_png().unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{}: not a PNG", spec.file);
        let ink = pixmap
            .pixels()
            .iter()
            .filter(|p| p.alpha() > 0 && (p.red() < 200 || p.green() < 200 || p.blue() < 200))
            .count();
        let total = (size.width() * size.height()) as usize;
        assert!(ink * 300 > total, "{}: only {ink} of {total} pixels drawn", spec.file);
    }
}

#[test]
fn committed_figures_are_current() {
    let dir = tempfile::tempdir().unwrap();
    let (text, summaries) = figures(&root(), dir.path()).unwrap();
    assert_eq!(summaries.len(), FIGURE_SET.len());
    let kinds: Vec<Kind> = summaries
        .iter()
        .map(|s| match s.kind.as_str() {
            "slip" => Kind::Slip,
            "design" => Kind::Design,
            "idler" => Kind::Idler,
            "validation" => Kind::Validation,
            "tornado" => Kind::Tornado,
            "reliability" => Kind::Reliability,
            "coverage" => Kind::Coverage,
            _ => Kind::Tradeoff,
        })
        .collect();
    for k in Kind::ALL {
        assert!(kinds.contains(&k), "the set draws every kind: {k:?} missing");
    }
    let readme = std::fs::read_to_string(root().join("results/README.md")).unwrap();
    for (spec, s) in FIGURE_SET.iter().zip(&summaries) {
        check_figure(s);
        assert!(text.contains(spec.file));
        let fresh = std::fs::read(dir.path().join(spec.file)).unwrap();
        let committed = std::fs::read(root().join("results/figures").join(spec.file)).unwrap_or_default();
        assert!(
            fresh == committed,
            "results/figures/{} is stale: regenerate with `cargo run --release -- figures`",
            spec.file
        );
        assert!(readme.contains(&format!("figures/{}", spec.file)), "results/README.md does not link {}", spec.file);
    }
}

// ---- atomic writes ----

#[test]
fn failed_plots_leave_files_alone() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("slip.svg");
    std::fs::write(&path, "old").unwrap();
    let bad = PlotOptions { cg_offsets: Some(vec![0.5]), ..none() };
    let e = plot(&table6(), Kind::Slip, &bad).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("design.cg_offset_m"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    let missing = dir.path().join("no/such/dir/slip.svg");
    let e = plot(&table6(), Kind::Slip, &none()).unwrap().write(&missing).unwrap_err();
    assert_eq!(e.exit_code(), 1);
    assert!(std::fs::read_dir(dir.path()).unwrap().count() == 1, "no stray temporary file");
    // A good plot replaces the file whole.
    plot(&table6(), Kind::Slip, &none()).unwrap().write(&path).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("<svg"));
    assert!(!dir.path().join("slip.svg.tmp").exists());
}

// ---- the command line ----

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
}

fn run(args: &[&str], cwd: &Path) -> Output {
    bin().args(args).current_dir(cwd).output().unwrap()
}

fn p(name: &str) -> String {
    root().join("problems").join(name).to_string_lossy().into_owned()
}

#[track_caller]
fn bad(args: &[&str], needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let o = run(args, dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "`{needle}` not in {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "{args:?} wrote a file");
}

#[test]
fn cli_plot_writes_where_it_says() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(&["plot", "design", &p("sepang-table6.json")], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("wrote design.svg (design: 6 panels, "), "{:?}", o.stdout);
    assert!(dir.path().join("design.svg").exists());
    let out = dir.path().join("x.svg");
    let o = run(
        &["plot", "slip", &p("sepang-table6.json"), "--out", out.to_str().unwrap(), "--cg-offsets", "-0.1,0,0.2"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with(&format!("wrote {}", out.display())));
    assert!(std::fs::read_to_string(&out).unwrap().contains("e = −0.1 m (CG ahead of the mid-point)"));
}

#[test]
fn cli_plot_refuses_bad_input() {
    let t6 = p("sepang-table6.json");
    bad(&["plot", "slip", &t6, "--cg-offsets", "0.5"], "design.cg_offset_m");
    bad(&["plot", "slip", &t6, "--cg-offsets", "nan"], "design.cg_offset_m");
    bad(&["plot", "slip", &t6, "--weights", "0"], "design.weight_kn");
    bad(&["plot", "design", &t6, "--weights", "-3"], "design.weight_kn");
    bad(&["plot", "slip", &t6, "--weights", "abc"], "--weights");
    bad(&["plot", "idler", &t6, "--weights", "10"], "--weights applies to `slip` and `design` only");
    bad(&["plot", "design", &t6, "--cg-offsets", "0"], "--cg-offsets applies to `slip` only");
    bad(&["plot", "slip", &t6, "--cg-offsets", "0", "--weights", "10"], "not both");
    bad(&["plot", "slip", &t6, "--cg-offsets", "0,0.01,0.02,0.03,0.04,0.05,0.06,0.07"], "at most 7");
    bad(&["plot", "validation", &t6], "validation");
    bad(&["plot", "pie", &t6], "pie");
    bad(&["plot", "slip", "no-such-file.json"], "no-such-file.json");
    let dir = tempfile::tempdir().unwrap();
    let o = run(&["plot", "slip", &t6, "--out", "/nonexistent-dir/x.svg"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write /nonexistent-dir/x.svg"));
}

#[test]
fn cli_sweep_and_validate_plots() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    let t6 = p("sepang-table6.json");
    let plain = run(&["sweep", &t6, "--format", "csv", "--to", "0.3"], dir.path());
    let with = run(&["sweep", &t6, "--format", "csv", "--to", "0.3", "--plots", figs.to_str().unwrap()], dir.path());
    assert_eq!(with.status.code(), Some(0), "{}", String::from_utf8_lossy(&with.stderr));
    assert_eq!(plain.stdout, with.stdout, "--plots leaves stdout alone");
    assert!(String::from_utf8_lossy(&with.stderr).contains("slip.svg"));
    let svg = read_svg(&figs.join("slip.svg"));
    assert!(svg.texts.iter().any(|t| t == "slip i, %"));
    let o = run(&["validate", &p("kubota-rc20p.json"), "--plots", figs.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(figs.join("validation.svg").exists());
    let o = run(&["sweep", &t6, "--from", "0.2", "--to", "0.1", "--plots", figs.to_str().unwrap()], dir.path());
    assert_eq!(o.status.code(), Some(2));
}
