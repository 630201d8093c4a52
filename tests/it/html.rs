//! The HTML reports as a user gets them (issue 20): every HTML file the commands write parses as
//! HTML5 without an error and loads nothing from the network; and in a real browser (headless
//! Chromium, Debian's `chromium`; `scripts/test` installs it) each page logs no console message, its
//! DOM holds the headline and the Table 6 values, and its screenshot is not blank.
//!
//! The browser is found as `$TRACKOPT_CHROMIUM`, else `chromium` on the PATH. Without one the
//! browser tests fail and say how to install it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use scraper::{Html, Selector};

pub(crate) fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
}

fn run(dir: &Path, args: &[&str]) -> Output {
    let o = bin().current_dir(dir).args(args).output().unwrap();
    assert!(o.status.success(), "trackopt {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The HTML pages of one run of each command that writes one, made once in a temporary folder.
pub(crate) struct Pages {
    _dir: tempfile::TempDir,
    /// (what, path) of every HTML file written.
    pub(crate) files: Vec<(&'static str, PathBuf)>,
}

pub(crate) fn pages() -> &'static Pages {
    static PAGES: OnceLock<Pages> = OnceLock::new();
    PAGES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let p = |name: &str| repo(&format!("problems/{name}.json")).to_string_lossy().into_owned();
        run(d, &["solve", &p("sepang-buildable"), "--quiet", "--out", "buildable"]);
        run(d, &["solve", &p("sepang-robust"), "--quiet", "--out", "robust"]);
        run(d, &["sensitivity", &p("sepang-buildable"), "--quiet", "--out", "buildable"]);
        run(d, &["calibrate", &p("kubota-rc20p-calibrate"), "--quiet", "--out", "calibrate"]);
        run(d, &["reproduce", "--root", env!("CARGO_MANIFEST_DIR"), "--html", "reproduction.html"]);
        let files = vec![
            ("solve", d.join("buildable/report.html")),
            ("solve (reliability)", d.join("robust/report.html")),
            ("sensitivity", d.join("buildable/sensitivity.html")),
            ("calibrate", d.join("calibrate/report.html")),
            ("reproduce", d.join("reproduction.html")),
        ];
        Pages { _dir: dir, files }
    })
}

pub(crate) fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

pub(crate) fn sel(s: &str) -> Selector {
    Selector::parse(s).unwrap()
}

