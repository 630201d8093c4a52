//! The command line as a user meets it: exit codes and messages for bad input, and the JSON shape.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs the binary in a fresh temporary folder, so that nothing it writes lands in the repository.
fn run(args: &[&str]) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    bin().current_dir(cwd.path()).args(args).output().expect("the binary runs")
}

/// Writes `text` as a problem file in a fresh temporary folder and runs `args` + the file.
fn run_with(text: &str, args: &[&str]) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, text).unwrap();
    let mut all: Vec<&str> = args.to_vec();
    let p = path.to_str().unwrap().to_owned();
    all.push(&p);
    (run(&all), dir)
}

fn table6() -> String {
    std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[track_caller]
fn assert_bad_input(text: &str, needles: &[&str]) {
    let (o, _dir) = run_with(text, &["eval"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(o.stdout.is_empty(), "nothing on stdout for bad input");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

#[test]
fn eval_json_has_the_section9_keys() {
    let o = run(&["eval", repo("problems/sepang-table6.json").to_str().unwrap(), "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "ground_pressure_kpa",
        "pressure_front_kpa",
        "pressure_rear_kpa",
        "sinkage_front_m",
        "sinkage_main_m",
        "sinkage_rear_m",
        "max_sinkage_m",
        "trim_angle_deg",
        "entry_angle_deg",
        "exit_angle_deg",
        "slip_front",
        "slip_main",
        "slip_rear",
        "thrust_kn",
        "compaction_kn",
        "bulldozing_kn",
        "internal_kn",
        "resistance_kn",
        "drawbar_pull_kn",
        "tractive_efficiency",
        "engine_power_kw",
        "drawbar_power_kw",
        "sprocket_torque_knm",
        "speed_fluctuation",
        "motion_resistance_coeff",
        "drawbar_pull_coeff",
        "peak_ground_pressure_kpa",
        "road_wheel_fit_m",
        "wheel_spacing_to_pitch",
        "footprint_m2",
    ] {
        assert!(v["performance"][k].is_number(), "performance.{k} missing");
    }
    assert!(v["design"]["weight_kn"].is_number() && v["terrain"]["cohesion_kpa"].is_number());
    let eta = v["performance"]["tractive_efficiency"].as_f64().unwrap();
    assert!((eta - 0.7511).abs() < 5e-5, "{eta}");
}

#[test]
fn flags_override_the_file() {
    let path = repo("problems/sepang-table6.json");
    let o = run(&["eval", path.to_str().unwrap(), "--slip", "0.2", "--model", "literal", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "literal");
    assert_eq!(v["performance"]["slip"], 0.2);
    let o = run(&["eval", path.to_str().unwrap(), "--slip", "1.5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("slip") && stderr(&o).contains("(0, 1)"), "{}", stderr(&o));
}

#[test]
fn malformed_json_reports_line_and_column() {
    let bad = table6().replacen("\"speed_kmh\": 10,", "\"speed_kmh\": 10,,", 1);
    assert_bad_input(&bad, &["p.json:", "design: key must be a string"]);
    let (o, _d) = run_with(&bad, &["eval"]);
    // Line and column of the second comma.
    let line = table6().lines().position(|l| l.contains("\"speed_kmh\"")).unwrap() + 1;
    assert!(stderr(&o).contains(&format!("p.json:{line}:")), "{}", stderr(&o));
}

#[test]
fn nan_is_malformed_json() {
    assert_bad_input(&table6().replace("19.62", "NaN"), &["p.json:", "expected value"]);
}

#[test]
fn unknown_field_lists_the_valid_names() {
    assert_bad_input(
        &table6().replace("\"cg_height_m\"", "\"cg_heigth_m\""),
        &["design", "unknown field `cg_heigth_m`", "cg_height_m", "weight_kn"],
    );
    assert_bad_input(&table6().replace("\"operating\"", "\"operation\""), &["unknown field `operation`", "operating"]);
}

#[test]
fn missing_field_is_named() {
    assert_bad_input(&table6().replace("\"grouser_height_m\": 0.06,", ""), &["missing field `grouser_height_m`"]);
}

#[test]
fn wrong_type_and_huge_numbers_name_the_path() {
    assert_bad_input(&table6().replace("\"road_wheels\": 7", "\"road_wheels\": 7.5"), &["design.road_wheels"]);
    assert_bad_input(&table6().replace("\"road_wheels\": 7", "\"road_wheels\": -7"), &["design.road_wheels"]);
    assert_bad_input(&table6().replace("19.62", "1e999"), &["design.weight_kn", "out of range"]);
    assert_bad_input(&table6().replace("19.62", "\"heavy\""), &["design.weight_kn", "expected f64"]);
}

#[test]
fn out_of_range_names_field_value_and_range() {
    assert_bad_input(&table6().replace("19.62", "-19.62"), &["design.weight_kn = -19.62", "[0.01, 500]"]);
    assert_bad_input(
        &table6().replace("\"transmission_efficiency\": 1.0", "\"transmission_efficiency\": 1.5"),
        &["design.transmission_efficiency = 1.5", "[0.1, 1]"],
    );
    assert_bad_input(
        &table6().replace(
            "\"sepang-undrained-design\"",
            r#"{"preset": "sepang-undrained-design", "friction_angle_deg": 75}"#,
        ),
        &["terrain.friction_angle_deg = 75", "[0, 60)"],
    );
    assert_bad_input(&table6().replace("\"slip\": 0.10", "\"slip\": 0"), &["operating.slip = 0", "(0, 1)"]);
}

#[test]
fn impossible_geometry_is_refused() {
    assert_bad_input(
        &table6().replace("\"cg_offset_m\": 0.20", "\"cg_offset_m\": 0.40"),
        &["design.cg_offset_m = 0.4", "lifts"],
    );
    assert_bad_input(
        &table6().replace("\"grouser_height_m\": 0.06", "\"grouser_height_m\": 0.5"),
        &["design.grouser_height_m", "π/2"],
    );
    assert_bad_input(
        &table6().replace("\"track_pitch_m\": 0.10", "\"track_pitch_m\": 0.45"),
        &["design.track_pitch_m", "Eq. 34"],
    );
    assert_bad_input(
        &table6().replace("\"sprocket_pitch_diameter_m\": 0.40", "\"sprocket_pitch_diameter_m\": 0.25"),
        &["sprocket is buried", "0.1405"],
    );
}

#[test]
fn unknown_preset_lists_the_presets() {
    assert_bad_input(
        &table6().replace("sepang-undrained-design", "clay"),
        &["unknown terrain preset `clay`", "sepang-drained"],
    );
}

#[test]
fn missing_file_is_bad_input() {
    let o = run(&["eval", "/nonexistent/problem.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("cannot read /nonexistent/problem.json"), "{}", stderr(&o));
}

#[test]
fn bad_sweep_grid_is_bad_input() {
    let (o, _d) = run_with(&table6(), &["sweep", "--step", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--step 0: must be positive"), "{}", stderr(&o));
    let (o, _d) = run_with(&table6(), &["sweep", "--to", "1.2"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sweep_csv_marks_one_peak() {
    let (o, _d) = run_with(&table6(), &["sweep", "--format", "csv"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 51);
    assert_eq!(lines.iter().filter(|l| l.ends_with(",1")).count(), 1);
    assert!(lines.iter().any(|l| l.starts_with("0.09,") && l.ends_with(",1")));
}

#[test]
fn unknown_command_and_flag_exit_2() {
    assert_eq!(run(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(run(&["eval", "x.json", "--colour"]).status.code(), Some(2));
}

#[test]
fn metrics_lists_every_metric_and_suggests_a_near_name() {
    let o = run(&["metrics", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["metrics"].as_array().unwrap().len(), trackopt::model::METRICS.len());
    assert_eq!(v["schema_version"], trackopt::SCHEMA_VERSION);
    let text = String::from_utf8(run(&["metrics"]).stdout).unwrap();
    assert!(text.starts_with("# trackopt metrics\n"), "{text}");
    let dp = text.lines().position(|l| l.starts_with("- `drawbar_pull_kn`: unit kN")).expect("a record per metric");
    assert!(text.lines().skip(dp).take(3).collect::<String>().contains("Eq. 32: DP = F_tt − R_tm"), "{text}");
    assert!(text.lines().all(|l| l.chars().count() <= 100), "{text}");
    let o = run(&["metrics", "drawbar_pul_kn"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(o.stdout.is_empty());
    let hint = err.find("did you mean `drawbar_pull_kn`?").expect("a suggestion");
    assert!(hint < err.find("valid names").unwrap(), "{err}");
}

#[test]
fn eval_marks_the_limits_a_design_breaks() {
    let o = run(&["eval", repo("problems/sepang-max-te.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    assert!(out.contains("the design breaks 1 of the problem's 5 limits"), "{out}");
    // The performance table marks the broken metric, the limits table gives its margin.
    assert!(out.lines().any(|l| l.starts_with("| largest sinkage") && l.contains("0.1405 ✗")), "{out}");
    assert!(
        out.lines().any(|l| l.starts_with("| `max_sinkage_m`") && l.contains("-0.0405") && l.contains('✗')),
        "{out}"
    );
}

/// Every text report opens with one level-1 heading that names its command, and has no other
/// (issue 20: some reports started with `#`, others with `##`).
#[test]
fn every_text_report_opens_with_one_heading_naming_its_command() {
    let p = |f: &str| repo(f).to_str().unwrap().to_owned();
    let cases: Vec<(&str, Vec<String>)> = vec![
        ("eval", vec![p("problems/sepang-table6.json")]),
        ("sweep", vec![p("problems/sepang-table6.json")]),
        ("solve", vec![p("problems/sepang-max-te.json"), "--quiet".into()]),
        ("sensitivity", vec![p("problems/sepang-max-te.json"), "--quiet".into(), "--samples".into(), "64".into()]),
        ("calibrate", vec![p("problems/kubota-rc20p-calibrate.json"), "--quiet".into()]),
        ("validate", vec![p("problems/kubota-rc20p.json")]),
        ("map", vec![p("problems/sepang-buildable.json")]),
        ("presets", vec![]),
        ("metrics", vec![]),
    ];
    for (command, args) in cases {
        let mut all = vec![command];
        all.extend(args.iter().map(String::as_str));
        let o = run(&all);
        assert_eq!(o.status.code(), Some(0), "{command}: {}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let first = text.lines().next().unwrap_or_default();
        assert!(
            first == format!("# trackopt {command}") || first.starts_with(&format!("# trackopt {command}: ")),
            "{command}: {first}"
        );
        let level1 = text.lines().filter(|l| l.starts_with("# ")).count();
        assert_eq!(level1, 1, "{command}: one level-1 heading\n{text}");
    }
}
