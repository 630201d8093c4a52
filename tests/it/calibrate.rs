//! `trackopt calibrate`: recovery of known parameters from data the model made, bad data files,
//! the committed results of the shipped problems, and cross-validation against in-sample error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use rand::{Rng, SeedableRng};
use trackopt::calibrate::{calibrate, Calibration};
use trackopt::commands::calibrate::{outputs, OUTPUT_FILES, PNG_FILE};
use trackopt::model::{evaluate, preset, Operating, Terrain, Variant};
use trackopt::problem::Problem;
use trackopt::stats::normal_inv_cdf;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The Kubota design block of the shipped problem.
fn kubota_design() -> serde_json::Value {
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo("problems/kubota-rc20p.json")).unwrap()).unwrap();
    p["design"].clone()
}

/// A problem file with this `calibrate` section, and a data file, in a fresh folder.
fn write_problem(calibrate: serde_json::Value, csv: &str) -> (PathBuf, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("data.csv"), csv).unwrap();
    let problem = serde_json::json!({
        "name": "synthetic",
        "terrain": "sepang-undrained-design",
        "design": kubota_design(),
        "calibrate": calibrate,
    });
    let path = dir.path().join("p.json");
    std::fs::write(&path, serde_json::to_string_pretty(&problem).unwrap()).unwrap();
    (path, dir)
}

/// The true terrain of the synthetic tests.
fn truth() -> Terrain {
    let mut t = preset("sepang-undrained-design").unwrap().terrain;
    t.shear_modulus_m = 0.05;
    t.friction_angle_deg = 18.0;
    t.peat_stiffness_kn_m3 = 300.0;
    t
}

const TRUE_VALUES: [(&str, f64); 3] =
    [("friction_angle_deg", 18.0), ("shear_modulus_m", 0.05), ("peat_stiffness_kn_m3", 300.0)];

/// Model-made rows: slip, DP, TE, sinkage, with optional Gaussian noise (SDs in model units).
fn synthetic_csv(noise: Option<(u64, f64, f64)>) -> String {
    let spec: trackopt::problem::DesignSpec = serde_json::from_value(kubota_design()).unwrap();
    let design = trackopt::model::Design::try_from(&spec).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(noise.map_or(0, |n| n.0));
    let mut gauss = || normal_inv_cdf(rng.random_range(1e-12..1.0 - 1e-12));
    let mut out = String::from("slip,drawbar_pull_kn,tractive_efficiency,max_sinkage_m\n");
    for k in 1..=20 {
        let slip = 0.02 * k as f64;
        let p = evaluate(&design, &truth(), &Operating { slip }, Variant::Default).unwrap();
        let (dp_sd, te_sd) = noise.map_or((0.0, 0.0), |n| (n.1, n.2));
        let dp = p.drawbar_pull_kn + dp_sd * gauss();
        let te = p.tractive_efficiency + te_sd * gauss();
        out.push_str(&format!("{slip},{dp},{te},{}\n", p.max_sinkage_m));
    }
    out
}

fn fit_section(weights: serde_json::Value) -> serde_json::Value {
    serde_json::json!({
        "data": "data.csv",
        "fit": {"shear_modulus_m": {"min": 0.01, "max": 0.2},
                "friction_angle_deg": {"min": 5.0, "max": 40.0},
                "peat_stiffness_kn_m3": {"min": 50.0, "max": 1000.0}},
        "weights": weights,
        "starts": 4
    })
}

fn value(c: &Calibration, name: &str) -> (f64, f64) {
    let p = c.parameters.iter().find(|p| p.name == name).unwrap();
    (p.value, p.standard_error)
}

