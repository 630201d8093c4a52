//! `trackopt solve`: quality against an independent method, multipliers, determinism,
//! infeasible problems and bad problem files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use trackopt::model::{evaluate, sprocket_diameter_from_teeth, Design, Operating, Variant};
use trackopt::opt::optimise as solve;
use trackopt::opt::solve::Status;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

use crate::oracle;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn spec_with_seed(file: &str, seed: u64) -> OptSpec {
    let text = std::fs::read_to_string(repo(file)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["solver"]["seed"] = seed.into();
    let p = Problem::from_json(&v.to_string(), &repo(file)).unwrap();
    OptSpec::from_problem(p).unwrap()
}

/// An independent optimum of `sepang-max-te`, sharing no code with the pipeline: a coarse
/// exhaustive grid over the seven continuous variables for every (n, z), the best grid points
/// polished by COBYLA (the `cobyla` crate, a translation of NLopt's), on the model itself.
fn reference_max_te() -> (f64, u32, u32) {
    let terrain = trackopt::model::preset("sepang-undrained-design").unwrap().terrain;
    // Bounds of sepang-max-te.json: B, L, H, D_fi, T_p, D_r, e.
    let lo = [0.20, 1.30, 0.02, 0.30, 0.08, 0.15, -0.30];
    let hi = [0.40, 2.20, 0.06, 0.60, 0.15, 0.35, 0.30];
    let design = |u: &[f64], n: u32, z: u32| {
        let x: Vec<f64> = (0..7).map(|i| lo[i] + u[i].clamp(0.0, 1.0) * (hi[i] - lo[i])).collect();
        let tp = x[4];
        Design {
            track_width_m: x[0],
            contact_length_m: x[1],
            grouser_height_m: x[2],
            idler_diameter_m: x[3],
            track_pitch_m: tp,
            road_wheel_diameter_m: x[5],
            cg_offset_m: x[6],
            road_wheels: n,
            sprocket_teeth: Some(z),
            sprocket_pitch_diameter_m: sprocket_diameter_from_teeth(tp, z),
            ..Design::table6()
        }
    };
    // Constraint values c_k ≥ 0 (scaled), objective −η; refused designs are very bad.
    let eval = |u: &[f64], n: u32, z: u32| -> Option<(f64, [f64; 6])> {
        let d = design(u, n, z);
        let p = evaluate(&d, &terrain, &Operating { slip: 0.10 }, Variant::Default).ok()?;
        let s = p.wheel_spacing_to_pitch;
        Some((
            -p.tractive_efficiency,
            [
                (0.10 - p.max_sinkage_m) / 0.10,
                (17.0 - p.ground_pressure_kpa) / 17.0,
                (p.speed_fluctuation - 0.0275) / 0.0275,
                (0.0372 - p.speed_fluctuation) / 0.0372,
                p.road_wheel_fit_m,
                (s - 2.0).min(2.5 - s) / 2.0,
            ],
        ))
    };
    let mut best = (f64::NEG_INFINITY, 0, 0);
    for n in 4..=9 {
        for z in 9..=16 {
            // δ = 1 − cos(π/z) must lie in [0.0275, 0.0372].
            let delta = 1.0 - (std::f64::consts::PI / f64::from(z)).cos();
            if !(0.0275..=0.0372).contains(&delta) {
                continue;
            }
            // Grid: 4 levels per variable.
            let levels = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
            let mut pts: Vec<(f64, Vec<f64>)> = Vec::new();
            for idx in 0..4usize.pow(7) {
                let u: Vec<f64> = (0..7).map(|i| levels[(idx / 4usize.pow(i as u32)) % 4]).collect();
                if let Some((f, c)) = eval(&u, n, z) {
                    if c.iter().all(|&ci| ci >= 0.0) {
                        pts.push((f, u));
                    }
                }
            }
            pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
            for (_, u0) in pts.iter().take(3) {
                let f = |u: &[f64], _: &mut ()| eval(u, n, z).map_or(1e3, |r| r.0);
                let cons: Vec<Box<dyn cobyla::Func<()>>> = (0..6)
                    .map(|k| {
                        Box::new(move |u: &[f64], _: &mut ()| eval(u, n, z).map_or(-1e3, |r| r.1[k]))
                            as Box<dyn cobyla::Func<()>>
                    })
                    .collect();
                let cref: Vec<&dyn cobyla::Func<()>> = cons.iter().map(|c| c.as_ref()).collect();
                let stop = cobyla::StopTols { ftol_rel: 1e-14, ftol_abs: 1e-15, xtol_rel: 1e-12, ..Default::default() };
                let bounds = vec![(0.0, 1.0); 7];
                let res = cobyla::minimize(f, u0, &bounds, &cref, (), 20_000, cobyla::RhoBeg::All(0.1), Some(stop));
                let (x, _) = match res {
                    Ok((_, x, v)) => (x, v),
                    Err((_, x, v)) => (x, v),
                };
                if let Some((fv, c)) = eval(&x, n, z) {
                    if c.iter().all(|&ci| ci >= -1e-9) && -fv > best.0 {
                        best = (-fv, n, z);
                    }
                }
            }
        }
    }
    best
}

#[test]
fn pipeline_reaches_the_independent_optimum_for_seeds_1_to_20() {
    let (eta_ref, n_ref, z_ref) = reference_max_te();
    assert!(eta_ref > 0.75, "reference {eta_ref}");
    for seed in 1..=20 {
        let spec = spec_with_seed("problems/sepang-max-te.json", seed);
        let s = solve(&spec, &|| {}).unwrap();
        // 10 of the 48 branches are skipped by the heuristic relaxation bound: not a proof.
        assert_eq!(s.status, Status::HeuristicOptimal, "seed {seed}");
        assert!(s.certificate.branches_bounded_heuristically > 0, "seed {seed}");
        assert!(
            s.objective >= eta_ref - 1e-6,
            "seed {seed}: pipeline {} < reference {eta_ref} (n = {n_ref}, z = {z_ref})",
            s.objective
        );
        assert!(
            s.objective <= eta_ref + 1e-6,
            "seed {seed}: pipeline {} beats the reference {eta_ref} by > 1e-6",
            s.objective
        );
        assert_eq!((s.design.road_wheels, s.design.sprocket_teeth), (n_ref, Some(z_ref)), "seed {seed}");
    }
}

fn spec_of(path: &Path, seed: u64, exhaustive: bool) -> OptSpec {
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["solver"]["seed"] = seed.into();
    v["solver"]["exhaustive"] = exhaustive.into();
    OptSpec::from_problem(Problem::from_json(&v.to_string(), path).unwrap()).unwrap()
}

/// Issue 9's problem set (tests/problems and sepang-max-te): seeds 1–5 reach the oracle's
/// optimum, `optimal` comes only with two agreeing starts, and the exhaustive search finds the
/// bounded search's optimum. Seeds 1–40: scripts/robustness.sh.
#[test]
fn problem_set_seeds_1_to_5_reach_the_independent_optimum() {
    let files = oracle::problem_files(&repo(""));
    assert!(files.len() >= 9, "{files:?}");
    for file in &files {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let r = oracle::reference(&spec_of(file, 1, true)).unwrap_or_else(|| panic!("{name}: oracle found nothing"));
        for seed in 1..=5 {
            let spec = spec_of(file, seed, false);
            let s = solve(&spec, &|| {}).unwrap();
            let gap = oracle::gap(&spec, s.objective, r.objective);
            assert!(gap <= 1e-6, "{name} seed {seed}: {} short of the oracle's {r:?} by {gap:e}", s.objective);
            // The oracle is a coarse grid + COBYLA: the pipeline may not beat it by much.
            assert!(gap >= -1e-4, "{name} seed {seed}: {} beats the oracle's {r:?} by {:e}", s.objective, -gap);
            assert_ne!(s.status, Status::Infeasible, "{name} seed {seed}");
            if matches!(s.status, Status::Optimal | Status::HeuristicOptimal) {
                assert!(s.stats.starts_at_optimum >= 2, "{name} seed {seed}: optimal without two agreeing starts");
                // `optimal` only with no branch bounded heuristically.
                assert_eq!(
                    s.status == Status::Optimal,
                    s.certificate.branches_bounded_heuristically == 0,
                    "{name} seed {seed}"
                );
            } else {
                assert!(!s.status_reason.is_empty(), "{name} seed {seed}");
            }
            if seed == 1 {
                let e = solve(&spec_of(file, 1, true), &|| {}).unwrap();
                assert!(
                    (e.objective - s.objective).abs() <= 1e-7 * s.objective.abs(),
                    "{name}: exhaustive {} vs bounded {}",
                    e.objective,
                    s.objective
                );
                assert_eq!(e.stats.branches_bounded, 0, "{name}");
            }
        }
    }
}

/// 3–20 road wheels × 8–60 teeth: the bounded search skips most branches by its relaxations
/// and still finds the exhaustive search's optimum; every skipped branch says why.
#[test]
fn wide_integer_ranges_bounded_equals_exhaustive() {
    let file = repo("problems/sepang-max-te-wide.json");
    let b = solve(&spec_of(&file, 1, false), &|| {}).unwrap();
    let e = solve(&spec_of(&file, 1, true), &|| {}).unwrap();
    assert_eq!(b.branches.len(), 18 * 53);
    assert!((b.objective - e.objective).abs() <= 1e-7 * e.objective, "{} vs {}", b.objective, e.objective);
    assert_eq!((b.design.road_wheels, b.design.sprocket_teeth), (e.design.road_wheels, e.design.sprocket_teeth));
    assert!(b.stats.branches_bounded > 0 && b.stats.relaxations > 0);
    assert!(b.stats.evaluations * 4 < e.stats.evaluations, "{} vs {}", b.stats.evaluations, e.stats.evaluations);
    for br in &b.branches {
        use trackopt::opt::solve::BranchStatus;
        match br.status {
            BranchStatus::Pruned => assert!(br.reason.starts_with("proof: "), "{br:?}"),
            BranchStatus::Bounded => assert!(br.reason.starts_with("heuristic bound: "), "{br:?}"),
            _ => {}
        }
    }
}

#[test]
fn seed_flag_overrides_the_file() {
    let path = repo("problems/sepang-max-te.json");
    let run = |extra: &[&str]| {
        let o = bin().args(["solve", path.to_str().unwrap(), "--format", "json"]).args(extra).output().unwrap();
        assert_eq!(o.status.code(), Some(0));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = run(&["--seed", "7"]);
    assert_eq!(v["solver"]["seed"], 7);
    assert_eq!(run(&[])["solver"]["seed"], 1);
    assert_eq!(v["status_reason"], "heuristic_bounding");
    assert!(v["status_detail"].as_str().unwrap().contains("SQP starts"));
    assert!(v["solver"]["starts_at_optimum"].as_u64().unwrap() >= 2);
}

#[test]
fn shadow_prices_agree_with_re_solves() {
    for file in ["problems/sepang-max-te.json", "problems/sepang-min-footprint.json"] {
        let s = solve(&spec_with_seed(file, 1), &|| {}).unwrap();
        let active: Vec<_> = s.constraints.iter().filter(|c| c.active).collect();
        assert!(!active.is_empty(), "{file}: no active constraint");
        for c in active {
            let r = c.resolve_multiplier.expect("every active constraint is re-solved");
            assert!(
                (c.multiplier - r).abs() <= 1e-4 * c.multiplier.abs().max(1e-3),
                "{file} {}: dual {} vs re-solve {r}",
                c.name,
                c.multiplier
            );
        }
    }
}

#[test]
fn max_te_optimum_is_sinkage_bound_and_positive_price() {
    let s = solve(&spec_with_seed("problems/sepang-max-te.json", 1), &|| {}).unwrap();
    let sink = s.constraints.iter().find(|c| c.name == trackopt::model::Metric::MaxSinkageM).unwrap();
    assert!(sink.active && sink.multiplier > 0.0, "{sink:?}");
    assert!((s.performance.max_sinkage_m - 0.10).abs() < 1e-8);
    // Minimum footprint: the 17 kPa limit binds, so 2BL = W/17 exactly.
    let f = solve(&spec_with_seed("problems/sepang-min-footprint.json", 1), &|| {}).unwrap();
    assert!((f.objective - 19.62 / 17.0).abs() < 1e-6, "{}", f.objective);
    let p = f.constraints.iter().find(|c| c.name == trackopt::model::Metric::GroundPressureKpa).unwrap();
    // ∂(W/σ)/∂σ = −W/σ² at σ = 17.
    assert!((p.multiplier + 19.62 / 289.0).abs() < 1e-5, "{}", p.multiplier);
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
}

fn run_file(text: &str, args: &[&str]) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, text).unwrap();
    let mut cmd = bin();
    // Relative output paths land in the temporary folder, never in the repository.
    cmd.current_dir(dir.path()).arg("solve").arg(&path).args(args);
    (cmd.output().unwrap(), dir)
}

