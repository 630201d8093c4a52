//! The committed `results/` are what `scripts/make-results.sh` makes now.

use std::path::Path;

use trackopt::commands::{solve, to_json};
use trackopt::Problem;

/// The report without its wall-time line (the only part that varies between runs).
fn without_wall_time(s: &str) -> String {
    s.lines().filter(|l| !l.starts_with("- wall time")).collect::<Vec<_>>().join("\n")
}

#[test]
fn committed_solve_results_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["sepang-max-te", "sepang-min-footprint", "sepang-buildable", "sepang-robust"] {
        let p = Problem::from_path(root.join(format!("problems/{name}.json"))).unwrap();
        let sol = trackopt::solve(&p, &Default::default(), &trackopt::Quiet).unwrap();
        let dir = root.join("results").join(name);
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let hint = "stale: regenerate with scripts/make-results.sh";
        assert!(read("result.json") == to_json(&sol), "{name}/result.json {hint}");
        assert!(read("design.csv") == solve::design_csv(sol.design()), "{name}/design.csv {hint}");
        let problem = solve::problem_json(&p, sol.design(), &dir);
        assert!(read("problem.json") == problem, "{name}/problem.json {hint}");
        assert!(
            without_wall_time(&read("report.md")) == without_wall_time(&solve::text(&sol, None)),
            "{name}/report.md {hint}"
        );
    }
}

#[test]
fn committed_sensitivity_results_are_current() {
    use trackopt::commands::sensitivity::{csvs, text};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in ["sepang-max-te", "sepang-min-footprint", "sepang-buildable", "sepang-robust"] {
        let p = Problem::from_path(root.join(format!("problems/{name}.json"))).unwrap();
        let s = trackopt::sensitivity(&p, &Default::default(), &trackopt::Quiet).unwrap();
        let dir = root.join("results").join(name);
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let hint = "stale: regenerate with scripts/make-results.sh";
        assert!(read("sensitivity.md") == text(&s), "{name}/sensitivity.md {hint}");
        assert!(read("sensitivity.json") == to_json(&s), "{name}/sensitivity.json {hint}");
        for (f, csv) in csvs(&s) {
            assert!(read(f) == csv, "{name}/{f} {hint}");
        }
    }
}
