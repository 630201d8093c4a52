//! Whole-solve speed: `solve` of the bundled problems (bounded integer search, multistart per
//! branch, shadow-price re-solves), and of the wide-integer problem (3–20 road wheels × 8–60
//! teeth) bounded and exhaustive. Run with `cargo bench --bench solve`; figures in
//! `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::opt::optimise as solve;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, exhaustive) in [
        ("sepang-max-te", false),
        ("sepang-min-footprint", false),
        ("sepang-max-te-wide", false),
        ("sepang-max-te-wide", true),
    ] {
        let p = Problem::from_file(&root.join(format!("problems/{name}.json"))).unwrap();
        let mut spec = OptSpec::from_problem(p).unwrap();
        spec.settings.exhaustive = exhaustive;
        let label = if exhaustive { format!("{name} (exhaustive)") } else { name.to_string() };
        let s = solve(&spec, &|| {}).unwrap();
        println!(
            "{label}: objective {:.6}, {} model evaluations, {} QP solves, {} branches searched of {}, {} relaxations",
            s.objective,
            s.stats.evaluations,
            s.stats.qp_solves,
            s.stats.branches_searched,
            s.branches.len(),
            s.stats.relaxations
        );
        let mut g = c.benchmark_group("solve");
        if exhaustive {
            g.sample_size(10);
        }
        g.bench_function(&label, |b| b.iter(|| solve(black_box(&spec), &|| {}).unwrap()));
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
