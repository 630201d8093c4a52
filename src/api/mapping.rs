//! [`map`]: where a design can go. The go/no-go grid over two terrain fields (or one and the
//! weight) and, with a units file, each terrain unit's P(GO) on its own seeded draws, for the
//! problem's design or the designs given: the JSON of `trackopt map --format json`.
//!
//! ```
//! use trackopt::{AxisSpec, MapOptions, Problem, Quiet};
//!
//! let problem = Problem::from_path("problems/sepang-table6.json")?;
//! let opts = MapOptions {
//!     x: Some(AxisSpec::parse("x", "mat_stiffness_kn_m3=10:60:6")?),
//!     y: Some(AxisSpec::parse("y", "weight_kn=10:30:5")?),
//!     units: Some("data/sepang-plantation.geojson".into()),
//!     samples: Some(256),
//!     ..MapOptions::default()
//! };
//! let m = trackopt::map(&problem, &opts, &Quiet)?;
//! assert_eq!(m.first.cells.len(), 6 * 5);
//! assert!(m.first.units.iter().all(|u| (0.0..=1.0).contains(&u.p_go)));
//! // A bad option is named in the library's terms.
//! let bad = MapOptions { samples: Some(0), ..MapOptions::default() };
//! let e = trackopt::map(&problem, &bad, &Quiet).unwrap_err();
//! assert_eq!(e.to_string(), "samples = 0: is outside the allowed range [1, 1048576]");
//! # Ok::<(), trackopt::Error>(())
//! ```

use crate::error::Result;
use crate::problem::Problem;
use crate::progress::Progress;

pub use crate::map::{AxisSpec, MapDesign, MapField, DEFAULT_CONFIDENCE, DEFAULT_SAMPLES};
pub use crate::mapping::MapOptions;

/// The map of `problem` ([`MapOptions`]): every option and the units' file checked before any
/// model run. It stops when `progress` asks, or at the problem's `solver.time_limit_s`, between
/// its stages (each design's grid, its units): [`crate::Error::Interrupted`] or
/// [`crate::Error::TimeLimit`], with no partial map.
pub fn map(problem: &Problem, opts: &MapOptions, progress: &dyn Progress) -> Result<crate::map::MapResult> {
    let plan = crate::mapping::plan(problem, opts)?;
    let limit = crate::control::problem_time_limit(problem)?;
    let data = crate::control::watched(progress, limit, |stop| plan.run(stop))?;
    Ok(crate::mapping::result(&data))
}
