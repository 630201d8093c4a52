//! The bundled problems and data, embedded in the binary, so that `reproduce` and `figures` work
//! from any folder: without `--root`, they use the current folder when it is a trackopt checkout
//! (it has the bundled problem files), else these copies, laid out the same way in a temporary
//! folder that is removed afterwards.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Every file `reproduce` and `figures` read, relative to the repository root, with its text.
pub const FILES: [(&str, &str); 7] = [
    ("problems/sepang-table6.json", include_str!("../../problems/sepang-table6.json")),
    ("problems/sepang-max-te.json", include_str!("../../problems/sepang-max-te.json")),
    ("problems/kubota-rc20p.json", include_str!("../../problems/kubota-rc20p.json")),
    ("problems/sepang-robust.json", include_str!("../../problems/sepang-robust.json")),
    ("data/kubota_rc20p.csv", include_str!("../../data/kubota_rc20p.csv")),
    ("problems/sepang-plantation-payload.json", include_str!("../../problems/sepang-plantation-payload.json")),
    ("data/sepang-plantation.geojson", include_str!("../../data/sepang-plantation.geojson")),
];

/// A repository root to read the bundled problems from; a temporary one is removed on drop.
#[derive(Debug)]
pub struct Root {
    path: PathBuf,
    temporary: bool,
}

impl Root {
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the embedded copies are used.
    pub fn is_embedded(&self) -> bool {
        self.temporary
    }

    /// `--root DIR` when given (it must hold the bundled problem files), else the current folder
    /// when it holds them, else the embedded copies.
    pub fn resolve(root: Option<&Path>) -> Result<Root> {
        let holds_all = |dir: &Path| FILES.iter().all(|(f, _)| dir.join(f).is_file());
        match root {
            Some(dir) if holds_all(dir) => Ok(Root { path: dir.to_path_buf(), temporary: false }),
            Some(dir) => {
                let missing: Vec<&str> = FILES.iter().map(|f| f.0).filter(|f| !dir.join(f).is_file()).collect();
                Err(Error::Argument(format!(
                    "--root {}: not a trackopt checkout (missing {}); give the folder that holds problems/ and \
                     data/, or leave --root out to use the copies built into trackopt",
                    dir.display(),
                    missing.join(", ")
                )))
            }
            None if holds_all(Path::new(".")) => Ok(Root { path: PathBuf::from("."), temporary: false }),
            None => Root::embedded(),
        }
    }

    /// The embedded copies, written to a fresh temporary folder.
    pub fn embedded() -> Result<Root> {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let path = std::env::temp_dir().join(format!("trackopt-bundled-{}-{nanos}", std::process::id()));
        let root = Root { path, temporary: true };
        for (f, text) in FILES {
            let p = root.path.join(f);
            let dir = p.parent().unwrap_or(&root.path);
            std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
            std::fs::write(&p, text).map_err(|source| Error::Write { path: p.clone(), source })?;
        }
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
    fn embedded_copies_match_the_checkout_and_are_removed() {
        let here = Path::new(env!("CARGO_MANIFEST_DIR"));
        let r = Root::embedded().unwrap();
        for (f, _) in FILES {
            assert_eq!(std::fs::read(r.path().join(f)).unwrap(), std::fs::read(here.join(f)).unwrap(), "{f}");
        }
        let p = r.path().to_path_buf();
        drop(r);
        assert!(!p.exists());
        let e = Root::resolve(Some(Path::new("/no/such/dir"))).unwrap_err().to_string();
        assert!(e.contains("--root /no/such/dir") && e.contains("problems/sepang-table6.json"), "{e}");
        assert!(!Root::resolve(Some(here)).unwrap().is_embedded());
    }
}
