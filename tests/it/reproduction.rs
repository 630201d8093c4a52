//! The committed reports are what their commands print now.

use std::path::Path;

#[test]
fn committed_reproduction_report_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let opts = trackopt::commands::reproduce::ReproduceOptions {
        text: trackopt::report::TextOptions { width: None, ..trackopt::report::TextOptions::every_section() },
        ..Default::default()
    };
    let fresh = trackopt::commands::reproduce::run(root, &opts).unwrap();
    let committed = std::fs::read_to_string(root.join("results/reproduction.md")).unwrap();
    assert!(
        fresh == committed,
        "results/reproduction.md is stale: regenerate with `cargo run --release -- reproduce --wide > results/reproduction.md`"
    );
}

#[test]
fn the_library_reproduction_is_the_report_and_the_json() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let here = trackopt::reproduce(Some(root)).unwrap();
    // The copies built into trackopt give the same numbers as the checkout.
    assert_eq!(trackopt::reproduce(None).unwrap(), here);
    let checks: Vec<_> = here.checks().collect();
    assert!(checks.len() > 40, "{}", checks.len());
    let committed = std::fs::read_to_string(root.join("results/reproduction.md")).unwrap();
    for c in &checks {
        if let Some(n) = &c.numbers {
            assert_eq!(n.reproduced, (n.trackopt - n.paper).abs() <= n.tolerance, "{}", c.quantity);
            assert_eq!(n.reproduced, c.verdict == "reproduced", "{}: {}", c.quantity, c.verdict);
        }
        assert!(committed.contains(&c.quantity), "{} is a row of the report", c.quantity);
    }
    // Both verdicts occur: the model does not reproduce every paper number (results/reproduction.md).
    assert!(checks.iter().any(|c| c.numbers.as_ref().is_some_and(|n| !n.reproduced)));
    // A folder that is not a checkout is refused, naming the parameter and what it lacks.
    let e = trackopt::reproduce(Some(Path::new("/nonexistent"))).unwrap_err();
    assert!(matches!(&e, trackopt::Error::Parameter { parameter, .. } if parameter == "root"), "{e}");
    assert!(e.to_string().contains("missing problems/sepang-table6.json"), "{e}");
}

#[test]
fn validation_scores_of_the_papers_prediction() {
    // docs/MODEL.md §7: the paper's own prediction on the cleaned data.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = trackopt::problem::Problem::from_file(&root.join("problems/kubota-rc20p.json")).unwrap();
    let v = trackopt::validate::validation(&p).unwrap();
    let dp = v.drawbar_pull_paper.unwrap();
    let te = v.tractive_efficiency_paper.unwrap();
    let close = |a: f64, b: f64, tol: f64| assert!((a - b).abs() <= tol, "{a} vs {b}");
    close(dp.mean, 0.704, 0.0005);
    close(dp.sd, 0.609, 0.0005);
    close(dp.se, 0.140, 0.0005);
    close(dp.t, 5.04, 0.005);
    close(dp.rmse, 0.920, 0.0005);
    close(te.mean, 1.770, 0.0005);
    close(te.sd, 2.379, 0.0005);
    close(te.se, 0.546, 0.0005);
    close(te.t, 3.24, 0.005);
    close(te.rmse, 2.91, 0.005);
    close(te.p_two_sided, 0.0045, 0.00005);
    // The default model with the design terrain: DP RMSE ≈ 2.8 kN, TE RMSE ≈ 15 points.
    close(v.drawbar_pull_trackopt.rmse, 2.8, 0.1);
    close(v.tractive_efficiency_trackopt.rmse, 15.0, 0.5);
}
