//! The terrain's uncertainty: the distributions `sensitivity` samples and the chance constraint
//! of a `reliability` section draws from (docs/MODEL.md §5), one source for both: the model
//! document's defaults ([`default_distributions`]) with the problem file's
//! `sensitivity.distributions` overrides ([`distributions`]).

use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::{Preset, Terrain, TerrainField};
use crate::problem::Problem;

/// Distribution of one terrain parameter for the global analysis.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, serde::Deserialize, schemars::JsonSchema)]
pub struct TerrainDist {
    pub parameter: TerrainField,
    pub mean: f64,
    pub sd: f64,
    pub lower: f64,
    pub upper: f64,
}

/// Physical truncation of each terrain parameter: stiffness, cohesion, K and γ_d positive,
/// 0 < φ < 60°.
pub const PHYSICAL: [(f64, f64); 6] =
    [(1e-6, 30.0), (1e-6, 200.0), (1e-6, 60.0 - 1e-6), (1e-6, 2.0), (1e-6, 1.0e5), (1e-6, 1.0e6)];

/// Default distributions (docs/MODEL.md §5): the preset's uncertainty means and SDs (Table 1's
/// undrained means and SDs; for K the preset's K with Table 1's 8.4 % relative SD), truncated to
/// physical values. Without a preset: the terrain's values with Table 1's undrained relative SDs.
pub fn default_distributions(terrain: &Terrain, preset: Option<&Preset>) -> Vec<TerrainDist> {
    let undrained = crate::model::preset("sepang-undrained").expect("preset exists");
    TerrainField::ALL
        .into_iter()
        .map(|f| {
            let k = f.index();
            let (mean, sd) = match preset {
                Some(p) => (p.uncertainty_mean[k], p.sd[k]),
                None => {
                    let rel = undrained.sd[k] / undrained.terrain.get(f);
                    (terrain.get(f), rel * terrain.get(f))
                }
            };
            TerrainDist { parameter: f, mean, sd, lower: PHYSICAL[k].0, upper: PHYSICAL[k].1 }
        })
        .collect()
}

/// The terrain distributions of a problem: [`default_distributions`], then the problem file's
/// `sensitivity.distributions` overrides, each checked (the field named in the error).
pub fn distributions(problem: &Problem) -> Result<Vec<TerrainDist>> {
    let file = &problem.file;
    let mut dists = default_distributions(&problem.terrain, problem.preset.as_ref());
    let overrides = problem.raw.sensitivity.as_ref().and_then(|s| s.distributions.clone()).unwrap_or_default();
    for (name, o) in overrides {
        let path = format!("sensitivity.distributions.{name}");
        let k = name.parse::<TerrainField>().map_err(|e| Error::input(file, &path, e.to_string()))?.index();
        let d = &mut dists[k];
        d.mean = o.mean.unwrap_or(d.mean);
        d.sd = o.sd.unwrap_or(d.sd);
        d.lower = o.min.unwrap_or(d.lower);
        d.upper = o.max.unwrap_or(d.upper);
        let phys = PHYSICAL[k];
        // An SD wider than the physical range says nothing more: it only flattens the distribution.
        let width = phys.1 - phys.0;
        if !(d.sd >= 0.0 && d.sd <= width && d.lower < d.upper && d.lower >= phys.0 && d.upper <= phys.1) {
            return Err(Error::input(
                file,
                &path,
                format!(
                    "needs 0 ≤ sd ≤ {} (the width of the physical range) and {} ≤ min < max ≤ {} (physical \
                     values); got sd {}, [{}, {}]",
                    crate::table::num(width),
                    phys.0,
                    phys.1,
                    d.sd,
                    d.lower,
                    d.upper
                ),
            ));
        }
    }
    Ok(dists)
}

/// The sampled inputs of [`crate::gsa`] for a list of terrain distributions (truncated normals).
pub fn inputs(dists: &[TerrainDist], file: &std::path::Path) -> Result<Vec<crate::gsa::Input>> {
    dists
        .iter()
        .map(|d| crate::gsa::Input::trunc_normal(d.parameter.name(), d.mean, d.sd, d.lower, d.upper))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::input(file, "sensitivity.distributions", e))
}
