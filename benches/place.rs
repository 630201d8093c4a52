//! Design for a place: `solve` of the two bundled place problems (the deterministic optimum, the
//! cover-set solves, the verification of every unit, the next unit re-solved, the three designs
//! compared on the place) and the payload-coverage front of `plot coverage`. Run with
//! `cargo bench --bench place`; figures in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::place::PlaceProblem;
use trackopt::problem::Problem;

fn place(name: &str) -> PlaceProblem {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = Problem::from_file(&root.join(format!("problems/{name}.json"))).unwrap();
    PlaceProblem::of(&p).unwrap().unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("place");
    g.sample_size(10);
    for name in ["sepang-plantation-payload", "sepang-plantation-buildable"] {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let p = Problem::from_file(&root.join(format!("problems/{name}.json"))).unwrap();
        let s = place(name).solve(&|| {}).unwrap();
        println!(
            "{name}: {:?}, objective {:.6}, go_area_share {:.4}, {} pipeline runs, {} model evaluations, {} QP solves",
            s.optimum.status,
            s.optimum.objective,
            s.outcome.go_area_share,
            s.outcome.work.pipeline_runs,
            s.outcome.work.evaluations,
            s.outcome.work.qp_solves
        );
        // The whole `trackopt solve`: the problem read and checked, the units read and drawn, the
        // solve, the local sensitivity.
        g.bench_function(format!("solve {name}"), |b| {
            b.iter(|| trackopt::solve(black_box(&p), &Default::default(), &trackopt::Quiet).unwrap())
        });
    }
    let payload = place("sepang-plantation-payload");
    g.bench_function("coverage front sepang-plantation-payload", |b| {
        b.iter(|| black_box(&payload).coverage(&|| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
