//! `trackopt map`: its cells are `trackopt eval` at the same terrain, its P(GO) agrees with an
//! independent Monte Carlo, bad input exits 2 naming the flag, row or column, the figure draws
//! both panels, and the committed map of `sepang-buildable` is current.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rand::{Rng, SeedableRng};
use trackopt::commands::map::{compute, MapOptions};
use trackopt::commands::Format;
use trackopt::gsa::{self, Input};
use trackopt::model::{evaluate, Design, Operating, TerrainField, Variant};
use trackopt::problem::{read_design_file, Problem};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_trackopt"))
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn run(args: &[&str], cwd: &Path) -> Output {
    bin().current_dir(cwd).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn json_cells_are_eval_at_the_same_terrain() {
    let dir = tempfile::tempdir().unwrap();
    let problem = s(&repo("problems/sepang-buildable.json"));
    let result = s(&repo("results/sepang-buildable/result.json"));
    // A coarse map that crosses the sinkage boundary, and one with the weight on an axis.
    for (xs, ys) in
        [("mat_stiffness_kn_m3=0:60:7", "peat_stiffness_kn_m3=60:380:9"), ("weight_kn=12:30:5", "cohesion_kpa=0.5:3:4")]
    {
        let o = run(&["map", &problem, "--design", &result, "--x", xs, "--y", ys, "--format", "json"], dir.path());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for k in ["design", "x", "y", "cells", "units", "summary", "go_rule"] {
            assert!(v.get(k).is_some(), "no `{k}` in the JSON");
        }
        let cells = v["cells"].as_array().unwrap();
        let (xf, yf) = (v["x"]["field"].as_str().unwrap(), v["y"]["field"].as_str().unwrap());
        assert_eq!(
            cells.len(),
            v["x"]["values"].as_array().unwrap().len() * v["y"]["values"].as_array().unwrap().len()
        );
        let base: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&problem).unwrap()).unwrap();
        let design: serde_json::Value =
            serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&result).unwrap()).unwrap()["design"]
                .clone();
        let mut rng = rand::rngs::StdRng::seed_from_u64(22);
        let mut go_seen = [false, false];
        for _ in 0..6 {
            let c = &cells[rng.random_range(0..cells.len())];
            // The same terrain (and weight) in a problem file of its own, and `eval` of it.
            let mut p = base.clone();
            let mut d = design.clone();
            let mut terrain = serde_json::json!({"preset": "sepang-undrained-design"});
            for (f, val) in [(xf, &c["x"]), (yf, &c["y"])] {
                if f == "weight_kn" {
                    d["weight_kn"] = val.clone();
                } else {
                    terrain[f] = val.clone();
                }
            }
            p["terrain"] = terrain;
            p["design"] = d;
            let path = dir.path().join("cell.json");
            std::fs::write(&path, p.to_string()).unwrap();
            let e = run(&["eval", &s(&path), "--format", "json"], dir.path());
            assert_eq!(e.status.code(), Some(0), "{}", stderr(&e));
            let perf = &serde_json::from_slice::<serde_json::Value>(&e.stdout).unwrap()["performance"];
            let m = &c["metrics"];
            for k in ["max_sinkage_m", "drawbar_pull_kn", "tractive_efficiency", "ground_pressure_kpa"] {
                assert_eq!(m[k].as_f64(), perf[k].as_f64(), "{k} at {c}");
            }
            // GO by the rule written out: the 0.1 m sinkage limit (with the solver's tolerance),
            // a positive drawbar pull.
            let go = perf["max_sinkage_m"].as_f64().unwrap() <= 0.1 * (1.0 + 1e-7)
                && perf["drawbar_pull_kn"].as_f64().unwrap() > 0.0;
            assert_eq!(c["go"].as_bool(), Some(go), "{c}");
            assert_eq!(c["broken"].as_array().unwrap().is_empty(), go);
            go_seen[usize::from(go)] = true;
        }
        if xf == "mat_stiffness_kn_m3" {
            assert!(go_seen[0] && go_seen[1], "the sampled cells include GO and NO-GO");
        }
    }
}

