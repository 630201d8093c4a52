//! The HTML reports printed and on a phone (issue 35, "Reports that print and fit a phone"), in
//! headless Chromium: the printout (`--print-to-pdf`, read back with poppler's `pdftotext`) keeps
//! every column of every table (a wide one as one record per row), prints the provenance line and
//! leaves no heading alone at the foot of a page; in a 390 px window no part of a page, every detail
//! section opened, reaches past the window's right edge (no sideways scroll, no table scrolling in its
//! own box), and the figures scale to the width.
//!
//! pdftotext is found as `$TRACKOPT_PDFTOTEXT`, else `pdftotext` on the PATH (Debian's
//! `poppler-utils`; scripts/test installs it). Without it these tests fail and say so.

use std::path::{Path, PathBuf};
use std::process::Command;

use scraper::Html;

use crate::html::{browser, pages, read, sel, text};

fn pdftotext() -> PathBuf {
    if let Some(p) = std::env::var_os("TRACKOPT_PDFTOTEXT") {
        return PathBuf::from(p);
    }
    std::env::var_os("PATH")
        .into_iter()
        .flat_map(|paths| std::env::split_paths(&paths).collect::<Vec<_>>())
        .map(|d| d.join("pdftotext"))
        .find(|p| p.is_file())
        .unwrap_or_else(|| {
            panic!(
                "no pdftotext: install Debian's `poppler-utils` (apt-get install poppler-utils; scripts/test does) \
                 or set TRACKOPT_PDFTOTEXT"
            )
        })
}

/// The pages of Chromium's printout of `page` (Letter, no header or footer of its own), as the
/// text pdftotext reads from each.
fn printed_text(page: &Path) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let pdf = dir.path().join("page.pdf");
    let o =
        browser(dir.path(), page, &["--no-pdf-header-footer".to_string(), format!("--print-to-pdf={}", pdf.display())]);
    assert!(o.status.success(), "chromium --print-to-pdf {}: {}", page.display(), String::from_utf8_lossy(&o.stderr));
    let o = Command::new(pdftotext()).arg("-enc").arg("UTF-8").arg(&pdf).arg("-").output().expect("pdftotext runs");
    assert!(o.status.success(), "pdftotext: {}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut pages: Vec<String> = text.split('\u{c}').map(String::from).collect();
    if pages.last().is_some_and(|p| p.trim().is_empty()) {
        pages.pop();
    }
    pages
}

/// Text without any whitespace: pdftotext breaks lines where the page does.
fn squeezed(s: &str) -> String {
    s.chars().filter(|c| !c.is_whitespace()).collect()
}

/// What the printout of each table of a page must show: the headers of its columns that have a
/// cell with text; for a table printed as records (`records-print`), whose first cell titles each
/// record as the terminal's records do, the first column's cells in place of its header.
fn table_words(doc: &Html) -> Vec<Vec<String>> {
    doc.select(&sel("div.table"))
        .map(|t| {
            let records = t.value().classes().any(|c| c == "records-print");
            let headers: Vec<String> = t.select(&sel("thead th")).map(text).collect();
            let rows: Vec<Vec<String>> =
                t.select(&sel("tbody tr")).map(|r| r.select(&sel("td")).map(text).collect()).collect();
            let mut words: Vec<String> = headers
                .iter()
                .enumerate()
                .filter(|(k, _)| !(records && *k == 0))
                .filter(|(k, _)| rows.iter().any(|r| r.get(*k).is_some_and(|c| !c.is_empty())))
                .map(|(_, h)| h.clone())
                .collect();
            if records {
                words.extend(rows.iter().filter_map(|r| r.first().cloned()));
            }
            words
        })
        .collect()
}

