//! The README, `results/README.md` and the `--help` texts say what the commands do now (issue 24
//! item 12): the "Two commands" block is the command's own output, the commands table names every
//! option, and the counts and claims are measured here.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::oracle;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn read(p: &str) -> String {
    std::fs::read_to_string(repo(p)).unwrap()
}

/// Runs the binary in a fresh temporary folder, so that nothing it writes lands in the repository.
fn run(args: &[&str]) -> (Output, tempfile::TempDir) {
    let cwd = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd.path()).args(args).output().unwrap();
    (o, cwd)
}

fn stdout(args: &[&str]) -> String {
    let (o, _dir) = run(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// The text of the first fenced block of `lang` after `marker` in `text`.
fn block_after<'a>(text: &'a str, marker: &str, lang: &str) -> &'a str {
    let at = text.find(marker).unwrap_or_else(|| panic!("`{marker}` not in the README"));
    let open = format!("```{lang}\n");
    let start = at + text[at..].find(&open).expect("a fenced block") + open.len();
    let end = start + text[start..].find("\n```").expect("a closed block");
    &text[start..end]
}

#[test]
fn the_two_commands_block_is_what_the_command_prints() {
    let readme = read("README.md");
    let command = block_after(&readme, "## Two commands", "sh");
    assert_eq!(command, "cargo run --release -- solve problems/sepang-buildable.json");
    let shown = block_after(&readme, "The report opens with its headline", "text");
    let out = stdout(&["solve", repo("problems/sepang-buildable.json").to_str().unwrap(), "--quiet"]);
    // The headline: every line before the report's first section.
    let headline: Vec<&str> = out.lines().take_while(|l| !l.starts_with("## ")).collect();
    let headline = headline.join("\n");
    assert_eq!(shown, headline.trim_end(), "README's block against `trackopt solve problems/sepang-buildable.json`");
    assert!(shown.starts_with("# trackopt solve: sepang-buildable\n"), "{shown}");
    // The length the README gives is the report's, and every line fits 100 columns.
    let at = readme.find("integer choice in one\nparagraph: ").expect("the sentence on the report's length");
    let n: usize = readme[at..].split_whitespace().nth(5).unwrap().parse().expect("a line count");
    assert_eq!(n, out.lines().count(), "the README's line count of the default report");
    assert!(n <= 120 && out.lines().all(|l| l.chars().count() <= 100));
}

#[test]
fn the_robustness_count_is_the_problem_sets() {
    let readme = read("README.md");
    let at = readme.find("`scripts/robustness.sh` solves a problem set of ").expect("the sentence");
    let rest = &readme[at + "`scripts/robustness.sh` solves a problem set of ".len()..];
    let n: usize = rest.split_whitespace().next().unwrap().parse().expect("a count in digits");
    let set = oracle::problem_files(Path::new(env!("CARGO_MANIFEST_DIR")));
    assert_eq!(n, set.len());
    let rows = read("results/robustness.md").lines().filter(|l| l.starts_with("| `")).count();
    assert_eq!(rows, set.len(), "results/robustness.md has one row per problem");
}