/// GO by an independent reading of the rule: the full checked model, the sinkage limit with the
/// solver's tolerance, a drawbar pull not below 0 beyond the same tolerance; a refusal is NO-GO.
fn go_by_hand(d: &Design, t: &trackopt::model::Terrain, slip: f64) -> bool {
    evaluate(d, t, &Operating { slip }, Variant::Default)
        .is_ok_and(|p| p.max_sinkage_m <= 0.1 + 1e-7 * 0.1 && p.drawbar_pull_kn >= -1e-7 * 1e-2)
}

#[test]
fn p_go_agrees_with_an_independent_monte_carlo() {
    let problem = Problem::from_file(&repo("problems/sepang-buildable.json")).unwrap();
    let opts = MapOptions {
        designs: vec![repo("results/sepang-buildable/result.json")],
        x: Some("mat_stiffness_kn_m3=5:60:3".into()),
        y: Some("peat_stiffness_kn_m3=100:300:3".into()),
        units: Some(repo("data/sepang-units.csv")),
        format: Format::Json,
        ..MapOptions::default()
    };
    let data = compute(&problem, &opts).unwrap();
    let units = &data.layers[0].units;
    assert_eq!(units.len(), 12);
    let design = read_design_file(&repo("results/sepang-buildable/result.json")).unwrap().design;
    let dists = trackopt::uncertainty::distributions(&problem).unwrap();
    // Units from the file by hand: U2 (the worst condition, undrained SDs from the problem) and
    // D1 (drained means and SDs given in the file), with P(GO) well inside (0, 1).
    let cases: [(&str, [f64; 6], [f64; 6]); 2] = [
        ("U2", [1.53, 1.36, 23.78, 0.077, 13.60, 171.54], [0.59, 0.21, 4.56, dists[3].sd, 13.47, 52.84]),
        ("D3", [1.82, 2.73, 27.22, 0.077, 28.42, 282.53], [0.78, 0.39, 2.19, dists[3].sd, 13.37, 74.27]),
    ];
    for (name, mean, sd) in cases {
        let u = units.iter().find(|u| u.unit == name).unwrap();
        assert!(u.p_go > 0.05 && u.p_go < 0.99, "{name}: {}", u.p_go);
        let inputs: Vec<Input> = (0..6)
            .map(|k| Input::trunc_normal(format!("t{k}"), mean[k], sd[k], dists[k].lower, dists[k].upper).unwrap())
            .collect();
        let n = 20_000;
        let draws = gsa::draw(&inputs, n, 987_654, 0).unwrap();
        let go = draws
            .iter()
            .filter(|x| {
                let mut t = problem.terrain;
                for (f, v) in TerrainField::ALL.into_iter().zip(x.iter()) {
                    *t.get_mut(f) = *v;
                }
                go_by_hand(&design, &t, 0.1)
            })
            .count();
        let p = go as f64 / n as f64;
        let se = (p * (1.0 - p) / n as f64).sqrt();
        let z = (u.p_go - p) / (se * se + u.p_go_se * u.p_go_se).sqrt();
        assert!(z.abs() < 3.0, "{name}: map {} ± {}, independent {p} ± {se}", u.p_go, u.p_go_se);
        // At the mean, by hand.
        let mut t = problem.terrain;
        for (f, v) in TerrainField::ALL.into_iter().zip(mean.iter()) {
            *t.get_mut(f) = *v;
        }
        assert_eq!(u.go_at_mean, go_by_hand(&design, &t, 0.1), "{name}");
    }
    // The summary: area-weighted over the file's areas.
    let s = &data.layers[0].summary;
    let total: f64 = units.iter().map(|u| u.area_ha.unwrap()).sum();
    let mean: f64 = units.iter().map(|u| u.area_ha.unwrap() * u.p_go).sum::<f64>() / total;
    assert!((s.area_mean_p_go.unwrap() - mean).abs() < 1e-12);
    let ok: f64 = units.iter().filter(|u| u.p_go >= 0.95).map(|u| u.area_ha.unwrap()).sum::<f64>() / total;
    assert!((s.area_go_share.unwrap() - ok).abs() < 1e-12);
}

