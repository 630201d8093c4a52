//! Regression tests of hardening round 4 (issue 35): each numbered defect, through the built
//! binary, writing only under temporary folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn repo_s(p: &str) -> String {
    repo(p).to_str().unwrap().to_owned()
}

/// Runs the binary in `cwd`.
fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackopt")).current_dir(cwd).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(p: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(repo(p)).unwrap()).unwrap()
}

/// Writes `text` as `name` in `dir` and returns its path as a string.
fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

/// Exit 2 and a stderr holding every one of `needles`.
#[track_caller]
fn assert_refused(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    for n in needles {
        assert!(e.contains(n), "missing {n:?} in: {e}");
    }
}

// 1. A target that is a link, a device or the wrong kind is refused (exit 2, named), and left
// as it was; a rename never replaces a symlink.
#[cfg(unix)]
#[test]
fn out_targets_that_are_links_or_devices_are_refused() {
    use std::os::unix::fs::symlink;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t6 = repo_s("problems/sepang-table6.json");
    let cal = repo_s("problems/kubota-rc20p-calibrate.json");
    let kept = write(d, "kept.svg", "keep");
    symlink(&kept, d.join("link.svg")).unwrap();
    std::fs::create_dir(d.join("real")).unwrap();
    symlink(d.join("real"), d.join("linkdir")).unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["plot", "slip", &t6, "--out", "link.svg"], "link.svg: it is a symbolic link"),
        (vec!["plot", "slip", &t6, "--out", "/dev/null"], "/dev/null: it is a device, FIFO or socket"),
        (vec!["plot", "slip", &t6, "--out", "real"], "real: it is a folder"),
        (vec!["map", &t6, "--out", "/dev/null"], "/dev/null: it is a device"),
        (vec!["map", &t6, "--out", "link.svg"], "link.svg: it is a symbolic link"),
        (vec!["map", &t6, "--plots", "linkdir"], "linkdir: it is a symbolic link"),
        (vec!["map", &t6, "--plots", "kept.svg"], "kept.svg: it is a regular file"),
        (vec!["solve", &t6, "--quiet", "--out", "linkdir"], "linkdir: it is a symbolic link"),
        (vec!["solve", &t6, "--quiet", "--out", "/dev/null"], "/dev/null: it is a device"),
        (vec!["solve", &t6, "--quiet", "--plots", "/dev/null"], "/dev/null: it is a device"),
        (vec!["sweep", &t6, "--plots", "linkdir"], "linkdir: it is a symbolic link"),
        (vec!["reproduce", "--html", "link.svg"], "link.svg: it is a symbolic link"),
        (vec!["figures", "--out", "/dev/null"], "/dev/null: it is a device"),
        (vec!["calibrate", "--out", "linkdir", &cal], "linkdir: it is a symbolic link"),
    ];
    for (args, needle) in cases {
        let o = run_in(d, &args);
        assert_refused(&o, &[needle, "nothing written"]);
    }
    // All left as they were: the link still a link to the kept file, the device a device.
    assert!(std::fs::symlink_metadata(d.join("link.svg")).unwrap().file_type().is_symlink());
    assert!(std::fs::symlink_metadata(d.join("linkdir")).unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), "keep");
    assert_eq!(std::fs::read_dir(d.join("real")).unwrap().count(), 0);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // The library writer refuses too (the check is in io::write_atomic itself).
    let e = trackopt::io::write_atomic(&d.join("link.svg"), "x").unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    assert!(std::fs::symlink_metadata(d.join("link.svg")).unwrap().file_type().is_symlink());
    // A regular file is replaced as before.
    let o = run_in(d, &["plot", "slip", &t6, "--out", "kept.svg"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&kept).unwrap().starts_with("<svg"));
}