fn max_te() -> String {
    std::fs::read_to_string(repo("problems/sepang-max-te.json")).unwrap()
}

#[test]
fn same_seed_same_json_whatever_the_thread_count() {
    let path = repo("problems/sepang-max-te.json");
    let run = |threads: &str| {
        let o = bin()
            .args(["solve", path.to_str().unwrap(), "--format", "json"])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0));
        o.stdout
    };
    let a = run("1");
    assert_eq!(a, run("2"));
    assert_eq!(a, run("2"));
    let v: serde_json::Value = serde_json::from_slice(&a).unwrap();
    for k in ["status", "objective", "design", "performance", "constraints", "integer_branches", "solver"] {
        assert!(!v[k].is_null(), "{k} missing");
    }
    for k in ["evaluations", "qp_solves", "kkt_residual", "seed"] {
        assert!(!v["solver"][k].is_null(), "solver.{k} missing");
    }
    for c in v["constraints"].as_array().unwrap() {
        for k in ["name", "value", "lower", "upper", "active", "multiplier"] {
            assert!(c.get(k).is_some(), "constraint key {k} missing");
        }
    }
    for b in v["integer_branches"].as_array().unwrap() {
        for k in ["road_wheels", "sprocket_teeth", "objective", "feasible"] {
            assert!(b.get(k).is_some(), "branch key {k} missing");
        }
    }
}

