//! `trackopt sensitivity problems/sepang-max-te.json` at its defaults (solve, local and
//! one-at-a-time, Sobol N = 4096, Morris 50 trajectories, reliability 2 × 20 000 samples). Run with
//! `cargo bench --bench sensitivity`; figures in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use trackopt::problem::Problem;
use trackopt::sensitivity::{analyse, Settings};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = Problem::from_file(&root.join("problems/sepang-max-te.json")).unwrap();
    let settings = Settings::from_problem(&p);
    let s = analyse(&p, &settings).unwrap();
    println!("sensitivity sepang-max-te: {} model runs", s.model_evaluations);
    c.bench_function("sensitivity sepang-max-te (defaults)", |b| b.iter(|| analyse(&p, &settings).unwrap()));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
