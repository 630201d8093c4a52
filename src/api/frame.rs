//! P(GO) of a design per terrain unit of a table held in memory (a pandas DataFrame, a
//! GeoDataFrame, any columnar frame): `trackopt map --units` on a [`Frame`] in place of a file.
//! The checks and the numbers are the command's.

use std::path::Path;

use serde::Serialize;

use crate::error::Result;
use crate::map::{self, MapDesign};
use crate::problem::Problem;
use crate::progress::Progress;

pub use crate::gis::{frame_columns, Cell, Cells, Crs, Frame, FrameColumn, FrameShapes};
pub use crate::map::{check_confidence, UnitResult, DEFAULT_SEED, MAX_SAMPLES, P_GO_LEVEL};

/// Model evaluations per stop check (units × samples): about a tenth of a second on two cores,
/// so that a stop (Ctrl-C) is prompt.
const CHUNK_EVALUATIONS: usize = 1 << 18;

/// Options of [`map_frame`].
#[derive(Clone, Copy, Debug)]
pub struct FrameOptions {
    /// Draws per unit, in [1, [`MAX_SAMPLES`]].
    pub samples: usize,
    /// The seed of the draws: every unit gets the same common uniforms of `(samples, seed)`.
    pub seed: u64,
    /// The P(GO) a unit needs to count as reliably GO in the summary, in (0, 1].
    pub confidence: f64,
}

/// The units of a frame mapped ([`map_frame`]), one entry per row.
#[derive(Clone, Debug, Serialize)]
pub struct FrameMap {
    /// Each unit's area, ha (`None`: none given or computable).
    pub area_ha: Vec<Option<f64>>,
    /// Where each area comes from (`area_ha`, `geodesic WGS84`, `planar EPSG:…`, `none`).
    pub area_source: Vec<String>,
    /// Each unit's P(GO), its interval and the rule broken most.
    pub units: Vec<UnitResult>,
    /// The area-weighted share of units reliably GO (units without an area weigh 1).
    pub area_go_share: Option<f64>,
    /// The same with each unit's lower Wilson bound.
    pub area_go_share_low: Option<f64>,
    /// The area-weighted mean P(GO).
    pub area_mean_p_go: Option<f64>,
    /// The GO rule, in words.
    pub go_rule: String,
    /// The slip the design was evaluated at.
    pub slip: f64,
}

/// P(GO) of the problem's design at `slip` (None: its `operating.slip`) on each unit (row) of
/// `frame`, which `name` names in messages: the rows are read and checked as a units file's rows
/// (an error names the row and the column), each unit's terrain drawn from the problem's
/// distributions around the unit's values. A stop through `progress` ends the run with an error.
pub fn map_frame(
    problem: &Problem,
    slip: Option<f64>,
    frame: &Frame<'_>,
    name: &Path,
    opts: &FrameOptions,
    progress: &dyn Progress,
) -> Result<FrameMap> {
    let slip = slip.unwrap_or(problem.operating.slip);
    let design = problem.design.with_sprocket_resolved();
    design.check().map_err(|e| crate::error::Error::model(&problem.file, e))?;
    check_confidence(opts.confidence)?;
    let dists = crate::uncertainty::distributions(problem)?;
    let rule = map::GoRule::of(problem)?;
    let md = MapDesign { label: "design".into(), slip, design };
    let per_chunk = (CHUNK_EVALUATIONS / opts.samples.max(1)).max(1);
    let (read, units) = crate::control::watched(progress, None, |stop| -> Result<_> {
        let read = crate::gis::frame_units(frame, name)?;
        crate::gis::check_units(&read.specs, name)?;
        let uts = map::unit_terrains(&read.specs, &problem.terrain, &dists, name)?;
        stop.check("the map's terrain units")?;
        let u = map::common_uniforms(opts.samples, opts.seed)?;
        let mut out = Vec::with_capacity(uts.len());
        for chunk in uts.chunks(per_chunk) {
            stop.check("the map's terrain units")?;
            out.extend(map::units(&rule, &md, problem.variant, chunk, &u));
        }
        Ok((read, out))
    })?;
    let shares = map::unit_shares(&units, opts.confidence);
    Ok(FrameMap {
        area_ha: read.specs.iter().map(|s| s.area_ha).collect(),
        area_source: read.area_sources.iter().map(|s| s.label()).collect(),
        units,
        area_go_share: shares.area_go_share,
        area_go_share_low: shares.area_go_share_low,
        area_mean_p_go: shares.area_mean_p_go,
        go_rule: rule.describe().replace('`', ""),
        slip,
    })
}
