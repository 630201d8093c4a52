//! The chance-constrained solve (`reliability` section) against an independent estimate: a
//! brute-force Monte Carlo over a fine sweep of the one variable that trades reliability for the
//! objective; bad input for the section; the bundled robust optima meet their targets.

use std::path::{Path, PathBuf};
use std::process::Command;

use rayon::prelude::*;
use serde_json::{json, Value};
use trackopt::model::TerrainField;
use trackopt::opt::optimise as solve;
use trackopt::opt::solve::Status;
use trackopt::opt::spec::{OptSpec, Sense};
use trackopt::problem::Problem;
use trackopt::sensitivity::Target;
use trackopt::tol::with_tolerance;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The paper's Table 6 problem (design, terrain, slip) with an optimisation on top.
fn problem(variables: Value, constraints: Value, objective: Value, reliability: Value) -> Value {
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("notes");
    o.insert("variables".into(), variables);
    o.insert("constraints".into(), constraints);
    o.insert("objective".into(), objective);
    o.insert("reliability".into(), reliability);
    v
}

fn parse(v: &Value) -> Problem {
    Problem::from_json(&v.to_string(), Path::new("test.json")).unwrap()
}

/// Brute force: at each value of `var`, the probability that every limit holds jointly, from `m`
/// fresh terrain draws (seed 77, the same draws at every value) and the full model.
fn brute_force(v: &Value, var: &str, grid: &[f64], m: usize) -> Vec<f64> {
    let p = parse(v);
    let spec = OptSpec::from_problem(p.clone()).unwrap();
    let dists = trackopt::sensitivity::distributions(&p).unwrap();
    let inputs = trackopt::sensitivity::inputs(&dists, &p.file).unwrap();
    let draws = trackopt::gsa::draw(&inputs, m, 77, 4).unwrap();
    let limits: Vec<_> = spec.constraints.iter().map(|c| with_tolerance((c.lower, c.upper))).collect();
    let field = trackopt::model::Design::field(var).unwrap();
    grid.par_iter()
        .map(|&x| {
            let mut d = p.design;
            (field.set)(&mut d, x);
            let target = Target {
                design: d,
                terrain: p.terrain,
                variant: p.variant,
                slip: spec.objective.slip,
                metrics: spec.constraints.iter().map(|c| c.metric).collect(),
            };
            let held = draws
                .iter()
                .filter(|x| {
                    let mut t = p.terrain;
                    for (f, v) in TerrainField::ALL.into_iter().zip(x.iter()) {
                        *t.get_mut(f) = *v;
                    }
                    target.eval(&d, &t).is_some_and(|vals| {
                        vals.iter()
                            .zip(&limits)
                            .all(|(&v, &(lo, hi))| lo.is_none_or(|l| v >= l) && hi.is_none_or(|h| v <= h))
                    })
                })
                .count();
            held as f64 / m as f64
        })
        .collect()
}

