//! Statuses that say what the solver knows (issue 24, items 1 and 2), through the front door.

use std::path::Path;

use trackopt::{Problem, Quiet, SolveOptions};

fn problem_with(edit: impl Fn(&mut serde_json::Value)) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-max-te.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v);
    Problem::from_value(&v).unwrap()
}

fn solve(p: &Problem) -> serde_json::Value {
    serde_json::to_value(trackopt::solve(p, &SolveOptions::default(), &Quiet).unwrap()).unwrap()
}

/// With no continuous variable every open branch is evaluated: `optimal` then means what its
/// reason says, and it is the best of all branches, each evaluated on its own.
#[test]
fn an_integer_only_problem_evaluates_every_branch() {
    let p = problem_with(|v| {
        let vars = v["variables"].as_object_mut().unwrap();
        vars.retain(|k, _| k == "road_wheels" || k == "sprocket_teeth");
        vars.insert("sprocket_teeth".into(), serde_json::json!({"min": 9, "max": 30}));
        // Without the speed-fluctuation limit the teeth prune nothing: 6 × 22 branches.
        v["constraints"].as_object_mut().unwrap().remove("speed_fluctuation");
        v["design"]["cg_offset_m"] = 0.0.into();
    });
    let s = solve(&p);
    assert_eq!(s["status"], "optimal", "{}", s["status_detail"]);
    assert_eq!(s["status_reason"], "enumeration");
    assert_eq!(s["solver"]["branches_bounded"], 0);
    assert_eq!(s["solver"]["relaxations"], 0);
    // Every branch a proof does not rule out (road wheels that cannot fit) is evaluated.
    let searched = s["solver"]["branches_searched"].as_u64().unwrap();
    assert_eq!(searched + s["solver"]["branches_pruned"].as_u64().unwrap(), 6 * 22);
    assert!(searched >= 70, "{searched}");
    assert!(s["solver"]["evaluations"].as_u64().unwrap() < 1000, "{}", s["solver"]["evaluations"]);
    // The best feasible branch, found by evaluating each design directly.
    let mut best = f64::NEG_INFINITY;
    for n in 4..=9u32 {
        for z in 9..=30u32 {
            let mut design = p.raw.design;
            design.road_wheels = n;
            design.sprocket_teeth = Some(z);
            design.sprocket_pitch_diameter_m = None;
            let q = p.clone().with_design_of(&trackopt::model::Design::try_from(&design).unwrap());
            let Ok(e) = trackopt::evaluate(&q, &Default::default()) else { continue };
            let perf = e.performance;
            let keeps = perf.max_sinkage_m <= 0.1 + 1e-9
                && perf.ground_pressure_kpa <= 17.0 + 1e-9
                && perf.road_wheel_fit_m >= -1e-9
                && (2.0 - 1e-9..=2.5 + 1e-9).contains(&perf.wheel_spacing_to_pitch);
            if keeps {
                best = best.max(perf.tractive_efficiency);
            }
        }
    }
    assert_eq!(s["objective"]["value"].as_f64().unwrap(), best);
}

/// An optimum at a vertex of the box (every continuous variable on a bound) is recognised: the
/// KKT test there is the signs of the bound multipliers, and it is made.
#[test]
fn a_vertex_optimum_is_optimal_with_its_kkt_test() {
    let p = problem_with(|v| v["variables"]["cg_offset_m"]["max"] = 0.0.into());
    let s = solve(&p);
    // The KKT and multistart evidence of `optimal`; branches bounded heuristically make it
    // `heuristic_optimal`.
    let bounded = s["certificate"]["branches_bounded_heuristically"].as_u64().unwrap();
    assert_eq!(s["status"], if bounded > 0 { "heuristic_optimal" } else { "optimal" }, "{}", s["status_detail"]);
    assert_eq!(s["certificate"]["kkt_met"], true);
    assert_eq!(s["solver"]["sqp_status"], "converged");
    assert_eq!(s["solver"]["sqp_polished"], true);
    let kkt = s["solver"]["kkt_residual"].as_f64().expect("a KKT residual, not null");
    assert!(kkt <= 1e-6, "{kkt}");
    let vars = s["variables"].as_array().unwrap();
    assert!(vars.iter().all(|v| !v["at_bound"].is_null()), "every variable at a bound: {vars:?}");
    // Maximising η, the bounds that bind have multipliers of the right sign (≥ 0).
    assert!(vars.iter().all(|v| v["multiplier"].as_f64().unwrap() >= 0.0), "{vars:?}");
}

