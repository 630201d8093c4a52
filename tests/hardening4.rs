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
