//! Times `solve` on problem files (median of repeated runs, shadow-price re-solves included):
//! `cargo run --release --example time_solve -- problems/sepang-max-te.json ...`. A quick check
//! between benches; `cargo bench --bench solve` gives the figures in results/bench.md.

use std::path::Path;
use std::time::Instant;

use trackopt::opt::optimise as solve;
use trackopt::opt::spec::OptSpec;
use trackopt::problem::Problem;

fn main() {
    for arg in std::env::args().skip(1) {
        let spec = OptSpec::from_problem(Problem::from_file(Path::new(&arg)).expect("problem")).expect("spec");
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..15 {
            let t = Instant::now();
            last = Some(solve(&spec, &|| {}).expect("solve"));
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let s = last.expect("ran");
        println!(
            "{arg}: median {:.1} ms; {:?} objective {:.6} at n = {}, z = {:?}; {} evaluations, {} QPs; {} searched, {} bounded, {} relaxations; starts {}/{}",
            times[times.len() / 2],
            s.status,
            s.objective,
            s.design.road_wheels,
            s.design.sprocket_teeth,
            s.stats.evaluations,
            s.stats.qp_solves,
            s.stats.branches_searched,
            s.stats.branches_bounded,
            s.stats.relaxations,
            s.stats.starts_at_optimum,
            s.stats.starts
        );
    }
}
