//! Regression tests of the hardening issue (issue 12): each numbered defect, through the built
//! binary, writing only under temporary folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs the binary in `cwd`.
fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(p: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(repo(p)).unwrap()).unwrap()
}

/// Writes `v` as `name` in `dir` and returns its path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

#[track_caller]
fn assert_no_panic(o: &Output) {
    assert_ne!(o.status.code(), Some(101), "{}", stderr(o));
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

// 1. Tiny weights and track widths no longer panic in the axis ticks.
#[test]
fn plots_of_tiny_designs_do_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = json("problems/sepang-table6.json");
    v["design"]["weight_kn"] = serde_json::json!(1e-300);
    let tiny = write(dir.path(), "tiny.json", &v.to_string());
    let table6 = repo("problems/sepang-table6.json");
    let t6 = table6.to_str().unwrap();
    for args in [
        vec!["plot", "slip", tiny.as_str(), "--out", "a.svg"],
        vec!["plot", "design", tiny.as_str(), "--out", "b.svg"],
        vec!["plot", "slip", t6, "--weights=1e-300", "--out", "c.svg"],
        vec!["plot", "slip", t6, "--weights=1e-300,19.62", "--out", "d.svg"],
    ] {
        let o = run_in(dir.path(), &args);
        assert_no_panic(&o);
        assert!(matches!(o.status.code(), Some(0) | Some(2)), "{args:?}: {}", stderr(&o));
        if o.status.code() == Some(0) {
            let svg = std::fs::read_to_string(dir.path().join(args[args.len() - 1])).unwrap();
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "{args:?}");
        }
    }
}

// 4. Duplicate keys in any map section are refused with the key and its line.
#[test]
fn duplicate_keys_are_refused_with_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("problems/sepang-max-te.json")).unwrap();
    let line = text.lines().position(|l| l.contains("\"max_sinkage_m\": {")).unwrap() + 1;
    let dup = text.replacen("\"max_sinkage_m\": {", "\"max_sinkage_m\": {\"max\": 10},\n    \"max_sinkage_m\": {", 1);
    let p = write(dir.path(), "dup.json", &dup);
    let o = run_in(dir.path(), &["solve", &p]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("duplicate key `max_sinkage_m`"), "{e}");
    assert!(e.contains(&format!("dup.json:{}:", line + 1)), "line {}: {e}", line + 1);

    let text = std::fs::read_to_string(repo("problems/kubota-rc20p-calibrate.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["calibrate"]["data"] = serde_json::json!(repo("data/kubota_rc20p.csv").to_str().unwrap());
    let pretty = serde_json::to_string_pretty(&v).unwrap();
    let (key, _) = v["calibrate"]["weights"].as_object().unwrap().iter().next().unwrap();
    let needle = format!("\"{key}\": ");
    let i = pretty.find("\"weights\": {").unwrap();
    let at = i + pretty[i..].find(&needle).unwrap();
    let dup = format!("{}{needle}1,\n{}", &pretty[..at], &pretty[at..]);
    let p = write(dir.path(), "dupw.json", &dup);
    let o = run_in(dir.path(), &["calibrate", &p]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("duplicate key `{key}`")), "{}", stderr(&o));
}

