//! Issue 33: every status proven as stated, a time limit, and Ctrl-C.
//!
//! The branch statuses (`heuristic_optimal` when a branch is bounded heuristically, `optimal`
//! with every branch searched or pruned by a proof), the chance target held by the Wilson lower
//! bound, the rounded design verified by its own Monte Carlo, the intervals of P(GO), the time
//! limit (library and CLI) and SIGINT to a child `trackopt`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use trackopt::control::{Control, StopReason};
use trackopt::opt::solve::{BranchStatus, StatusReason};
use trackopt::{Problem, SolveOptions, Status};

const BIN: &str = env!("CARGO_BIN_EXE_trackopt");

fn problem_json(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(format!("problems/{name}.json")).unwrap()).unwrap()
}

/// `problems/NAME.json` with `edit` applied, written into `dir`.
fn edited(dir: &Path, name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut v = problem_json(name);
    edit(&mut v);
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

fn solver(v: &mut Value) -> &mut serde_json::Map<String, Value> {
    let o = v.as_object_mut().unwrap();
    o.entry("solver").or_insert_with(|| serde_json::json!({})).as_object_mut().unwrap()
}

#[test]
fn heuristic_bounding_is_not_called_optimal() {
    let p = Problem::from_path("problems/sepang-max-te.json").unwrap();
    let s = trackopt::solve(&p, &SolveOptions::default(), &trackopt::Quiet).unwrap();
    let c = s.certificate();
    assert!(c.branches_bounded_heuristically > 0, "{c:?}");
    assert_eq!(s.status(), Status::HeuristicOptimal, "{}", s.status_reason());
    assert_eq!(s.reason(), StatusReason::HeuristicBounding);
    assert_eq!(
        c.branches,
        c.branches_solved + c.branches_pruned_by_proof + c.branches_bounded_heuristically + c.branches_not_searched
    );
    let bounded = s.optimum().branches.iter().filter(|b| b.status == BranchStatus::Bounded).count();
    assert_eq!(bounded, c.branches_bounded_heuristically);
    assert!(c.kkt_met && c.kkt_residual.unwrap() <= c.kkt_tolerance && c.starts_agreeing >= 2, "{c:?}");
    // The JSON: the reason as a word, the sentence beside it, the certificate.
    let v = serde_json::to_value(&s).unwrap();
    assert_eq!(v["status"], "heuristic_optimal");
    assert_eq!(v["status_reason"], "heuristic_bounding");
    assert!(v["status_detail"].as_str().unwrap().contains("not a proof"));
    assert_eq!(v["certificate"]["branches_bounded_heuristically"], c.branches_bounded_heuristically);
    // The headline says it in one line.
    let text = trackopt::commands::solve::report::status_line(s.optimum());
    assert!(text.starts_with("**Status: heuristic optimal**") && !text.contains('\n'), "{text}");
}

#[test]
fn searching_every_branch_earns_optimal() {
    let dir = tempfile::tempdir().unwrap();
    let path = edited(dir.path(), "sepang-max-te", |v| {
        solver(v).insert("exhaustive".into(), Value::Bool(true));
    });
    let s = trackopt::solve(&Problem::from_path(&path).unwrap(), &SolveOptions::default(), &trackopt::Quiet).unwrap();
    let c = s.certificate();
    assert_eq!(s.status(), Status::Optimal, "{}", s.status_reason());
    assert_eq!(s.reason(), StatusReason::KktAndMultistart);
    assert_eq!(c.branches_bounded_heuristically, 0);
    assert_eq!(c.branches_solved + c.branches_pruned_by_proof, c.branches);
    // The same optimum as the heuristic search's.
    let h = trackopt::solve(
        &Problem::from_path("problems/sepang-max-te.json").unwrap(),
        &SolveOptions::default(),
        &trackopt::Quiet,
    )
    .unwrap();
    assert!((s.objective() - h.objective()).abs() <= 1e-7 * h.objective().abs());
}

#[test]
fn the_chance_target_is_met_by_the_lower_confidence_bound() {
    use trackopt::opt::reliability::verified_interval;
    use trackopt::stats::wilson_interval;
    // 190 040 of 200 000 (0.9502) was `meets` under the old rule (p ≥ target − 3 SE); its 95 %
    // Wilson lower bound is below 0.95.
    let p = trackopt::gsa::Probability { p: 0.9502, se: (0.9502f64 * 0.0498 / 200_000.0).sqrt() };
    assert!(p.p >= 0.95 - 3.0 * p.se);
    let i = verified_interval(p, 200_000, 0.95);
    assert_eq!(i, wilson_interval(190_040, 200_000, 0.95));
    assert!(i.low < 0.95 && i.high > 0.9502, "{i:?}");

    // The robust problem: the lower bound, at the level the report states, decides.
    let s = trackopt::solve(
        &Problem::from_path("problems/sepang-robust.json").unwrap(),
        &SolveOptions::default(),
        &trackopt::Quiet,
    )
    .unwrap();
    let r = s.optimum().reliability.as_ref().unwrap();
    let ch = s.certificate().chance.unwrap();
    assert_eq!(r.confidence, 0.95);
    assert_eq!(ch.lower_bound, r.achieved_interval.low);
    assert!(r.achieved_interval.low <= r.achieved && r.achieved <= r.achieved_interval.high);
    assert_eq!(r.meets_target, r.achieved_interval.low >= r.target);
    assert!(r.meets_target, "{r:?}");
    assert_ne!(s.status(), Status::Infeasible);
    let text = trackopt::commands::solve::report::status_line(s.optimum());
    assert!(text.contains("95 % lower confidence bound"), "{text}");
}

#[test]
fn a_confidence_level_outside_0_1_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = edited(dir.path(), "sepang-robust", |v| {
        v["reliability"]["confidence"] = serde_json::json!(1.0);
    });
    let e = Problem::from_path(&path).unwrap_err();
    assert!(e.to_string().contains("reliability.confidence = 1"), "{e}");
    assert_eq!(e.exit_code(), 2);
}