// 8. --format csv: no cell a spreadsheet opens runs as a formula; numbers stay numbers.
#[test]
fn csv_cells_are_neutralised() {
    let dir = tempfile::tempdir().unwrap();
    let units = write(dir.path(), "u.csv", "unit,area_ha\n=1+2,5\n-cmd,3\n@SUM(A1),2\n+x,1\nplain,1\n");
    let o = run_in(
        dir.path(),
        &["map", &repo_s("problems/sepang-table6.json"), "--units", &units, "--samples", "64", "--format", "csv"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for cell in ["'=1+2", "'-cmd", "'@SUM(A1)", "'+x", ",plain,"] {
        assert!(out.contains(cell), "{cell} not in {out}");
    }
    let mut rdr = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(out.as_bytes());
    for rec in rdr.records() {
        for cell in rec.unwrap().iter() {
            let risky = cell.starts_with(['=', '+', '-', '@', '\t', '\r']);
            assert!(!risky || cell.parse::<f64>().is_ok() || cell == "-", "{cell:?} in {out}");
        }
    }
}

// 3. The map's work, designs × (cells + units × samples), is bounded and named.
#[test]
fn map_work_is_bounded_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = String::from("unit,area_ha\n");
    for i in 0..1000 {
        rows.push_str(&format!("U{i},1\n"));
    }
    let units = write(dir.path(), "u.csv", &rows);
    let t6 = repo_s("problems/sepang-table6.json");
    let o = run_in(dir.path(), &["map", &t6, "--units", &units, "--samples", "1048576"]);
    assert_refused(
        &o,
        &[
            "--samples 1048576: the map would take about 1.049e9 model evaluations (1 designs × (1681 cells + 1000 \
             units × 1048576 samples))",
            "more than the limit of 2e8; lower it (or map fewer units)",
        ],
    );
    assert!(o.stdout.is_empty());
}

// 4. Control characters: refused in a problem's strings and in unit names (named), escaped in
// labels from file names; every SVG stays well-formed.
#[test]
fn control_characters_are_refused_or_escaped() {
    let dir = tempfile::tempdir().unwrap();
    for (field, bad) in [("name", "a\u{1b}[31mred"), ("name", "bell\u{7}"), ("name", "nul\u{0}")] {
        let mut v = json("problems/sepang-table6.json");
        v[field] = serde_json::json!(bad);
        let p = write(dir.path(), "p.json", &v.to_string());
        let o = run_in(dir.path(), &["eval", &p]);
        assert_refused(&o, &["p.json: name: contains the control character U+"]);
        assert!(!stderr(&o).contains('\u{1b}') && !stderr(&o).contains('\u{7}'));
    }
    // In notes a line break is text; an ESC is not.
    let mut v = json("problems/sepang-table6.json");
    v["notes"] = serde_json::json!(["one\nline", "two\u{1b}"]);
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(&run_in(dir.path(), &["eval", &p]), &["notes[1]: contains the control character U+001B"]);
    let units = write(dir.path(), "u.csv", "unit,area_ha\nok,1\n\"bad\u{1b}]0;x\u{7}\",2\n");
    let o = run_in(dir.path(), &["map", &repo_s("problems/sepang-table6.json"), "--units", &units, "--samples", "64"]);
    assert_refused(
        &o,
        &["u.csv:row 3, column unit: unit `bad\\u{1b}]0;x\\u{7}` contains the control character U+001B"],
    );
    assert!(!stderr(&o).contains('\u{1b}'));
    // A design file whose name holds ESC: its label (the path) is escaped in the map and the SVG.
    let result = run_in(dir.path(), &["eval", &repo_s("problems/sepang-table6.json"), "--format", "json"]);
    let name = "d\u{1b}[2J.json";
    write(dir.path(), name, &stdout(&result));
    let o = run_in(
        dir.path(),
        &[
            "map",
            &repo_s("problems/sepang-table6.json"),
            "--design",
            name,
            "--out",
            "m.svg",
            "--x",
            "cohesion_kpa=1:2:3",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stdout(&o).contains('\u{1b}') && stdout(&o).contains("d\\u{1b}[2J.json"), "{}", stdout(&o));
    let svg = std::fs::read_to_string(dir.path().join("m.svg")).unwrap();
    assert!(!svg.chars().any(|c| c.is_control() && c != '\n' && c != '\t' && c != '\r'));
    roxmltree::Document::parse(&svg).expect("a well-formed SVG");
    // A problem file named with a control character and no `name`: the name is escaped.
    let mut v = json("problems/sepang-table6.json");
    v.as_object_mut().unwrap().remove("name");
    write(dir.path(), "p\u{7}.json", &v.to_string());
    let o = run_in(dir.path(), &["plot", "slip", "p\u{7}.json", "--out", "s.svg"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(dir.path().join("s.svg")).unwrap();
    roxmltree::Document::parse(&svg).expect("a well-formed SVG");
}

// 5. `solve report.html`: exactly one embedded problem outside comments; a BOM is stripped.
#[test]
fn an_html_report_embeds_exactly_one_problem_and_boms_are_stripped() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let max_te = repo_s("problems/sepang-max-te.json");
    let o = run_in(dir.path(), &["solve", &max_te, "--quiet", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let open = r#"<script type="application/json" id="trackopt-problem">"#;
    // A decoy inside a comment ahead of the real block is not a problem: the real one is taken.
    let decoy = format!("<!-- {open}{{\"terrain\": \"clay\"}}</script> -->");
    let commented = html.replacen("<head>", &format!("<head>{decoy}"), 1);
    let p = write(dir.path(), "commented.html", &commented);
    let o = run_in(dir.path(), &["eval", &p, "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let direct = run_in(dir.path(), &["eval", out.join("report.html").to_str().unwrap(), "--format", "json"]);
    assert_eq!(stdout(&o), stdout(&direct).replace("report", "commented"));
    // Two live blocks: refused, naming the count.
    let start = html.find(open).unwrap();
    let end = start + html[start..].find("</script>").unwrap() + "</script>".len();
    let two = html.replacen("<head>", &format!("<head>{}", &html[start..end]), 1);
    let p = write(dir.path(), "two.html", &two);
    assert_refused(&run_in(dir.path(), &["solve", &p, "--quiet"]), &["two.html: 2 embedded trackopt problems"]);
    // Only in a comment: none.
    let only = commented.replacen(&html[start..end], "", 1);
    let p = write(dir.path(), "none.html", &only);
    assert_refused(&run_in(dir.path(), &["eval", &p]), &["an HTML file without an embedded trackopt problem"]);
    // A BOM ahead of an HTML report and of a problem file.
    let p = write(dir.path(), "bom.html", &format!("\u{feff}{html}"));
    let o = run_in(dir.path(), &["eval", &p, "--format", "json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(repo("problems/sepang-table6.json")).unwrap();
    let p = write(dir.path(), "bom.json", &format!("\u{feff}{text}"));
    let o = run_in(dir.path(), &["eval", &p]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

// 6. area_ha and the SDs have upper bounds, named.
#[test]
fn areas_and_sds_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let t6 = repo_s("problems/sepang-table6.json");
    let cases = [
        ("unit,area_ha\nA,1\nB,1e308\n", "row 3, column area_ha: area_ha = 1e308 is above the largest unit area of 1e8 ha"),
        (
            "unit,cohesion_kpa_sd\nA,1e308\n",
            "row 2, column cohesion_kpa_sd: cohesion_kpa_sd = 1e308 is above 200, the width of cohesion_kpa's physical range",
        ),
    ];
    for (text, needle) in cases {
        let units = write(dir.path(), "u.csv", text);
        assert_refused(&run_in(dir.path(), &["map", &t6, "--units", &units, "--samples", "64"]), &[needle]);
    }
    let mut v = json("problems/sepang-table6.json");
    v["sensitivity"] = serde_json::json!({"distributions": {"cohesion_kpa": {"sd": 1e308}}});
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["sensitivity", &p, "--quiet", "--samples", "64"]),
        &["sensitivity.distributions.cohesion_kpa: needs 0 ≤ sd ≤ 200 (the width of the physical range)"],
    );
}

// 7. solver.round: one range, [1e-6, 0.1] m, named; a variable narrower than it is named.
#[test]
fn solver_round_has_one_range_and_names_the_variable() {
    let dir = tempfile::tempdir().unwrap();
    let base = json("problems/sepang-max-te.json");
    for (round, needle) in [
        (5e-324, "solver.round: solver.round = 5e-324 is outside the allowed range [1e-6, 0.1] m"),
        (0.5, "solver.round: solver.round = 0.5 is outside the allowed range [1e-6, 0.1] m"),
        (
            5.0,
            "solver.round: solver.round = 5 is outside the allowed range [1e-6, 0.1] m; did you mean millimetres? the \
             field is in metres",
        ),
        (-1.0, "solver.round: solver.round = -1 is outside the allowed range [1e-6, 0.1] m"),
    ] {
        let mut v = base.clone();
        v["solver"]["round"] = serde_json::json!(round);
        let p = write(dir.path(), "p.json", &v.to_string());
        let o = run_in(dir.path(), &["solve", &p, "--quiet"]);
        assert_refused(&o, &[needle]);
    }
    // A variable whose range is narrower than the round: that variable named.
    let mut v = base.clone();
    v["solver"]["round"] = serde_json::json!(0.05);
    v["variables"]["grouser_height_m"] = serde_json::json!({"min": 0.02, "max": 0.06});
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["solve", &p, "--quiet"]),
        &["solver.round = 0.05 is wider than variables.grouser_height_m's range [0.02, 0.06] (0.04 wide)"],
    );
    // A variable's own step below a micrometre: refused with its range.
    let mut v = base.clone();
    v["variables"]["track_width_m"]["step"] = serde_json::json!(1e-9);
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["solve", &p, "--quiet"]),
        &["variables.track_width_m.step = 0.000000001 is outside the allowed range [1e-6,"],
    );
}

// Guard rails: a limit or a bound in millimetres for a field in metres.
#[test]
fn millimetres_for_metres_get_the_hint() {
    let dir = tempfile::tempdir().unwrap();
    let hint = "did you mean millimetres? the field is in metres";
    let mut v = json("problems/sepang-max-te.json");
    v["constraints"]["max_sinkage_m"] = serde_json::json!({"max": 100});
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["solve", &p, "--quiet"]),
        &["constraints.max_sinkage_m.max = 100 m is implausible for max_sinkage_m (at most 5 m", hint],
    );
    // eval judges the same limits: the same refusal.
    assert_refused(&run_in(dir.path(), &["eval", &p]), &["constraints.max_sinkage_m.max = 100 m", hint]);
    let mut v = json("problems/sepang-max-te.json");
    v["constraints"]["road_wheel_fit_m"] = serde_json::json!({"min": -50});
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(&run_in(dir.path(), &["solve", &p, "--quiet"]), &["at most 10 m", hint]);
    // A variable bound and a design value over 10 in a field in metres.
    let mut v = json("problems/sepang-max-te.json");
    v["variables"]["track_width_m"] = serde_json::json!({"min": 0.2, "max": 300});
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["solve", &p, "--quiet"]),
        &["variables.track_width_m.max = 300 is outside the allowed range [0.01, 3]", hint],
    );
    let mut v = json("problems/sepang-table6.json");
    v["design"]["track_width_m"] = serde_json::json!(300);
    let p = write(dir.path(), "p.json", &v.to_string());
    assert_refused(
        &run_in(dir.path(), &["eval", &p]),
        &["design.track_width_m = 300 is outside the allowed range", hint],
    );
    // Not for a value that is only out of range (4 m), nor for a field not in metres.
    v["design"]["track_width_m"] = serde_json::json!(4);
    let p = write(dir.path(), "p.json", &v.to_string());
    let o = run_in(dir.path(), &["eval", &p]);
    assert_refused(&o, &["design.track_width_m = 4 is outside the allowed range"]);
    assert!(!stderr(&o).contains(hint));
    v["design"]["track_width_m"] = serde_json::json!(0.3);
    v["design"]["weight_kn"] = serde_json::json!(5000);
    let p = write(dir.path(), "p.json", &v.to_string());
    let o = run_in(dir.path(), &["eval", &p]);
    assert_refused(&o, &["design.weight_kn = 5000"]);
    assert!(!stderr(&o).contains(hint));
}

