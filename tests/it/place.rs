//! Design for a place (`place` section): the reported design against brute force on a small
//! place, its per-unit P(GO) against `trackopt map --units`, and bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

use rayon::prelude::*;
use serde_json::{json, Value};
use trackopt::map::{self, GoRule, MapDesign};
use trackopt::problem::Problem;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn trackopt(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_trackopt")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Three units of different stiffness (areas 50, 30 and 20 ha): the paper's Table 1 undrained
/// means, its worst condition (stiffnesses at the undrained mean − 1 SD) and the drained means.
const UNITS: &str =
    "unit,area_ha,bulk_density_kn_m3,cohesion_kpa,friction_angle_deg,mat_stiffness_kn_m3,peat_stiffness_kn_m3\n\
U1,50,1.53,1.36,23.78,27.07,224.38\n\
U2,30,1.53,1.36,23.78,13.60,171.54\n\
U3,20,1.82,2.73,27.22,41.79,356.8\n";

/// The paper's Table 6 problem with the payload and the track width free, the mean pressure
/// limited, and a place of [`UNITS`] that must be GO on `share` of its area.
fn payload_problem(dir: &Path, share: f64) -> PathBuf {
    std::fs::write(dir.join("units.csv"), UNITS).unwrap();
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("notes");
    o.insert(
        "variables".into(),
        json!({"weight_kn": {"min": 10, "max": 40}, "track_width_m": {"min": 0.2, "max": 0.4}}),
    );
    o.insert(
        "constraints".into(),
        json!({"ground_pressure_kpa": {"max": 17}, "max_sinkage_m": {"max": 0.1}, "go_area_share": {"min": share}}),
    );
    o.insert("objective".into(), json!({"maximize": "weight_kn", "slip": 0.1}));
    o.insert(
        "place".into(),
        json!({"units": "units.csv", "confidence": 0.9, "samples": 2000, "seed": 3, "verify_samples": 4000}),
    );
    let path = dir.join("payload.json");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

fn solve_json(path: &Path) -> (i32, Value, String) {
    let (code, out, err) = trackopt(&["solve", path.to_str().unwrap(), "--format", "json", "--quiet"]);
    (code, serde_json::from_str(&out).unwrap_or(Value::Null), err)
}

/// Brute force on a grid of (weight, width): the heaviest design whose mean pressure keeps its
/// limit and whose verified go_area_share (the solver's own verification draws, as `map` counts
/// a unit) reaches `share`.
fn brute_force(path: &Path, share: f64) -> (f64, f64) {
    let p = Problem::from_file(path).unwrap();
    let rule = GoRule::of(&p).unwrap();
    let dists = trackopt::uncertainty::distributions(&p).unwrap();
    let specs = map::read_units(&path.with_file_name("units.csv")).unwrap();
    let units = map::unit_terrains(&specs, &p.terrain, &dists, path).unwrap();
    let u = map::common_uniforms(4000, 4).unwrap();
    let areas = [50.0, 30.0, 20.0];
    let grid: Vec<(f64, f64)> =
        (0..=60).flat_map(|i| (0..=20).map(move |j| (10.0 + 0.5 * i as f64, 0.2 + 0.01 * j as f64))).collect();
    grid.par_iter()
        .filter_map(|&(w, b)| {
            let mut d = p.design;
            d.weight_kn = w;
            d.track_width_m = b;
            let d = d.with_sprocket_resolved();
            let perf =
                trackopt::model::evaluate(&d, &p.terrain, &trackopt::model::Operating { slip: 0.1 }, p.variant).ok()?;
            if perf.ground_pressure_kpa > 17.0 * (1.0 + 1e-6) {
                return None;
            }
            let md = MapDesign { label: "grid".into(), slip: 0.1, design: d };
            let res = map::units(&rule, &md, p.variant, &units, &u);
            let go: f64 = res.iter().zip(areas).filter(|(r, _)| r.p_go_low >= 0.9).map(|(_, a)| a).sum();
            (go / 100.0 >= share).then_some((w, b))
        })
        .reduce(|| (0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
fn the_payload_for_a_place_agrees_with_brute_force() {
    let dir = tempfile::tempdir().unwrap();
    let path = payload_problem(dir.path(), 0.6);
    let (code, v, err) = solve_json(&path);
    assert_eq!(code, 0, "{err}");
    let w = v["design"]["weight_kn"].as_f64().unwrap();
    let place = &v["place"];
    // The reported design is verified to meet the requirement…
    assert_eq!(place["meets_requirement"], json!(true), "{place}");
    assert!(place["go_area_share"].as_f64().unwrap() >= 0.6, "{place}");
    // …is no heavier than the heaviest design of the grid that meets it, one grid step aside
    // (P(GO) falls with the weight: a heavier verified design would be a grid design too)…
    let (w_bf, b_bf) = brute_force(&path, 0.6);
    assert!(w_bf > 10.0, "the brute force found no design");
    assert!(w <= w_bf + 0.5 + 1e-9, "solver {w} kN, brute force {w_bf} kN at width {b_bf}");
    // …and within 3 % of it: the SAA's level two standard errors above the target, and its own
    // draws, leave the solver a little on the safe side of the verified optimum.
    assert!(w >= 0.97 * w_bf, "solver {w} kN, brute force {w_bf} kN at width {b_bf}");
    // The drained unit is easiest and the worst condition hardest: the cover set is U3 and U1.
    let covered: Vec<&str> = place["units"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|u| u["covered"] == json!(true))
        .map(|u| u["unit"].as_str().unwrap())
        .collect();
    assert_eq!(covered, ["U1", "U3"]);
}

#[test]
fn a_place_no_design_reaches_exits_3_with_the_largest_share() {
    let dir = tempfile::tempdir().unwrap();
    let path = payload_problem(dir.path(), 0.6);
    // The worst-condition unit cannot be GO at 90 % this heavy: ask for all of the place.
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["constraints"]["go_area_share"] = json!({"min": 1.0});
    v["variables"]["weight_kn"] = json!({"min": 30, "max": 40});
    v["constraints"]["ground_pressure_kpa"] = json!({"max": 40});
    std::fs::write(&path, v.to_string()).unwrap();
    let (code, out, err) = trackopt(&["solve", path.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 3, "{out}\n{err}");
    // At 30 kN only the drained unit (20 % of the area) can be covered.
    assert!(err.contains("the largest go_area_share a verified design reaches is 0.2000"), "{err}");
    assert!(out.contains("not met") && out.contains("place_unverified"), "{out}");
    let (code, v, _) = solve_json(&path);
    assert_eq!(code, 3);
    assert_eq!(v["status"], json!("infeasible"));
    assert_eq!(v["place"]["largest_share"], json!(0.2));
    assert_eq!(v["place"]["meets_requirement"], json!(false));
}

#[test]
fn the_place_units_are_what_map_units_computes() {
    let dir = tempfile::tempdir().unwrap();
    let (code, v, err) = solve_json(&repo("problems/sepang-plantation-buildable.json"));
    assert_eq!(code, 0, "{err}");
    let result = dir.path().join("result.json");
    std::fs::write(&result, v.to_string()).unwrap();
    let place = &v["place"];
    let (samples, seed) = (place["verify_samples"].to_string(), place["verify_seed"].to_string());
    let (code, out, err) = trackopt(&[
        "map",
        repo("problems/sepang-plantation-buildable.json").to_str().unwrap(),
        "--design",
        result.to_str().unwrap(),
        "--units",
        repo("data/sepang-plantation.geojson").to_str().unwrap(),
        "--unit-field",
        "block",
        "--samples",
        &samples,
        "--seed",
        &seed,
        "--format",
        "geojson",
    ]);
    assert_eq!(code, 0, "{err}");
    let g: Value = serde_json::from_str(&out).unwrap();
    let features = g["features"].as_array().unwrap();
    let units = place["units"].as_array().unwrap();
    assert_eq!(features.len(), units.len());
    for (f, u) in features.iter().zip(units) {
        assert_eq!(f["properties"]["block"], u["unit"]);
        assert_eq!(f["properties"]["p_go"], u["p_go"], "{}", u["unit"]);
        assert_eq!(f["properties"]["p_go_low"], u["p_go_low"], "{}", u["unit"]);
    }
}

#[test]
fn bad_place_input_exits_2_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let path = payload_problem(dir.path(), 0.6);
    let base: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        ("no units", Box::new(|v| v["place"]["units"] = json!("")), "place.units"),
        ("missing units file", Box::new(|v| v["place"]["units"] = json!("nowhere.csv")), "place.units"),
        ("confidence 1", Box::new(|v| v["place"]["confidence"] = json!(1.0)), "place.confidence"),
        ("confidence 0", Box::new(|v| v["place"]["confidence"] = json!(0)), "place.confidence"),
        ("samples 99", Box::new(|v| v["place"]["samples"] = json!(99)), "place.samples"),
        ("unknown field", Box::new(|v| v["place"]["sample"] = json!(200)), "sample"),
        ("share 1.5", Box::new(|v| v["constraints"]["go_area_share"] = json!({"min": 1.5})), "go_area_share.min"),
        ("share -0.1", Box::new(|v| v["constraints"]["go_area_share"] = json!({"min": -0.1})), "go_area_share.min"),
        ("share max", Box::new(|v| v["constraints"]["go_area_share"] = json!({"max": 0.5})), "go_area_share.max"),
        (
            "expected share 1.5",
            Box::new(|v| v["constraints"]["expected_go_share"] = json!({"min": 1.5})),
            "expected_go_share.min",
        ),
        (
            "no place",
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("place");
            }),
            "place",
        ),
        (
            "no requirement",
            Box::new(|v| {
                v["constraints"].as_object_mut().unwrap().remove("go_area_share");
            }),
            "place",
        ),
        ("unit_field on a CSV", Box::new(|v| v["place"]["unit_field"] = json!("block")), "place.unit_field"),
        (
            "fixed design-field objective",
            Box::new(|v| v["objective"] = json!({"maximize": "speed_kmh"})),
            "objective.maximize",
        ),
    ];
    for (what, edit, field) in cases {
        let mut v = base.clone();
        edit(&mut v);
        std::fs::write(&path, v.to_string()).unwrap();
        let (code, out, err) = trackopt(&["solve", path.to_str().unwrap(), "--quiet"]);
        assert_eq!(code, 2, "{what}: {out}\n{err}");
        assert!(err.contains(field), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
    }
    // An empty units file.
    std::fs::write(dir.path().join("units.csv"), "unit,area_ha\n").unwrap();
    std::fs::write(&path, base.to_string()).unwrap();
    let (code, _, err) = trackopt(&["solve", path.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("units.csv"), "{err}");
}

#[test]
fn an_expected_go_share_limit_is_met_on_the_verification_draws() {
    let dir = tempfile::tempdir().unwrap();
    let path = payload_problem(dir.path(), 0.6);
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let c = v["constraints"].as_object_mut().unwrap();
    c.remove("go_area_share");
    c.insert("expected_go_share".into(), json!({"min": 0.8}));
    std::fs::write(&path, v.to_string()).unwrap();
    let (code, v, err) = solve_json(&path);
    assert_eq!(code, 0, "{err}");
    let place = &v["place"];
    assert_eq!(place["meets_requirement"], json!(true), "{place}");
    // The area-weighted mean of the reported units' P(GO) is the verified share, and meets 0.8.
    let units = place["units"].as_array().unwrap();
    let mean: f64 =
        units.iter().map(|u| u["area_ha"].as_f64().unwrap() * u["p_go"].as_f64().unwrap()).sum::<f64>() / 100.0;
    assert!((mean - place["expected_go_share"].as_f64().unwrap()).abs() < 1e-12);
    assert!(mean >= 0.8, "{mean}");
    // Holding it by covering units is a restriction: never more than heuristic.
    assert_eq!(v["status"], json!("heuristic_optimal"));
    assert_eq!(v["status_reason"], json!("place_cover_order"));
    // Beyond what any design reaches: exit 3 naming the metric.
    let mut w: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    w["constraints"]["expected_go_share"] = json!({"min": 0.999});
    std::fs::write(&path, w.to_string()).unwrap();
    let (code, _, err) = trackopt(&["solve", path.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("the largest expected_go_share a verified design reaches"), "{err}");
}