/// The printout's checks on one page's source `html` and its printed `pages`.
fn check_printout(what: &str, html: &str, pages: &[String]) {
    let doc = Html::parse_document(html);
    let all = squeezed(&pages.concat());
    // Every column of every table, however wide.
    for words in table_words(&doc) {
        for w in &words {
            assert!(all.contains(&squeezed(w)), "{what}: {w:?} of a table ({words:?}) is not printed");
        }
    }
    // The provenance line.
    let provenance =
        doc.select(&sel("footer p.provenance")).next().map(text).unwrap_or_else(|| panic!("{what}: a provenance line"));
    assert!(provenance.starts_with(&format!("Made by trackopt {}", env!("CARGO_PKG_VERSION"))), "{what}: {provenance}");
    assert!(all.contains(&squeezed(&provenance)), "{what}: the provenance {provenance:?} is not printed");
    // No heading (or detail section's title) as the last thing on a page, its section on the next.
    let headings: Vec<String> =
        doc.select(&sel("h1, h2, h3, h4, h5, summary")).map(text).filter(|h| !h.is_empty()).collect();
    for (k, page) in pages.iter().enumerate().take(pages.len().saturating_sub(1)) {
        let lines: Vec<&str> = page.lines().filter(|l| !l.trim().is_empty()).collect();
        let tail = squeezed(&lines[lines.len().saturating_sub(3)..].concat());
        for h in &headings {
            assert!(!tail.ends_with(&squeezed(h)), "{what}: the heading {h:?} is alone at the foot of page {}", k + 1);
        }
    }
}

#[test]
fn the_printout_check_catches_a_lost_column_a_lone_heading_and_no_provenance() {
    // Negative control, printed as the reports are: a table wider than the page, a heading whose
    // section cannot follow it on its page, and a footer the print style hides.
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("bad.html");
    let cols: String = (0..14).map(|k| format!("<th>column number {k} of a very wide table</th>")).collect();
    let cells: String = (0..14).map(|k| format!("<td>{k}</td>")).collect();
    std::fs::write(
        &page,
        format!(
            "<!DOCTYPE html><html><head><title>x</title><style>table {{ white-space: nowrap }} \
             footer {{ display: none }}</style></head><body><h2>Lead</h2><div style=\"height: 8.5in\"></div>\
             <h2>Alone at the foot</h2><div style=\"height: 9in; break-inside: avoid\">y</div>\
             <table><thead><tr>{cols}</tr></thead><tbody><tr>{cells}</tr></tbody></table>\
             <footer><p class=\"provenance\">Made by trackopt {} · seed 1.</p></footer></body></html>",
            env!("CARGO_PKG_VERSION")
        ),
    )
    .unwrap();
    let pages = printed_text(&page);
    let printed = squeezed(&pages.concat());
    assert!(!printed.contains(&squeezed("column number 13 of a very wide table")), "a column off the edge is lost");
    assert!(!printed.contains("Madebytrackopt"), "the hidden footer is not printed");
    let lone = pages.iter().any(|p| p.lines().rfind(|l| !l.trim().is_empty()) == Some("Alone at the foot"));
    assert!(lone, "the heading is alone at the foot of a page: {pages:?}");
    let check = std::panic::catch_unwind(|| check_printout("control", &read(&page), &pages));
    assert!(check.is_err(), "the printout check fails on the control");
}

#[test]
fn every_printed_report_keeps_every_column_its_provenance_and_no_lone_heading() {
    for (what, path) in &pages().files {
        let pages = printed_text(path);
        assert!(pages.len() > 1, "{what}: {} printed pages", pages.len());
        check_printout(what, &read(path), &pages);
    }
    // The solve report's provenance names the problem file and the seed.
    let solve = read(&pages().files[0].1);
    let doc = Html::parse_document(&solve);
    let provenance = doc.select(&sel("footer p.provenance")).next().map(text).unwrap();
    assert!(
        provenance.contains("problem file sepang-buildable.json") && provenance.contains("solver seed 1"),
        "{provenance}"
    );
    // Its "Local sensitivity" table has 12 columns: as records in print.
    let local = doc
        .select(&sel("div.table"))
        .find(|t| t.select(&sel("thead th")).count() == 12)
        .expect("the 12-column local sensitivity table");
    assert!(local.value().classes().any(|c| c == "records-print"), "{:?}", local.value());
}