/// Solves `v` and checks it against the brute-force sweep of `var` within the sampling errors.
fn check_against_brute_force(v: &Value, var: &str, lo: f64, hi: f64) {
    let p = parse(v);
    let spec = OptSpec::from_problem(p).unwrap();
    let sol = solve(&spec, &|| {}).unwrap();
    assert_ne!(sol.status, Status::Infeasible, "{:?}", sol.conflicts);
    let r = sol.reliability.as_ref().expect("a reliability outcome");
    let x_s = (trackopt::model::Design::field(var).unwrap().get)(&sol.design);
    let grid: Vec<f64> = (0..=160).map(|k| lo + (hi - lo) * k as f64 / 160.0).collect();
    let m = 40_000;
    let bf = brute_force(v, var, &grid, m);
    // Brute-force probability at the solver's design, interpolated on the grid.
    let k = grid.iter().position(|&g| g >= x_s).unwrap_or(grid.len() - 1).max(1);
    let t = (x_s - grid[k - 1]) / (grid[k] - grid[k - 1]);
    let p_bf = bf[k - 1] + t * (bf[k] - bf[k - 1]);
    let beta = r.target;
    let se_bf = (beta * (1.0 - beta) / m as f64).sqrt();
    let se_saa = (r.saa_level * (1.0 - r.saa_level) / r.samples as f64).sqrt();
    // The verification agrees with the brute force at the solver's design…
    let s1 = (se_bf.powi(2) + r.achieved_se.powi(2)).sqrt();
    assert!((p_bf - r.achieved).abs() <= 4.0 * s1, "brute force {p_bf} vs verified {} ± {}", r.achieved, r.achieved_se);
    // …the design meets the target by the brute force…
    assert!(p_bf >= beta - 4.0 * se_bf, "brute force {p_bf} below the target {beta}");
    // …and no design of the sweep better by more than one grid step has the reliability the SAA
    // enforced (within the sampling errors of both estimates).
    let sign = if spec.objective.sense == Sense::Maximize { 1.0 } else { -1.0 };
    let obj_at = |x: f64| {
        let mut d = sol.design;
        (trackopt::model::Design::field(var).unwrap().set)(&mut d, x);
        let pr = &spec.problem;
        // None where the model refuses the design at the problem's terrain (the solver cannot use it).
        let (perf, _) = spec.objective.slip.evaluate(&d, &pr.terrain, pr.variant).ok()?;
        Some(sign * spec.objective.quantity.value(&d, &perf))
    };
    let f_s = obj_at(x_s).unwrap();
    let step = (hi - lo) / 160.0;
    let s2 = (se_bf.powi(2) + se_saa.powi(2)).sqrt();
    for (&x, &pb) in grid.iter().zip(&bf) {
        if obj_at(x).is_some_and(|f| f > f_s) && (x - x_s).abs() > 1.5 * step {
            assert!(
                pb < r.saa_level + 4.0 * s2,
                "{var} = {x} is better than the solver's {x_s} and holds on {pb} ≥ level {} + 4σ",
                r.saa_level
            );
        }
    }
    // The deterministic optimum and the cost are consistent with the solve.
    let det = r.deterministic_objective.unwrap();
    assert!((r.cost.unwrap() - sign * (det - sol.objective)).abs() < 1e-12);
}

#[test]
fn heaviest_carrier_agrees_with_brute_force() {
    // The heaviest carrier on Table 6's running gear whose sinkage stays ≤ 100 mm on 95 % of the
    // peat: weight trades ground pressure (the objective, ∝ W) for reliability.
    let v = problem(
        json!({"weight_kn": {"min": 5, "max": 25}}),
        json!({"max_sinkage_m": {"max": 0.1}}),
        json!({"maximize": "ground_pressure_kpa", "slip": 0.1}),
        json!({"target": 0.95}),
    );
    check_against_brute_force(&v, "weight_kn", 8.0, 16.0);
}

#[test]
fn shortest_track_agrees_with_brute_force() {
    // The shortest track (smallest footprint) that sinks ≤ 150 mm on 90 % of the peat: contact
    // length trades footprint for reliability.
    let v = problem(
        json!({"contact_length_m": {"min": 1.3, "max": 2.2}}),
        json!({"max_sinkage_m": {"max": 0.15}}),
        json!({"minimize": "footprint_m2", "slip": 0.1}),
        json!({"target": 0.9}),
    );
    check_against_brute_force(&v, "contact_length_m", 1.3, 2.2);
}

#[test]
fn full_model_path_agrees_with_brute_force() {
    // A thrust-based limit (drawbar-pull coefficient ≥ 0.33) depends on every terrain field, so
    // every draw runs the full model; fewer draws keep the test quick.
    let v = problem(
        json!({"weight_kn": {"min": 5, "max": 30}}),
        json!({"drawbar_pull_coeff": {"min": 0.33}}),
        json!({"maximize": "ground_pressure_kpa", "slip": 0.1}),
        json!({"target": 0.9, "samples": 4000, "verify_samples": 40000}),
    );
    check_against_brute_force(&v, "weight_kn", 4.0, 12.0);
}