#[test]
fn infeasible_problem_exits_3_with_the_conflicts() {
    let text = max_te()
        .replace("\"max_sinkage_m\": {\n      \"max\": 0.1\n    }", "\"max_sinkage_m\": {\n      \"max\": 0.01\n    }");
    assert_ne!(text, max_te(), "the replacement must apply");
    let (o, dir) = run_file(&text, &["--format", "json", "--out", "outdir"]);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["status"], "infeasible");
    let conflicts = v["conflicts"].as_array().unwrap();
    assert!(conflicts.iter().any(|c| c["name"].as_str().unwrap().starts_with("max_sinkage_m")), "{conflicts:?}");
    // The least-violation design is reported, and --out still writes its report.
    assert!(v["design"]["track_width_m"].is_number());
    let report = std::fs::read_to_string(dir.path().join("outdir/report.md")).unwrap();
    assert!(report.contains("INFEASIBLE"), "{report}");
    // The short diagnosis on standard error names a conflicting limit.
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("infeasible") && err.contains("max_sinkage_m"), "{err}");
}

#[track_caller]
fn assert_refused(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let o = bin().arg("solve").arg(&path).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in {err}");
    }
    assert!(!out.exists(), "nothing may be written for bad input");
}

#[test]
fn bad_optimisation_sections_are_refused_with_the_field() {
    let t = max_te();
    assert_refused(
        &t.replace("\"track_width_m\": {\n      \"min\": 0.2,", "\"track_width_m\": {\n      \"min\": 0.5,"),
        &["variables.track_width_m", "min = 0.5 is above max = 0.4"],
    );
    assert_refused(
        &t.replace("\"cg_offset_m\": {", "\"cg_ofset_m\": {"),
        &["variables.cg_ofset_m", "not a design variable", "cg_offset_m"],
    );
    assert_refused(
        &t.replace("\"ground_pressure_kpa\": {", "\"ground_presure_kpa\": {"),
        &["constraints.ground_presure_kpa", "unknown metric", "did you mean `ground_pressure_kpa`? valid names"],
    );
    assert_refused(
        &t.replace("\"maximize\": \"tractive_efficiency\"", "\"maximize\": \"happiness\""),
        &["objective.maximize", "unknown metric `happiness`; valid names"],
    );
    assert_refused(
        &t.replace("\"min\": 0.3,\n      \"max\": 0.6", "\"min\": 0.3,\n      \"max\": 6.0"),
        &["variables.idler_diameter_m.max = 6", "[0.02, 5]"],
    );
    assert_refused(
        &t.replace("\"min\": 4,\n      \"max\": 9", "\"min\": 4.5,\n      \"max\": 9"),
        &["variables.road_wheels.min", "not a whole number"],
    );
    assert_refused(
        &t.replace("\"slip\": 0.1\n  },\n  \"solver\"", "\"slip\": 1.1\n  },\n  \"solver\""),
        &["objective.slip = 1.1", "(0, 1)"],
    );
    assert_refused(&t.replace("\"seed\": 1", "\"seed\": -1"), &["solver.seed"]);
    assert_refused(&t.replace("\"seed\": 1", "\"sed\": 1"), &["unknown field `sed`", "seed"]);
    assert_refused(&t.replace("\"objective\": {", "\"objectiv\": {"), &["unknown field `objectiv`"]);
    let no_obj: serde_json::Value = {
        let mut v: serde_json::Value = serde_json::from_str(&t).unwrap();
        v.as_object_mut().unwrap().remove("objective");
        v
    };
    assert_refused(&no_obj.to_string(), &["objective", "missing"]);
}

#[test]
fn out_writes_the_report_set_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    let o = bin()
        .args(["solve", repo("problems/sepang-max-te.json").to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    assert_eq!(
        names,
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
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("### Vehicle parameters") && report.contains("## Integer branches"));
    // A file where the folder should be: refused as bad input (exit 2) before the solve, the file kept.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    let o = bin()
        .args(["solve", repo("problems/sepang-max-te.json").to_str().unwrap(), "--out"])
        .arg(&blocker)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "x");
}

#[test]
fn paper_design_is_marked_where_it_breaks_the_limits() {
    let o = bin().args(["solve", repo("problems/sepang-max-te.json").to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("0.1405 ✗"), "Table 6's 140 mm rear sinkage is marked");
    assert!(text.contains("`max_sinkage_m` = 0.1405"));
}
