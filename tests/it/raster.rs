//! `trackopt map --raster`: the GeoTIFF it writes reads back on the inputs' grid, a tile gives
//! the whole raster's values to the bit, P(GO) of cells agrees with an independent Monte Carlo,
//! nodata propagates, and bad input exits 2 naming the file and writing nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rand::{Rng, SeedableRng};
use trackopt::control::Stop;
use trackopt::geotiff::{self, GeoKeys, Georef, Grid, WriteOptions};
use trackopt::map::GoRule;
use trackopt::model::{evaluate, Design, Operating, TerrainField, Variant};
use trackopt::problem::{read_design_file, Problem};
use trackopt::raster::{p_go_cells, CellFields, CellModel};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const W: u32 = 23;
const H: u32 = 9;

fn grid(w: u32, h: u32, epsg: u16) -> Grid {
    Grid {
        width: w,
        height: h,
        georef: Georef::ScaleTiepoint {
            scale: [30.0, 30.0, 0.0],
            tiepoint: [0.0, 0.0, 0.0, 730_000.0, 310_000.0, 0.0],
        },
        geokeys: GeoKeys {
            directory: vec![1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, epsg],
            doubles: None,
            ascii: None,
        },
    }
}

fn write(path: &Path, g: &Grid, v: &[f32]) -> String {
    let opts = WriteOptions { nodata: -9999.0, band_name: "x".into(), items: Vec::new() };
    geotiff::write_f32(path, g, v, &opts).unwrap();
    s(path)
}

/// m_m from very soft to firm along the rows, k_p across the columns: NO-GO, GO and between.
fn stiffness() -> (Vec<f32>, Vec<f32>) {
    let mut mm = Vec::new();
    let mut kp = Vec::new();
    for r in 0..H {
        for c in 0..W {
            mm.push(2.0 + 6.0 * r as f32);
            kp.push(60.0 + 12.0 * c as f32);
        }
    }
    (mm, kp)
}

struct Setup {
    problem: Problem,
    design: Design,
    rule: GoRule,
    dists: Vec<trackopt::uncertainty::TerrainDist>,
}

fn setup() -> Setup {
    let problem = Problem::from_file(&repo("problems/sepang-buildable.json")).unwrap();
    let design = read_design_file(&repo("results/sepang-buildable/result.json")).unwrap().design;
    let rule = GoRule::of(&problem).unwrap();
    let dists = trackopt::uncertainty::distributions(&problem).unwrap();
    Setup { problem, design, rule, dists }
}

