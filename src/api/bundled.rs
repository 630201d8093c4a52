//! The problem files and data of a trackopt checkout (`problems/`, `data/`), embedded in the
//! library, so that a program built on it (or the pip-installed Python package) can list them and
//! write them into a folder of its own, laid out as in the checkout (the problem files' relative
//! paths, `../data/…`, resolve there).
//!
//! ```
//! let names: Vec<&str> = trackopt::bundled_problems().iter().map(|p| p.name).collect();
//! assert!(names.contains(&"sepang-buildable"));
//! let dir = tempfile::tempdir().unwrap();
//! let written = trackopt::write_bundled(dir.path(), false)?;
//! let problem = trackopt::Problem::from_path(&dir.path().join("problems/kubota-rc20p.json"))?;
//! assert_eq!(problem.name, "kubota-rc20p");
//! assert!(written.len() > names.len()); // and the data they read
//! # Ok::<(), trackopt::Error>(())
//! ```

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Every bundled file, by its path relative to the checkout's root, with its text.
const FILES: [(&str, &str); 18] = [
    ("problems/kubota-rc20p-calibrate-field.json", include_str!("../../problems/kubota-rc20p-calibrate-field.json")),
    ("problems/kubota-rc20p-calibrate-wide.json", include_str!("../../problems/kubota-rc20p-calibrate-wide.json")),
    ("problems/kubota-rc20p-calibrate.json", include_str!("../../problems/kubota-rc20p-calibrate.json")),
    ("problems/kubota-rc20p.json", include_str!("../../problems/kubota-rc20p.json")),
    ("problems/sepang-buildable-field.json", include_str!("../../problems/sepang-buildable-field.json")),
    ("problems/sepang-buildable.json", include_str!("../../problems/sepang-buildable.json")),
    ("problems/sepang-max-te-wide.json", include_str!("../../problems/sepang-max-te-wide.json")),
    ("problems/sepang-max-te.json", include_str!("../../problems/sepang-max-te.json")),
    ("problems/sepang-min-footprint.json", include_str!("../../problems/sepang-min-footprint.json")),
    ("problems/sepang-plantation-buildable.json", include_str!("../../problems/sepang-plantation-buildable.json")),
    ("problems/sepang-plantation-payload.json", include_str!("../../problems/sepang-plantation-payload.json")),
    ("problems/sepang-robust.json", include_str!("../../problems/sepang-robust.json")),
    ("problems/sepang-table6.json", include_str!("../../problems/sepang-table6.json")),
    ("data/kubota_rc20p.csv", include_str!("../../data/kubota_rc20p.csv")),
    ("data/sepang-plantation.geojson", include_str!("../../data/sepang-plantation.geojson")),
    ("data/sepang-units.csv", include_str!("../../data/sepang-units.csv")),
    ("data/sepang_terrain.csv", include_str!("../../data/sepang_terrain.csv")),
    ("data/table6_design.csv", include_str!("../../data/table6_design.csv")),
];

/// A bundled problem file.
#[derive(Clone, Copy, Debug)]
pub struct BundledProblem {
    /// The file's stem (`sepang-buildable`), which is also the problem's `name`.
    pub name: &'static str,
    /// Its path relative to the folder [`write_bundled`] writes (`problems/sepang-buildable.json`).
    pub file: &'static str,
    /// Its JSON text.
    pub text: &'static str,
}

/// The bundled problem files, by name.
pub fn bundled_problems() -> Vec<BundledProblem> {
    FILES
        .iter()
        .filter_map(|&(file, text)| {
            let name = file.strip_prefix("problems/")?.strip_suffix(".json")?;
            Some(BundledProblem { name, file, text })
        })
        .collect()
}

/// Writes every bundled problem file and the data they read into `dir` (`dir/problems/…`,
/// `dir/data/…`, created as needed), and returns the paths written. A file that exists with other
/// content is refused, naming it, unless `overwrite`; one with the same content is left as it is
/// (and listed). Nothing is written when any file would be refused.
pub fn write_bundled(dir: &Path, overwrite: bool) -> Result<Vec<PathBuf>> {
    if !overwrite {
        for (file, text) in FILES {
            let path = dir.join(file);
            if path.exists() && std::fs::read(&path).map_or(true, |b| b != text.as_bytes()) {
                return Err(Error::Argument(format!(
                    "{} exists and differs from the bundled copy; pass overwrite to replace it",
                    path.display()
                )));
            }
        }
    }
    let mut out = Vec::with_capacity(FILES.len());
    for (file, text) in FILES {
        let path = dir.join(file);
        let parent = path.parent().unwrap_or(dir);
        std::fs::create_dir_all(parent).map_err(|source| Error::Write { path: parent.to_path_buf(), source })?;
        if std::fs::read(&path).map_or(true, |b| b != text.as_bytes()) {
            crate::io::write_atomic(&path, text)?;
        }
        out.push(path);
    }
    Ok(out)
}

