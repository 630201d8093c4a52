//! Versioned, readable results: every JSON output validates against the JSON Schema that
//! `trackopt schema KIND` prints, carries `schema_version`, and reads back into its Rust type
//! unchanged; the committed `results/` validate too.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_owned()
}

/// Runs the binary in `cwd` (a temporary folder).
fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd).args(args).output().expect("the binary runs")
}

fn json_of(o: &Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

/// The schema `trackopt schema KIND` prints, compiled.
fn validator(kind: &str, cwd: &Path) -> jsonschema::Validator {
    let schema = json_of(&run(&["schema", kind], cwd));
    assert_eq!(schema["$schema"], "https://json-schema.org/draft/2020-12/schema", "{kind}");
    jsonschema::validator_for(&schema).unwrap_or_else(|e| panic!("`schema {kind}` is no valid JSON Schema: {e}"))
}

#[track_caller]
fn assert_valid(v: &jsonschema::Validator, instance: &Value, what: &str) {
    let errors: Vec<String> =
        v.iter_errors(instance).take(10).map(|e| format!("at `{}`: {e}", e.instance_path())).collect();
    assert!(errors.is_empty(), "{what} does not validate against its schema:\n{}", errors.join("\n"));
}

/// A result read back into its Rust type writes the same JSON.
#[track_caller]
fn assert_reads_back<T: serde::de::DeserializeOwned + serde::Serialize>(value: &Value, what: &str) {
    let text = serde_json::to_string(value).unwrap();
    let read: T = trackopt::api::parse_result(&text, Path::new(what)).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(&serde_json::to_value(&read).unwrap(), value, "{what} reads back into its type unchanged");
}

/// The schema kind of a committed result file, by its name (and `calibrate` in its folder).
fn kind_of(path: &Path) -> Option<&'static str> {
    let dir = path.parent().unwrap().file_name().unwrap().to_string_lossy();
    match path.file_name().unwrap().to_str().unwrap() {
        "result.json" if dir.contains("calibrate") => Some("calibrate"),
        "result.json" => Some("result"),
        "sensitivity.json" => Some("sensitivity"),
        "coverage.json" => Some("coverage"),
        "problem.json" => Some("problem"),
        // A calibrated terrain: a terrain file (input, like data/), not a result.
        "calibrated.json" => None,
        other => panic!("{}: a results/ JSON file no test knows the kind of ({other})", path.display()),
    }
}

#[test]
fn every_committed_result_validates_against_its_schema() {
    let cwd = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for dir in std::fs::read_dir(repo("results")).unwrap() {
        let dir = dir.unwrap().path();
        if dir.is_dir() {
            for f in std::fs::read_dir(&dir).unwrap() {
                let f = f.unwrap().path();
                if f.extension().is_some_and(|e| e == "json") {
                    files.push(f);
                }
            }
        }
    }
    files.sort();
    let mut checked = std::collections::BTreeMap::<&str, usize>::new();
    for f in &files {
        let Some(kind) = kind_of(f) else { continue };
        let value: Value = serde_json::from_str(&std::fs::read_to_string(f).unwrap()).unwrap();
        assert_valid(&validator(kind, cwd.path()), &value, &f.display().to_string());
        let name = f.display().to_string();
        // Every committed result carries the version and reads back into its type unchanged.
        if kind != "problem" {
            assert_eq!(value["schema_version"], trackopt::SCHEMA_VERSION, "{name}");
        }
        match kind {
            "result" => assert_reads_back::<trackopt::api::SolveResult>(&value, &name),
            "sensitivity" => assert_reads_back::<trackopt::Sensitivity>(&value, &name),
            "calibrate" => assert_reads_back::<trackopt::Calibration>(&value, &name),
            "coverage" => assert_reads_back::<trackopt::CoverageFront>(&value, &name),
            _ => {}
        }
        *checked.entry(kind).or_default() += 1;
    }
    // Every kind the committed results hold was met.
    for kind in ["result", "sensitivity", "calibrate", "coverage", "problem"] {
        assert!(checked.get(kind).is_some_and(|&n| n > 0), "no committed `{kind}` JSON checked: {checked:?}");
    }
}