#[test]
fn the_rounded_design_is_verified_under_a_chance_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let path = edited(dir.path(), "sepang-robust", |v| {
        solver(v).insert("round".into(), serde_json::json!(0.01));
    });
    let s = trackopt::solve(&Problem::from_path(&path).unwrap(), &SolveOptions::default(), &trackopt::Quiet).unwrap();
    let r = s.rounded().expect("a rounded design");
    let v = r.reliability.expect("the rounded design's own Monte Carlo");
    assert!(v.achieved_interval.low <= v.achieved && v.achieved <= v.achieved_interval.high);
    assert_eq!(v.meets_target, v.achieved_interval.low >= 0.95);
    // Its own draws, not the optimum's number copied: a different design gives a different count
    // unless the rounding moved nothing.
    let unrounded = s.optimum().reliability.as_ref().unwrap().achieved;
    if r.design != *s.design() {
        assert_ne!(v.achieved, unrounded);
    }
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(json["rounded"]["reliability"]["achieved"], v.achieved);
}

#[test]
fn p_go_has_a_wilson_interval_even_at_zero_and_one() {
    let out = Command::new(BIN)
        .args(["map", "problems/sepang-max-te.json", "--units", "data/sepang-units.csv", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let units = v["layers"][0]["units"].as_array().or_else(|| v["units"].as_array()).expect("units");
    assert!(!units.is_empty());
    for u in units {
        let (p, lo, hi) =
            (u["p_go"].as_f64().unwrap(), u["p_go_low"].as_f64().unwrap(), u["p_go_high"].as_f64().unwrap());
        assert!(lo <= p && p <= hi, "{u}");
        // Never a zero-width interval, whatever the SE says at 0 or 1.
        assert!(hi - lo > 0.0, "{u}");
    }
}

#[test]
fn a_time_limit_returns_the_best_design_found_with_what_was_not_searched() {
    let dir = tempfile::tempdir().unwrap();
    // Every branch searched: far longer than the limit.
    let path = edited(dir.path(), "sepang-max-te-wide", |v| {
        solver(v).insert("exhaustive".into(), Value::Bool(true));
    });
    let started = Instant::now();
    let out = Command::new(BIN)
        .args(["solve", path.to_str().unwrap(), "--time-limit", "0.05", "--format", "json"])
        .output()
        .unwrap();
    let wall = started.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("warning: time limit reached"), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "time_limit");
    assert_eq!(v["status_reason"], "time_limit");
    assert_eq!(v["certificate"]["stopped"], "time_limit");
    assert!(v["certificate"]["branches_not_searched"].as_u64().unwrap() > 0, "{}", v["certificate"]);
    assert!(v["certificate"]["feasible"].as_bool().unwrap());
    assert!(v["constraints"].as_array().unwrap().iter().all(|c| c["margin"].as_f64().unwrap() >= -1e-9));
    let not_searched = v["integer_branches"].as_array().unwrap().iter().filter(|b| b["status"] == "not_searched");
    assert_eq!(not_searched.count() as u64, v["certificate"]["branches_not_searched"].as_u64().unwrap());
    // Not a speed assertion: a solve that ignored the limit would take many seconds.
    assert!(wall < Duration::from_secs(20), "{wall:?}");
}

#[test]
fn bad_time_limits_are_refused_naming_the_field() {
    let out = Command::new(BIN).args(["solve", "problems/sepang-max-te.json", "--time-limit", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--time-limit = 0"));
    let dir = tempfile::tempdir().unwrap();
    let path = edited(dir.path(), "sepang-max-te", |v| {
        solver(v).insert("time_limit_s".into(), serde_json::json!(-1.0));
    });
    let e = Problem::from_path(&path).and_then(|p| trackopt::solve(&p, &SolveOptions::default(), &trackopt::Quiet));
    let e = e.expect_err("refused");
    assert!(e.to_string().contains("solver.time_limit_s = -1"), "{e}");
    assert_eq!(e.exit_code(), 2);
}

/// Stops as soon as asked.
struct Now;
impl Control for Now {
    fn should_stop(&self) -> Option<StopReason> {
        Some(StopReason::Interrupted)
    }
}

#[test]
fn a_rust_caller_stops_a_run_through_the_control_trait() {
    let p = Problem::from_path("problems/sepang-max-te.json").unwrap();
    let e = trackopt::solve(&p, &SolveOptions::default(), &Now).expect_err("interrupted");
    assert!(matches!(e, trackopt::Error::Interrupted(_)), "{e}");
    assert_eq!(e.exit_code(), 130);
    let e = trackopt::sensitivity(&p, &Default::default(), &Now).expect_err("interrupted");
    assert!(matches!(e, trackopt::Error::Interrupted(_)), "{e}");
}

/// Runs `trackopt ARGS`, sends SIGINT after `delay`, and returns (exit code, stderr, time from
/// the signal to the exit).
fn interrupted(args: &[&str], delay: Duration) -> (Option<i32>, String, Duration) {
    let child = Command::new(BIN).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(delay);
    let sent = Instant::now();
    // SAFETY: kill(2) on the pid of a child this test spawned and has not yet waited for.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(rc, 0);
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned(), sent.elapsed())
}

#[test]
fn sigint_stops_a_long_sensitivity_writes_nothing_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // About 15 s of work on the shared machine.
    let args = ["sensitivity", "problems/sepang-max-te.json", "--samples", "65536", "--out", out.to_str().unwrap()];
    let (code, err, after) = interrupted(&args, Duration::from_millis(1500));
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted: stopped the sensitivity analysis; nothing was written"), "{err}");
    assert!(!out.exists(), "a partial --out folder");
    // Not a speed assertion: the uninterrupted run takes many seconds more.
    assert!(after < Duration::from_secs(5), "{after:?}");
}

#[test]
fn sigint_stops_a_solve() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let (code, err, _) = interrupted(
        &["solve", "problems/sepang-robust.json", "--out", out.to_str().unwrap()],
        Duration::from_millis(300),
    );
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted: stopped the"), "{err}");
    assert!(!out.exists());
}