/// The files `reproduce` and `figures` read, relative to a checkout's root: a folder that holds
/// them all can stand in for the embedded copies ([`Root::resolve`]).
const CHECKOUT_FILES: [&str; 7] = [
    "problems/sepang-table6.json",
    "problems/sepang-max-te.json",
    "problems/kubota-rc20p.json",
    "problems/sepang-robust.json",
    "data/kubota_rc20p.csv",
    "problems/sepang-plantation-payload.json",
    "data/sepang-plantation.geojson",
];

/// A checkout's root to read the bundled problems from: a folder given, the current folder when
/// it is a checkout, or the embedded copies written to a temporary folder, removed on drop.
#[derive(Debug)]
pub(crate) struct Root {
    path: PathBuf,
    temporary: bool,
}

impl Root {
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the embedded copies are used.
    #[cfg(test)]
    fn is_embedded(&self) -> bool {
        self.temporary
    }

    /// `root` when given (it must hold the files `reproduce` and `figures` read; else an
    /// [`Error::Parameter`] naming `root`), else the current folder when it holds them, else the
    /// embedded copies.
    pub(crate) fn resolve(root: Option<&Path>) -> Result<Root> {
        let holds_all = |dir: &Path| CHECKOUT_FILES.iter().all(|f| dir.join(f).is_file());
        match root {
            Some(dir) if holds_all(dir) => Ok(Root { path: dir.to_path_buf(), temporary: false }),
            Some(dir) => {
                let missing: Vec<&str> = CHECKOUT_FILES.iter().copied().filter(|f| !dir.join(f).is_file()).collect();
                Err(Error::parameter(
                    "root",
                    dir.display(),
                    format!(
                        "not a trackopt checkout (missing {}); give the folder that holds problems/ and data/, or \
                         leave `root` out to use the copies built into trackopt",
                        missing.join(", ")
                    ),
                ))
            }
            None if holds_all(Path::new(".")) => Ok(Root { path: PathBuf::from("."), temporary: false }),
            None => Root::embedded(),
        }
    }

    /// The embedded copies ([`write_bundled`]), written to a fresh temporary folder.
    pub(crate) fn embedded() -> Result<Root> {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let path = std::env::temp_dir().join(format!("trackopt-bundled-{}-{nanos}", std::process::id()));
        let root = Root { path, temporary: true };
        write_bundled(&root.path, false)?;
        Ok(root)
    }
}

impl Drop for Root {
    fn drop(&mut self) {
        if self.temporary {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_file_of_the_checkout_is_bundled() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut on_disk: Vec<String> = Vec::new();
        for folder in ["problems", "data"] {
            for e in std::fs::read_dir(here.join(folder)).unwrap() {
                on_disk.push(format!("{folder}/{}", e.unwrap().file_name().to_string_lossy()));
            }
        }
        on_disk.sort();
        let mut bundled: Vec<String> = FILES.iter().map(|f| f.0.to_string()).collect();
        bundled.sort();
        assert_eq!(bundled, on_disk, "add the new file to FILES in src/api/bundled.rs");
        for (f, text) in FILES {
            assert_eq!(std::fs::read_to_string(here.join(f)).unwrap(), text, "{f}");
        }
    }

    #[test]
    fn embedded_copies_match_the_checkout_and_are_removed() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let r = Root::embedded().unwrap();
        assert!(r.is_embedded());
        for f in CHECKOUT_FILES {
            assert_eq!(std::fs::read(r.path().join(f)).unwrap(), std::fs::read(here.join(f)).unwrap(), "{f}");
        }
        let p = r.path().to_path_buf();
        drop(r);
        assert!(!p.exists());
        let e = Root::resolve(Some(Path::new("/no/such/dir"))).unwrap_err().to_string();
        assert!(
            e.starts_with("root = /no/such/dir: not a trackopt checkout") && e.contains("problems/sepang-table6.json"),
            "{e}"
        );
        assert!(!Root::resolve(Some(here)).unwrap().is_embedded());
    }

    #[test]
    fn a_changed_file_is_refused_unless_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        write_bundled(dir.path(), false).unwrap();
        let p = dir.path().join("problems/sepang-table6.json");
        std::fs::write(&p, "{}").unwrap();
        let e = write_bundled(dir.path(), false).unwrap_err().to_string();
        assert!(e.contains("sepang-table6.json exists and differs"), "{e}");
        write_bundled(dir.path(), true).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            FILES.iter().find(|f| f.0 == "problems/sepang-table6.json").unwrap().1
        );
    }
}
