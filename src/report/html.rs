//! Writing a [`Doc`] as one self-contained HTML page (maud templates: every string is escaped).
//!
//! The page loads nothing: the style sheet is inline (with a print style and a narrow-screen
//! layout), figures are inline SVG, and a Content-Security-Policy forbids any other source, so a
//! browser refuses (and reports) anything that would reach the network. Detail sections are
//! closed `<details>`. The exact problem and the result can be embedded as JSON
//! (`<script type="application/json" id="trackopt-problem">` and `id="trackopt-result"`), so that
//! `trackopt solve report.html` re-runs the report ([`crate::problem::Problem::from_path`] reads
//! the embedded problem).

use maud::{html, Markup, PreEscaped, DOCTYPE};

use super::doc::{Align, Block, Cell, Doc, Figure, Inline, Item, Span, Table, BROKEN_MARK};

/// The id of the embedded problem's `<script>` element.
pub const PROBLEM_ID: &str = "trackopt-problem";
/// The id of the embedded result's `<script>` element.
pub const RESULT_ID: &str = "trackopt-result";

/// What the page embeds besides the document.
#[derive(Clone, Debug, Default)]
pub struct HtmlOptions {
    /// The problem as JSON (after every override), embedded so the report can be re-run.
    pub problem: Option<String>,
    /// The result as JSON (what `--format json` prints).
    pub result: Option<String>,
    /// The command that re-runs the report, shown in its footer.
    pub rerun: Option<String>,
    /// Where the report comes from, after "trackopt VERSION" in its footer (shown on screen and in
    /// print): e.g. `problem file sepang-buildable.json`, `seed 1`. Each part must be the same for
    /// every run of the same input (no wall-clock date: the committed results are compared byte
    /// for byte with fresh output).
    pub provenance: Vec<String>,
}

/// A table whose natural width (in characters, as the terminal measures it) is above this is
/// printed as one record per row, every column kept (a page holds about 100 characters of the
/// print style's table text).
pub const PRINT_RECORDS_ABOVE_CHARS: usize = 100;
/// A table wider than this is shown as one record per row on a narrow screen (a 390 px phone
/// holds about 48 characters of table text).
pub const PHONE_RECORDS_ABOVE_CHARS: usize = 48;

