//! Output that feeds back in, figures that follow the problem, and the command line's conventions
//! (issue 13 items 3–6), through the binary. Every run works in a fresh temporary folder.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd).args(args).output().expect("the binary runs")
}

fn run_stdin(cwd: &Path, args: &[&str], input: &str) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_trackopt"))
        .current_dir(cwd)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    child.wait_with_output().unwrap()
}

#[track_caller]
fn ok(o: &Output) -> String {
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(&ok(o)).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Solves `problem` with `--out DIR/out` and returns the folder and result.json.
fn solve(dir: &Path, problem: &Path) -> (PathBuf, serde_json::Value) {
    let out = dir.join("out");
    let o = run_in(dir, &["solve", problem.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    ok(&o);
    let r = serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    (out, r)
}

#[test]
fn eval_of_the_result_reproduces_the_optimum_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let problem = repo("problems/sepang-max-te.json");
    let (out, r) = solve(dir.path(), &problem);
    let best = r["objective"]["value"].as_f64().unwrap();
    // One sprocket field: the teeth the solver enumerated.
    let d = &r["design"];
    assert!(d["sprocket_teeth"].is_u64() && d.get("sprocket_pitch_diameter_m").is_none(), "{d}");
    let result = out.join("result.json");
    let e = json(&run_in(
        dir.path(),
        &["eval", problem.to_str().unwrap(), "--design", result.to_str().unwrap(), "--format", "json"],
    ));
    assert_eq!(e["performance"]["tractive_efficiency"].as_f64().unwrap().to_bits(), best.to_bits());
    // problem.json: the problem with the optimum as its design parses and evaluates to it.
    let e = json(&run_in(dir.path(), &["eval", out.join("problem.json").to_str().unwrap(), "--format", "json"]));
    assert_eq!(e["performance"]["tractive_efficiency"].as_f64().unwrap().to_bits(), best.to_bits());
    // The design pasted alone (a bare design object) does the same.
    let bare = dir.path().join("design.json");
    std::fs::write(&bare, d.to_string()).unwrap();
    let e = json(&run_in(
        dir.path(),
        &["eval", problem.to_str().unwrap(), "--design", bare.to_str().unwrap(), "--format", "json"],
    ));
    assert_eq!(e["performance"]["tractive_efficiency"].as_f64().unwrap().to_bits(), best.to_bits());
    // sweep, plot and sensitivity take the same flag.
    let s = json(&run_in(
        dir.path(),
        &["sweep", problem.to_str().unwrap(), "--design", result.to_str().unwrap(), "--format", "json"],
    ));
    let row = s["rows"].as_array().unwrap().iter().find(|r| (r["slip"].as_f64().unwrap() - 0.10).abs() < 1e-12);
    let te = row.expect("slip 0.10 in the sweep")["tractive_efficiency"].as_f64().unwrap();
    assert!((te - best).abs() <= 1e-12, "{te} vs {best}");
    let svg = dir.path().join("slip.svg");
    ok(&run_in(
        dir.path(),
        &[
            "plot",
            "slip",
            problem.to_str().unwrap(),
            "--design",
            result.to_str().unwrap(),
            "--out",
            svg.to_str().unwrap(),
        ],
    ));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"design": {"weight_kn": 1}}"#).unwrap();
    let o = run_in(dir.path(), &["sensitivity", problem.to_str().unwrap(), "--design", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("design") && stderr(&o).contains("missing field"), "{}", stderr(&o));
}

#[test]
fn problem_json_paths_resolve_from_its_folder() {
    // A problem with a terrain file beside it: problem.json, written elsewhere, still finds it.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("src");
    std::fs::create_dir(&src).unwrap();
    std::fs::write(src.join("terrain.json"), r#"{"preset": "sepang-undrained-design"}"#).unwrap();
    let text = std::fs::read_to_string(repo("problems/sepang-max-te.json"))
        .unwrap()
        .replace("\"terrain\": \"sepang-undrained-design\"", "\"terrain\": {\"file\": \"terrain.json\"}");
    let problem = src.join("p.json");
    std::fs::write(&problem, text).unwrap();
    let (out, r) = solve(dir.path(), &problem);
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("problem.json")).unwrap()).unwrap();
    assert_eq!(p["terrain"]["file"], "../src/terrain.json");
    let e = json(&run_in(&src, &["eval", out.join("problem.json").to_str().unwrap(), "--format", "json"]));
    assert_eq!(e["performance"]["tractive_efficiency"], r["objective"]["value"]);
}

#[test]
fn objective_slip_defaults_to_the_operating_slip() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("problems/sepang-max-te.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["objective"].as_object_mut().unwrap().remove("slip");
    v["operating"]["slip"] = 0.2.into();
    let p = dir.path().join("p.json");
    std::fs::write(&p, v.to_string()).unwrap();
    let r = json(&run_in(dir.path(), &["solve", p.to_str().unwrap(), "--quiet", "--format", "json"]));
    assert_eq!(r["objective"]["slip"], 0.2);
}

#[test]
fn plot_design_follows_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("problems/sepang-max-te.json"))
        .unwrap()
        .replace("\"weight_kn\": 19.62", "\"weight_kn\": 30")
        .replace("\"max\": 17.0", "\"max\": 25.0");
    let p = dir.path().join("p30.json");
    std::fs::write(&p, text).unwrap();
    let out = dir.path().join("d.svg");
    ok(&run_in(dir.path(), &["plot", "design", p.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let svg = std::fs::read_to_string(&out).unwrap();
    let texts = svg_texts(&svg);
    assert!(texts.iter().any(|t| t == "W = 30 kN"), "{texts:?}");
    assert!(!texts.iter().any(|t| t.contains("19.62") || t.contains("13.73")), "{texts:?}");
    // Its own limits, not the paper's 17 kPa; no paper markers on a user's vehicle.
    assert!(texts.iter().any(|t| t.contains("limit 25 kPa")), "{texts:?}");
    assert!(!texts.iter().any(|t| t.contains("17 kPa") || t.contains("paper's text")), "{texts:?}");
    // Its variable bounds on the width axis (0.20–0.40 in the bundled problem, here widened).
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("\"min\": 0.2,\n      \"max\": 0.4", "\"min\": 0.3,\n      \"max\": 0.7");
    std::fs::write(&p, text).unwrap();
    ok(&run_in(dir.path(), &["plot", "design", p.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let svg = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let ticks: Vec<f64> =
        doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()?.trim().parse().ok()).collect();
    assert!(ticks.contains(&0.7) && ticks.contains(&0.3) && !ticks.contains(&0.25), "{ticks:?}");
    // A problem without limits gets no limit line.
    let text = std::fs::read_to_string(repo("problems/sepang-table6.json"))
        .unwrap()
        .replace("\"weight_kn\": 19.62", "\"weight_kn\": 30");
    std::fs::write(&p, text).unwrap();
    ok(&run_in(dir.path(), &["plot", "design", p.to_str().unwrap(), "--out", out.to_str().unwrap()]));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(!svg.contains("limit") && !svg.contains("bearing capacity"), "no limit line");
}

#[test]
fn plot_png_is_a_png_and_other_extensions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let t6 = repo("problems/sepang-table6.json");
    let out = ok(&run_in(dir.path(), &["plot", "slip", t6.to_str().unwrap(), "--out", "x.png"]));
    assert!(out.starts_with("wrote x.png (PNG, slip:"), "{out}");
    let png = std::fs::read(dir.path().join("x.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    // No temporary SVG is left beside it.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["x.png"]);
    let o = run_in(dir.path(), &["plot", "slip", t6.to_str().unwrap(), "--out", "x.pdf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`.pdf`") && stderr(&o).contains(".png"), "{}", stderr(&o));
}

#[test]
fn format_offers_only_what_the_command_writes() {
    let dir = tempfile::tempdir().unwrap();
    let t6 = repo("problems/sepang-table6.json");
    for cmd in ["eval", "solve", "sensitivity", "calibrate"] {
        let o = run_in(dir.path(), &[cmd, t6.to_str().unwrap(), "--format", "csv"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(stderr(&o).contains("possible values: text, json"), "{cmd}: {}", stderr(&o));
    }
    let csv = ok(&run_in(dir.path(), &["sweep", t6.to_str().unwrap(), "--format", "csv"]));
    assert!(csv.starts_with("slip,"), "{csv}");
}

#[test]
fn every_argument_has_help() {
    let dir = tempfile::tempdir().unwrap();
    for cmd in [
        "eval",
        "sweep",
        "validate",
        "plot",
        "figures",
        "solve",
        "sensitivity",
        "init",
        "reproduce",
        "calibrate",
        "presets",
        "metrics",
        "completions",
    ] {
        let help = ok(&run_in(dir.path(), &[cmd, "--help"]));
        // Every argument line (two-space indent, then `-` or `<`) is followed by text on the same
        // line or an indented description on the next.
        let lines: Vec<&str> = help.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let flag =
                t.starts_with("--") || t.starts_with('<') || (t.len() > 3 && t.starts_with('-') && &t[2..3] == ",");
            if l.starts_with("  ") && flag {
                let described = t.split("  ").filter(|s| !s.is_empty()).count() > 1
                    || lines.get(i + 1).is_some_and(|n| n.starts_with("          ") && !n.trim().is_empty());
                assert!(described || t.starts_with("-h") || t.starts_with("-V"), "{cmd}: `{t}` has no help");
            }
        }
    }
    let v = ok(&run_in(dir.path(), &["--version"]));
    assert_eq!(v.trim(), format!("trackopt {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn completions_for_each_shell() {
    let dir = tempfile::tempdir().unwrap();
    let bash = ok(&run_in(dir.path(), &["completions", "bash"]));
    assert!(bash.contains("_trackopt") && bash.contains("sensitivity"), "{bash}");
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        assert!(!ok(&run_in(dir.path(), &["completions", shell])).is_empty(), "{shell}");
    }
    assert_eq!(run_in(dir.path(), &["completions", "tcsh"]).status.code(), Some(2));
}

#[test]
fn a_problem_on_stdin() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap();
    let from_file =
        json(&run_in(dir.path(), &["eval", repo("problems/sepang-table6.json").to_str().unwrap(), "--format", "json"]));
    let o = run_stdin(dir.path(), &["eval", "-", "--format", "json"], &text);
    let from_stdin = json(&o);
    assert_eq!(from_stdin["performance"], from_file["performance"]);
    // Relative paths inside resolve against the current folder.
    let kubota = std::fs::read_to_string(repo("problems/kubota-rc20p.json")).unwrap();
    let o = run_stdin(dir.path(), &["validate", "-"], &kubota);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("../data/kubota_rc20p.csv"), "{}", stderr(&o));
    let o = run_stdin(&repo("problems"), &["validate", "-", "--format", "json"], &kubota);
    ok(&o);
    let o = run_stdin(dir.path(), &["eval", "-"], "{");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).starts_with("error: <stdin>:"), "{}", stderr(&o));
}

#[test]
fn maximise_gets_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let text =
        std::fs::read_to_string(repo("problems/sepang-max-te.json")).unwrap().replace("\"maximize\"", "\"maximise\"");
    let o = run_stdin(dir.path(), &["solve", "-"], &text);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean `maximize`?"), "{}", stderr(&o));
}

#[test]
fn calibrate_without_out_says_how_to_write_the_terrain() {
    let dir = tempfile::tempdir().unwrap();
    let out = ok(&run_in(dir.path(), &["calibrate", repo("problems/kubota-rc20p-calibrate.json").to_str().unwrap()]));
    assert!(out.contains("run with `--out DIR` to write the calibrated terrain as DIR/calibrated.json"), "{out}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");
}

#[test]
fn reproduce_and_figures_work_from_any_folder() {
    let dir = tempfile::tempdir().unwrap();
    let here = ok(&run_in(dir.path(), &["reproduce", "--wide"]));
    let committed = std::fs::read_to_string(repo("results/reproduction.md")).unwrap();
    assert!(here == committed, "reproduce from another folder differs from results/reproduction.md");
    let o = run_in(dir.path(), &["reproduce", "--root", "nowhere"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a trackopt checkout") && stderr(&o).contains("--root"), "{}", stderr(&o));
    let out = ok(&run_in(dir.path(), &["figures", "--out", "figs"]));
    assert_eq!(out.lines().count(), trackopt::commands::plot::FIGURE_SET.len(), "{out}");
    for name in ["design.svg", "validation.svg"] {
        let same = std::fs::read_to_string(dir.path().join("figs").join(name)).unwrap()
            == std::fs::read_to_string(repo("results/figures").join(name)).unwrap();
        assert!(same, "{name} differs from results/figures");
    }
}

#[test]
fn calibration_figure_uses_the_common_style() {
    let svg = std::fs::read_to_string(repo("results/kubota-rc20p-calibrate/fit.svg")).unwrap();
    let texts = svg_texts(&svg);
    for label in
        ["Drawbar pull, kN", "Tractive efficiency, %", "slip, %", "measured", "fitted", "leave-one-out prediction"]
    {
        assert!(texts.iter().any(|t| t == label), "{label}: {texts:?}");
    }
    assert!(texts.iter().any(|t| t.starts_with("reference: ")), "the legend says what `reference` is: {texts:?}");
    assert!(!texts.iter().any(|t| t.contains("drawbar_pull_kn") || t.contains("points")), "{texts:?}");
}

#[test]
fn calibrate_reports_its_stages_to_the_progress_callback() {
    use std::sync::atomic::{AtomicU64, Ordering};
    #[derive(Default)]
    struct Count {
        total: AtomicU64,
        steps: AtomicU64,
        finished: AtomicU64,
    }
    impl trackopt::progress::Progress for Count {
        fn begin(&self, _label: &str, total: Option<u64>) {
            self.total.store(total.unwrap_or(0), Ordering::SeqCst);
        }
        fn step(&self) {
            self.steps.fetch_add(1, Ordering::SeqCst);
        }
        fn finish(&self) {
            self.finished.fetch_add(1, Ordering::SeqCst);
        }
    }
    for name in ["kubota-rc20p-calibrate", "kubota-rc20p-calibrate-wide"] {
        let p = trackopt::problem::Problem::from_file(&repo(&format!("problems/{name}.json"))).unwrap();
        let c = Count::default();
        let cal = trackopt::calibrate::calibrate_with_progress(&p, &c).unwrap();
        // The fit and the leave-one-out refits, and the trade-off when the problem has one.
        let expected = 2 + u64::from(cal.tradeoff.is_some());
        assert_eq!(c.total.load(Ordering::SeqCst), expected, "{name}");
        assert_eq!(c.steps.load(Ordering::SeqCst), expected, "{name}: every stage reported");
        assert_eq!(c.finished.load(Ordering::SeqCst), 1, "{name}");
    }
}

/// The trimmed text of every `<text>` element of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_string())
        .collect()
}
