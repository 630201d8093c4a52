//! Model speed: one evaluation, and a 50-point slip sweep. Run with
//! `cargo bench --bench model`; figures are recorded in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use trackopt::model::{evaluate, evaluate_unchecked, preset, Design, Operating, Variant};
use trackopt::sweep::{slip_grid, sweep};

fn bench(c: &mut Criterion) {
    let terrain = preset("sepang-undrained-design").unwrap().terrain;
    let design = Design::table6();
    let op = Operating { slip: 0.10 };
    c.bench_function("evaluate (checked, Table 6)", |b| {
        b.iter(|| evaluate(black_box(&design), black_box(&terrain), black_box(&op), Variant::Default).unwrap())
    });
    c.bench_function("evaluate_unchecked (Table 6)", |b| {
        b.iter(|| {
            evaluate_unchecked(black_box(&design), black_box(&terrain), black_box(0.10), Variant::Default).unwrap()
        })
    });
    let slips = slip_grid(0.01, 0.50, 0.01).unwrap();
    c.bench_function("sweep 50 slips (Table 6)", |b| {
        b.iter(|| sweep(black_box(&design), black_box(&terrain), Variant::Default, black_box(&slips)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