#[test]
fn the_field_variant_works_in_chance_constraints() {
    // The same full-model limit under the model variant of the Kubota field data (docs/MODEL.md
    // §3, "Opt-in model variants"): its slip resistance and running-gear loss move the drawbar
    // pull, and the chance-constrained optimum still agrees with brute force.
    let mut v = problem(
        json!({"weight_kn": {"min": 5, "max": 30}}),
        json!({"drawbar_pull_coeff": {"min": 0.25}}),
        json!({"maximize": "ground_pressure_kpa", "slip": 0.1}),
        json!({"target": 0.9, "samples": 4000, "verify_samples": 40000}),
    );
    let field: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-buildable-field.json")).unwrap()).unwrap();
    v["model"] = field["model"].clone();
    assert!(!parse(&v).variant.is_reading_only());
    // The optimum is near 17.2 kN (17.96 kN under the paper's reading).
    check_against_brute_force(&v, "weight_kn", 12.0, 24.0);
}

#[test]
fn bundled_robust_optima_meet_their_targets() {
    let mut checked = 0;
    for entry in std::fs::read_dir(repo("problems")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let v: Value = serde_json::from_str(&text).unwrap();
        if v.get("reliability").is_none() {
            continue;
        }
        let spec = OptSpec::from_problem(Problem::from_file(&path).unwrap()).unwrap();
        let sol = solve(&spec, &|| {}).unwrap();
        let r = sol.reliability.as_ref().unwrap();
        assert_ne!(sol.status, Status::Infeasible, "{}", path.display());
        assert!(r.meets_target && r.achieved >= r.target, "{}: {} < {}", path.display(), r.achieved, r.target);
        checked += 1;
    }
    assert!(checked >= 1, "no bundled problem has a reliability section");
}

fn run_with(v: &Value, cmd: &str) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt")).args([cmd, path.to_str().unwrap()]).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn bad_reliability_sections_are_input_errors() {
    let base = |rel: Value| {
        problem(
            json!({"weight_kn": {"min": 5, "max": 25}}),
            json!({"max_sinkage_m": {"max": 0.1}}),
            json!({"maximize": "ground_pressure_kpa"}),
            rel,
        )
    };
    for (rel, needles) in [
        (json!({"target": 1.2}), vec!["reliability.target", "1.2", "(0, 1)"]),
        (json!({"target": 0.0}), vec!["reliability.target", "(0, 1)"]),
        (json!({"target": 0.95, "samples": 100}), vec!["reliability.samples", "100", "[400,", "20 expected failures"]),
        (json!({"target": 0.99, "verify_samples": 1000}), vec!["reliability.verify_samples", "1000", "[2000,"]),
        (json!({"target": 0.95, "sample": 100}), vec!["reliability", "sample", "verify_samples"]),
        (json!({"samples": 1000}), vec!["reliability", "target"]),
    ] {
        for cmd in ["solve", "eval"] {
            let (code, err) = run_with(&base(rel.clone()), cmd);
            assert_eq!(code, Some(2), "{rel}: {err}");
            assert!(!err.contains("panicked"), "{err}");
            for n in &needles {
                assert!(err.contains(n), "`{n}` not in: {err}");
            }
        }
    }
    // A section on a problem without variables.
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().insert("reliability".into(), json!({"target": 0.95}));
    let (code, err) = run_with(&v, "eval");
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("reliability") && err.contains("variables"), "{err}");
}

#[test]
fn an_unreachable_target_exits_3() {
    // Even the longest track sinks more than 120 mm on more than 10 % of the peat.
    let v = problem(
        json!({"contact_length_m": {"min": 1.3, "max": 2.2}}),
        json!({"max_sinkage_m": {"max": 0.12}}),
        json!({"minimize": "footprint_m2"}),
        json!({"target": 0.9, "verify_samples": 20000}),
    );
    let (code, err) = run_with(&v, "solve");
    assert_eq!(code, Some(3), "{err}");
}

