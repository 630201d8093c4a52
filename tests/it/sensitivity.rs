//! `trackopt sensitivity`: determinism, bad sample counts, a solve result as input, and what it
//! says about the bundled problem.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs the binary in a fresh temporary folder, so that nothing it writes lands in the repository.
fn run(args: &[&str], threads: &str) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
        .current_dir(cwd.path())
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap()
}

fn max_te() -> String {
    repo("problems/sepang-max-te.json").to_str().unwrap().to_owned()
}

#[test]
fn identical_results_whatever_the_thread_count() {
    let args = ["sensitivity", &max_te(), "--samples", "256", "--format", "json"];
    let a = run(&args, "1");
    assert_eq!(a.status.code(), Some(0), "{}", String::from_utf8_lossy(&a.stderr));
    let b = run(&args, "2");
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn bad_sample_counts_are_refused_before_any_work() {
    for n in ["0", "1000", "1099511627776", "8"] {
        let o = run(&["sensitivity", &max_te(), "--samples", n], "2");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--samples {n}: {err}");
        assert!(err.contains(&format!("--samples {n}")) && err.contains("power of two"), "{err}");
    }
    let o = run(&["sensitivity", &max_te(), "--samples", "many"], "2");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn analyses_a_solve_result_and_names_bad_distributions() {
    let o = run(
        &[
            "sensitivity",
            &max_te(),
            "--design",
            repo("results/sepang-max-te/result.json").to_str().unwrap(),
            "--samples",
            "64",
            "--format",
            "json",
        ],
        "2",
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["design_source"].as_str().unwrap().ends_with("result.json"));
    assert_eq!(v["shadow_prices"].as_array().unwrap().len(), 0, "no solve ran");

    let dir = tempfile::tempdir().unwrap();
    let mut p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(max_te()).unwrap()).unwrap();
    p["sensitivity"] = serde_json::json!({"distributions": {"cohesion": {"sd": 0.1}}});
    let path = dir.path().join("p.json");
    std::fs::write(&path, p.to_string()).unwrap();
    let o = run(&["sensitivity", path.to_str().unwrap()], "2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("sensitivity.distributions.cohesion") && err.contains("cohesion_kpa"), "{err}");
    p["sensitivity"] = serde_json::json!({"distributions": {"cohesion_kpa": {"sd": -1.0}}});
    std::fs::write(&path, p.to_string()).unwrap();
    let o = run(&["sensitivity", path.to_str().unwrap()], "2");
    assert_eq!(o.status.code(), Some(2));
    p["sensitivity"] = serde_json::json!({"sample": 64});
    std::fs::write(&path, p.to_string()).unwrap();
    let o = run(&["sensitivity", path.to_str().unwrap()], "2");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(2) && err.contains("unknown field `sample`"), "{err}");
}

#[test]
fn the_optimum_is_more_reliable_than_table6_but_not_robust() {
    let o = run(&["sensitivity", &max_te(), "--samples", "1024", "--format", "json"], "2");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sink = v["reliability"].as_array().unwrap().iter().find(|r| r["constraint"] == "max_sinkage_m").unwrap();
    let (opt, t6) = (sink["chosen_p"].as_f64().unwrap(), sink["given_p"].as_f64().unwrap());
    assert!(opt > t6 + 0.3, "optimum {opt} vs Table 6 {t6}");
    assert!(opt < 0.95, "the optimum uses the sinkage limit fully at the design terrain: {opt}");
    // Issue 24 item 8: a limit that does not depend on the terrain holds on every draw the model
    // accepts (not on 1 − the refused share), and the refused share is reported on its own.
    let text = String::from_utf8_lossy(&run(&["sensitivity", &max_te(), "--samples", "1024", "--wide"], "2").stdout)
        .into_owned();
    let fluct = v["reliability"].as_array().unwrap().iter().find(|r| r["constraint"] == "speed_fluctuation").unwrap();
    assert_eq!(fluct["terrain_independent"], true);
    assert_eq!(fluct["chosen_p_accepted"].as_f64(), Some(1.0));
    assert_eq!(fluct["given_p_accepted"].as_f64(), Some(1.0));
    let refused = 1.0 - v["accepted_chosen"].as_f64().unwrap();
    assert!(refused > 0.0, "some draws bury a wheel: {refused}");
    assert!((fluct["chosen_p"].as_f64().unwrap() - (1.0 - refused)).abs() < 1e-12);
    let row = text.lines().find(|l| l.starts_with("| `speed_fluctuation`")).expect("a row");
    assert!(row.contains("(does not depend on the terrain)") && row.contains("1.0000 ± 0.0000"), "{row}");
    let refused_row = text.lines().find(|l| l.contains("share of draws the model refuses")).expect("its own row");
    assert!(refused_row.contains(&format!("{refused:.4}")), "{refused_row}");
    // Friction angle and peat stiffness drive η (total Sobol indices).
    let mut sob: Vec<(String, f64)> = v["sobol"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["metric"] == "tractive_efficiency")
        .map(|r| (r["parameter"].as_str().unwrap().to_owned(), r["total"].as_f64().unwrap()))
        .collect();
    sob.sort_by(|a, b| b.1.partial_cmp(&a.1).unwrap());
    assert_eq!(sob[0].0, "friction_angle_deg");
    assert_eq!(sob[1].0, "peat_stiffness_kn_m3");
}