/// The text of an element, whitespace collapsed.
pub(crate) fn text(e: scraper::ElementRef<'_>) -> String {
    e.text().collect::<String>().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Every problem, result and resource reference of a page is local: no attribute names another
/// origin, no script runs, no style sheet or font is fetched.
fn check_self_contained(what: &str, doc: &Html) {
    for e in doc.select(&sel("*")) {
        for (name, value) in e.value().attrs() {
            if matches!(name, "src" | "href" | "srcset" | "action" | "xlink:href" | "poster" | "data") {
                assert!(
                    value.starts_with('#') || value.starts_with("data:"),
                    "{what}: <{} {name}={value:?}>",
                    e.value().name()
                );
            }
        }
    }
    for s in doc.select(&sel("script")) {
        assert_eq!(s.value().attr("type"), Some("application/json"), "{what}: only data scripts");
        assert!(s.value().attr("src").is_none(), "{what}");
    }
    assert_eq!(doc.select(&sel("link")).count(), 0, "{what}: no linked resource");
    let css: String = doc.select(&sel("style")).map(|s| s.text().collect::<String>()).collect();
    assert!(!css.contains("url(") && !css.contains("@import"), "{what}: the style sheet fetches nothing");
    assert!(css.contains("@media print"), "{what}: a print style sheet");
    assert!(css.contains("max-width"), "{what}: a narrow-window rule");
    let csp = doc
        .select(&sel(r#"meta[http-equiv="Content-Security-Policy"]"#))
        .next()
        .and_then(|m| m.value().attr("content"))
        .unwrap_or_else(|| panic!("{what}: a content security policy"));
    assert!(csp.contains("default-src 'none'"), "{what}: {csp}");
}

#[test]
fn every_html_report_parses_as_html5_and_is_self_contained() {
    for (what, path) in &pages().files {
        let src = read(path);
        let doc = Html::parse_document(&src);
        assert!(doc.errors.is_empty(), "{what}: HTML5 parse errors {:?}", doc.errors);
        check_self_contained(what, &doc);
        let h1: Vec<String> = doc.select(&sel("h1")).map(text).collect();
        assert_eq!(h1.len(), 1, "{what}: one title");
        assert!(h1[0].starts_with("trackopt") || h1[0].starts_with("Reproduction"), "{what}: {h1:?}");
        assert!(doc.select(&sel("footer")).next().is_some_and(|f| text(f).contains(env!("CARGO_PKG_VERSION"))));
        // Every table sits in a box that scrolls sideways on a narrow window (`.table`).
        for t in doc.select(&sel("table")) {
            let parent =
                t.parent().and_then(scraper::ElementRef::wrap).map(|p| p.value().classes().any(|c| c == "table"));
            assert_eq!(parent, Some(true), "{what}: a table outside its scrolling box");
        }
        // Every figure is inline SVG.
        for f in doc.select(&sel("figure")) {
            assert_eq!(f.select(&sel("svg")).count(), 1, "{what}: a figure without its SVG");
        }
    }
}

#[test]
fn the_solve_report_embeds_problem_and_result_and_reruns() {
    let pages = pages();
    let report = &pages.files[0].1;
    let doc = Html::parse_document(&read(report));
    let data = |id: &str| -> serde_json::Value {
        let s = doc.select(&sel(&format!("script#{id}"))).next().unwrap_or_else(|| panic!("no {id}"));
        serde_json::from_str(&s.text().collect::<String>()).unwrap()
    };
    let result = data("trackopt-result");
    let committed: serde_json::Value =
        serde_json::from_str(&read(&report.parent().unwrap().join("result.json"))).unwrap();
    assert_eq!(result["design"], committed["design"]);
    assert_eq!(data("trackopt-problem")["name"], "sepang-buildable");
    // The figures of the issue: track size, slip curves, tornado; for a reliability problem its curve.
    let captions = |d: &Html| d.select(&sel("figure figcaption")).map(text).collect::<Vec<_>>().join(" | ");
    let c = captions(&doc);
    for f in ["Track size", "Slip curves", "One at a time"] {
        assert!(c.contains(f), "{c}");
    }
    let robust = Html::parse_document(&read(&pages.files[1].1));
    assert!(captions(&robust).contains("Price of reliability: sepang-robust"), "{}", captions(&robust));
    assert!(!c.contains("Price of reliability"), "no reliability figure for a deterministic problem: {c}");
    // A report is a problem: re-running it gives the same optimum.
    let dir = report.parent().unwrap();
    let o = run(dir, &["solve", "report.html", "--quiet", "--format", "json"]);
    let again: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(again["design"], committed["design"]);
    assert_eq!(again["objective"]["value"], committed["objective"]["value"]);
}

#[test]
fn strings_from_the_problem_file_are_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let mut p: serde_json::Value = serde_json::from_str(&read(&repo("problems/sepang-max-te.json"))).unwrap();
    let evil = "x</script><script>alert(1)</script><b>bold</b> & \"q\"";
    p["name"] = evil.into();
    let file = dir.path().join("evil.json");
    std::fs::write(&file, p.to_string()).unwrap();
    run(dir.path(), &["solve", "evil.json", "--quiet", "--out", "o"]);
    let src = read(&dir.path().join("o/report.html"));
    let doc = Html::parse_document(&src);
    assert!(doc.errors.is_empty(), "{:?}", doc.errors);
    check_self_contained("escaped", &doc);
    assert_eq!(doc.select(&sel("b")).count(), 0, "markup from the problem file is text");
    assert_eq!(doc.select(&sel("script")).count(), 2);
    assert!(text(doc.select(&sel("h1")).next().unwrap()).contains(evil));
    let embedded = doc.select(&sel("script#trackopt-problem")).next().unwrap().text().collect::<String>();
    let v: serde_json::Value = serde_json::from_str(&embedded).unwrap();
    assert_eq!(v["name"], evil);
}

// ---- in a real browser ----

pub(crate) fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("TRACKOPT_CHROMIUM") {
        return PathBuf::from(p);
    }
    let found = std::env::var_os("PATH")
        .into_iter()
        .flat_map(|paths| std::env::split_paths(&paths).collect::<Vec<_>>())
        .map(|d| d.join("chromium"))
        .find(|p| p.is_file());
    found.unwrap_or_else(|| {
        panic!(
            "no headless browser: install Debian's `chromium` (apt-get install chromium; scripts/test does) or set \
             TRACKOPT_CHROMIUM to a Chromium binary"
        )
    })
}

/// What the browser made of a page: its DOM after loading, its console messages, and its
/// screenshot at a window size.
struct Rendered {
    dom: String,
    console: Vec<String>,
}

pub(crate) fn browser(profile: &Path, page: &Path, extra: &[String]) -> Output {
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .expect("chromium runs")
}

fn render(page: &Path) -> Rendered {
    let profile = tempfile::tempdir().unwrap();
    let o = browser(profile.path(), page, &["--dump-dom".to_string()]);
    assert!(o.status.success(), "chromium failed on {}: {}", page.display(), String::from_utf8_lossy(&o.stderr));
    let console =
        String::from_utf8_lossy(&o.stderr).lines().filter(|l| l.contains(":CONSOLE")).map(String::from).collect();
    Rendered { dom: String::from_utf8(o.stdout).unwrap(), console }
}

/// The screenshot at `width` × `height` as RGBA pixels.
pub(crate) fn screenshot(page: &Path, width: u32, height: u32) -> resvg::tiny_skia::Pixmap {
    let profile = tempfile::tempdir().unwrap();
    let shot = profile.path().join("shot.png");
    let o = browser(
        profile.path(),
        page,
        &[format!("--screenshot={}", shot.display()), format!("--window-size={width},{height}")],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = resvg::tiny_skia::Pixmap::load_png(&shot).expect("a PNG screenshot");
    assert_eq!((png.width(), png.height()), (width, height));
    png
}

/// The share of pixels that are not white, and of those that are the report's red (a broken limit).
pub(crate) fn ink(p: &resvg::tiny_skia::Pixmap) -> (f64, usize) {
    let px = p.pixels();
    let inked = px.iter().filter(|c| c.red() < 240 || c.green() < 240 || c.blue() < 240).count();
    let red = px.iter().filter(|c| c.red() > 150 && c.green() < 60 && c.blue() < 80).count();
    (inked as f64 / px.len() as f64, red)
}

#[test]
fn the_browser_check_catches_a_console_error_and_a_blank_page() {
    // Negative controls: the checks below can fail.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.html");
    std::fs::write(&bad, "<!DOCTYPE html><html><head><title>x</title></head><body><p>x</p><script>console.error('boom')</script></body></html>").unwrap();
    let r = render(&bad);
    assert!(r.console.iter().any(|l| l.contains("boom")), "console messages are seen: {:?}", r.console);
    let blank = dir.path().join("blank.html");
    std::fs::write(&blank, "<!DOCTYPE html><html><head><title>x</title></head><body></body></html>").unwrap();
    assert!(ink(&screenshot(&blank, 400, 300)).0 < 0.001, "a blank page has no ink");
}

#[test]
fn every_html_report_renders_in_chromium_without_a_console_message() {
    for (what, path) in &pages().files {
        let r = render(path);
        assert!(r.console.is_empty(), "{what}: console messages {:?}", r.console);
        let dom = Html::parse_document(&r.dom);
        assert_eq!(dom.select(&sel("h1")).count(), 1, "{what}: the page rendered");
        let (share, _) = ink(&screenshot(path, 1100, 1600));
        assert!(share > 0.02, "{what}: screenshot nearly blank ({share})");
        // A phone-width window: still drawn (wide tables scroll inside their own box).
        let (share, _) = ink(&screenshot(path, 390, 1200));
        assert!(share > 0.02, "{what}: phone-width screenshot nearly blank ({share})");
    }
}

#[test]
fn the_rendered_solve_report_shows_the_headline_and_table_6() {
    let pages = pages();
    let report = &pages.files[0].1;
    let result: serde_json::Value = serde_json::from_str(&read(&report.parent().unwrap().join("result.json"))).unwrap();
    let r = render(report);
    let dom = Html::parse_document(&r.dom);
    let body = text(dom.select(&sel("main")).next().expect("a main element"));
    let eta = result["objective"]["value"].as_f64().unwrap();
    assert!(body.contains(&format!("η {eta:.4}")), "the headline η {eta:.4}");
    // sepang-buildable skips 10 branches on the heuristic relaxation bound: not a proof.
    assert!(body.contains("Status: heuristic optimal"), "the status line");
    // The Table 6 rows: the optimum beside the given design, read back from the DOM.
    let given: serde_json::Value = serde_json::from_str(&read(&repo("problems/sepang-buildable.json"))).unwrap();
    let rows: Vec<Vec<String>> = dom
        .select(&sel("table tr"))
        .map(|tr| tr.select(&sel("td")).map(text).collect::<Vec<_>>())
        .filter(|r: &Vec<String>| !r.is_empty())
        .collect();
    for (label, field) in [
        ("Track width", "track_width_m"),
        ("Track ground contact length", "contact_length_m"),
        ("Road-wheel diameter", "road_wheel_diameter_m"),
        ("Number of road wheels (each side)", "road_wheels"),
        ("Sprocket teeth", "sprocket_teeth"),
    ] {
        let row = rows.iter().find(|r| r[0] == label).unwrap_or_else(|| panic!("no row {label}"));
        // parameter, symbol, optimum, rounded (sepang-buildable rounds its lengths to 5 mm), given, unit.
        let (opt, rounded, giv) = (&row[2], &row[3], &row[4]);
        let r = result["rounded"]["design"][field].as_f64().unwrap();
        assert!((rounded.parse::<f64>().unwrap() - r).abs() <= 5e-4 * r.abs().max(1.0), "{label}: {rounded} vs {r}");
        let want = result["design"][field].as_f64().unwrap();
        let got: f64 = opt.parse().unwrap_or_else(|_| panic!("{label}: {opt}"));
        assert!((got - want).abs() <= 5e-4 * want.abs().max(1.0), "{label}: {got} vs {want}");
        match given["design"][field].as_f64() {
            Some(g) => {
                assert!((giv.parse::<f64>().unwrap() - g).abs() <= 5e-4 * g.abs().max(1.0), "{label}: {giv} vs {g}")
            }
            None => assert_eq!(giv, "–", "{label}"),
        }
    }
    // The given design's broken limits are marked, and drawn in the report's red.
    let broken: Vec<String> = dom.select(&sel("td.broken")).map(text).collect();
    assert!(broken.iter().any(|b| b.starts_with("0.1405")), "{broken:?}");
    let (_, red) = ink(&screenshot(report, 1100, 2400));
    assert!(red > 50, "the broken-limit marks are red on the page ({red} red pixels)");
    // The details are closed sections.
    let details: Vec<String> = dom.select(&sel("details > summary")).map(text).collect();
    assert!(details.iter().any(|d| d == "Integer branches") && details.iter().any(|d| d == "Solver"), "{details:?}");
    assert!(dom.select(&sel("details[open]")).next().is_none());
}

/// Pages of a PDF that Chromium prints of `page`.
fn printed_pages(page: &Path) -> usize {
    let profile = tempfile::tempdir().unwrap();
    let pdf = profile.path().join("page.pdf");
    let o = browser(
        profile.path(),
        page,
        &["--no-pdf-header-footer".to_string(), format!("--print-to-pdf={}", pdf.display())],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&pdf).unwrap();
    let needle = b"/Type /Page";
    (0..bytes.len().saturating_sub(needle.len()))
        .filter(|&k| &bytes[k..k + needle.len()] == needle && bytes.get(k + needle.len()) != Some(&b's'))
        .count()
}

#[test]
fn a_printed_report_holds_its_closed_details() {
    // The print style sheet opens every <details>: the printout of the page as written has as many
    // pages as that of the same page with every section opened by hand.
    let report = &pages().files[0].1;
    let dir = tempfile::tempdir().unwrap();
    let open = dir.path().join("open.html");
    let src = read(report);
    assert!(src.contains("<details>"));
    std::fs::write(&open, src.replace("<details>", "<details open>")).unwrap();
    let (closed, opened) = (printed_pages(report), printed_pages(&open));
    assert!(opened > 1, "{opened}");
    assert_eq!(closed, opened, "printing leaves the closed sections out");
}
