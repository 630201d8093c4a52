//! `trackopt reproduce`: the paper's numbers reproduced ([`crate::reproduce`]), as a report
//! (text, or a self-contained HTML page) or as JSON. Its text is committed as
//! `results/reproduction.md`; a test checks the committed file against a fresh run.

use std::path::Path;

use super::{to_json, Format};
use crate::error::Result;
use crate::report::{Column, Doc, HtmlOptions, Table, TextOptions};
use crate::reproduce::{PaperCheck, Reproduction};
use crate::table::sig;

/// One table row of a check: quantity, paper, trackopt, difference, verdict.
fn row(check: &PaperCheck) -> [String; 5] {
    let diff = match &check.numbers {
        Some(n) => format!("{}{}", if n.difference >= 0.0 { "+" } else { "" }, sig(n.difference, 2)),
        None => "–".to_string(),
    };
    [check.quantity.clone(), check.paper.clone(), check.trackopt.clone(), diff, check.verdict.clone()]
}

/// Options of `reproduce`.
#[derive(Clone, Debug, Default)]
pub struct ReproduceOptions {
    /// `--format`: the report (text) or the [`Reproduction`] as JSON.
    pub format: Format,
    /// How the text report is written (`--wide`).
    pub text: TextOptions,
    /// Where the HTML report goes (`--html FILE`).
    pub html: Option<std::path::PathBuf>,
}

/// The reproduction, `root` being the repository (for the bundled Kubota problem).
pub fn reproduction(root: &Path) -> Result<Reproduction> {
    crate::api::reproduce(Some(root))
}

/// The reproduction report of `r`.
pub fn doc(r: &Reproduction) -> Doc {
    let mut doc = Doc::new("Reproduction of the paper's numbers");
    doc.paragraph(
        "Made by `trackopt reproduce --wide > results/reproduction.md`; never edited by hand (a test compares this \
         file with a fresh run). Terrain `sepang-undrained-design`, model `default`, design Table 6 (e = +0.20 m) \
         unless a row says otherwise. Paper numbers are as printed; trackopt's are docs/MODEL.md's reading of \
         Eq. 1–36. A row is *reproduced* when the difference is within the paper's own rounding (or the stated \
         tolerance).",
    );
    for s in &r.sections {
        doc.section(&s.title);
        doc.paragraph(&s.intro);
        let mut t = Table::new(vec![
            Column::text("quantity"),
            Column::number("paper"),
            Column::number("trackopt"),
            Column::number("difference").wide(),
            Column::text("verdict"),
        ]);
        for check in &s.checks {
            t.row(row(check));
        }
        doc.table(t);
    }
    doc.paragraph(
        "The calibration of terrain parameters to the Kubota data is `trackopt calibrate \
         problems/kubota-rc20p-calibrate.json`; its report is in `results/kubota-rc20p-calibrate/`.",
    );
    doc
}

/// Runs `reproduce`: the report as text (or the JSON), and with `--html FILE` as a
/// self-contained HTML page.
pub fn run(root: &Path, opts: &ReproduceOptions) -> Result<String> {
    let r = reproduction(root)?;
    let doc = doc(&r);
    if let Some(path) = &opts.html {
        let html = doc.html(&HtmlOptions {
            rerun: Some("trackopt reproduce".into()),
            provenance: vec!["the repository's bundled problems and data".into()],
            ..HtmlOptions::default()
        });
        crate::io::write_atomic(path, &html)?;
    }
    Ok(match opts.format {
        Format::Json => to_json(&r),
        _ => doc.text(&opts.text),
    })
}