#[test]
fn price_of_reliability_curve() {
    // The heaviest-carrier problem with fewer draws: the curve falls as the target rises, its
    // point at 0.95 is the solve at 0.95, and the deterministic optimum lies on it.
    let v = problem(
        json!({"weight_kn": {"min": 5, "max": 25}}),
        json!({"max_sinkage_m": {"max": 0.1}}),
        json!({"maximize": "ground_pressure_kpa", "slip": 0.1}),
        json!({"target": 0.95, "samples": 4000, "verify_samples": 40000}),
    );
    let p = parse(&v);
    let c = trackopt::opt::reliability::curve(&p).unwrap();
    let pts: Vec<(f64, f64)> = c.points.iter().map(|q| (q.target, q.objective.unwrap())).collect();
    assert_eq!(pts.len(), trackopt::opt::reliability::TARGETS.len());
    assert!(pts.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9), "{pts:?}");
    let sol = solve(&OptSpec::from_problem(p.clone()).unwrap(), &|| {}).unwrap();
    let at95 = pts.iter().find(|q| q.0 == 0.95).unwrap().1;
    assert!((at95 - sol.objective).abs() <= 1e-9 * sol.objective.abs(), "{at95} vs {}", sol.objective);
    // Between the curve's points around its reliability, the deterministic optimum's objective.
    let (pd, fd) = c.deterministic.unwrap();
    let k = pts.iter().position(|q| q.0 > pd).unwrap();
    assert!(fd <= pts[k - 1].1 + 1e-9 && fd >= pts[k].1 - 1e-9, "{pd} {fd} {:?}", &pts[k - 1..=k]);
    assert!(c.given.as_ref().is_some_and(|g| g.broken.is_empty()) && c.problem_target == Some(0.95));
    // The drawn figure.
    let spec = OptSpec::from_problem(p).unwrap();
    let s = trackopt::plot::reliability::draw(&spec, &c).unwrap().summary;
    let line = &s.panels[0].series[0];
    assert_eq!(line.points.len(), pts.len());
    assert!((line.points[6].1 - at95).abs() < 1e-9);
}

/// The progress of a chance-constrained solve matches the work done: each pipeline run (the
/// deterministic solve, then each surrogate solve) begins its own count with the branch total,
/// and steps exactly that many times (it once showed "integer branches 96/48": two runs against
/// one total). A deterministic solve is one run.
#[test]
fn progress_counts_each_pipeline_run_against_its_own_total() {
    use std::sync::Mutex;
    #[derive(Default)]
    struct Runs(Mutex<Vec<(String, Option<u64>, u64)>>, Mutex<u64>);
    impl trackopt::progress::Progress for Runs {
        fn begin(&self, label: &str, total: Option<u64>) {
            self.0.lock().unwrap().push((label.to_string(), total, 0));
        }
        fn step(&self) {
            let mut runs = self.0.lock().unwrap();
            runs.last_mut().expect("a step after a begin").2 += 1;
        }
        fn finish(&self) {
            *self.1.lock().unwrap() += 1;
        }
    }
    for (name, several) in [("sepang-robust", true), ("sepang-max-te", false)] {
        let p = Problem::from_file(&repo(&format!("problems/{name}.json"))).unwrap();
        let branches = OptSpec::from_problem(p.clone()).unwrap().branches().len() as u64;
        let runs = Runs::default();
        let sol = trackopt::api::solve(&p, &trackopt::api::SolveOptions::default(), &runs).unwrap();
        let runs_seen = runs.0.lock().unwrap().clone();
        assert_eq!(*runs.1.lock().unwrap(), 1, "{name}: one finish");
        for (label, total, steps) in &runs_seen {
            assert_eq!(*total, Some(branches), "{name}: {label}");
            assert_eq!(*steps, branches, "{name}: {label}: steps against its total");
        }
        if several {
            assert!(runs_seen.len() >= 2, "{name}: the deterministic solve and a surrogate solve: {runs_seen:?}");
            assert!(runs_seen[0].0.contains("deterministic"), "{runs_seen:?}");
            assert!(runs_seen[1..].iter().all(|r| r.0.contains("surrogate solve")), "{runs_seen:?}");
            assert!(sol.optimum().reliability.is_some(), "{name}");
        } else {
            assert_eq!(runs_seen.len(), 1, "{name}: {runs_seen:?}");
        }
    }
}