/// An infeasible report leads with what cannot be met, by how much, and the best value the
/// broken limit reaches under the others (issue 24, item 3).
#[test]
fn an_infeasible_report_says_what_is_reachable() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-buildable.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["design"]["weight_kn"] = 25.0.into();
    v["constraints"]["drawbar_pull_kn"] = serde_json::json!({"min": 20.0});
    let p = Problem::from_value(&v).unwrap();
    let sol = trackopt::solve(&p, &SolveOptions::default(), &Quiet).unwrap();
    assert_eq!(sol.status(), trackopt::Status::Infeasible);
    assert!(sol.infeasibility().is_some_and(|e| e.exit_code() == 3));
    let r = &sol.reachable()[0];
    assert_eq!(r.name, trackopt::model::Metric::DrawbarPullKn);
    let best = r.best.expect("the other limits can be kept");
    // No design does better than the best reachable value, and the least-violation design is
    // no better than it either.
    assert!(best < 20.0 && !r.met_alone && r.value <= best + 1e-6, "{r:?}");
    // The same number from an optimisation of drawbar pull under the other limits.
    let mut alone = v.clone();
    alone["constraints"].as_object_mut().unwrap().remove("drawbar_pull_kn");
    alone["objective"] = serde_json::json!({"maximize": "drawbar_pull_kn", "slip": 0.1});
    let direct = trackopt::solve(&Problem::from_value(&alone).unwrap(), &SolveOptions::default(), &Quiet).unwrap();
    assert!((direct.objective() - best).abs() <= 1e-6 * best, "{} vs {best}", direct.objective());
    let text = trackopt::commands::solve::text(&sol, &trackopt::report::TextOptions::default());
    let head: Vec<&str> = text.lines().take(12).collect();
    assert!(
        head.iter().any(|l| l.starts_with("- `drawbar_pull_kn` ≥ 20 kN: the least-violation design reaches")),
        "{head:?}"
    );
    assert!(!text.contains("binding limits"), "an infeasible point prices no limit");
    let json = serde_json::to_value(&sol).unwrap();
    assert_eq!(json["reachable"][0]["name"], "drawbar_pull_kn");
}

/// A design you can order (issue 24, item 5): with a grid step the optimum is also reported
/// rounded to it, re-evaluated and re-checked; a limit the nearest grid point breaks sends the
/// rounding to the best neighbouring grid point.
#[test]
fn the_optimum_rounds_to_a_parts_grid_that_keeps_every_limit() {
    for cg_step in [None, Some(0.005)] {
        let p = problem_with(|v| {
            v["solver"]["round"] = 0.01.into();
            if let Some(s) = cg_step {
                v["variables"]["cg_offset_m"]["step"] = s.into();
            }
        });
        let sol = trackopt::solve(&p, &SolveOptions::default(), &Quiet).unwrap();
        let r = sol.rounded().expect("a rounded design");
        for v in &sol.spec().variables {
            let x = (v.field.get)(&r.design);
            let step = v.step.unwrap();
            assert!(((x / step).round() * step - x).abs() < 1e-12, "{} = {x} is off its grid {step}", v.field.name);
            assert!(x >= v.lower && x <= v.upper, "{} = {x}", v.field.name);
        }
        // Re-evaluated: the same numbers as evaluating the rounded design directly.
        let e = trackopt::evaluate(&p.clone().with_design_of(&r.design), &Default::default()).unwrap();
        assert_eq!(e.performance, r.performance);
        assert!(r.broken.is_empty(), "{:?}", r.broken);
        assert!(e.performance.max_sinkage_m <= 0.1 + 1e-9 && e.performance.ground_pressure_kpa <= 17.0 + 1e-9);
        assert!(r.cost >= 0.0 && r.cost < 0.01, "{}", r.cost);
        let json = serde_json::to_value(&sol).unwrap();
        let expected = if cg_step.is_some() { "best_neighbour" } else { "nearest" };
        assert_eq!(json["rounded"]["grid_point"], expected, "{}", json["rounded"]);
    }
    // Without a step nothing is rounded, and today's JSON has no `rounded`.
    let sol = trackopt::solve(&problem_with(|_| {}), &SolveOptions::default(), &Quiet).unwrap();
    assert!(sol.rounded().is_none() && serde_json::to_value(&sol).unwrap().get("rounded").is_none());
}

#[test]
fn a_bad_step_is_refused_naming_its_field() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit); 4] = [
        ("variables.road_wheels.step", |v| v["variables"]["road_wheels"]["step"] = 1.into()),
        ("variables.track_width_m.step", |v| v["variables"]["track_width_m"]["step"] = (-0.01).into()),
        ("variables.track_width_m.step", |v| v["variables"]["track_width_m"]["step"] = 0.5.into()),
        ("constraints.max_sinkage_m.step", |v| v["constraints"]["max_sinkage_m"]["step"] = 0.01.into()),
    ];
    for (field, edit) in cases {
        let p = problem_with(edit);
        let e = trackopt::solve(&p, &SolveOptions::default(), &Quiet).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{e}");
        assert!(e.to_string().contains(field), "{field}: {e}");
    }
}
