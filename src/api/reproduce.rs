//! [`reproduce`]: every paper number docs/MODEL.md lists, the paper's value beside trackopt's,
//! with the difference and a verdict (the JSON of `trackopt reproduce --format json`; its report
//! is `results/reproduction.md`).
//!
//! ```
//! let r = trackopt::reproduce(None)?; // the copies of the bundled problems built into trackopt
//! let pressure = r.checks().find(|c| c.quantity == "mean ground pressure, kPa").unwrap();
//! let n = pressure.numbers.as_ref().unwrap();
//! assert!(n.reproduced && (n.trackopt - 16.35).abs() <= n.tolerance);
//! assert!(r.checks().any(|c| c.verdict.starts_with("**not reproduced**")));
//! # Ok::<(), trackopt::Error>(())
//! ```

use std::path::Path;

use super::bundled::Root;
use crate::error::Result;
use crate::problem::Problem;

pub use crate::reproduce::{CheckNumbers, PaperCheck, Reproduction, ReproductionSection};

/// Reproduces the paper's numbers. They are computed from the model and the Kubota problem
/// (`problems/kubota-rc20p.json` and its data, for Tables 2–5) of `root`, a trackopt checkout;
/// `None`: the copies built into trackopt. A `root` without the bundled files is an
/// [`crate::Error::Parameter`] naming `root` and the files it lacks.
pub fn reproduce(root: Option<&Path>) -> Result<Reproduction> {
    let root = match root {
        Some(dir) => Root::resolve(Some(dir))?,
        None => Root::embedded()?,
    };
    let kubota = Problem::from_file(&root.path().join("problems/kubota-rc20p.json"))?;
    crate::reproduce::reproduce(&kubota)
}