#[test]
fn the_cli_raster_reads_back_and_a_tile_gives_the_same_values() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(W, H, 32647);
    let (mut mm, kp) = stiffness();
    mm[30] = f32::NAN; // nodata in one input
    let a = write(&dir.path().join("mm.tif"), &g, &mm);
    let b = write(&dir.path().join("kp.tif"), &g, &kp);
    let out = dir.path().join("p.tif");
    let o = run(&[
        "map",
        &s(&repo("problems/sepang-buildable.json")),
        "--design",
        &s(&repo("results/sepang-buildable/result.json")),
        "--raster",
        &format!("mat_stiffness_kn_m3={a}"),
        "--raster",
        &format!("peat_stiffness_kn_m3={b}"),
        "--out",
        &s(&out),
        "--samples",
        "200",
        "--seed",
        "5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("207 cells, 1 of them") && text.contains("EPSG:32647"), "{text}");
    let r = geotiff::read(&out, None).unwrap();
    assert_eq!(r.grid, g);
    assert_eq!((r.sample_type, r.nodata), ("Float32", Some(-9999.0)));
    assert!(r.values[30].is_nan());
    assert_eq!(r.values.iter().filter(|v| v.is_nan()).count(), 1);

    // The library on the whole grid, then on a tile (rows 2–5, columns 7–15) by global index.
    let su = setup();
    let m = CellModel {
        rule: &su.rule,
        design: &su.design,
        slip: read_design_file(&repo("results/sepang-buildable/result.json")).unwrap().slip.unwrap(),
        variant: su.problem.variant,
        terrain: &su.problem.terrain,
        dists: &su.dists,
    };
    let mm64: Vec<f64> = mm.iter().map(|v| f64::from(*v)).collect();
    let kp64: Vec<f64> = kp.iter().map(|v| f64::from(*v)).collect();
    let mut f = CellFields::default();
    f.mean[TerrainField::MatStiffnessKnM3.index()] = Some(&mm64);
    f.mean[TerrainField::PeatStiffnessKnM3.index()] = Some(&kp64);
    let all: Vec<u64> = (0..(W * H) as u64).collect();
    let stop = Stop::new();
    let whole = p_go_cells(&m, &f, 200, 5, &all, &trackopt::Quiet, &stop).unwrap();
    // The CLI wrote the library's values, as f32.
    for (cli, lib) in r.values.iter().zip(&whole) {
        assert!((cli.is_nan() && lib.is_nan()) || *cli == f64::from(*lib as f32), "{cli} {lib}");
    }
    let data: Vec<f64> = whole.iter().copied().filter(|p| !p.is_nan()).collect();
    let (lo, hi) = (data.iter().copied().fold(1.0, f64::min), data.iter().copied().fold(0.0, f64::max));
    assert!(lo < 0.05 && hi > 0.9 && data.iter().any(|p| *p > 0.1 && *p < 0.9), "{lo} {hi}");
    let tile: Vec<u64> = (2..6).flat_map(|r| (7..16).map(move |c| (r * W + c) as u64)).collect();
    let tm: Vec<f64> = tile.iter().map(|&i| mm64[i as usize]).collect();
    let tk: Vec<f64> = tile.iter().map(|&i| kp64[i as usize]).collect();
    let mut tf = CellFields::default();
    tf.mean[TerrainField::MatStiffnessKnM3.index()] = Some(&tm);
    tf.mean[TerrainField::PeatStiffnessKnM3.index()] = Some(&tk);
    let part = p_go_cells(&m, &tf, 200, 5, &tile, &trackopt::Quiet, &stop).unwrap();
    for (p, &i) in part.iter().zip(&tile) {
        assert_eq!(p.to_bits(), whole[i as usize].to_bits(), "cell {i}");
    }
    // One cell alone, too; another seed gives other draws.
    let one = p_go_cells(&m, &tf, 200, 5, &tile[5..6], &trackopt::Quiet, &stop);
    assert!(one.is_err(), "a slice of another length than the indices is refused");
    let (m1, k1) = ([tm[5]], [tk[5]]);
    let mut of = CellFields::default();
    of.mean[TerrainField::MatStiffnessKnM3.index()] = Some(&m1);
    of.mean[TerrainField::PeatStiffnessKnM3.index()] = Some(&k1);
    assert_eq!(
        p_go_cells(&m, &of, 200, 5, &tile[5..6], &trackopt::Quiet, &stop).unwrap()[0].to_bits(),
        part[5].to_bits()
    );
    let other = p_go_cells(&m, &f, 200, 6, &all, &trackopt::Quiet, &stop).unwrap();
    assert_ne!(other, whole);
}

/// A standard normal by Box–Muller from rand's StdRng: independent of the map's generator and
/// of its quantile inversion.
fn normal(rng: &mut rand::rngs::StdRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// GO by an independent reading of the rule: the full checked model, each terrain-dependent limit
/// with the solver's tolerance (1e-7 × |limit|), a positive drawbar pull; a refusal is NO-GO.
fn go_by_hand(rule: &GoRule, d: &Design, t: &trackopt::model::Terrain, slip: f64) -> bool {
    evaluate(d, t, &Operating { slip }, Variant::Default).is_ok_and(|p| {
        rule.limits.iter().all(|l| {
            let v = (l.metric.get)(&p);
            l.lower.is_none_or(|a| v >= a - 1e-7 * a.abs()) && l.upper.is_none_or(|b| v <= b + 1e-7 * b.abs())
        }) && p.drawbar_pull_kn > 0.0
    })
}

#[test]
fn p_go_of_cells_agrees_with_an_independent_monte_carlo() {
    let su = setup();
    let slip = read_design_file(&repo("results/sepang-buildable/result.json")).unwrap().slip.unwrap();
    let m = CellModel {
        rule: &su.rule,
        design: &su.design,
        slip,
        variant: su.problem.variant,
        terrain: &su.problem.terrain,
        dists: &su.dists,
    };
    // Ten cells with means and SDs of m_m, k_p and cohesion of their own.
    let mm = [8.0, 14.0, 20.0, 26.0, 30.0, 12.0, 40.0, 18.0, 22.0, 35.0];
    let kp = [150.0, 180.0, 200.0, 220.0, 260.0, 300.0, 120.0, 240.0, 170.0, 210.0];
    let mm_sd = [8.0, 10.0, 12.0, 13.5, 6.0, 9.0, 14.0, 11.0, 4.0, 13.0];
    let c_mean = [1.36, 1.0, 2.0, 1.5, 1.2, 0.8, 1.36, 2.5, 1.1, 1.7];
    let mut f = CellFields::default();
    f.mean[TerrainField::MatStiffnessKnM3.index()] = Some(&mm);
    f.mean[TerrainField::PeatStiffnessKnM3.index()] = Some(&kp);
    f.sd[TerrainField::MatStiffnessKnM3.index()] = Some(&mm_sd);
    f.mean[TerrainField::CohesionKpa.index()] = Some(&c_mean);
    let idx: Vec<u64> = (1000..1010).collect();
    let n_map = 4096;
    let p = p_go_cells(&m, &f, n_map, 11, &idx, &trackopt::Quiet, &Stop::new()).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(424_242);
    let mut inside = 0;
    for i in 0..10 {
        let mut mean = [0.0; 6];
        let mut sd = [0.0; 6];
        for fl in TerrainField::ALL {
            let k = fl.index();
            mean[k] = su.problem.terrain.get(fl);
            sd[k] = su.dists[k].sd;
        }
        mean[4] = mm[i];
        mean[5] = kp[i];
        sd[4] = mm_sd[i];
        mean[1] = c_mean[i];
        let n = 20_000;
        let mut go = 0;
        for _ in 0..n {
            let mut t = su.problem.terrain;
            for fl in TerrainField::ALL {
                let k = fl.index();
                let (lo, hi) = (su.dists[k].lower, su.dists[k].upper);
                // Truncated normal by rejection.
                let v = loop {
                    let v = mean[k] + sd[k] * normal(&mut rng);
                    if v >= lo && v <= hi {
                        break v;
                    }
                };
                *t.get_mut(fl) = v;
            }
            go += usize::from(go_by_hand(&su.rule, &su.design, &t, slip));
        }
        let q = go as f64 / n as f64;
        let se = (q * (1.0 - q) / n as f64 + p[i] * (1.0 - p[i]) / n_map as f64).sqrt();
        assert!((p[i] - q).abs() <= 4.0 * se + 1e-12, "cell {i}: map {} independent {q} (SE {se})", p[i]);
        inside += usize::from(p[i] > 0.02 && p[i] < 0.98);
    }
    assert!(inside >= 6, "most cells are between NO-GO and GO: {p:?}");
}

#[test]
fn bad_rasters_exit_2_naming_the_file_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let g = grid(W, H, 32647);
    let (mm, kp) = stiffness();
    let a = write(&d.join("mm.tif"), &g, &mm);
    let small = write(&d.join("small.tif"), &grid(W - 1, H, 32647), &kp[..((W - 1) * H) as usize]);
    let crs = write(&d.join("crs.tif"), &grid(W, H, 32648), &kp);
    let mut neg = kp.clone();
    neg[2 * W as usize + 5] = -4.0;
    let neg = write(&d.join("neg.tif"), &g, &neg);
    std::fs::write(d.join("text.tif"), "not a tiff").unwrap();
    // A TIFF without GeoTIFF tags.
    let plain = d.join("plain.tif");
    {
        let f = std::fs::File::create(&plain).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(f).unwrap();
        enc.write_image::<tiff::encoder::colortype::Gray32Float>(W, H, &kp).unwrap();
    }
    // Two bands.
    let stack = d.join("stack.tif");
    {
        let f = std::fs::File::create(&stack).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(f).unwrap();
        let mut img = enc.new_image::<tiff::encoder::colortype::RGB32Float>(W, H).unwrap();
        img.encoder().write_tag(tiff::tags::Tag::ModelPixelScaleTag, &[30.0f64, 30.0, 0.0][..]).unwrap();
        img.encoder().write_tag(tiff::tags::Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0][..]).unwrap();
        let v: Vec<f32> = kp.iter().flat_map(|x| [*x, *x, *x]).collect();
        img.write_data(&v).unwrap();
    }
    let problem = s(&repo("problems/sepang-buildable.json"));
    let out = d.join("out.tif");
    let base = |extra: &[&str]| {
        let mut v: Vec<String> =
            vec!["map".into(), problem.clone(), "--raster".into(), format!("mat_stiffness_kn_m3={a}")];
        v.extend(extra.iter().map(|x| x.to_string()));
        v
    };
    let p = |f: &str| format!("peat_stiffness_kn_m3={f}");
    let cases: Vec<(Vec<String>, String, &str)> = vec![
        (base(&["--raster", &p(&small), "--out", &s(&out)]), small.clone(), "size 22 × 9 cells"),
        (base(&["--raster", &p(&crs), "--out", &s(&out)]), crs.clone(), "its CRS (EPSG:32648) is not EPSG:32647"),
        (
            base(&["--raster", &p(&neg), "--out", &s(&out)]),
            neg.clone(),
            "row 2, column 5 (from 0): peat_stiffness_kn_m3 = -4 is outside the allowed range",
        ),
        (base(&["--raster", &p(&s(&d.join("text.tif"))), "--out", &s(&out)]), s(&d.join("text.tif")), "not a TIFF"),
        (base(&["--raster", &p(&s(&plain)), "--out", &s(&out)]), s(&plain), "not a GeoTIFF"),
        (base(&["--raster", &p(&s(&stack)), "--out", &s(&out)]), s(&stack), "3 bands; choose one with --band N"),
        (base(&["--raster", "wetness=x.tif", "--out", &s(&out)]), "--raster".into(), "unknown field `wetness`"),
        (base(&[]), "--raster".into(), "needs --out FILE.tif"),
        (base(&["--out", &s(&d.join("p.svg"))]), "--out".into(), "GeoTIFF (.tif or .tiff)"),
        (base(&["--units", "u.csv", "--out", &s(&out)]), "--units".into(), "cannot be given with --raster"),
        (base(&["--band", "2", "--out", &s(&out)]), a.clone(), "--band 2 is outside the raster's bands [1, 1]"),
    ];
    for (args, named, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(&named) && e.contains(needle), "{args:?}: {e}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // An existing symbolic link is not replaced; nothing is left behind.
    #[cfg(unix)]
    {
        let target = d.join("keep.txt");
        std::fs::write(&target, "keep").unwrap();
        let link = d.join("link.tif");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let args =
            ["map", &problem, "--raster", &format!("mat_stiffness_kn_m3={a}"), "--out", &s(&link), "--samples", "8"];
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("in the way"), "{}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    }
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty());
}

#[test]
fn an_sd_raster_and_int16_input_with_nodata() {
    // Int16 with GDAL_NODATA, as GDAL writes a classified stiffness layer.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mm16.tif");
    let g = grid(4, 3, 32647);
    {
        let f = std::fs::File::create(&path).unwrap();
        let mut enc = tiff::encoder::TiffEncoder::new(f).unwrap();
        let mut img = enc.new_image::<tiff::encoder::colortype::GrayI16>(4, 3).unwrap();
        img.encoder().write_tag(tiff::tags::Tag::ModelPixelScaleTag, &[30.0f64, 30.0, 0.0][..]).unwrap();
        img.encoder()
            .write_tag(tiff::tags::Tag::ModelTiepointTag, &[0.0f64, 0.0, 0.0, 730_000.0, 310_000.0, 0.0][..])
            .unwrap();
        img.encoder().write_tag(tiff::tags::Tag::GeoKeyDirectoryTag, &g.geokeys.directory[..]).unwrap();
        img.encoder().write_tag(tiff::tags::Tag::GdalNodata, "-32768").unwrap();
        img.write_data(&[5i16, 10, 15, 20, 25, 30, -32768, 40, 45, 50, 55, 60]).unwrap();
    }
    let r = geotiff::read(&path, None).unwrap();
    assert_eq!(r.sample_type, "Int16");
    assert_eq!(r.grid, g);
    assert!(r.values[6].is_nan() && r.values[7] == 40.0);
    let sd = write(&dir.path().join("sd.tif"), &g, &[0.0; 12]);
    let out = dir.path().join("p.tif");
    let o = run(&[
        "map",
        &s(&repo("problems/sepang-buildable.json")),
        "--raster",
        &format!("mat_stiffness_kn_m3={}", s(&path)),
        "--raster",
        &format!("mat_stiffness_kn_m3_sd={sd}"),
        "--out",
        &s(&out),
        "--samples",
        "32",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["nodata_cells"], 1);
    assert_eq!(j["crs"], "EPSG:32647");
    let p = geotiff::read(&out, None).unwrap();
    assert!(p.values[6].is_nan());
    assert!(p.values.iter().filter(|v| !v.is_nan()).all(|v| (0.0..=1.0).contains(v)));
}