#[test]
fn exact_data_give_back_the_parameters() {
    let (path, _dir) =
        write_problem(fit_section(serde_json::json!({"tractive_efficiency": 10.0})), &synthetic_csv(None));
    let c = calibrate(&Problem::from_file(&path).unwrap()).unwrap();
    for (name, truth) in TRUE_VALUES {
        let (v, se) = value(&c, name);
        assert!(((v - truth) / truth).abs() < 1e-6, "{name}: {v} vs {truth}");
        assert!(se < 1e-6 * truth, "{name}: SE {se} of an exact fit");
    }
    assert!(c.warnings.iter().all(|w| !w.contains("bound")), "{:?}", c.warnings);
    for q in &c.quantities {
        assert!(q.fitted.rmse < 1e-6 && q.loo.rmse < 1e-5, "{}: {} {}", q.name, q.fitted.rmse, q.loo.rmse);
    }
}

#[test]
fn noisy_data_give_back_the_parameters_within_their_standard_errors() {
    // Noise SD 0.05 kN and 0.005 (half a point); weights 1/SD make s² ≈ 1.
    let csv = synthetic_csv(Some((11, 0.05, 0.005)));
    let weights = serde_json::json!({"drawbar_pull_kn": 20.0, "tractive_efficiency": 200.0, "max_sinkage_m": 1e-9});
    let (path, _dir) = write_problem(fit_section(weights), &csv);
    let c = calibrate(&Problem::from_file(&path).unwrap()).unwrap();
    for (name, truth) in TRUE_VALUES {
        let (v, se) = value(&c, name);
        assert!(se.is_finite() && se > 0.0, "{name}: SE {se}");
        assert!((v - truth).abs() < 4.0 * se, "{name}: {v} ± {se} vs {truth}");
    }
    assert!((0.5..2.0).contains(&c.residual_variance), "s² = {}", c.residual_variance);
    for q in &c.quantities {
        assert!(q.loo.rmse >= q.fitted.rmse, "{}: LOO {} < in-sample {}", q.name, q.loo.rmse, q.fitted.rmse);
    }
}

#[test]
fn a_down_weighted_outlier_does_not_move_the_fit() {
    let mut csv = String::new();
    for (k, line) in synthetic_csv(None).lines().enumerate() {
        match k {
            0 => csv.push_str(&format!("{line},weight\n")),
            // Row 5: drawbar pull off by 3 kN, weight 1e-9.
            5 => {
                let mut cells: Vec<String> = line.split(',').map(str::to_owned).collect();
                cells[1] = (cells[1].parse::<f64>().unwrap() + 3.0).to_string();
                csv.push_str(&format!("{},1e-9\n", cells.join(",")));
            }
            _ => csv.push_str(&format!("{line},1\n")),
        }
    }
    let (path, _dir) = write_problem(fit_section(serde_json::json!({})), &csv);
    let c = calibrate(&Problem::from_file(&path).unwrap()).unwrap();
    for (name, truth) in TRUE_VALUES {
        let (v, _) = value(&c, name);
        assert!(((v - truth) / truth).abs() < 1e-5, "{name}: {v} vs {truth}");
    }
}

/// Runs the binary in a fresh temporary folder, so that nothing it writes lands in the repository.
fn run(args: &[&str]) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd.path()).args(args).output().expect("the binary runs")
}