#[test]
fn fresh_outputs_carry_the_version_validate_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    let table6 = s(&repo("problems/sepang-table6.json"));
    let max_te = s(&repo("problems/sepang-max-te.json"));
    let buildable = s(&repo("problems/sepang-buildable.json"));
    let kubota = s(&repo("problems/kubota-rc20p.json"));
    let out = cwd.join("solved");
    let runs: Vec<(&str, Vec<&str>)> = vec![
        ("eval", vec!["eval", &table6, "--format", "json"]),
        ("sweep", vec!["sweep", &table6, "--format", "json"]),
        ("result", vec!["solve", &max_te, "--format", "json"]),
        ("validate", vec!["validate", &kubota, "--format", "json"]),
        ("sensitivity", vec!["sensitivity", &max_te, "--samples", "64", "--format", "json"]),
        ("metrics", vec!["metrics", "--format", "json"]),
        ("reproduce", vec!["reproduce", "--format", "json"]),
        (
            "map",
            vec![
                "map",
                &buildable,
                "--x",
                "weight_kn=12:30:3",
                "--y",
                "cohesion_kpa=0.5:3:3",
                "--design",
                &table6,
                "--design",
                &buildable,
                "--format",
                "json",
            ],
        ),
    ];
    for (kind, args) in &runs {
        let v = json_of(&run(args, cwd));
        assert_eq!(v["schema_version"], trackopt::SCHEMA_VERSION, "{kind}");
        assert_valid(&validator(kind, cwd), &v, kind);
        match *kind {
            "eval" => assert_reads_back::<trackopt::Evaluation>(&v, kind),
            "sweep" => assert_reads_back::<trackopt::Sweep>(&v, kind),
            "result" => assert_reads_back::<trackopt::api::SolveResult>(&v, kind),
            "validate" => assert_reads_back::<trackopt::Validation>(&v, kind),
            "map" => assert_reads_back::<trackopt::MapResult>(&v, kind),
            "sensitivity" => assert_reads_back::<trackopt::Sensitivity>(&v, kind),
            "reproduce" => assert_reads_back::<trackopt::Reproduction>(&v, kind),
            "metrics" => assert_reads_back::<trackopt::Metrics>(&v, kind),
            _ => {}
        }
    }
    // `solve --out`: result.json is the same JSON, and reads back from its file.
    let o = run(&["solve", &max_te, "--out", &s(&out)], cwd);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let r = trackopt::api::SolveResult::read(&out.join("result.json")).unwrap();
    assert_eq!(r.schema_version, trackopt::SchemaVersion::CURRENT);
    assert_eq!(r.status, trackopt::Status::HeuristicOptimal);
    assert!(r.objective.value > 0.79, "{}", r.objective.value);
}

#[test]
fn the_library_result_is_the_json() {
    let problem = trackopt::Problem::from_path(repo("problems/sepang-max-te.json")).unwrap();
    let solution = trackopt::solve(&problem, &trackopt::SolveOptions::default(), &trackopt::Quiet).unwrap();
    let result = solution.result();
    assert_eq!(serde_json::to_value(&solution).unwrap(), serde_json::to_value(&result).unwrap());
    assert_eq!(result.objective.value, solution.objective());
}

#[test]
fn a_newer_major_is_refused_by_name_and_an_unversioned_result_reads() {
    let dir = tempfile::tempdir().unwrap();
    let committed = repo("results/sepang-max-te/result.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&committed).unwrap()).unwrap();
    // Written before versioning: no `schema_version`. It reads, as the README's users have it.
    v.as_object_mut().unwrap().remove("schema_version");
    let old = dir.path().join("old.json");
    std::fs::write(&old, v.to_string()).unwrap();
    let r = trackopt::api::SolveResult::read(&old).unwrap();
    assert_eq!(r.schema_version, trackopt::SchemaVersion::UNVERSIONED);
    let o = run(&["eval", &s(&repo("problems/sepang-max-te.json")), "--design", &s(&old)], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    // A newer major: refused by `--design` and by the reader, naming the version.
    v["schema_version"] = "2.0".into();
    let new = dir.path().join("new.json");
    std::fs::write(&new, v.to_string()).unwrap();
    let e = trackopt::api::SolveResult::read(&new).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e.to_string().contains("schema_version \"2.0\" is newer than this trackopt reads"), "{e}");
    let o = run(&["eval", &s(&repo("problems/sepang-max-te.json")), "--design", &s(&new)], dir.path());
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("schema_version \"2.0\" is newer"), "{err}");
}

#[test]
fn schema_kinds_and_the_default() {
    let dir = tempfile::tempdir().unwrap();
    let bare = json_of(&run(&["schema"], dir.path()));
    assert_eq!(bare, json_of(&run(&["schema", "problem"], dir.path())), "bare `schema` is the problem's");
    assert_eq!(bare["title"], "ProblemFile");
    let o = run(&["schema", "reslut"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("result"));
}

#[test]
fn the_python_typeddicts_are_generated_from_these_schemas() {
    // python/trackopt/results.py equals a fresh generation from `trackopt schema KIND`.
    let o = Command::new("python3")
        .arg(repo("scripts/gen-typeddicts.py"))
        .arg("--check")
        .env("TRACKOPT_BIN", env!("CARGO_BIN_EXE_trackopt"))
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .expect("python3 runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}
