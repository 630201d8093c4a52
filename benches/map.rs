//! `trackopt map` speed: a 201 × 201 go/no-go map, P(GO) of 1,000 terrain units × 4,096 draws
//! each (the twelve units of `data/sepang-units.csv` repeated), and P(GO) of every cell of a
//! 1,000 × 1,000 raster at 256 draws per cell (`map --raster`), for the optimum of
//! `sepang-buildable`. Run with `cargo bench --bench map` (`-- raster` for the raster alone);
//! figures in `results/bench.md`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trackopt::map::{self, AxisSpec, GoRule, MapDesign, MapField};
use trackopt::model::TerrainField;
use trackopt::problem::{read_design_file, Problem};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = Problem::from_file(&root.join("problems/sepang-buildable.json")).unwrap();
    let d = read_design_file(&root.join("results/sepang-buildable/result.json")).unwrap();
    let md = MapDesign { label: "optimum".into(), slip: d.slip.unwrap_or(0.1), design: d.design };
    let rule = GoRule::of(&p).unwrap();
    let dists = trackopt::uncertainty::distributions(&p).unwrap();
    let ax = |f: TerrainField| {
        let s = AxisSpec { field: MapField::Terrain(f), range: None };
        let mut a = map::axis("--x", &s, &dists, &md.design).unwrap();
        let (lo, hi) = (a.values[0], *a.values.last().unwrap());
        a.values = (0..201).map(|i| lo + (hi - lo) * i as f64 / 200.0).collect();
        a
    };
    let (x, y) = (ax(TerrainField::MatStiffnessKnM3), ax(TerrainField::PeatStiffnessKnM3));
    c.bench_function("map 201 x 201 (sepang-buildable optimum)", |b| {
        b.iter(|| map::map(black_box(&rule), black_box(&md), &p.terrain, p.variant, &x, &y))
    });
    let file = root.join("data/sepang-units.csv");
    let twelve = map::unit_terrains(&map::read_units(&file).unwrap(), &p.terrain, &dists, &file).unwrap();
    let units: Vec<_> = twelve.iter().cycle().take(1000).cloned().collect();
    let u = map::common_uniforms(4096, 1).unwrap();
    let r = map::units(&rule, &md, p.variant, &units, &u);
    println!("1000 units: mean P(GO) {:.4}", r.iter().map(|x| x.p_go).sum::<f64>() / 1000.0);
    let mut g = c.benchmark_group("units");
    g.sample_size(10);
    g.bench_function("1000 units x 4096 draws (sepang-buildable optimum)", |b| {
        b.iter(|| map::units(black_box(&rule), black_box(&md), p.variant, &units, &u))
    });
    g.finish();
    raster(c, &p, &md, &rule, &dists);
}

/// 1,000 × 1,000 cells, m_m and k_p rasters (smooth fields around Table 1's undrained means,
/// from very soft to firm), every other field and every SD from the problem; 256 draws a cell.
fn raster(c: &mut Criterion, p: &Problem, md: &MapDesign, rule: &GoRule, dists: &[trackopt::uncertainty::TerrainDist]) {
    use trackopt::control::Stop;
    use trackopt::raster::{p_go_cells, CellFields, CellModel};
    let n = 1000usize;
    let (mut mm, mut kp) = (Vec::with_capacity(n * n), Vec::with_capacity(n * n));
    for r in 0..n {
        for col in 0..n {
            let (r, col) = (r as f64, col as f64);
            mm.push(27.07 + 18.0 * (col / 97.0).sin() * (r / 131.0).cos());
            kp.push(224.38 + 90.0 * (col / 151.0 + r / 113.0).cos());
        }
    }
    let mut f = CellFields::default();
    f.mean[TerrainField::MatStiffnessKnM3.index()] = Some(&mm);
    f.mean[TerrainField::PeatStiffnessKnM3.index()] = Some(&kp);
    let m = CellModel { rule, design: &md.design, slip: md.slip, variant: p.variant, terrain: &p.terrain, dists };
    let idx: Vec<u64> = (0..(n * n) as u64).collect();
    let draws = 256;
    let t = std::time::Instant::now();
    let v = p_go_cells(&m, &f, draws, 1, &idx, &trackopt::Quiet, &Stop::new()).unwrap();
    let secs = t.elapsed().as_secs_f64();
    println!(
        "raster 1000 x 1000 x {draws}: mean P(GO) {:.4}, {secs:.1} s, {:.3e} cell-draws/s on {} threads",
        v.iter().sum::<f64>() / v.len() as f64,
        (n * n * draws) as f64 / secs,
        rayon::current_num_threads()
    );
    let mut g = c.benchmark_group("raster");
    // Ten runs of one raster each (the fewest criterion takes).
    g.sample_size(10).sampling_mode(criterion::SamplingMode::Flat);
    g.throughput(criterion::Throughput::Elements((n * n * draws) as u64));
    g.bench_function("1000 x 1000 cells x 256 draws (sepang-buildable optimum)", |b| {
        b.iter(|| p_go_cells(black_box(&m), &f, draws, 1, &idx, &trackopt::Quiet, &Stop::new()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