// A problem no design can carry (the 200 kN carrier): on standard output, exit 3, the heaviest
// weight a design in the box carries, found by solves of that question.
#[test]
fn a_load_no_design_carries_reports_the_heaviest_one_that_is_carried() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = json("problems/sepang-max-te.json");
    v["design"]["weight_kn"] = serde_json::json!(200);
    let p = write(dir.path(), "heavy.json", &v.to_string());
    let o = run_in(dir.path(), &["solve", &p, "--quiet"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = stdout(&o).replace("\n  ", " ");
    assert!(text.contains("**Status: INFEASIBLE**"), "{text}");
    assert!(text.contains("`weight_kn` = 200 kN: the heaviest weight a design in the box carries"), "{text}");
    assert!(stderr(&o).contains("infeasible: none of the 48 integer branches"), "{}", stderr(&o));
    let o = run_in(dir.path(), &["solve", &p, "--quiet", "--format", "json"]);
    assert_eq!(o.status.code(), Some(3));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["status"], "infeasible");
    let w = j["heaviest_weight_kn"].as_f64().unwrap();
    assert!(text.contains(&format!("is {} kN", trackopt::table::sig(w, 3))), "{text}");
    // The answer is right: at that weight the problem solves, 1 % heavier it does not.
    for (weight, code) in [(w, 0), (w * 1.01, 3)] {
        v["design"]["weight_kn"] = serde_json::json!(weight);
        let q = write(dir.path(), "q.json", &v.to_string());
        let o = run_in(dir.path(), &["solve", &q, "--quiet"]);
        assert_eq!(o.status.code(), Some(code), "{weight}: {}", stderr(&o));
    }
}

