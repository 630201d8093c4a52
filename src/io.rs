//! File input and output: reading text (as an input error naming the file), parsing JSON with
//! line, column and field path, and writing so that nothing half-written is ever left behind.
//!
//! Every input file is read by [`read_text`]: only a regular file (a FIFO, a device or a folder
//! is refused at once, so `/dev/zero` or a named pipe cannot hang or exhaust memory) of at most
//! [`MAX_INPUT_BYTES`]. Every multi-file `--out` set is written by [`write_set`]: the whole set
//! in a fresh temporary folder first, then swapped in, or rolled back.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Parses JSON text into `T`, reporting line, column and the field path on failure.
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        // serde_path_to_error writes `?` for a segment it cannot name (inside a malformed map).
        let path = crate::error::excerpt(&e.path().to_string().replace(".?", "").replace('?', ""));
        let inner = e.into_inner();
        Error::Json {
            file: file.to_path_buf(),
            line: inner.line(),
            column: inner.column(),
            path,
            message: suggest(&strip_position(&inner.to_string())),
        }
    })?;
    de.end().map_err(|e| Error::Json {
        file: file.to_path_buf(),
        line: e.line(),
        column: e.column(),
        path: String::new(),
        message: strip_position(&e.to_string()),
    })?;
    Ok(value)
}

/// serde's "unknown field `maximise`, expected one of `maximize`, …" gains "did you mean
/// `maximize`?" when one expected name is close (Jaro–Winkler similarity ≥ 0.8, as clap uses).
fn suggest(msg: &str) -> String {
    let Some(rest) = msg.strip_prefix("unknown field `") else { return msg.to_owned() };
    let Some((unknown, expected)) = rest.split_once('`') else { return msg.to_owned() };
    let best = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .map(|name| (strsim::jaro_winkler(unknown, name), name))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((_, name)) => format!("{msg}; did you mean `{name}`?"),
        None => msg.to_owned(),
    }
}

/// serde_json appends " at line L column C"; the error already carries them.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_owned(),
        None => msg.to_owned(),
    }
}

/// The largest input file read (problem, terrain, design or data file): 64 MiB.
pub const MAX_INPUT_BYTES: u64 = 64 * 1024 * 1024;

/// Reads a regular file of at most [`MAX_INPUT_BYTES`] to a string, as an input error (exit 2)
/// when it cannot be read, is not a regular file, or is larger. A leading UTF-8 byte order mark
/// is dropped.
pub fn read_text(path: &Path) -> Result<String> {
    let rerr = |source| Error::Read { path: path.to_path_buf(), source };
    let refuse = |what: String| rerr(std::io::Error::new(std::io::ErrorKind::InvalidInput, what));
    // The type is checked before opening: opening a FIFO for reading blocks until a writer comes.
    let meta = std::fs::metadata(path).map_err(rerr)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a folder" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(refuse(format!("it is {kind}; only regular files are read")));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(refuse(format!("{} bytes is more than the limit of {MAX_INPUT_BYTES} bytes (64 MiB)", meta.len())));
    }
    let file = std::fs::File::open(path).map_err(rerr)?;
    // Bounded even if the file grows while it is read.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes).map_err(rerr)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(refuse(format!("more than the limit of {MAX_INPUT_BYTES} bytes (64 MiB)")));
    }
    let mut text = String::from_utf8(bytes).map_err(|_| refuse("it is not UTF-8 text".into()))?;
    // A UTF-8 byte order mark (editors on Windows write one) is not part of the text.
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// The path that names `target` from inside the folder `dir` (both relative to the current
/// folder or absolute), through their real locations: `../problems/x.json` and the like.
pub fn relative_from(dir: &Path, target: &Path) -> PathBuf {
    // A folder not made yet: its parent's real location and its name.
    let real = |p: &Path| {
        std::fs::canonicalize(p)
            .or_else(|e| match (p.parent(), p.file_name()) {
                (Some(d), Some(n)) => {
                    std::fs::canonicalize(if d.as_os_str().is_empty() { Path::new(".") } else { d }).map(|d| d.join(n))
                }
                _ => Err(e),
            })
            .or_else(|_| std::path::absolute(p))
    };
    let (Ok(d), Ok(t)) = (real(dir), real(target)) else {
        return target.to_path_buf();
    };
    let (dc, tc): (Vec<_>, Vec<_>) = (d.components().collect(), t.components().collect());
    let common = dc.iter().zip(&tc).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..dc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    out
}

