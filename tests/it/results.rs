//! The committed `results/` are what `scripts/make-results.sh` makes now.

use std::path::Path;

use trackopt::commands::{solve, to_json};
use trackopt::Problem;

/// The report without its wall-time line (the only part that varies between runs).
/// A report without its wall time: the Markdown line, or the HTML list item.
fn without_wall_time(s: &str) -> String {
    let lines = s.lines().filter(|l| !l.starts_with("- wall time")).collect::<Vec<_>>().join("\n");
    match (lines.find("<li>wall time "), lines.find("<li>wall time ").and_then(|k| lines[k..].find("</li>"))) {
        (Some(a), Some(len)) => format!("{}{}", &lines[..a], &lines[a + len + 5..]),
        _ => lines,
    }
}

#[test]
fn committed_solve_results_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in [
        "sepang-max-te",
        "sepang-min-footprint",
        "sepang-buildable",
        "sepang-robust",
        "sepang-buildable-field",
        "sepang-plantation-payload",
        "sepang-plantation-buildable",
    ] {
        let p = Problem::from_path(root.join(format!("problems/{name}.json"))).unwrap();
        let sol = trackopt::solve(&p, &Default::default(), &trackopt::Quiet).unwrap();
        let dir = root.join("results").join(name);
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let hint = "stale: regenerate with scripts/make-results.sh";
        // Every file `solve --out` writes, the reports without their wall-time line.
        for (file, text) in solve::outputs(&dir, &sol, &to_json(&sol)).unwrap() {
            assert!(without_wall_time(&read(file)) == without_wall_time(&text), "{name}/{file} {hint}");
        }
    }
}

#[test]
fn committed_sensitivity_results_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["sepang-max-te", "sepang-min-footprint", "sepang-buildable", "sepang-robust"] {
        let p = Problem::from_path(root.join(format!("problems/{name}.json"))).unwrap();
        let s = trackopt::sensitivity(&p, &Default::default(), &trackopt::Quiet).unwrap();
        let dir = root.join("results").join(name);
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
        let hint = "stale: regenerate with scripts/make-results.sh";
        let files = trackopt::commands::sensitivity::outputs(&p, &s, &dir).unwrap();
        assert!(files.iter().any(|(f, _)| *f == "sensitivity.html"));
        for (f, text) in files {
            assert!(read(f) == text, "{name}/{f} {hint}");
        }
    }
}

/// Each `sepang-buildable` optimum evaluated under the other model (scripts/make-results.sh).
#[test]
fn committed_cross_evaluations_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (problem, result, file) in [
        ("sepang-buildable-field", "sepang-buildable", "paper-optimum-under-field-model.md"),
        ("sepang-buildable", "sepang-buildable-field", "field-optimum-under-paper-reading.md"),
    ] {
        let cwd = tempfile::tempdir().unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_trackopt"))
            .current_dir(cwd.path())
            .arg("eval")
            .arg(root.join(format!("problems/{problem}.json")))
            .arg("--design")
            .arg(root.join(format!("results/{result}/result.json")))
            .arg("--wide")
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let committed = std::fs::read(root.join("results/sepang-buildable-field").join(file)).unwrap();
        assert!(
            out.stdout == committed,
            "results/sepang-buildable-field/{file} stale: regenerate with scripts/make-results.sh"
        );
    }
}