const STYLE: &str = r#"
:root { --ink: #1a1a1a; --muted: #5a5a5a; --rule: #d0d0d0; --head: #f2f2f2; --bad: #b00020; }
* { box-sizing: border-box; }
body { margin: 0; color: var(--ink); background: #fff; font: 16px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
main { max-width: 62rem; margin: 0 auto; padding: 1rem 1.25rem 3rem; }
h1 { font-size: 1.6rem; margin: 0.5rem 0 1rem; }
h2 { font-size: 1.25rem; margin: 2rem 0 0.6rem; border-bottom: 1px solid var(--rule); padding-bottom: 0.2rem; }
h3 { font-size: 1.05rem; margin: 1.4rem 0 0.4rem; }
p, ul { margin: 0.5rem 0; }
code { font: 0.9em/1.3 ui-monospace, "DejaVu Sans Mono", Menlo, Consolas, monospace; background: #f5f5f5; padding: 0 0.2em; border-radius: 3px; }
pre { overflow-x: auto; background: #f7f7f7; padding: 0.6rem; }
.table { overflow-x: auto; margin: 0.5rem 0 1rem; }
table { border-collapse: collapse; font-size: 0.92rem; }
th, td { border-bottom: 1px solid var(--rule); padding: 0.25rem 0.6rem; vertical-align: top; }
th { background: var(--head); text-align: left; font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.broken { color: var(--bad); font-weight: 600; }
dl.pairs { display: grid; grid-template-columns: max-content 1fr; gap: 0.15rem 1rem; margin: 0.5rem 0; }
dl.pairs dt { color: var(--muted); }
dl.pairs dd { margin: 0; }
figure { margin: 1rem 0; }
figure svg { display: block; max-width: 100%; height: auto; }
figcaption { color: var(--muted); font-size: 0.9rem; margin-top: 0.3rem; }
details { margin: 0.8rem 0; border: 1px solid var(--rule); border-radius: 4px; padding: 0.3rem 0.8rem; }
details > summary { cursor: pointer; font-weight: 600; padding: 0.2rem 0; }
details[open] > summary { margin-bottom: 0.4rem; }
footer { margin-top: 2.5rem; color: var(--muted); font-size: 0.85rem; border-top: 1px solid var(--rule); padding-top: 0.6rem; }
h1, h2, h3, h4, h5, p, li, dd, figcaption, summary { overflow-wrap: break-word; }
@media (max-width: 40rem) {
  body { font-size: 15px; }
  main { padding: 0.6rem 0.7rem 2rem; }
  dl.pairs { grid-template-columns: 1fr; }
  dl.pairs dd { margin-bottom: 0.3rem; }
  th, td { padding: 0.2rem 0.35rem; }
  code { overflow-wrap: anywhere; }
RECORDS_PHONE}
@media print {
  body { font-size: 10.5pt; }
  main { max-width: none; padding: 0; }
  details { border: none; padding: 0; }
  details > summary { list-style: none; font-size: 1.1rem; font-weight: 600; }
  details::details-content { content-visibility: visible; display: block; }
  .table { overflow: visible; }
  figure, table, tr { break-inside: avoid; }
  h1, h2, h3, h4, h5, summary { break-after: avoid; }
  :is(h2, h3, h4, h5, summary) + * { break-before: avoid; }
  code { overflow-wrap: anywhere; }
RECORDS_PRINT}
"#;

/// The style rules that write the tables matched by `t` (a selector of `div.table` elements) as
/// one record per row, as the terminal does: the first cell as the record's title, then each
/// other cell after its column's header (`data-label`); empty cells left out.
fn records_css(t: &str) -> String {
    [
        "{t} { overflow: visible; }",
        "{t} table, {t} tbody, {t} tr, {t} td { display: block; width: auto; }",
        "{t} thead { position: absolute; width: 1px; height: 1px; overflow: hidden; clip-path: inset(50%); }",
        "{t} tr { border-bottom: 1px solid var(--rule); padding: 0.3rem 0; break-inside: avoid; }",
        "{t} td, {t} td.num { display: grid; grid-template-columns: minmax(0, 2fr) minmax(0, 3fr); gap: 0 0.6rem; \
         border: none; padding: 0.05rem 0; text-align: left; white-space: normal; overflow-wrap: anywhere; }",
        "{t} td::before { content: attr(data-label); color: var(--muted); }",
        "{t} td:first-child { display: block; font-weight: 600; }",
        "{t} td:first-child::before { content: none; }",
        "{t} td:empty { display: none; }",
    ]
    .iter()
    .map(|r| format!("  {}\n", r.replace("{t}", t)))
    .collect()
}

/// The page's style sheet: [`STYLE`] with the record layouts of wide tables (on a narrow screen,
/// the tables wider than [`PHONE_RECORDS_ABOVE_CHARS`]; in print, those wider than
/// [`PRINT_RECORDS_ABOVE_CHARS`]).
fn style() -> String {
    STYLE
        .replace("RECORDS_PHONE", &records_css(".table.records-phone"))
        .replace("RECORDS_PRINT", &records_css(".table.records-print"))
}

/// The Content-Security-Policy of every page: nothing may load; inline styles only, no script
/// runs (the JSON `<script>` elements are data, which a browser never executes).
pub const CSP: &str =
    "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; form-action 'none'";

/// The `<head>` of every page trackopt writes: UTF-8, a phone-width viewport, the [`CSP`] under
/// which nothing loads, the generator, the title, and the reports' style followed by `extra_style`.
pub(crate) fn head(title: &str, extra_style: &str) -> Markup {
    html! {
        head {
            meta charset="utf-8";
            meta name="viewport" content="width=device-width, initial-scale=1";
            meta http-equiv="Content-Security-Policy" content=(CSP);
            meta name="generator" content={ "trackopt " (env!("CARGO_PKG_VERSION")) };
            title { (title) }
            style { (PreEscaped(style())) (PreEscaped(extra_style)) }
        }
    }
}

impl Doc {
    /// The document as one self-contained HTML page: every detail section is included, closed.
    pub fn html(&self, o: &HtmlOptions) -> String {
        let version = env!("CARGO_PKG_VERSION");
        let page = html! {
            (DOCTYPE)
            html lang="en" {
                (head(&Inline(self.title.clone()).plain(), ""))
                body {
                    main {
                        h1 { (inline(&Inline(self.title.clone()))) }
                        @for b in &self.blocks { (block(b)) }
                        footer {
                            p.provenance {
                                "Made by trackopt " (version)
                                @for part in &o.provenance { " · " (inline(&Inline(part.clone()))) }
                                "."
                            }
                            @if let Some(cmd) = &o.rerun {
                                p { "This page holds its exact problem; re-run it with " code { (cmd) } "." }
                            }
                        }
                    }
                    @if let Some(p) = &o.problem {
                        script type="application/json" id=(PROBLEM_ID) { (PreEscaped(script_json(p))) }
                    }
                    @if let Some(r) = &o.result {
                        script type="application/json" id=(RESULT_ID) { (PreEscaped(script_json(r))) }
                    }
                }
            }
        };
        let mut s = page.into_string();
        s.push('\n');
        s
    }
}

/// JSON safe inside a `<script>` element: `<`, `>` and `&` occur in JSON only inside strings,
/// where their `\u` escapes mean the same characters, so no `</script>` or `<!--` can appear.
fn script_json(json: &str) -> String {
    json.trim_end().replace('<', "\\u003c").replace('>', "\\u003e").replace('&', "\\u0026")
}

fn inline(i: &Inline) -> Markup {
    html! {
        @for s in i.spans() {
            @match s {
                Span::Text(t) => (t),
                Span::Code(t) => code { (t) },
                Span::Strong(t) => strong { (t) },
            }
        }
    }
}

fn block(b: &Block) -> Markup {
    html! {
        @match b {
            Block::Heading { level, text } => (heading(*level, text)),
            Block::Paragraph { text } => p { (inline(text)) },
            Block::List { items } => ul { @for i in items { (item(i)) } },
            Block::Pairs { pairs } => dl.pairs { @for (k, v) in pairs { dt { (inline(k)) } dd { (inline(v)) } } },
            Block::Table { table } => (table_html(table)),
            Block::Figure { figure } => (figure_html(figure)),
            Block::Code { text } => pre { (text) },
            Block::Details { details } => details {
                summary { (details.title) }
                @for b in &details.blocks { (block(b)) }
            },
        }
    }
}

fn heading(level: u8, text: &Inline) -> Markup {
    html! {
        @match level {
            0..=2 => h2 { (inline(text)) },
            3 => h3 { (inline(text)) },
            4 => h4 { (inline(text)) },
            _ => h5 { (inline(text)) },
        }
    }
}

fn item(i: &Item) -> Markup {
    html! {
        li {
            (inline(&i.text))
            @if !i.children.is_empty() { ul { @for c in &i.children { (item(c)) } } }
        }
    }
}

fn cell_class(right: bool, c: &Cell) -> Option<&'static str> {
    match (right, c.broken) {
        (true, true) => Some("num broken"),
        (true, false) => Some("num"),
        (false, true) => Some("broken"),
        (false, false) => None,
    }
}

/// The table's natural width in characters: its widest cell or header per column, with the
/// separators of a pipe table (as the terminal writer measures it).
fn natural_width(t: &Table) -> usize {
    let cell = |c: &Cell| c.text.plain().chars().count() + if c.broken { 2 } else { 0 };
    let col =
        |k: usize| t.rows.iter().map(|r| r.get(k).map_or(0, cell)).chain([t.columns[k].header().chars().count()]).max();
    4 + (0..t.columns.len()).filter_map(col).sum::<usize>() + 3 * t.columns.len().saturating_sub(1)
}

/// The class of a table's box: wide tables are written as records on a phone and in print.
fn table_class(t: &Table) -> &'static str {
    match natural_width(t) {
        w if w > PRINT_RECORDS_ABOVE_CHARS => "table records-phone records-print",
        w if w > PHONE_RECORDS_ABOVE_CHARS => "table records-phone",
        _ => "table",
    }
}

fn table_html(t: &Table) -> Markup {
    let right: Vec<bool> = t.columns.iter().map(|c| c.align == Align::Right).collect();
    let headers: Vec<String> = t.columns.iter().map(|c| c.header()).collect();
    html! {
        div class=(table_class(t)) {
            table {
                thead { tr { @for (k, c) in t.columns.iter().enumerate() {
                    th class=[right[k].then_some("num")] scope="col" { (c.header()) }
                } } }
                tbody { @for r in &t.rows { tr {
                    @for (k, c) in r.iter().enumerate() {
                        td class=[cell_class(right[k], c)] title=[c.broken.then_some("breaks a limit")]
                            data-label=[headers.get(k)] {
                            (inline(&c.text))
                            @if c.broken { " " (BROKEN_MARK) }
                        }
                    }
                } } }
            }
        }
    }
}

/// The SVG element of a figure's text (without an XML declaration or doctype before it).
fn svg_element(svg: &str) -> &str {
    svg.find("<svg").map_or("", |k| &svg[k..])
}

fn figure_html(f: &Figure) -> Markup {
    html! {
        figure {
            (PreEscaped(svg_element(&f.svg)))
            figcaption {
                strong { (f.title) }
                @if !f.caption.0.is_empty() { ". " (inline(&f.caption)) }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::doc::Column;

    #[test]
    fn strings_are_escaped_and_json_cannot_close_its_script() {
        let mut d = Doc::new("<b>name</b>");
        d.paragraph("a `<script>` **&amp;**");
        let mut t = Table::new(vec![Column::text("x<y"), Column::number("v")]);
        t.row([Cell::from("<i>"), Cell::broken("1")]);
        d.table(t);
        let h = d.html(&HtmlOptions {
            problem: Some(r#"{"name": "</script><script>alert(1)</script>"}"#.into()),
            ..HtmlOptions::default()
        });
        assert!(h.contains("<title>&lt;b&gt;name&lt;/b&gt;</title>"), "{h}");
        assert!(h.contains("<code>&lt;script&gt;</code> <strong>&amp;amp;</strong>"), "{h}");
        assert!(
            h.contains("<th scope=\"col\">x&lt;y</th>") && h.contains("<td data-label=\"x&lt;y\">&lt;i&gt;</td>"),
            "{h}"
        );
        assert!(h.contains(r#"<td class="num broken" title="breaks a limit" data-label="v">1 ✗</td>"#), "{h}");
        assert_eq!(h.matches("</script>").count(), 1, "{h}");
        let json = h.split("id=\"trackopt-problem\">").nth(1).and_then(|s| s.split("</script>").next()).unwrap();
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(v["name"], "</script><script>alert(1)</script>");
    }

    #[test]
    fn wide_tables_are_records_on_a_phone_and_in_print_and_the_footer_prints() {
        let mut d = Doc::new("t");
        let mut narrow = Table::new(vec![Column::text("a"), Column::number("b")]);
        narrow.row(["x", "1"]);
        d.table(narrow);
        let mut mid = Table::new(vec![Column::text("parameter"), Column::number("optimum").unit("m")]);
        mid.row(["a parameter with a name of about forty", "0.123456"]);
        d.table(mid);
        let mut wide = Table::new((0..12).map(|k| Column::number(format!("elasticity of column {k}"))).collect());
        wide.row((0..12).map(|k| Cell::from(format!("{k}"))).collect::<Vec<_>>());
        d.table(wide);
        let h = d.html(&HtmlOptions {
            provenance: vec!["problem file `p.json`".into(), "seed 7".into()],
            ..HtmlOptions::default()
        });
        let classes: Vec<&str> =
            h.match_indices("<div class=\"").map(|(k, _)| h[k + 12..].split('"').next().unwrap()).collect();
        assert_eq!(classes, ["table", "table records-phone", "table records-phone records-print"], "{h}");
        assert!(h.contains(r#"<td class="num" data-label="elasticity of column 11">11</td>"#), "{h}");
        assert!(h.contains("Made by trackopt ") && h.contains(" · problem file <code>p.json</code> · seed 7."), "{h}");
        let print = &h[h.find("@media print").unwrap()..];
        assert!(!print.contains("footer { display: none"), "the provenance prints");
        assert!(print.contains(".table.records-print td::before { content: attr(data-label)"), "{print}");
    }

    #[test]
    fn details_are_closed_and_svg_is_inline() {
        let mut d = Doc::new("t");
        d.details("Solver", |d| {
            d.figure(Figure {
                title: "f".into(),
                svg: "<?xml version=\"1.0\"?>\n<svg x=\"1\"></svg>".into(),
                ..Figure::default()
            });
        });
        let h = d.html(&HtmlOptions::default());
        assert!(h.contains("<details><summary>Solver</summary><figure><svg x=\"1\"></svg>"), "{h}");
        assert!(!h.contains("<?xml") && !h.contains("trackopt-problem"), "{h}");
    }
}