/// What a writer puts at its target path: one file, or a folder of files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetKind {
    /// A single file (`map --out`, `plot --out`, `reproduce --html`).
    File,
    /// A folder holding a set of files (`solve --out`, `calibrate --out`, `plot figures --out`).
    Folder,
}

/// The one check every writer makes before it writes: `path` either does not exist, or is what
/// the writer expects, a regular file ([`TargetKind::File`]) or a real folder
/// ([`TargetKind::Folder`]). A symlink (even to a regular file), a device (`/dev/null`), a FIFO,
/// a socket, or the wrong kind is refused as bad input (exit 2) naming the path, before anything
/// is written: a rename over it would replace the link or the device with a regular file.
pub fn check_target(path: &Path, expect: TargetKind) -> Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(source) => return Err(Error::Write { path: path.to_path_buf(), source }),
    };
    let ft = meta.file_type();
    let found = if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a folder"
    } else if ft.is_file() {
        "a regular file"
    } else {
        "a device, FIFO or socket"
    };
    let ok = match expect {
        TargetKind::File => ft.is_file(),
        TargetKind::Folder => ft.is_dir(),
    };
    if ok {
        return Ok(());
    }
    let wanted = match expect {
        TargetKind::File => "a new or regular file",
        TargetKind::Folder => "a new or existing folder",
    };
    Err(Error::Argument(format!(
        "{}: it is {found}, in the way; trackopt writes only {wanted} there (nothing written)",
        path.display()
    )))
}

/// Creates the folder `dir` (and its parents) for figures to be written into, after
/// [`check_target`]: an existing `dir` must be a real folder, not a link or a device.
pub fn create_folder(dir: &Path) -> Result<()> {
    check_target(dir, TargetKind::Folder)?;
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })
}

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename.
/// A target that exists and is not a regular file is refused first ([`check_target`]).
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    write_atomic_bytes(path, text.as_bytes())
}

/// [`write_atomic`] for bytes (a PNG).
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    check_target(path, TargetKind::File)?;
    let werr = |source| Error::Write { path: path.to_path_buf(), source };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        // Checked again just before the rename: a link or device put there meanwhile is refused.
        check_target(path, TargetKind::File).map_err(|e| std::io::Error::other(e.to_string()))?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(werr(e));
    }
    Ok(())
}

/// Writes a set of files into `dir` as one: all or nothing. The set is first written into a fresh
/// temporary folder (beside `dir` when `dir` does not exist yet, then renamed to `dir`; inside it
/// otherwise), then swapped in: the old files of the same names are renamed away into a second
/// temporary folder, the new ones renamed in, and the old ones deleted. When any step fails the
/// old files are put back and both temporary folders removed, so a failed run leaves the old set
/// untouched and no temporary file. Other files in `dir` (another command's set) are kept. An
/// existing entry of one of the names that is not a regular file, or a `dir` that is not a real
/// folder (a symlink, a device), is refused before anything is written ([`check_target`]).
pub fn write_set<C: AsRef<[u8]>>(dir: &Path, files: &[(&str, C)]) -> Result<()> {
    let names: Vec<&str> = files.iter().map(|(n, _)| *n).collect();
    write_set_with(dir, &names, |folder| {
        for (name, text) in files {
            let path = folder.join(name);
            let r = std::fs::File::create(&path).and_then(|mut f| {
                f.write_all(text.as_ref())?;
                f.sync_all()
            });
            r.map_err(|source| Error::Write { path, source })?;
        }
        Ok(())
    })
}

