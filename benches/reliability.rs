//! Chance-constrained solve speed: `solve problems/sepang-robust.json` (the deterministic
//! optimum, the surrogate solves, the verification on 200 000 fresh draws), the same with
//! `drawbar_pull_kn` ≥ 7 (the full model on every draw), the reliability curve of
//! `plot reliability`, and one evaluation of the chance-constraint row. Run with
//! `cargo bench --bench reliability`; figures in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::opt::optimise as solve;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("problems/sepang-robust.json");
    let p = Problem::from_file(&path).unwrap();
    let spec = OptSpec::from_problem(p.clone()).unwrap();
    let s = solve(&spec, &|| {}).unwrap();
    let r = s.reliability.as_ref().unwrap();
    println!(
        "sepang-robust: {:?}, objective {:.6}, verified {:.4} ± {:.4}, {} model evaluations, {} QP solves, {} pipeline runs",
        s.status, s.objective, r.achieved, r.achieved_se, s.stats.evaluations, s.stats.qp_solves, r.pipeline_runs
    );
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["constraints"]["drawbar_pull_kn"] = serde_json::json!({"min": 7.0});
    let drawbar = OptSpec::from_problem(Problem::from_json(&v.to_string(), &path).unwrap()).unwrap();
    let sd = solve(&drawbar, &|| {}).unwrap();
    let rd = sd.reliability.as_ref().unwrap();
    println!(
        "sepang-robust + drawbar_pull_kn >= 7: {:?}, verified {:.4} ± {:.4}, {} model evaluations, {} pipeline runs",
        sd.status, rd.achieved, rd.achieved_se, sd.stats.evaluations, rd.pipeline_runs
    );
    c.bench_function("solve sepang-robust", |b| b.iter(|| solve(black_box(&spec), &|| {}).unwrap()));
    c.bench_function("solve sepang-robust + drawbar_pull_kn >= 7", |b| {
        b.iter(|| solve(black_box(&drawbar), &|| {}).unwrap())
    });
    c.bench_function("reliability curve sepang-robust", |b| {
        b.iter(|| trackopt::opt::reliability::curve(black_box(&p)).unwrap())
    });
    c.bench_function("OptSpec::from_problem sepang-robust (draws)", |b| {
        b.iter(|| OptSpec::from_problem(black_box(p.clone())).unwrap())
    });
    let chance = spec.chance.clone().unwrap();
    c.bench_function("chance row at the robust optimum", |b| b.iter(|| chance.value(black_box(&s.design))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
