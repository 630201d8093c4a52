//! Default text output fits 100 columns (characters, not bytes), `--wide` keeps every word of it,
//! and the first screen of `solve` carries the headline (issue 13 items 1–2).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const COLUMNS: usize = 100;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs the binary in a fresh temporary folder, so that nothing it writes lands in the repository.
fn run(args: &[&str]) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd.path()).args(args).output().unwrap()
}

fn bundled() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(repo("problems"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.to_str().unwrap().to_owned())
        .collect();
    v.sort();
    v
}

#[track_caller]
fn assert_narrow(what: &str, text: &str) {
    for (k, line) in text.lines().enumerate() {
        let n = line.chars().count();
        assert!(n <= COLUMNS, "{what}: line {} is {n} columns wide: {line}", k + 1);
    }
}

/// The columns the narrow output names as left out ("Columns left out at this width (`--wide`
/// shows them): `a`, `b`."), and every word of those columns in the wide output's tables.
fn left_out_words(narrow: &str, wide: &str) -> std::collections::HashSet<String> {
    let flat = narrow.replace('\n', " ");
    let mut names = std::collections::HashSet::new();
    for (k, _) in flat.match_indices("Columns left out at this width (`--wide` shows them): ") {
        let rest = &flat[k..];
        let list = &rest[rest.find("): ").unwrap() + 3..rest.find(".  ").or(rest.find(". ")).unwrap_or(rest.len())];
        names.extend(list.split("`, `").map(|n| n.trim_matches('`').to_string()));
    }
    let mut words = std::collections::HashSet::new();
    let lines: Vec<&str> = wide.lines().collect();
    let cells = |l: &str| l.trim().trim_matches('|').split(" | ").map(|c| c.trim().to_string()).collect::<Vec<_>>();
    let mut k = 0;
    while k + 1 < lines.len() {
        if lines[k].starts_with('|') && lines[k + 1].starts_with("| -") {
            let dropped: Vec<usize> =
                cells(lines[k]).iter().enumerate().filter(|(_, h)| names.contains(*h)).map(|(i, _)| i).collect();
            words.extend(
                dropped
                    .iter()
                    .flat_map(|&i| cells(lines[k]).get(i).cloned())
                    .flat_map(|h| h.split_whitespace().map(str::to_string).collect::<Vec<_>>()),
            );
            k += 2;
            while k < lines.len() && lines[k].starts_with('|') {
                let row = cells(lines[k]);
                for &i in &dropped {
                    if let Some(c) = row.get(i) {
                        words.extend(c.split_whitespace().map(str::to_string));
                    }
                }
                k += 1;
            }
        } else {
            k += 1;
        }
    }
    words
}

/// Every word of the full output is still in the default one, but the wall time (which varies)
/// and the words of the columns the default names as left out.
#[track_caller]
fn assert_same_words(what: &str, narrow: &str, wide: &str) {
    let wide: String = wide.lines().filter(|l| !l.starts_with("- wall time")).collect::<Vec<_>>().join("\n");
    let mut spared = left_out_words(narrow, &wide);
    // A table written as records names no first-column header: header words may go.
    let lines: Vec<&str> = wide.lines().collect();
    for w in lines.windows(2).filter(|w| w[0].starts_with('|') && w[1].starts_with("| -")) {
        spared.extend(w[0].split_whitespace().map(str::to_string));
    }
    for w in wide.split_whitespace().filter(|w| *w != "|" && !w.chars().all(|c| c == '-' || c == ':')) {
        assert!(
            narrow.contains(w) || spared.contains(w),
            "{what}: `{w}` of the --wide output is missing by default, outside the columns it names as left out"
        );
    }
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn every_command_fits_100_columns_on_every_bundled_problem() {
    // `solve` without `--full` leaves its detail sections out (it names them); `--full` has them all.
    let commands: &[&[&str]] = &[
        &["eval"],
        &["sweep"],
        &["validate"],
        &["solve", "--quiet", "--full"],
        &["sensitivity", "--quiet"],
        &["calibrate"],
    ];
    let mut checked = vec![0; commands.len()];
    let mut wider = 0;
    for problem in bundled() {
        for (k, cmd) in commands.iter().enumerate() {
            let mut args = cmd.to_vec();
            args.push(&problem);
            let o = run(&args);
            if o.status.code() != Some(0) {
                // Not every problem has every section (a calibration problem has no objective).
                assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
                continue;
            }
            let what = format!("{} {problem}", cmd[0]);
            let narrow = stdout(&o);
            assert_narrow(&what, &narrow);
            args.push("--wide");
            let wide = stdout(&run(&args));
            assert_same_words(&what, &narrow, &wide);
            wider += usize::from(wide.lines().any(|l| l.chars().count() > COLUMNS));
            checked[k] += 1;
        }
    }
    assert!(checked.iter().all(|&n| n > 0), "each command ran on some bundled problem: {checked:?}");
    assert!(wider > 0, "some --wide output is wider than {COLUMNS} columns, so the default does fit it");
    let root = repo("");
    for args in [vec!["presets"], vec!["reproduce", "--root", root.to_str().unwrap()]] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        let narrow = stdout(&o);
        assert_narrow(args[0], &narrow);
        let mut wide_args = args.clone();
        wide_args.push("--wide");
        assert_same_words(args[0], &narrow, &stdout(&run(&wide_args)));
    }
}

/// The lines of a first screen of a solve report.
const SCREEN_LINES: usize = 30;

#[test]
fn the_first_screen_of_solve_carries_the_headline() {
    for name in ["sepang-max-te", "sepang-min-footprint"] {
        let o = run(&["solve", "--quiet", repo(&format!("problems/{name}.json")).to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0));
        // A screen of 30 lines: the "Build this" paragraph (issue 35) comes before the status.
        let head: Vec<String> = stdout(&o).lines().take(SCREEN_LINES).map(str::to_owned).collect();
        let head = head.join("\n");
        // sepang-max-te bounds branches heuristically (`heuristic optimal`); min-footprint does not.
        assert!(head.contains("**Status: optimal") || head.contains("**Status: heuristic optimal"), "{name}: {head}");
        assert!(head.contains("(given design "), "{name}: objective against the given design: {head}");
        assert!(head.contains("binding limits") && head.contains(" changes "), "{name}: binding limits: {head}");
        assert!(stdout(&o).contains("\n## Integer choice\n\n"), "{name}: the integer choice");
        assert!(head.contains("the given design "), "{name}: what the given design breaks: {head}");
    }
    // The paper's max-TE formulation: its headline names the broken sinkage limit and the prices.
    let o = run(&["solve", "--quiet", repo("problems/sepang-max-te.json").to_str().unwrap()]);
    let head: String = stdout(&o).lines().take(SCREEN_LINES).collect::<Vec<_>>().join("\n");
    assert!(head.contains("**η 0.7944** (given design 0.7511, +4.33 points)"), "{head}");
    assert!(head.contains("`max_sinkage_m` ≤ 0.1 m: raising it by 1 mm changes η by +0.0423 points"), "{head}");
    assert!(head.contains("`max_sinkage_m` = 0.1405 m, above its max 0.1"), "{head}");
}