/// The long options of a command's `--help`, without `--help`, `--version` and `--wide` (the
/// README says once that every text command takes `--wide`).
fn options(cmd: &str) -> Vec<String> {
    let help = stdout(&[cmd, "--help"]);
    let mut out = Vec::new();
    for l in help.lines() {
        let t = l.trim_start();
        if !t.starts_with('-') {
            continue;
        }
        if let Some(i) = t.find("--") {
            let name: String = t[i..].chars().take_while(|c| *c == '-' || c.is_ascii_alphanumeric()).collect();
            if !["--help", "--version", "--wide"].contains(&name.as_str()) {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn the_commands_table_names_every_option() {
    let readme = read("README.md");
    let table: Vec<&str> = readme.lines().filter(|l| l.starts_with("| `trackopt ")).collect();
    let help = stdout(&["--help"]);
    let commands: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.contains(&"metrics") && commands.len() >= 14, "{commands:?}");
    for cmd in commands {
        let row = table
            .iter()
            .find(|r| r.contains(&format!("`trackopt {cmd} ")) || r.contains(&format!("`trackopt {cmd}`")))
            .unwrap_or_else(|| panic!("no row for `{cmd}` in the README's commands table"));
        for opt in options(cmd) {
            assert!(row.contains(&opt), "the README's row for `{cmd}` leaves out `{opt}`: {row}");
        }
    }
}

#[test]
fn results_readme_gives_the_command_that_makes_each_file() {
    let script = read("scripts/make-results.sh");
    let line = script.lines().find(|l| l.contains("> results/reproduction.md")).expect("the script makes it");
    let args = line.trim().trim_start_matches("\"$bin\" ");
    let results = read("results/README.md");
    assert!(results.contains(&format!("cargo run --release -- {args}")), "results/README.md should give `{args}`");
}

#[test]
fn help_texts_are_true() {
    // The top-level help's line for `plot` names every kind `plot` accepts.
    let top = stdout(&["--help"]);
    let plot: String = top
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("plot "))
        .take_while(|l| !l.trim_start().starts_with("figures "))
        .collect();
    let plot_help = stdout(&["plot", "--help"]);
    // `plot --help` lists the kinds as "- NAME: description" under KIND.
    let kinds: Vec<&str> = plot_help
        .lines()
        .take_while(|l| !l.trim_start().starts_with("<PROBLEM>"))
        .filter_map(|l| l.trim_start().strip_prefix("- "))
        .filter_map(|l| l.split(':').next())
        .collect();
    assert!(kinds.len() == 8 && kinds.contains(&"reliability") && kinds.contains(&"coverage"), "{kinds:?}");
    for kind in kinds {
        assert!(plot.contains(kind), "`trackopt --help` leaves the plot kind `{kind}` out: {plot}");
    }
    for cmd in ["sweep", "plot", "sensitivity"] {
        let h = stdout(&[cmd, "--help"]);
        assert!(!h.contains("--slip"), "`{cmd}` has no --slip, its help should not name it: {h}");
    }
    assert!(stdout(&["eval", "--help"]).contains("--slip"));
    let init = stdout(&["init", "--help"]);
    assert!(init.contains("sepang-buildable") && !init.contains("each bound"), "{init}");
}

#[test]
fn init_starts_from_the_buildable_problem() {
    let text = stdout(&["init"]);
    assert_eq!(text, read("problems/sepang-buildable.json"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["name"], "sepang-buildable");
    // It solves as it is: `trackopt init | trackopt solve -` is the README's first step.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, &text).unwrap();
    let p = trackopt::problem::Problem::from_file(&path).unwrap();
    trackopt::opt::spec::OptSpec::from_problem(p).unwrap();
}

#[test]
fn a_plot_name_without_extension_is_an_svg() {
    let t6 = repo("problems/sepang-table6.json");
    let (o, dir) = run(&["plot", "slip", t6.to_str().unwrap(), "--out", "noext"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.path().join("noext")).unwrap();
    assert!(svg.contains("<svg"), "an SVG");
    let (o, _dir) = run(&["plot", "slip", t6.to_str().unwrap(), "--out", "x.pdf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(read("README.md").contains("A name\n  without an extension gets an SVG"));
}

#[test]
fn the_declared_licences_ship() {
    let cargo = read("Cargo.toml");
    assert!(cargo.contains("license = \"MIT OR Apache-2.0\""));
    let mit = read("LICENSE-MIT");
    let apache = read("LICENSE-APACHE");
    assert!(mit.starts_with("Copyright (c) ") && mit.contains("Permission is hereby granted, free of charge"));
    assert!(apache.starts_with("Copyright ") && apache.contains("Apache License\n                        Version 2.0"));
    assert!(read("README.md").contains("cargo install --profile dist --path ."));
}

/// The README's test command is `scripts/test`, the script CI runs, and the shipped builds (the
/// `cargo install` line, the wheel) keep the whole-program optimisation that release builds dropped
/// for the tests' sake (issue 35).
#[test]
fn the_readme_test_command_is_the_one_ci_runs() {
    let readme = read("README.md");
    let at = readme.find("Run the tests").expect("a test section");
    let block = &readme[at..][readme[at..].find("```sh\n").expect("a command block") + 6..];
    assert_eq!(block.lines().next(), Some("scripts/test"), "the first command after \"Run the tests\"");
    let script = read("scripts/test");
    assert!(script.starts_with("#!/usr/bin/env bash\n"));
    for step in
        ["cargo test --release", "python3 -m venv", "-m pytest -p no:cacheprovider -q python/tests", "\"${pip[@]}\" ."]
    {
        assert!(script.contains(step), "scripts/test runs {step}");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(repo("scripts/test")).unwrap().permissions().mode();
        assert!(mode & 0o111 != 0, "scripts/test is executable");
    }
    let ci = read(".ci/run");
    assert!(ci.lines().any(|l| l == "scripts/test"), ".ci/run calls scripts/test");
    let cargo = read("Cargo.toml");
    let dist = &cargo[cargo.find("[profile.dist]").expect("a dist profile")..];
    let dist = &dist[..dist[1..].find("\n[").map_or(dist.len(), |i| i + 1)];
    assert!(dist.contains("lto = \"fat\"") && dist.contains("codegen-units = 1"), "{dist}");
    assert!(read("pyproject.toml").contains("profile = \"dist\""), "the wheel is built with profile dist");
}

#[test]
fn where_can_it_go_starts_from_a_geojson_and_prints_what_it_shows() {
    let readme = read("README.md");
    let command = block_after(&readme, "### Where can it go?", "sh");
    assert_eq!(
        command,
        "trackopt map problems/sepang-buildable.json --design results/sepang-buildable/result.json \\\n  \
         --units data/sepang-plantation.geojson --unit-field block --out plantation.geojson"
    );
    let shown = block_after(&readme, "It prints, for the optimum of `sepang-buildable`", "text");
    // The command as the README gives it, from the repository root (the report names the files
    // as given), its GeoJSON written to a temporary folder.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plantation.geojson");
    let args: Vec<String> = command
        .replace("\\\n", " ")
        .split_whitespace()
        .skip(1)
        .map(|a| if a == "plantation.geojson" { out.to_string_lossy().into_owned() } else { a.to_string() })
        .collect();
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(repo(".")).args(&args).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    assert!(shown.starts_with("## results/sepang-buildable/result.json"), "{shown}");
    assert!(shown.ends_with("the same random numbers for every unit and design"), "{shown}");
    assert!(printed.contains(shown), "the README's block is not what the command prints:\n{printed}");
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(written["features"].as_array().unwrap().len(), 16);
    assert!(written["features"][0]["properties"]["p_go"].is_f64());
    assert!(written["description"].as_str().unwrap().starts_with("ILLUSTRATIVE"));
}

#[test]
fn design_for_a_place_shows_what_the_solve_prints() {
    let readme = read("README.md");
    let command = block_after(&readme, "### Design for a place", "sh");
    assert_eq!(command, "trackopt solve problems/sepang-plantation-payload.json");
    let shown = block_after(&readme, "It opens with:", "text");
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt"))
        .current_dir(repo("."))
        .args(["solve", "problems/sepang-plantation-payload.json", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    assert!(printed.contains(shown), "the README's block is not what the command prints:\n{printed}");
    // The numbers the paragraph after it quotes.
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo("results/sepang-plantation-payload/result.json")).unwrap())
            .unwrap();
    let det =
        v["place"]["compared"].as_array().unwrap().iter().find(|c| c["label"] == "deterministic optimum").unwrap();
    let after = &readme[readme.find("It opens with:").unwrap()..];
    assert!(after.contains(&format!("{:.2} kN", v["objective"]["value"].as_f64().unwrap())), "payload");
    assert!(after.contains(&format!("{:.2} kN", det["objective"].as_f64().unwrap())), "deterministic payload");
    assert!(after.contains(&format!("{:.1} %", 100.0 * det["go_area_share"].as_f64().unwrap())), "its share");
    assert_eq!(v["status_reason"], "place_cover_order");
}
