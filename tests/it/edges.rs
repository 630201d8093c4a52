//! Issue 12, items 2 and 3: the exact inputs reported, through the command line. Every accepted
//! design evaluates to finite, physical numbers; the rest exit 2 naming the field.

use std::path::Path;
use std::process::{Command, Output};

fn table6() -> serde_json::Value {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-table6.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// `trackopt eval --format json` on Table 6 with `design` and `terrain` overrides.
fn eval(design: serde_json::Value, terrain: Option<serde_json::Value>) -> (Output, Option<serde_json::Value>) {
    let mut p = table6();
    for (k, v) in design.as_object().unwrap() {
        p["design"][k] = v.clone();
    }
    if let Some(t) = terrain {
        p["terrain"] = t;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.json");
    std::fs::write(&path, serde_json::to_string(&p).unwrap()).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt"))
        .args(["eval", "--format", "json", path.to_str().unwrap()])
        .output()
        .unwrap();
    let json = serde_json::from_slice(&o.stdout).ok();
    (o, json)
}

#[track_caller]
fn refused(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(err.len() < 400, "a short message: {err}");
}

/// Every performance value is a finite number (no null), the slips are in [0, 1].
#[track_caller]
fn physical(json: &serde_json::Value) -> serde_json::Map<String, serde_json::Value> {
    let p = json["performance"].as_object().unwrap().clone();
    for (k, v) in &p {
        assert!(v.as_f64().is_some_and(f64::is_finite), "{k} = {v}");
    }
    for k in ["slip_front", "slip_main", "slip_rear"] {
        let s = p[k].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&s), "{k} = {s}");
    }
    p
}

#[test]
fn tiny_width_and_contact_are_refused_by_name() {
    // Issue 12: "eval of Table 6 with track width 1e-300 and contact length 1e-10 prints 32 nulls".
    let (o, _) = eval(serde_json::json!({"track_width_m": 1e-300, "contact_length_m": 1e-10}), None);
    refused(&o, &["design.track_width_m = 1e-300", "[0.01, 3]"]);
    let (o, _) = eval(serde_json::json!({"contact_length_m": 1e-10}), None);
    refused(&o, &["design.contact_length_m = 1e-10", "[0.1, 10]"]);
}

#[test]
fn vanishing_shear_modulus_is_refused_by_name() {
    // Issue 12: "Wong's peak law with shear_modulus_m 5e-324 gives a null thrust and efficiency".
    let t =
        serde_json::json!({"preset": "sepang-undrained-design", "shear_law": "wong-peak", "shear_modulus_m": 5e-324});
    let (o, _) = eval(serde_json::json!({}), Some(t));
    refused(&o, &["terrain.shear_modulus_m = 5e-324", "[0.000001, 2]"]);
}

#[test]
fn cg_ahead_to_the_lift_off_limit_gives_physical_slips() {
    // Issue 12: "cg_offset_m = −0.3333: slip_rear is 15.96, and 1581 at −0.333333". The sprocket
    // arc vanishes; its slip is the local slip of Eq. 8 at its one point, 1 − 0.9·cos(4.95°).
    for e in [-0.3333, -0.333333] {
        let (o, json) = eval(serde_json::json!({"cg_offset_m": e}), None);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let p = physical(&json.unwrap());
        let s = p["slip_rear"].as_f64().unwrap();
        assert!((s - 0.1034).abs() < 2e-4, "e = {e}: slip_rear = {s}");
        assert!(p["arc_length_rear_m"].as_f64().unwrap() >= 0.0);
        let eta = p["tractive_efficiency"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&eta), "η = {eta}");
    }
}

#[test]
fn a_track_shorter_than_its_sinkage_difference_is_refused() {
    // Issue 12: "On short tracks the trim angle is clamped at ±90°, which gives segment slips up to
    // 188 and η = −1.7". A 10 cm contact with 1.07 kN and 6e/L = 0.9: p_fi = 1.78 and p_rs =
    // 33.9 kPa sink 10 mm and 150 mm, a difference beyond L, so Eq. 5's trim does not exist.
    let (o, _) = eval(
        serde_json::json!({"contact_length_m": 0.1, "weight_kn": 1.07, "cg_offset_m": 0.015, "support_rollers": 0}),
        None,
    );
    refused(&o, &["design.contact_length_m = 0.1", "too short", "Eq. 5"]);
}

#[test]
fn new_metrics_and_table6_geometry_are_in_the_output() {
    let (o, json) = eval(serde_json::json!({"support_rollers": 3, "support_roller_diameter_m": 0.20}), None);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json = json.unwrap();
    let p = physical(&json);
    // Hand computation on Table 6 (issue 10): (2.0 − 0.4)/0.225 − 7 = 0.1111; 1.26·19.62 /
    // (2·7·0.30·√(0.10·0.22)) = 39.683 kPa; L_c = 2·2 + π·0.4 = 5.2566 m; y_cfi = 0.
    assert!((p["road_wheel_spare_slots"].as_f64().unwrap() - 0.111_111).abs() < 1e-6);
    assert!((p["mean_maximum_pressure_kpa"].as_f64().unwrap() - 39.683).abs() < 5e-4);
    assert!((p["track_length_m"].as_f64().unwrap() - 5.256_637).abs() < 1e-6);
    assert_eq!(p["idler_center_y_m"].as_f64().unwrap(), 0.0);
    assert_eq!(json["design"]["support_rollers"], 3);
    assert_eq!(json["design"]["support_roller_diameter_m"], 0.2);
    // Too many rollers for the top run: refused by name.
    let (o, _) = eval(serde_json::json!({"support_rollers": 9, "support_roller_diameter_m": 0.20}), None);
    refused(&o, &["design.support_rollers = 9", "do not fit"]);
}

#[test]
fn new_metrics_are_constrainable_and_in_the_schema() {
    let o = Command::new(env!("CARGO_BIN_EXE_trackopt")).arg("schema").output().unwrap();
    let schema: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names = schema["properties"]["constraints"]["propertyNames"]["enum"].as_array().unwrap();
    for m in ["road_wheel_spare_slots", "mean_maximum_pressure_kpa", "track_length_m", "idler_center_y_m"] {
        assert!(names.iter().any(|n| n == m), "{m} not a constraint key in the schema");
    }
    assert!(schema["$defs"]["DesignSpec"]["properties"]["support_rollers"].is_object());
    // A bundled problem with the two new limits parses into an optimisation with them.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("problems/sepang-max-te.json")).unwrap()).unwrap();
    p["constraints"]["road_wheel_spare_slots"] = serde_json::json!({"max": 1});
    p["constraints"]["mean_maximum_pressure_kpa"] = serde_json::json!({"max": 60});
    let problem = trackopt::problem::Problem::from_json(&p.to_string(), &root.join("problems/x.json")).unwrap();
    let spec = trackopt::opt::spec::OptSpec::from_problem(problem).unwrap();
    let names: Vec<&str> = spec.constraints.iter().map(|c| c.metric.name).collect();
    assert!(names.contains(&"road_wheel_spare_slots") && names.contains(&"mean_maximum_pressure_kpa"), "{names:?}");
}