// The "build this" line: on top of every solve report, from the rounded design, in mm and whole
// parts, with its verified reliability and the pointer to the robust problem; design.csv holds the
// rounded values and the JSON a `build` object in full precision.
#[test]
fn every_solve_report_opens_with_what_to_build() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = run_in(
        dir.path(),
        &["solve", &repo_s("problems/sepang-buildable.json"), "--quiet", "--out", out.to_str().unwrap()],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o).replace('\n', " ");
    let first = text.split("# trackopt solve: sepang-buildable  ").nth(1).unwrap();
    assert!(first.starts_with("**Build this** (rounded to the parts grid): track "), "{first}");
    assert!(first.contains("`problems/sepang-robust.json` is this problem with a `reliability` section"), "{first}");
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    let build = &result["build"];
    assert_eq!(build["rounded"], true);
    let rounded = &result["rounded"]["design"];
    for l in build["lengths_mm"].as_array().unwrap() {
        let (field, mm) = (l["field"].as_str().unwrap(), l["mm"].as_f64().unwrap());
        if let Some(m) = rounded[field].as_f64() {
            assert!((mm - 1000.0 * m).abs() < 1e-9, "{field}");
        }
    }
    // The 5 mm grid of every stepped length, in the line, the JSON and design.csv.
    let csv = std::fs::read_to_string(out.join("design.csv")).unwrap();
    for v in [
        "track_width_m",
        "contact_length_m",
        "grouser_height_m",
        "idler_diameter_m",
        "track_pitch_m",
        "road_wheel_diameter_m",
    ] {
        let m = rounded[v].as_f64().unwrap();
        assert!((m * 200.0 - (m * 200.0).round()).abs() < 1e-9, "{v} = {m}");
        let cell = csv.lines().find(|l| l.starts_with(&format!("{v},"))).unwrap().split(',').nth(1).unwrap();
        assert_eq!(cell.parse::<f64>().unwrap(), m, "{v}");
        assert!(cell.len() <= 6, "{v}: {cell} is not a rounded value");
        assert!(first.contains(&format!("{} mm", (m * 1000.0).round())), "{v}: {first}");
    }
    // The reliability: a share with its Wilson interval around it, below 95 % here.
    let r = &build["reliability"];
    let (p, lo, hi) = (r["share"].as_f64().unwrap(), r["low"].as_f64().unwrap(), r["high"].as_f64().unwrap());
    assert!(lo < p && p < hi && hi < 0.95, "{r}");
    let i = trackopt::stats::wilson_interval((p * 10_000.0).round() as u64, 10_000, 0.95);
    assert!((i.low - lo).abs() < 1e-12 && (i.high - hi).abs() < 1e-12);
    assert!(first.contains(&format!("**{:.1} % of the peat**", 100.0 * p)), "{first}");
    // The same line heads the Markdown and the HTML report.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("**Build this** (rounded to the parts grid)"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Build this</strong> (rounded to the parts grid)"), "the HTML report's build line");
    // Without a step: the continuous optimum, said so.
    let o = run_in(dir.path(), &["solve", &repo_s("problems/sepang-max-te.json"), "--quiet"]);
    assert!(
        stdout(&o).replace('\n', " ").contains("**Build this** (the continuous optimum: no `step`"),
        "{}",
        stdout(&o)
    );
}
