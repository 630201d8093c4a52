//! The surrogate solve of a chance constraint (docs/MODEL.md §5, "Method") against the quantile
//! solve it replaced (the kernel-smoothed quantile row at every model evaluation, kept as
//! `Method::Quantile`): the same optimum within 10⁻⁴ of the objective or better, on
//! `sepang-robust` and on variants drawn from it, with the same verification; and a chance
//! constraint on a limit that depends on every terrain field (drawbar pull), through the full model.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use serde_json::{json, Value};
use trackopt::opt::chance::DrawModel;
use trackopt::opt::reliability::{solve_with, Method, Start};
use trackopt::opt::solve::{solve_once, Optimum, Status};
use trackopt::opt::spec::{OptSpec, Sense};
use trackopt::problem::Problem;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn robust() -> Value {
    serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-robust.json")).unwrap()).unwrap()
}

fn spec_of(v: &Value) -> OptSpec {
    OptSpec::from_problem(Problem::from_json(&v.to_string(), Path::new("variant.json")).unwrap()).unwrap()
}

/// (surrogate, quantile) solves of one spec from the same deterministic optimum and verification.
fn both(spec: &OptSpec) -> (Optimum, Optimum) {
    let det = solve_once(&spec.with_chance(None), &|| {}).unwrap();
    let verifier = spec.chance.as_ref().unwrap().verifier().unwrap();
    let run = |method| solve_with(spec, &|| {}, &det, &verifier, &Start { design: None, method }).unwrap();
    (run(Method::Surrogate), run(Method::Quantile))
}

/// The surrogate optimum meets the target and is within 10⁻⁴ of the quantile optimum or better.
fn check(name: &str, spec: &OptSpec) {
    let (s, q) = both(spec);
    let (rs, rq) = (s.reliability.as_ref().unwrap(), q.reliability.as_ref().unwrap());
    assert_eq!(
        s.status == Status::Infeasible,
        q.status == Status::Infeasible,
        "{name}: {:?} vs {:?}",
        s.status,
        q.status
    );
    if q.status == Status::Infeasible {
        return;
    }
    assert!(rs.meets_target, "{name}: verified {} ± {} for the target {}", rs.achieved, rs.achieved_se, rs.target);
    assert!(rs.achieved >= rs.target - 3.0 * rs.achieved_se);
    let sign = if spec.objective.sense == Sense::Maximize { 1.0 } else { -1.0 };
    let gain = sign * (s.objective - q.objective);
    assert!(
        gain >= -1e-4,
        "{name}: surrogate {} vs quantile {} ({:?} vs {:?})",
        s.objective,
        q.objective,
        s.design,
        q.design
    );
    // The surrogate solve ends where the chance row itself holds.
    assert!(rs.chance_row_at_optimum <= 1e-6, "{name}: chance row {}", rs.chance_row_at_optimum);
    assert_eq!(rs.solve_method, Method::Surrogate);
    assert_eq!(rq.pipeline_runs, rq.solves + 1);
    assert!(rs.pipeline_runs > rs.solves);
}

#[test]
fn sepang_robust_surrogate_matches_the_quantile_solve() {
    check("sepang-robust", &spec_of(&robust()));
}

#[test]
fn drawn_variants_match_the_quantile_solve() {
    // Sinkage limit, target and seed drawn; 5000 draws keep the quantile reference quick.
    let mut rng = rand::rngs::StdRng::seed_from_u64(23);
    for i in 0..3 {
        let mut v = robust();
        let limit = 0.085 + 0.03 * rng.random::<f64>();
        let target = [0.9, 0.95][rng.random_range(0..2)];
        let seed = rng.random_range(1..1000u64);
        v["constraints"]["max_sinkage_m"] = json!({"max": limit});
        v["reliability"] = json!({"target": target, "samples": 5000, "seed": seed});
        if rng.random::<bool>() {
            v["objective"] = json!({"minimize": "footprint_m2", "slip": 0.1});
        }
        check(&format!("variant {i} ({limit:.4} m, {target}, seed {seed}, {})", v["objective"]), &spec_of(&v));
    }
}

#[test]
fn drawbar_pull_chance_constraint_goes_through_the_full_model() {
    // sepang-robust plus drawbar_pull_kn ≥ 7: a limit that depends on every terrain field. No
    // design holds both limits on 95 % of the peat, and the solve says so.
    let mut v = robust();
    v["constraints"]["drawbar_pull_kn"] = json!({"min": 7.0});
    let spec = spec_of(&v);
    let ch = spec.chance.as_ref().unwrap();
    assert_eq!(ch.model.path, DrawModel::FullModel);
    assert!(ch.model.dependent.contains(&"drawbar_pull_kn") && ch.model.dependent.contains(&"max_sinkage_m"));
    let sol = trackopt::opt::optimise(&spec, &|| {}).unwrap();
    let r = sol.reliability.as_ref().unwrap();
    assert_eq!(sol.status, Status::Infeasible);
    assert!(!r.meets_target && r.achieved < 0.95 - 3.0 * r.achieved_se, "{} ± {}", r.achieved, r.achieved_se);

    // At 4.5 kN and 90 % it is feasible: verified, and the chance row holds at the design.
    v["constraints"]["drawbar_pull_kn"] = json!({"min": 4.5});
    v["reliability"] = json!({"target": 0.9});
    let spec = spec_of(&v);
    let sol = trackopt::opt::optimise(&spec, &|| {}).unwrap();
    let r = sol.reliability.as_ref().unwrap();
    assert_ne!(sol.status, Status::Infeasible, "{:?}", sol.conflicts);
    assert!(r.meets_target && r.achieved >= 0.9 - 3.0 * r.achieved_se, "{} ± {}", r.achieved, r.achieved_se);
    assert!(r.chance_row_at_optimum <= 1e-6, "{}", r.chance_row_at_optimum);
    assert!(r.binding.metric.is_some());
}