// 5. Sensitivity of a problem without objective or constraints: its given design.
#[test]
fn sensitivity_without_limits_analyses_the_given_design() {
    let dir = tempfile::tempdir().unwrap();
    for p in ["problems/sepang-table6.json", "problems/kubota-rc20p.json"] {
        let path = repo(p);
        let o = run_in(dir.path(), &["sensitivity", path.to_str().unwrap(), "--samples", "64", "--quiet"]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{p}: {}", stderr(&o));
        assert!(text.contains("Design: file"), "{text}");
        assert!(text.contains("no reliability table"), "{text}");
        assert!(text.contains("`drawbar_pull_kn`") && text.contains("`tractive_efficiency`"), "{text}");
    }
    // With limits but no objective: a reliability table for those limits.
    let mut v = json("problems/sepang-table6.json");
    v["constraints"] = serde_json::json!({"max_sinkage_m": {"max": 0.1}});
    let p = write(dir.path(), "lim.json", &v.to_string());
    let o = run_in(dir.path(), &["sensitivity", &p, "--samples", "64", "--quiet", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["reliability"].as_array().unwrap().len(), 1);
    assert_eq!(s["reliability"][0]["constraint"], "max_sinkage_m");
}

// 6. Every branch refused: exit 3 with a few lines.
#[test]
fn an_infeasible_problem_exits_3_with_a_short_diagnosis() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = json("problems/sepang-max-te.json");
    v["constraints"]["road_wheel_fit_m"] = serde_json::json!({"min": 10});
    let p = write(dir.path(), "inf.json", &v.to_string());
    let o = run_in(dir.path(), &["solve", &p, "--quiet"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(e.len() < 600 && e.lines().count() <= 6, "{} bytes: {e}", e.len());
    assert!(e.contains("48 × road wheels cannot fit"), "{e}");
    assert!(e.contains("closest: n = 4"), "{e}");
}

// Issue 24 item 12: the refusal names the setting that makes the solve too large.
#[test]
fn too_much_work_names_the_knob_that_is_too_large() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (serde_json::json!({"solver": {"sqp_iterations": 10000}}), "solver.sqp_iterations"),
        (serde_json::json!({"solver": {"particles": 10000, "swarm_iterations": 200}}), "solver.particles"),
        (serde_json::json!({"solver": {"particles": 100, "swarm_iterations": 100000}}), "solver.swarm_iterations"),
        (
            serde_json::json!({"variables": {"road_wheels": {"min": 4, "max": 50}, "sprocket_teeth": {"min": 9, "max": 200}}}),
            "variables.sprocket_teeth",
        ),
    ];
    for (k, (patch, knob)) in cases.into_iter().enumerate() {
        let mut v = json("problems/sepang-max-te.json");
        for (section, fields) in patch.as_object().unwrap() {
            for (key, value) in fields.as_object().unwrap() {
                if v[section].is_null() {
                    v[section] = serde_json::json!({});
                }
                v[section][key] = value.clone();
            }
        }
        let p = write(dir.path(), &format!("big{k}.json"), &v.to_string());
        let o = run_in(dir.path(), &["solve", &p, "--quiet"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{knob}: {e}");
        assert!(e.contains(&format!(".json: {knob}: the solve would take")), "{knob}: {e}");
        assert!(e.contains(&format!("{knob} is the largest share of it")), "{knob}: {e}");
    }
}

// 7. Work is bounded: refused with the limit, at once.
#[test]
fn unbounded_work_is_refused_with_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = json("problems/sepang-max-te.json");
    v["solver"] = serde_json::json!({"particles": 10000, "swarm_iterations": 100000});
    let p = write(dir.path(), "big.json", &v.to_string());
    let started = std::time::Instant::now();
    let o = run_in(dir.path(), &["solve", &p, "--quiet"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("solver.particles") && e.contains("more than the limit of 5e7"), "{e}");
    let t6 = repo("problems/sepang-table6.json");
    let o = run_in(dir.path(), &["sensitivity", t6.to_str().unwrap(), "--samples", "1048576", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("must be a power of two in [16, 65536]"), "{}", stderr(&o));
    // calibrate: more rows than the limit are refused once read.
    let lines: Vec<String> = std::fs::read_to_string(repo("data/kubota_rc20p.csv"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_owned)
        .collect();
    let mut csv = format!("{}\n", lines[0]);
    for i in 0..20_001 {
        csv.push_str(&lines[1 + i % (lines.len() - 1)]);
        csv.push('\n');
    }
    write(dir.path(), "many.csv", &csv);
    let mut c = json("problems/kubota-rc20p-calibrate.json");
    c["calibrate"]["data"] = serde_json::json!("many.csv");
    let p = write(dir.path(), "many.json", &c.to_string());
    let o = run_in(dir.path(), &["calibrate", &p]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("20001 data rows is more than calibrate's limit of 20000 rows"), "{}", stderr(&o));
    assert!(started.elapsed().as_secs() < 60, "refusals take no time");
}

// 8. Only regular files are read; a bad cell is quoted short; figures creates nothing first.
#[test]
fn only_regular_files_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.json");
    let made = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    let mut targets = vec!["/dev/zero".to_string(), dir.path().to_str().unwrap().to_owned()];
    if made {
        targets.push(fifo.to_str().unwrap().to_owned());
    }
    for t in &targets {
        let o = run_in(dir.path(), &["eval", t]);
        assert_eq!(o.status.code(), Some(2), "{t}: {}", stderr(&o));
        assert!(stderr(&o).contains("only regular files are read"), "{}", stderr(&o));
    }
    // A data file that is a device, and a non-CSV data file with one long line.
    let mut c = json("problems/kubota-rc20p-calibrate.json");
    c["calibrate"]["data"] = serde_json::json!("/dev/zero");
    let p = write(dir.path(), "zero.json", &c.to_string());
    let o = run_in(dir.path(), &["calibrate", &p]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let secret = "s".repeat(5000);
    write(dir.path(), "bad.csv", &format!("slip,dp_measured_kn,te_measured_pct\n0.1,{secret},3\n0.2,1,2\n"));
    let mut c = json("problems/kubota-rc20p-calibrate.json");
    c["calibrate"]["data"] = serde_json::json!("bad.csv");
    c["calibrate"].as_object_mut().unwrap().remove("columns");
    c["calibrate"].as_object_mut().unwrap().remove("reference");
    c["calibrate"].as_object_mut().unwrap().remove("tradeoff");
    let p = write(dir.path(), "badcsv.json", &c.to_string());
    let o = run_in(dir.path(), &["calibrate", &p]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains(&format!("`{}…` is not a finite number", "s".repeat(40))), "{e}");
    assert!(e.len() < 400, "{e}");
    // figures: a root without the bundled problems creates no output folder.
    let out = dir.path().join("figs");
    let o = run_in(dir.path(), &["figures", "--root", dir.path().to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
}

// 9. --out sets are swapped in whole; a failed run leaves the old set and no temporary file.
#[test]
fn out_sets_are_atomic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("set");
    let max_te = repo("problems/sepang-max-te.json");
    let o = run_in(dir.path(), &["solve", max_te.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(names(dir.path()), ["set"]);
    assert_eq!(
        names(&out),
        [
            "design.csv",
            "design.svg",
            "problem.json",
            "report.html",
            "report.md",
            "result.json",
            "slip.svg",
            "tornado.svg"
        ]
    );
    // The old set: marked, so that a change would show.
    for f in ["report.md", "result.json"] {
        std::fs::write(out.join(f), format!("old {f}")).unwrap();
    }
    // A folder in the way of design.csv: the run fails and changes nothing.
    std::fs::remove_file(out.join("design.csv")).unwrap();
    std::fs::create_dir(out.join("design.csv")).unwrap();
    std::fs::write(out.join("design.csv").join("keep"), "x").unwrap();
    let o = run_in(dir.path(), &["solve", max_te.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("in the way"), "{}", stderr(&o));
    for f in ["report.md", "result.json"] {
        assert_eq!(std::fs::read_to_string(out.join(f)).unwrap(), format!("old {f}"));
    }
    assert_eq!(
        names(&out),
        [
            "design.csv",
            "design.svg",
            "problem.json",
            "report.html",
            "report.md",
            "result.json",
            "slip.svg",
            "tornado.svg"
        ]
    );
    assert_eq!(names(dir.path()), ["set"]);
    // calibrate's set into a path whose parent is a file: fails, leaves nothing.
    let file = dir.path().join("file");
    std::fs::write(&file, "keep").unwrap();
    let cal = repo("problems/kubota-rc20p-calibrate.json");
    let bad = file.join("sub");
    let o = run_in(dir.path(), &["calibrate", cal.to_str().unwrap(), "--out", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(names(dir.path()), ["file", "set"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
}

// 10. Messages: compact numbers, short echoes, named fields, the shape of notes.
#[test]
fn messages_are_compact_and_name_the_fields() {
    let dir = tempfile::tempdir().unwrap();
    let t6 = repo("problems/sepang-table6.json");
    let o = run_in(dir.path(), &["plot", "slip", t6.to_str().unwrap(), "--weights=1e308", "--out", "x.svg"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("= 1e308 ") && e.len() < 200, "{e}");

    let mut v = json("problems/sepang-max-te.json");
    let key = "k".repeat(1_000_000);
    v["constraints"][&key] = serde_json::json!({"max": 1});
    let p = write(dir.path(), "key.json", &v.to_string());
    let o = run_in(dir.path(), &["solve", &p]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(e.len() < 2000 && e.contains(&format!("`{}…`", "k".repeat(60))), "{} bytes", e.len());

    let mut v = json("problems/sepang-table6.json");
    v["design"]["weight_kn"] = serde_json::json!(200);
    v["design"]["idler_diameter_m"] = serde_json::json!(0.1);
    let p = write(dir.path(), "buried.json", &v.to_string());
    let o = run_in(dir.path(), &["eval", &p]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for f in ["idler_diameter_m", "weight_kn", "track_width_m", "contact_length_m", "cg_offset_m"] {
        assert!(e.contains(f), "{f} not in {e}");
    }

    for notes in [serde_json::json!(5), serde_json::json!(["a", 3])] {
        let mut v = json("problems/sepang-table6.json");
        v["notes"] = notes;
        let p = write(dir.path(), "notes.json", &v.to_string());
        let o = run_in(dir.path(), &["eval", &p]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains("a string or an array of strings") && !e.contains("untagged"), "{e}");
    }
}

// 7. The work the budget counts for a bundled problem at the default settings.
#[test]
fn the_default_solve_is_far_inside_the_work_budget() {
    let p = trackopt::problem::Problem::from_file(&repo("problems/sepang-max-te.json")).unwrap();
    let spec = trackopt::opt::spec::OptSpec::from_problem(p).unwrap();
    assert_eq!(spec.branches().len(), 48);
    // 7 continuous variables: 2·7 + 7·10/2 + 2 = 51 evaluations per SQP iteration, and
    // 64 + 8·7 + 3·60 = 300 iterations per branch.
    assert_eq!(spec.per_sqp_iteration(), 51);
    assert_eq!(spec.work(), 48.0 * (24.0 * 30.0 + 150.0 + 300.0 * 51.0));
    assert!(spec.work() * 50.0 < trackopt::opt::spec::MAX_SOLVER_WORK);
}
