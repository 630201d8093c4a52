//! Whole-solve speed: `solve problems/sepang-max-te.json` with every integer branch (swarm,
//! simplex, SQP, shadow-price re-solves). Run with `cargo bench --bench solve`; figures in
//! `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::opt::solve::solve;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["sepang-max-te", "sepang-min-footprint"] {
        let p = Problem::from_file(&root.join(format!("problems/{name}.json"))).unwrap();
        let spec = OptSpec::from_problem(p).unwrap();
        let s = solve(&spec, &|| {}).unwrap();
        println!(
            "{name}: {} model evaluations, {} QP solves, {} branches searched of {}",
            s.stats.evaluations,
            s.stats.qp_solves,
            s.stats.branches_searched,
            s.branches.len()
        );
        c.bench_function(&format!("solve {name}"), |b| b.iter(|| solve(black_box(&spec), &|| {}).unwrap()));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
