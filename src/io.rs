//! File input and output: reading text (as an input error naming the file), parsing JSON with
//! line, column and field path, and writing so that nothing half-written is ever left behind.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Parses JSON text into `T`, reporting line, column and the field path on failure.
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        // serde_path_to_error writes `?` for a segment it cannot name (inside a malformed map).
        let path = e.path().to_string().replace(".?", "").replace('?', "");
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

/// Reads a file to a string, as an input error when it cannot be read.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Read { path: path.to_path_buf(), source })
}

/// The path that names `target` from inside the folder `dir` (both relative to the current
/// folder or absolute), through their real locations: `../problems/x.json` and the like.
pub fn relative_from(dir: &Path, target: &Path) -> PathBuf {
    let real = |p: &Path| std::fs::canonicalize(p).or_else(|_| std::path::absolute(p));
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

/// Writes `text` to `path` atomically: a temporary file in the same folder, then a rename.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    write_atomic_bytes(path, text.as_bytes())
}

/// [`write_atomic`] for bytes (a PNG).
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    let werr = |source| Error::Write { path: path.to_path_buf(), source };
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(werr(e));
    }
    Ok(())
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