#[track_caller]
fn assert_bad(calibrate: serde_json::Value, csv: &str, needles: &[&str]) {
    let (path, _dir) = write_problem(calibrate, csv);
    let o = run(&["calibrate", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(o.stdout.is_empty(), "nothing on stdout for bad input");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

const GOOD_CSV: &str =
    "slip,drawbar_pull_kn,tractive_efficiency\n0.05,2.0,0.68\n0.10,3.7,0.69\n0.20,4.9,0.60\n0.30,6.4,0.53\n";

fn one_fit(name: &str, min: f64, max: f64) -> serde_json::Value {
    serde_json::json!({"data": "data.csv", "fit": {name: {"min": min, "max": max}}})
}

#[test]
fn bad_data_files_name_row_and_column() {
    let fit = || one_fit("shear_modulus_m", 0.01, 0.2);
    assert_bad(fit(), "s,drawbar_pull_kn\n0.1,2\n0.2,3\n", &["data.csv", "slip", "missing column"]);
    assert_bad(fit(), "slip,drawbar_pull_kn\n0.1,2\n0.2,abc\n", &["data.csv:row 3, column drawbar_pull_kn", "abc"]);
    assert_bad(fit(), "# comment\nslip,drawbar_pull_kn\n0.1,2\n1.2,3\n", &["row 4, column slip", "outside (0, 1)"]);
    assert_bad(fit(), "slip,drawbar_pull_kn\n0.1,2\n0,3\n", &["row 3, column slip"]);
    assert_bad(
        fit(),
        "slip,drawbar_pull_kn,tractive_efficiency\n0.1,2,69\n0.2,3,0.6\n",
        &["row 2, column tractive_efficiency", "scale"],
    );
    assert_bad(fit(), "slip,drawbar_pull_kn,weight\n0.1,2,1\n0.2,3,-1\n", &["row 3, column weight"]);
    assert_bad(fit(), "slip,drawbar_pul_kn\n0.1,2\n0.2,3\n", &["unknown column `drawbar_pul_kn`", "drawbar_pull_kn"]);
    assert_bad(fit(), "slip,drawbar_pull_kn\n0.1,2\n0.2,\n", &["row 3", "no measured value"]);
    assert_bad(fit(), "slip,weight\n0.1,1\n", &["no measured quantity"]);
}

#[test]
fn a_model_parameter_needs_its_switch() {
    assert_bad(
        one_fit("running_gear_loss_fraction", 0.0, 0.3),
        GOOD_CSV,
        &["calibrate.fit.running_gear_loss_fraction", "internal_resistance = \"thrust\"", "`default`"],
    );
}

#[test]
fn too_few_rows_and_bad_fit_sections_are_refused() {
    let three = serde_json::json!({"data": "data.csv", "fit": {
        "shear_modulus_m": {"min": 0.01, "max": 0.2}, "friction_angle_deg": {"min": 5, "max": 40},
        "cohesion_kpa": {"min": 0, "max": 5}, "peat_stiffness_kn_m3": {"min": 50, "max": 900}}});
    assert_bad(three, GOOD_CSV, &["calibrate.fit", "4 fitted parameters need at least 5 data rows", "has 4"]);
    assert_bad(
        one_fit("cohesion", 0.0, 5.0),
        GOOD_CSV,
        &["calibrate.fit.cohesion", "unknown parameter `cohesion`", "cohesion_kpa", "grouser_height_m"],
    );
    assert_bad(one_fit("shear_modulus_m", 0.0, 0.2), GOOD_CSV, &["calibrate.fit.shear_modulus_m.min", "[0.000001, 2]"]);
    assert_bad(
        one_fit("transmission_efficiency", 0.5, 1.2),
        GOOD_CSV,
        &["calibrate.fit.transmission_efficiency.max", "1.2"],
    );
    assert_bad(
        one_fit("cohesion_kpa", 3.0, 3.0),
        GOOD_CSV,
        &["calibrate.fit.cohesion_kpa", "min 3 must be below max 3"],
    );
    assert_bad(one_fit("weight_kn", 10.0, 30.0), GOOD_CSV, &["unknown parameter `weight_kn`"]);
    let mut extra = one_fit("cohesion_kpa", 0.0, 5.0);
    extra["method"] = "lm".into();
    assert_bad(extra, GOOD_CSV, &["calibrate", "unknown field `method`"]);
    let mut bad_weight = one_fit("cohesion_kpa", 0.0, 5.0);
    bad_weight["weights"] = serde_json::json!({"drawbar_pull": 1.0});
    assert_bad(bad_weight, GOOD_CSV, &["calibrate.weights.drawbar_pull", "tractive_efficiency"]);
    let mut bad_bound = one_fit("cohesion_kpa", 0.0, 5.0);
    bad_bound["fit"]["cohesion_kpa"] = serde_json::json!({"min": 0.0, "mx": 5.0});
    assert_bad(bad_bound, GOOD_CSV, &["calibrate.fit.cohesion_kpa", "mx"]);
    let mut column = one_fit("cohesion_kpa", 0.0, 5.0);
    column["columns"] = serde_json::json!({"drawbar_pull_kn": {"column": "dp"}});
    assert_bad(column, GOOD_CSV, &["missing column `dp`", "calibrate.columns.drawbar_pull_kn"]);
}

/// The shipped problems, calibrated once for all tests.
fn shipped(name: &str) -> &'static Calibration {
    static MAIN: OnceLock<Calibration> = OnceLock::new();
    static WIDE: OnceLock<Calibration> = OnceLock::new();
    static FIELD: OnceLock<Calibration> = OnceLock::new();
    let cell = match name {
        "kubota-rc20p-calibrate" => &MAIN,
        "kubota-rc20p-calibrate-field" => &FIELD,
        _ => &WIDE,
    };
    cell.get_or_init(|| calibrate(&Problem::from_file(&repo(&format!("problems/{name}.json"))).unwrap()).unwrap())
}

const SHIPPED: [&str; 3] = ["kubota-rc20p-calibrate", "kubota-rc20p-calibrate-wide", "kubota-rc20p-calibrate-field"];

/// The field variant (docs/MODEL.md §7) beats the paper's own prediction under leave-one-out
/// cross-validation, and so does choosing the variant by AICc inside each fold; its verdict
/// names every caveat.
#[test]
fn the_field_variant_beats_the_paper_under_cross_validation() {
    let c = shipped("kubota-rc20p-calibrate-field");
    let loo = |name: &str| c.quantities.iter().find(|q| q.name == name).unwrap().loo.rmse;
    let (dp, te) = (loo("drawbar_pull_kn"), loo("tractive_efficiency"));
    eprintln!("field variant LOO RMSE: {dp:.4} kN, {te:.4} points");
    // Measured: 0.480 kN and 2.70 points, against the paper's 0.920 and 2.91.
    assert!((dp - 0.480).abs() < 0.005 && (te - 2.70).abs() < 0.01, "{dp} {te}");
    let v = c.verdict.as_ref().unwrap();
    assert!(v.beats, "{}", v.statement);
    for (name, ours, paper, better) in &v.quantities {
        assert!(*better && ours < paper, "{name}: {ours} vs {paper}");
    }
    assert_eq!(v.on_bounds, ["mat_stiffness_kn_m3", "peat_stiffness_kn_m3"]);
    let caveats = v.caveats.join("\n");
    for needle in [
        "sits on the top of the fit box",
        "`running_gear_loss_fraction` against `transmission_efficiency`",
        "Runs test of the drawbar_pull_kn",
        "Runs test of the tractive_efficiency",
        "Selection-aware check",
        "19 rows of one vehicle",
    ] {
        assert!(caveats.contains(needle), "no caveat `{needle}` in:\n{caveats}");
    }
    let h = c.held_correlation.as_ref().unwrap();
    assert!(h.correlation.abs() > 0.95, "c_t and μ_t: {}", h.correlation);
    let s = c.selection.as_ref().unwrap();
    assert_eq!(s.candidates.len(), 6);
    assert_eq!(s.beats_reference, Some(true));
    let the_model_as_it_is = &s.candidates[0];
    assert_eq!(the_model_as_it_is.model, "default");
    // The candidate `default` is the shipped kubota-rc20p-calibrate fit: the same LOO figures.
    let main = shipped("kubota-rc20p-calibrate");
    for (name, r) in &the_model_as_it_is.loo_rmse {
        let q = main.quantities.iter().find(|q| q.name == *name).unwrap();
        assert!((r - q.loo.rmse).abs() < 1e-9, "{name}: {r} vs {}", q.loo.rmse);
    }
}

/// `sepang-buildable-field` uses the variant this calibration fitted, to the last digit.
#[test]
fn the_design_problem_uses_the_fitted_variant() {
    let c = shipped("kubota-rc20p-calibrate-field");
    let p = Problem::from_file(&repo("problems/sepang-buildable-field.json")).unwrap();
    assert_eq!(p.variant, c.variant, "copy the fitted `variant` of results/kubota-rc20p-calibrate-field/result.json");
}

#[test]
fn committed_results_are_current() {
    for name in SHIPPED {
        let problem = Problem::from_path(repo(&format!("problems/{name}.json"))).unwrap();
        let dir = repo(&format!("results/{name}"));
        for (file, fresh) in outputs(&problem, shipped(name), &dir).unwrap() {
            let path = repo(&format!("results/{name}/{file}"));
            let committed = std::fs::read_to_string(&path).unwrap_or_default();
            assert!(
                fresh == committed,
                "{} is stale: regenerate with `cargo run --release -- calibrate problems/{name}.json --out results/{name}`",
                path.display()
            );
        }
    }
}

#[test]
fn cross_validated_error_is_not_below_the_in_sample_error() {
    for name in SHIPPED {
        for q in &shipped(name).quantities {
            assert!(q.loo.rmse >= q.fitted.rmse, "{name} {}: LOO {} < in-sample {}", q.name, q.loo.rmse, q.fitted.rmse);
            assert!(q.fitted.rmse < q.start.as_ref().unwrap().rmse, "{name} {}: the fit beats the start", q.name);
        }
    }
}

#[test]
fn out_writes_a_terrain_a_problem_can_use() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal");
    let problem = repo("problems/kubota-rc20p-calibrate.json");
    let o = run(&["calibrate", problem.to_str().unwrap(), "--format", "json", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["parameters"].as_array().unwrap().len(), 4);
    let mut names: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    let mut expected: Vec<String> = OUTPUT_FILES.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(names, expected, "exactly the report files, no temporary files");
    // A problem that uses the calibrated terrain predicts what the fit predicted.
    let mut p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&problem).unwrap()).unwrap();
    p["terrain"] = serde_json::json!({"file": "calibrated.json"});
    p.as_object_mut().unwrap().remove("calibrate");
    let pp = out.join("use.json");
    std::fs::write(&pp, p.to_string()).unwrap();
    let o = run(&["eval", pp.to_str().unwrap(), "--slip", "0.1", "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let eval: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fitted = shipped("kubota-rc20p-calibrate").points.iter().find(|pt| pt.slip == 0.10).unwrap().values[0].fitted;
    let dp = eval["performance"]["drawbar_pull_kn"].as_f64().unwrap();
    assert!((dp - fitted).abs() < 1e-9, "{dp} vs {fitted}");
}

/// Issue 24, point 9: `--out DIR --png` adds the figure as a PNG (fit.svg rasterised, at its own
/// size); `--png` without `--out` is refused before any work, and nothing is written.
#[test]
fn png_writes_the_figure_rasterised() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal");
    let problem = repo("problems/kubota-rc20p-calibrate.json");
    let o = run(&["calibrate", problem.to_str().unwrap(), "--quiet", "--out", out.to_str().unwrap(), "--png"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(out.join(PNG_FILE)).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "a PNG file");
    let (w, h) =
        (u32::from_be_bytes(png[16..20].try_into().unwrap()), u32::from_be_bytes(png[20..24].try_into().unwrap()));
    let svg = std::fs::read_to_string(out.join("fit.svg")).unwrap();
    let attr = |name: &str| -> u32 {
        let at = svg.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        svg[at..].split('"').next().unwrap().trim_end_matches("px").parse::<f64>().unwrap().round() as u32
    };
    assert_eq!((w, h), (attr("width"), attr("height")), "the SVG's own size");
    for f in OUTPUT_FILES {
        assert!(out.join(f).is_file(), "{f}");
    }
    let o = run(&["calibrate", problem.to_str().unwrap(), "--quiet", "--png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--png: give --out DIR"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.stdout.is_empty(), "refused before the fit: no report");
}

#[test]
fn failures_leave_no_files_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cal");
    let (path, _d) = write_problem(one_fit("cohesion", 0.0, 1.0), GOOD_CSV);
    let o = run(&["calibrate", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists(), "no folder for a refused problem");
    // The output folder is a file: refused as bad input (exit 2), and no temporary files around it.
    std::fs::write(&out, "x").unwrap();
    let problem = repo("problems/kubota-rc20p-calibrate.json");
    let o = run(&["calibrate", problem.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    let o = run(&["calibrate", problem.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(o.status.code(), Some(2));
}

/// Issue 24, point 10: a measured (or reference) efficiency outside [0, 1] is refused with the
/// file, row, column, value and range named, exit 2, and nothing written.
#[test]
fn efficiencies_outside_0_1_are_refused_with_the_row_named() {
    let fit = || one_fit("shear_modulus_m", 0.01, 0.2);
    let negative = "slip,drawbar_pull_kn,tractive_efficiency\n0.05,2.0,0.68\n0.10,-0.2,-0.05\n0.20,4.9,0.60\n";
    assert_bad(fit(), negative, &["data.csv:row 3, column tractive_efficiency", "-0.05 is outside [0, 1]"]);
    let above = "slip,drawbar_pull_kn,tractive_efficiency\n0.05,2.0,0.68\n0.10,3.7,0.69\n0.20,4.9,1.02\n";
    assert_bad(fit(), above, &["data.csv:row 4, column tractive_efficiency", "1.02 is outside [0, 1]"]);
    // A percentage column read with its scale names the file's own column.
    let calibrate = serde_json::json!({"data": "data.csv", "fit": {"shear_modulus_m": {"min": 0.01, "max": 0.2}},
        "columns": {"tractive_efficiency": {"column": "te_pct", "scale": 0.01}}});
    let pct = "slip,drawbar_pull_kn,te_pct\n0.05,2.0,68\n0.10,3.7,-3\n0.20,4.9,60\n";
    assert_bad(calibrate, pct, &["data.csv:row 3, column te_pct", "-0.03 is outside [0, 1]"]);
    // Nothing is written for the refused file.
    let (path, dir) = write_problem(fit(), negative);
    let out = dir.path().join("cal");
    let o = run(&["calibrate", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty() && !out.exists(), "nothing written for a refused row");
}

/// Every null in a JSON value, by its path.
fn nulls(v: &serde_json::Value, path: &str, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(path.to_string()),
        serde_json::Value::Array(a) => a.iter().enumerate().for_each(|(k, x)| nulls(x, &format!("{path}[{k}]"), out)),
        serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| nulls(x, &format!("{path}.{k}"), out)),
        _ => {}
    }
}

/// Issue 24, point 10: `parameters[]` and `points[]` of the JSON hold no null: `on_bound` is a
/// word, and the implied resistance and thrust are numbers where they are defined and left out
/// where they are not (a row without η, a row with η = 0).
#[test]
fn calibrate_json_has_no_nulls_in_parameters_and_points() {
    let calibrate = serde_json::json!({"data": "data.csv", "fit": {
        "shear_modulus_m": {"min": 0.01, "max": 0.2}, "friction_angle_deg": {"min": 5, "max": 40}}});
    let csv = "slip,drawbar_pull_kn,tractive_efficiency\n0.02,0.0,0.0\n0.05,2.0,0.68\n0.10,3.7,\n\
               0.20,4.9,0.60\n0.30,6.4,0.53\n0.40,7.1,0.47\n";
    let (path, _dir) = write_problem(calibrate, csv);
    let o = run(&["calibrate", path.to_str().unwrap(), "--format", "json", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut found = Vec::new();
    nulls(&json["parameters"], "parameters", &mut found);
    nulls(&json["points"], "points", &mut found);
    assert!(found.is_empty(), "nulls: {found:?}");
    for p in json["parameters"].as_array().unwrap() {
        assert!(["min", "max", "none"].contains(&p["on_bound"].as_str().unwrap()), "{p}");
    }
    let points = json["points"].as_array().unwrap();
    assert_eq!(points.len(), 6);
    for (k, p) in points.iter().enumerate() {
        let defined = ![0, 2].contains(&k);
        for field in ["implied_resistance_kn", "implied_thrust_kn"] {
            assert_eq!(p[field].is_f64(), defined, "row {k} {field}: {p}");
            assert_eq!(p.get(field).is_some(), defined, "row {k} {field} left out when undefined: {p}");
        }
    }
    // The shipped wide calibration has a singular JᵀWJ: its standard errors and condition number
    // are left out, not null.
    let wide: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo("results/kubota-rc20p-calibrate-wide/result.json")).unwrap(),
    )
    .unwrap();
    let mut found = Vec::new();
    nulls(&wide["parameters"], "parameters", &mut found);
    nulls(&wide["points"], "points", &mut found);
    assert!(found.is_empty(), "nulls in the wide result: {found:?}");
    assert!(wide["parameters"].as_array().unwrap().iter().all(|p| p.get("standard_error").is_none()));
    assert!(wide.get("condition_number").is_none());
    // R = F − DP with F = μ_t(1 − i)·DP/η (μ_t = 1 in the Kubota design).
    let (r, f) =
        (points[1]["implied_resistance_kn"].as_f64().unwrap(), points[1]["implied_thrust_kn"].as_f64().unwrap());
    assert!((f - 0.95 * 2.0 / 0.68).abs() < 1e-12 && (r - (f - 2.0)).abs() < 1e-12, "{f} {r}");
}

/// Issue 24, point 11: a log of 3,000 model-made rows (noise SD 0.05 kN and 0.005) takes the
/// long-log path: the starts are screened on 500 of its rows (every 6th), the best is refitted to
/// all rows, and the folds are the one-step ones; the estimates still recover the true values
/// within 4 SE, and the leave-one-out error sits just above the in-sample error.
#[test]
fn a_long_log_is_screened_and_gives_back_the_parameters() {
    let spec: trackopt::problem::DesignSpec = serde_json::from_value(kubota_design()).unwrap();
    let design = trackopt::model::Design::try_from(&spec).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut csv = String::from("slip,drawbar_pull_kn,tractive_efficiency\n");
    for _ in 0..3000 {
        let slip: f64 = rng.random_range(0.02..0.5);
        let p = evaluate(&design, &truth(), &Operating { slip }, Variant::Default).unwrap();
        let dp = p.drawbar_pull_kn + 0.05 * normal_inv_cdf(rng.random_range(1e-12..1.0 - 1e-12));
        let te = p.tractive_efficiency + 0.005 * normal_inv_cdf(rng.random_range(1e-12..1.0 - 1e-12));
        csv.push_str(&format!("{slip},{dp},{te}\n"));
    }
    let weights = serde_json::json!({"drawbar_pull_kn": 20.0, "tractive_efficiency": 200.0});
    let (path, _dir) = write_problem(fit_section(weights), &csv);
    let c = calibrate(&Problem::from_file(&path).unwrap()).unwrap();
    assert_eq!(c.rows, 3000);
    assert_eq!(c.method.screened_rows, Some(500));
    assert!(c.method.loo.contains("Gauss-Newton step"), "{}", c.method.loo);
    for (name, truth) in TRUE_VALUES {
        let (v, se) = value(&c, name);
        assert!(se.is_finite() && se > 0.0, "{name}: SE {se}");
        assert!((v - truth).abs() < 4.0 * se, "{name}: {v} ± {se} vs {truth}");
    }
    for q in &c.quantities {
        let (fit, loo) = (q.fitted.rmse, q.loo.rmse);
        assert!(loo >= fit && loo < 1.01 * fit, "{}: LOO {loo} against in-sample {fit}", q.name);
    }
    let text = trackopt::report::calibration::render(&c);
    assert!(text.contains("screened on 500 of the 3000 rows"), "{text}");
}