/// What a 390 px wide frame makes of `page`, every `<details>` opened: the frame's width and the
/// elements (not inside `<pre>`, which scrolls its code) whose box reaches past its right edge, or a
/// `.table` box that scrolls sideways. Headless Chromium keeps its window at least 500 px wide, so
/// the page is loaded in a 390 px `<iframe>` of a probe page, whose script measures it
/// (`--allow-file-access-from-files` lets a file page read a file frame; the report runs no script).
fn phone_overflow(page: &Path) -> (f64, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let probe = dir.path().join("probe.html");
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let script = r#"<script>
window.addEventListener('load', () => {
  const f = document.getElementById('phone'), win = f.contentWindow, doc = win.document, out = [];
  for (const d of doc.querySelectorAll('details')) d.open = true;
  const w = win.innerWidth;
  if (doc.documentElement.scrollWidth > w) out.push('document scrollWidth ' + doc.documentElement.scrollWidth);
  for (const e of doc.querySelectorAll('main *')) {
    if (e.closest('pre') || e.closest('thead')) continue;
    const r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > w + 0.5) out.push(e.tagName + '.' + (typeof e.className === 'string' ? e.className : '') + ' right ' + r.right + ': ' + (e.textContent || '').slice(0, 60));
    if (e.classList.contains('table') && e.scrollWidth > e.clientWidth + 1) out.push('table box scrolls: ' + e.scrollWidth + ' > ' + e.clientWidth + ': ' + e.textContent.slice(0, 60));
  }
  const p = document.createElement('pre'); p.id = 'phone-probe';
  p.textContent = JSON.stringify({ width: w, overflow: out.slice(0, 20) });
  document.body.appendChild(p);
});
</script>"#;
    std::fs::write(
        &probe,
        format!(
            "<!DOCTYPE html><html><head><title>probe</title></head><body style=\"margin: 0\">\
             <iframe id=\"phone\" src=\"{url}\" style=\"width: 390px; height: 900px; border: 0\"></iframe>{script}</body></html>"
        ),
    )
    .unwrap();
    let o = browser(
        dir.path(),
        &probe,
        &["--allow-file-access-from-files".to_string(), "--window-size=500,900".to_string(), "--dump-dom".to_string()],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dom = Html::parse_document(&String::from_utf8(o.stdout).unwrap());
    let probe =
        dom.select(&sel("pre#phone-probe")).next().map(|e| e.text().collect::<String>()).expect("the probe ran");
    let v: serde_json::Value = serde_json::from_str(&probe).unwrap_or_else(|e| panic!("{e}: {probe}"));
    let overflow = v["overflow"].as_array().unwrap().iter().map(|s| s.as_str().unwrap().to_string()).collect();
    (v["width"].as_f64().unwrap(), overflow)
}

#[test]
fn the_phone_check_catches_a_wide_table() {
    // Negative control: a table wider than the window, in a box that scrolls sideways.
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("wide.html");
    std::fs::write(
        &page,
        "<!DOCTYPE html><html><head><title>x</title><meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">\
         <style>.table { overflow-x: auto }</style></head><body><main><div class=\"table\"><table><tr><td><div style=\"width: 800px\">\
         a cell far too wide for any phone held upright in one hand</div></td></tr></table></div></main></body></html>",
    )
    .unwrap();
    let (width, overflow) = phone_overflow(&page);
    assert_eq!(width, 390.0);
    assert!(overflow.iter().any(|o| o.starts_with("table box scrolls")), "{overflow:?}");
}

#[test]
fn every_report_fits_a_390_px_window_with_its_figures_scaled() {
    for (what, path) in &pages().files {
        let (width, overflow) = phone_overflow(path);
        assert_eq!(width, 390.0, "{what}: the window's width");
        assert!(overflow.is_empty(), "{what}: past the right edge of a 390 px window: {overflow:#?}");
    }
    // The figures scale: each inline SVG has a viewBox (so that `max-width: 100%; height: auto`
    // keeps its proportions).
    for (what, path) in &pages().files {
        let doc = Html::parse_document(&read(path));
        for svg in doc.select(&sel("figure > svg")) {
            assert!(svg.value().attr("viewBox").is_some(), "{what}: an SVG without a viewBox");
        }
    }
}
