//! P(GO) of a design cell by cell, on terrain arrays (a raster's bands, a NumPy array, a tile):
//! the values `trackopt map --raster` writes, each cell's draws from `(seed, index)` alone, so a
//! cell gives the same value alone, in a tile or in the whole raster.
//!
//! ```
//! use trackopt::{p_go_of_cells, CellOptions, Problem, Quiet};
//!
//! let problem = Problem::from_path("problems/sepang-table6.json")?;
//! let cohesion = [2.0, 4.0, 8.0];
//! let opts = CellOptions { samples: 256, seed: 1, confidence: Some(0.95) };
//! let r = p_go_of_cells(&problem, None, &[("cohesion_kpa", &cohesion[..])], &[0, 1, 2], &opts, &Quiet)?;
//! assert_eq!(r.p_go.len(), 3);
//! assert!(r.p_go_low.unwrap().iter().zip(&r.p_go).all(|(lo, p)| lo <= p));
//! # Ok::<(), trackopt::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::model::TerrainField;
use crate::problem::Problem;
use crate::progress::Progress;
use crate::raster::{p_go_cells, CellFields, CellModel};

/// Options of [`p_go_of_cells`].
#[derive(Clone, Copy, Debug)]
pub struct CellOptions {
    /// Draws per cell.
    pub samples: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// Also the lower bound of the Wilson interval of P(GO) at this level, in (0, 1).
    pub confidence: Option<f64>,
}

/// P(GO) of each cell ([`p_go_of_cells`]).
#[derive(Clone, Debug)]
pub struct CellPGo {
    /// P(GO) per cell (NaN where any input is NaN).
    pub p_go: Vec<f64>,
    /// With [`CellOptions::confidence`]: the lower bound of its Wilson interval per cell.
    pub p_go_low: Option<Vec<f64>>,
}

/// P(GO) of the problem's design at `slip` (None: the problem's `operating.slip`) on each cell:
/// `fields` are terrain field names (`cohesion_kpa`…) and `FIELD_sd`, each with one value per
/// cell (a field not given takes the problem's value and distribution SD); `index` is each cell's
/// global index, whose draws depend on `(seed, index)` alone. The problem's GO rule, terrain and
/// distributions apply. Errors name the argument: an unknown or repeated field (`fields`),
/// columns of another length than `index`, a confidence outside (0, 1) (`confidence`), a value
/// outside its field's range, a design the model refuses; a stop through `progress` ends the run.
pub fn p_go_of_cells(
    problem: &Problem,
    slip: Option<f64>,
    fields: &[(&str, &[f64])],
    index: &[u64],
    opts: &CellOptions,
    progress: &dyn Progress,
) -> Result<CellPGo> {
    let slip = slip.unwrap_or(problem.operating.slip);
    let d = problem.design.with_sprocket_resolved();
    d.check().map_err(|e| Error::model(&problem.file, e))?;
    if let Some(c) = opts.confidence {
        if !(c > 0.0 && c < 1.0) {
            return Err(Error::Argument(format!("confidence {c} is outside the allowed range (0, 1)")));
        }
    }
    let rule = crate::map::GoRule::of(problem)?;
    let dists = crate::uncertainty::distributions(problem)?;
    let mut cells = CellFields::default();
    for &(name, values) in fields {
        let Some((field, is_sd)) = TerrainField::by_column(name) else {
            let valid = TerrainField::column_names().join(", ");
            return Err(Error::Argument(format!("fields: unknown field `{name}`; valid: {valid}")));
        };
        if values.len() != index.len() {
            return Err(Error::Argument(format!(
                "fields.{name} has {} values and index {}: one value per cell",
                values.len(),
                index.len()
            )));
        }
        let slot = if is_sd { &mut cells.sd[field.index()] } else { &mut cells.mean[field.index()] };
        if slot.is_some() {
            return Err(Error::Argument(format!("fields: `{name}` is given twice")));
        }
        *slot = Some(values);
    }
    let model =
        CellModel { rule: &rule, design: &d, slip, variant: problem.variant, terrain: &problem.terrain, dists: &dists };
    let p_go = crate::control::watched(progress, None, |stop| {
        p_go_cells(&model, &cells, opts.samples, opts.seed, index, progress, stop)
    })?;
    let p_go_low = opts.confidence.map(|c| {
        let n = opts.samples as u64;
        p_go.iter()
            .map(|&q| {
                if q.is_nan() {
                    f64::NAN
                } else {
                    crate::stats::wilson_interval((q * n as f64).round() as u64, n, c).low
                }
            })
            .collect()
    });
    Ok(CellPGo { p_go, p_go_low })
}