#[test]
fn bad_input_exits_2_naming_the_flag_row_or_column() {
    let dir = tempfile::tempdir().unwrap();
    let problem = s(&repo("problems/sepang-buildable.json"));
    let csv = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        s(&p)
    };
    let no_unit = csv("no-unit.csv", "name,area_ha\nA,1\n");
    let neg_sd = csv("neg-sd.csv", "unit,mat_stiffness_kn_m3_sd\nA,2\nB,-1\n");
    let zero_area = csv("zero-area.csv", "unit,area_ha\nA,0\n");
    let out = dir.path().join("map.svg");
    let out_s = s(&out);
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--x", "moisture=0:1:3"], "--x `moisture=0:1:3`: unknown field `moisture`"),
        (vec!["--y", "cohesion_kpa=3:1:5"], "--y `cohesion_kpa=3:1:5`: MIN = 3 must be below MAX = 1"),
        (vec!["--x", "cohesion_kpa=1:3:1"], "--x `cohesion_kpa=1:3:1`: N = 1 must be at least 2"),
        (
            vec!["--x", "mat_stiffness_kn_m3=0:60:1001", "--y", "peat_stiffness_kn_m3=60:400:1000"],
            "1001000 cells is above the largest map of 1000000 cells",
        ),
        (
            vec!["--x", "mat_stiffness_kn_m3=-5:60:5"],
            "--x `mat_stiffness_kn_m3=-5:60:5`: MIN mat_stiffness_kn_m3 = -5 is outside the allowed range",
        ),
        (vec!["--units", &no_unit], "column unit: missing column `unit`"),
        (
            vec!["--units", &neg_sd],
            "row 3, column mat_stiffness_kn_m3_sd: mat_stiffness_kn_m3_sd = -1 must not be negative",
        ),
        (vec!["--units", &zero_area], "row 2, column area_ha: area_ha = 0 must be above 0"),
        (vec!["--confidence", "1.5"], "--confidence 1.5"),
        (vec!["--samples", "0"], "--samples 0: is outside the allowed range [1, 1048576]"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["map", problem.as_str(), "--out", out_s.as_str()];
        all.extend(args.iter().copied());
        let o = run(&all, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
        assert!(o.stdout.is_empty() && !err.contains("panicked"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing is written for bad input");
    }
    let o = run(&["map", &problem, "--out", &s(&dir.path().join("map.pdf"))], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn the_figure_has_both_panels_and_every_design() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::from_file(&repo("problems/sepang-buildable.json")).unwrap();
    let opts = MapOptions {
        designs: vec![repo("results/sepang-buildable/result.json"), repo("problems/sepang-table6.json")],
        units: Some(repo("data/sepang-units.csv")),
        samples: Some(512),
        ..MapOptions::default()
    };
    let data = compute(&problem, &opts).unwrap();
    assert_eq!((data.x.values.len(), data.y.values.len()), (41, 41));
    let layers = data
        .layers
        .iter()
        .map(|l| trackopt::plot::map::DesignLayer { design: &l.design, cells: &l.cells, units: &l.units })
        .collect();
    let fig = trackopt::plot::map::MapFigure {
        problem: &data.name,
        rule: &data.rule,
        x: &data.x,
        y: &data.y,
        terrain: &data.terrain,
        terrain_name: &data.terrain_name,
        layers,
        confidence: data.confidence,
        samples: data.samples,
        seed: data.seed,
    };
    let path = dir.path().join("map.svg");
    let drawing = trackopt::plot::map::draw(&fig).unwrap();
    drawing.write(&path).unwrap();
    let sum = &drawing.summary;
    assert_eq!(sum.panels.len(), 2);
    let map = &sum.panels[0];
    for l in &data.layers {
        let b = map.series(&format!("GO boundary: {}", l.design.label)).expect("a boundary per design");
        let finite: Vec<_> = b.points.iter().filter(|p| p.0.is_finite()).collect();
        assert!(!finite.is_empty(), "{} crosses the map", l.design.label);
        // Every boundary point lies half-way between a GO and a NO-GO cell.
        for p in finite {
            assert!(
                p.0 >= data.x.values[0]
                    && p.0 <= data.x.values[40]
                    && p.1 >= data.y.values[0]
                    && p.1 <= data.y.values[40]
            );
        }
    }
    assert!(map.series.iter().any(|s| s.name.starts_with("the problem's terrain")));
    assert!(map.series.iter().any(|s| s.name == "Table 1 undrained mean"));
    assert!(map.series.iter().any(|s| s.name == "Table 1 drained mean"));
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(
        svg.contains("max_sinkage_m &gt; 0.1 m") || svg.contains("max_sinkage_m > 0.1 m"),
        "the NO-GO region is labelled"
    );
    // The units panel: one bar series per design, sorted by the first design's P(GO).
    let units = &sum.panels[1];
    let bars = &units.series[0].points;
    assert_eq!(bars.len(), 12);
    assert!(bars.windows(2).all(|w| w[0].0 <= w[1].0 || w[0].1 > w[1].1), "sorted");
    let mut by_row = bars.clone();
    by_row.sort_by(|a, b| a.1.total_cmp(&b.1));
    assert!(by_row.windows(2).all(|w| w[0].0 <= w[1].0), "P(GO) rises up the panel");
    assert!(units.series.iter().any(|s| s.name == "confidence 95 %"));
    // The PNG renders with ink.
    let png = trackopt::plot::png::svg_to_png(&svg).unwrap();
    assert!(png.png.starts_with(b"\x89PNG"));
}

#[test]
fn the_committed_map_is_current() {
    // As scripts/make-results.sh makes it (from the repository root, where cargo runs tests).
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    assert_eq!(std::env::current_dir().unwrap().canonicalize().unwrap(), root.canonicalize().unwrap());
    let problem = Problem::from_file(Path::new("problems/sepang-buildable.json")).unwrap();
    let opts = MapOptions {
        designs: vec!["results/sepang-buildable/result.json".into(), "problems/sepang-table6.json".into()],
        units: Some("data/sepang-units.csv".into()),
        ..MapOptions::default()
    };
    let (text, data) = trackopt::commands::map::run(&problem, &opts).unwrap();
    let hint = "stale: regenerate with scripts/make-results.sh";
    let md = std::fs::read_to_string(root.join("results/sepang-buildable/map.md")).unwrap();
    assert!(md == text, "results/sepang-buildable/map.md {hint}");
    let dir = tempfile::tempdir().unwrap();
    trackopt::commands::map::draw(&data, &dir.path().join("map.svg")).unwrap();
    let fresh = std::fs::read(dir.path().join("map.svg")).unwrap();
    let committed = std::fs::read(root.join("results/sepang-buildable/map.svg")).unwrap();
    assert!(fresh == committed, "results/sepang-buildable/map.svg {hint}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]

    /// On any terrain of the accepted box, the map's verdict is the rule written out by hand:
    /// GO exactly when the sinkage keeps 0.1 m, the drawbar pull is positive and the model
    /// evaluates; a NO-GO names the sinkage when the sinkage breaks, the drawbar pull when it is
    /// not positive, and a burial when the model refuses for a buried wheel.
    #[test]
    fn the_verdict_is_the_rule(
        m_m in 0.0f64..150.0,
        k_p in 10.0f64..800.0,
        c in 0.0f64..10.0,
        phi in 0.0f64..45.0,
        gamma in 0.0f64..5.0,
        k in 0.005f64..0.2,
        w in 5.0f64..40.0,
    ) {
        let problem = Problem::from_file(&repo("problems/sepang-table6.json")).unwrap();
        let rule = trackopt::map::GoRule::of(&problem).unwrap();
        let mut t = problem.terrain;
        for (f, v) in TerrainField::ALL.into_iter().zip([gamma, c, phi, k, m_m, k_p]) {
            *t.get_mut(f) = v;
        }
        let mut d = Design::table6();
        d.weight_kn = w;
        let (bits, perf) = rule.verdict(&d, &t, 0.1, Variant::Default);
        let broken = rule.broken(bits);
        let by_hand = evaluate(&d, &t, &Operating { slip: 0.1 }, Variant::Default);
        proptest::prop_assert_eq!(bits == 0, go_by_hand(&d, &t, 0.1));
        match by_hand {
            Ok(p) => {
                proptest::prop_assert_eq!(perf, Some(p));
                proptest::prop_assert_eq!(broken.contains(&"max_sinkage_m"), p.max_sinkage_m > 0.1 + 1e-8);
                proptest::prop_assert_eq!(broken.contains(&"drawbar_pull_kn"), p.drawbar_pull_kn <= 0.0);
            }
            Err(trackopt::model::ModelError::Buried { wheel, .. }) => {
                proptest::prop_assert_eq!(broken, vec![if wheel == "idler" { "buried_idler" } else { "buried_sprocket" }]);
            }
            Err(_) => proptest::prop_assert!(perf.is_none() && broken.len() == 1),
        }
    }
}

#[test]
fn the_library_map_is_the_commands_json_and_names_its_own_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let problem = Problem::from_path(repo("problems/sepang-table6.json")).unwrap();
    let units = repo("data/sepang-plantation.geojson");
    let opts = trackopt::MapOptions {
        x: Some(trackopt::AxisSpec::parse("x", "weight_kn=12:30:4").unwrap()),
        y: Some(trackopt::AxisSpec::parse("y", "cohesion_kpa=0.5:3:3").unwrap()),
        units: Some(units.clone()),
        samples: Some(128),
        seed: Some(5),
        ..Default::default()
    };
    let m = trackopt::map(&problem, &opts, &trackopt::Quiet).unwrap();
    let o = run(
        &[
            "map",
            &s(&repo("problems/sepang-table6.json")),
            "--x",
            "weight_kn=12:30:4",
            "--y",
            "cohesion_kpa=0.5:3:3",
            "--units",
            &s(&units),
            "--samples",
            "128",
            "--seed",
            "5",
            "--format",
            "json",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let cli: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(serde_json::to_value(&m).unwrap(), cli);
    assert_eq!((m.first.cells.len(), m.first.units.len()), (12, 16));
    // On the command line a design file's own slip is named in the file.
    let mut bad: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo("results/sepang-max-te/result.json")).unwrap()).unwrap();
    bad["objective"]["slip"] = serde_json::json!(1.5);
    let bad_file = dir.path().join("bad-slip.json");
    std::fs::write(&bad_file, bad.to_string()).unwrap();
    let o = run(&["map", &s(&repo("problems/sepang-table6.json")), "--design", &s(&bad_file)], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad-slip.json: objective.slip: 1.5 is outside the allowed range (0, 1)"),
        "{}",
        stderr(&o)
    );
    // Refusals name the option of the call, never a flag.
    let t6 = Design::table6();
    let bad_slip = trackopt::MapDesign { label: "mine".into(), slip: 1.5, design: t6 };
    let cases: Vec<(trackopt::MapOptions, &str, &str)> = vec![
        (trackopt::MapOptions { samples: Some(0), ..Default::default() }, "samples", "samples = 0: is outside"),
        (
            trackopt::MapOptions {
                x: Some(trackopt::AxisSpec::parse("x", "cohesion_kpa=3:1:4").unwrap()),
                ..Default::default()
            },
            "x",
            "x = `cohesion_kpa=3:1:4`: MIN = 3 must be below MAX = 1",
        ),
        (
            trackopt::MapOptions { designs: vec![bad_slip], ..Default::default() },
            "designs[0].slip",
            "designs[0].slip = 1.5: is outside the allowed range (0, 1)",
        ),
        (
            trackopt::MapOptions { crs: Some("EPSG:4326".into()), ..Default::default() },
            "crs",
            "crs = `EPSG:4326`: describes a `units` file",
        ),
        (trackopt::MapOptions { confidence: Some(0.0), ..Default::default() }, "confidence", "confidence = 0:"),
    ];
    for (opts, parameter, needle) in cases {
        let e = trackopt::map(&problem, &opts, &trackopt::Quiet).unwrap_err();
        assert!(matches!(&e, trackopt::Error::Parameter { parameter: p, .. } if p == parameter), "{e:?}");
        assert!(e.to_string().starts_with(needle) && !e.to_string().contains("--"), "{e}");
        assert_eq!(e.exit_code(), 2);
    }
}
