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
            "the map would take about 1.049e9 model evaluations (1 designs × (1681 cells + 1000 units × --samples 1048576))",
            "more than the limit of 2e8; lower --samples",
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