/// [`write_set`] for files that `fill` writes itself into the folder it is given (figures drawn
/// straight to disk): `names` are the files it writes there; an error from `fill` rolls back like
/// any other and is returned as it is.
pub fn write_set_with(dir: &Path, names: &[&str], fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let werr = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Write { path, source }
    };
    let stamp = format!(
        "{}-{}",
        std::process::id(),
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos())
    );
    check_target(dir, TargetKind::Folder)?;
    match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // A new set: stage beside the target, then one rename creates it whole.
            let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
            let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            std::fs::create_dir_all(parent).map_err(werr(parent))?;
            let stage = parent.join(format!(".{name}.new-{stamp}"));
            std::fs::create_dir(&stage).map_err(werr(&stage))?;
            let r = fill(&stage).and_then(|_| std::fs::rename(&stage, dir).map_err(werr(dir)));
            if r.is_err() {
                let _ = std::fs::remove_dir_all(&stage);
            }
            r
        }
        Err(e) => Err(werr(dir)(e)),
        // Changed since the check above.
        Ok(m) if !m.is_dir() => Err(werr(dir)(std::io::Error::other("no longer a folder"))),
        Ok(_) => {
            let mut old: Vec<&str> = Vec::new();
            for &name in names {
                let p = dir.join(name);
                check_target(&p, TargetKind::File)?;
                if p.exists() {
                    old.push(name);
                }
            }
            let stage = dir.join(format!(".trackopt-new-{stamp}"));
            let backup = dir.join(format!(".trackopt-old-{stamp}"));
            std::fs::create_dir(&stage).map_err(werr(&stage))?;
            if let Err(e) = fill(&stage).and_then(|_| std::fs::create_dir(&backup).map_err(werr(&backup))) {
                let _ = std::fs::remove_dir_all(&stage);
                let _ = std::fs::remove_dir(&backup);
                return Err(e);
            }
            // Swap: old files away, new files in; on failure, undo in reverse.
            let mut moved_away: Vec<&str> = Vec::new();
            let mut moved_in: Vec<&str> = Vec::new();
            let mut result = Ok(());
            for name in &old {
                if let Err(e) = std::fs::rename(dir.join(name), backup.join(name)) {
                    result = Err(e);
                    break;
                }
                moved_away.push(name);
            }
            if result.is_ok() {
                for &name in names {
                    if let Err(e) = std::fs::rename(stage.join(name), dir.join(name)) {
                        result = Err(e);
                        break;
                    }
                    moved_in.push(name);
                }
            }
            if let Err(e) = result {
                for name in &moved_in {
                    let _ = std::fs::remove_file(dir.join(name));
                }
                for name in &moved_away {
                    let _ = std::fs::rename(backup.join(name), dir.join(name));
                }
                let _ = std::fs::remove_dir_all(&stage);
                let _ = std::fs::remove_dir_all(&backup);
                return Err(werr(dir)(e));
            }
            let _ = std::fs::remove_dir_all(&backup);
            std::fs::remove_dir_all(&stage).map_err(werr(&stage))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_leaves_nothing_on_failure() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no-such-dir").join("f.svg");
        assert!(matches!(write_atomic(&missing, "x"), Err(Error::Write { .. })));
        let ok = dir.path().join("f.svg");
        write_atomic(&ok, "<svg/>").unwrap();
        assert_eq!(std::fs::read_to_string(&ok).unwrap(), "<svg/>");
        // Only the file itself is left: no temporary copy beside it.
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["f.svg"]);
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_set_is_swapped_in_whole_or_not_at_all() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        let set = |a: &str| vec![("a.md", a.to_string()), ("b.json", format!("{{\"v\": \"{a}\"}}"))];
        // New set: created whole, nothing beside it.
        write_set(&dir, &set("one")).unwrap();
        assert_eq!(names(root.path()), ["out"]);
        assert_eq!(names(&dir), ["a.md", "b.json"]);
        // Another command's file in the folder is kept; the set is replaced.
        std::fs::write(dir.join("other.csv"), "x").unwrap();
        write_set(&dir, &set("two")).unwrap();
        assert_eq!(names(&dir), ["a.md", "b.json", "other.csv"]);
        assert_eq!(std::fs::read_to_string(dir.join("a.md")).unwrap(), "two");
        // A failure while writing the new set (a name that cannot be created) leaves the old set.
        let mut bad = set("three");
        bad.push(("no-such-folder/c.csv", String::new()));
        assert!(matches!(write_set(&dir, &bad), Err(Error::Write { .. })));
        assert_eq!(names(&dir), ["a.md", "b.json", "other.csv"]);
        assert_eq!(std::fs::read_to_string(dir.join("a.md")).unwrap(), "two");
        // A folder in the way of one name is refused before anything is written.
        std::fs::create_dir(dir.join("b.json.d")).unwrap();
        let mut way = set("four");
        way.push(("b.json.d", String::new()));
        assert!(write_set(&dir, &way).unwrap_err().to_string().contains("in the way"));
        assert_eq!(std::fs::read_to_string(dir.join("b.json")).unwrap(), "{\"v\": \"two\"}");
        assert_eq!(names(&dir), ["a.md", "b.json", "b.json.d", "other.csv"]);
        // A target that is a file: refused, and nothing created beside it.
        let file = root.path().join("file");
        std::fs::write(&file, "keep").unwrap();
        assert!(write_set(&file, &set("five")).is_err());
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
        assert_eq!(names(root.path()), ["file", "out"]);
        // A new set whose parent is a file: nothing is left behind.
        assert!(write_set(&file.join("sub"), &set("six")).is_err());
        assert_eq!(names(root.path()), ["file", "out"]);
    }

    #[test]
    fn only_regular_files_of_bounded_size_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let e = read_text(dir.path()).unwrap_err().to_string();
        assert!(e.contains("a folder; only regular files are read"), "{e}");
        let e = read_text(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let big = dir.path().join("big.csv");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_INPUT_BYTES + 1).unwrap();
        let e = read_text(&big).unwrap_err().to_string();
        assert!(e.contains("more than the limit of 67108864 bytes (64 MiB)"), "{e}");
        let ok = dir.path().join("ok.json");
        std::fs::write(&ok, "{}").unwrap();
        assert_eq!(read_text(&ok).unwrap(), "{}");
    }

    #[test]
    fn json_errors_carry_line_column_and_path() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct S {
            a: Vec<u32>,
        }
        let e = parse_json::<S>("{\n  \"a\": [1, \"x\"]\n}", Path::new("f.json")).unwrap_err();
        match e {
            Error::Json { line, path, .. } => {
                assert_eq!(line, 2);
                assert_eq!(path, "a[1]");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(read_text(Path::new("/no/such/file")), Err(Error::Read { .. })));
    }

    #[test]
    fn unknown_fields_get_a_suggestion() {
        let m = suggest("unknown field `maximise`, expected one of `maximize`, `minimize`, `slip`");
        assert!(m.ends_with("did you mean `maximize`?"), "{m}");
        let m = suggest("unknown field `zzz`, expected one of `maximize`, `minimize`");
        assert!(!m.contains("did you mean"), "{m}");
        assert_eq!(suggest("invalid type"), "invalid type");
    }

    #[test]
    fn relative_from_walks_up_and_down() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a/out"), dir.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        std::fs::write(b.join("t.csv"), "x").unwrap();
        assert_eq!(relative_from(&a, &b.join("t.csv")), Path::new("../../b/t.csv"));
        assert_eq!(relative_from(&b, &b.join("t.csv")), Path::new("t.csv"));
    }
}
