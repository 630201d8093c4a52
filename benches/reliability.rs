//! Chance-constrained solve speed: `solve problems/sepang-robust.json` (the deterministic
//! optimum, the sample-average solve on 20 000 terrain draws with every integer branch, the
//! verification on 200 000 fresh draws), and one evaluation of the chance-constraint row. Run with
//! `cargo bench --bench reliability`; figures in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::opt::optimise as solve;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = Problem::from_file(&root.join("problems/sepang-robust.json")).unwrap();
    let spec = OptSpec::from_problem(p.clone()).unwrap();
    let s = solve(&spec, &|| {}).unwrap();
    let r = s.reliability.as_ref().unwrap();
    println!(
        "sepang-robust: {:?}, objective {:.6}, verified {:.4} ± {:.4}, {} model evaluations, {} SAA solve(s), {} draws per row evaluation",
        s.status, s.objective, r.achieved, r.achieved_se, s.stats.evaluations, r.solves, r.draws_evaluated
    );
    c.bench_function("solve sepang-robust", |b| b.iter(|| solve(black_box(&spec), &|| {}).unwrap()));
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
