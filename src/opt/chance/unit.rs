//! The chance model of one terrain unit of a place ([`crate::place`]): the unit's draws judged
//! by `map`'s GO rule on the full model.

use std::sync::Arc;

use super::{Chance, ChanceModel, ChanceRow, DrawModel, Settings, Sinkage};
use crate::model::{Design, Metric, Terrain};
use crate::opt::formulation::{Formulation, Row};

impl ChanceModel {
    /// The chance model of one terrain unit of a place (`crate::place`): the unit's draws, judged
    /// by the GO rule of `map` on the full model — the terrain-dependent limits of `spec` (the
    /// flags of [`super::terrain_dependence`]; none: `max_sinkage_m` ≤ `default_max_sinkage_m`), and
    /// `drawbar_pull_kn` ≥ 0; a draw the model refuses, or outside its domain, is a violation.
    pub fn of_unit(
        spec: &Formulation,
        dependent: &[bool],
        draws: Vec<Terrain>,
        settings: Settings,
        default_max_sinkage_m: f64,
    ) -> ChanceModel {
        let mut rows = Vec::new();
        let mut names = Vec::new();
        for (k, (c, &dep)) in spec.constraints.iter().zip(dependent).enumerate() {
            if !dep {
                continue;
            }
            names.push(c.metric.name);
            // `max_sinkage_m` is the largest of three sinkages: its limit is held as one row per
            // sinkage (the same draws break it), so that a split surrogate has no kink where the
            // largest changes (the CG offset that balances the ends).
            let metrics: Vec<&'static crate::model::MetricInfo> = if c.metric.id == Metric::MaxSinkageM {
                vec![Metric::SinkageFrontM.info(), Metric::SinkageMainM.info(), Metric::SinkageRearM.info()]
            } else {
                vec![c.metric]
            };
            for m in metrics {
                for (upper, limit) in [(false, c.lower), (true, c.upper)] {
                    if let Some(limit) = limit {
                        rows.push(ChanceRow { row: Row::of_limit(k, m, upper, limit), sinkage: Sinkage::Other });
                    }
                }
            }
        }
        let extra = |metric: Metric, upper: bool, limit: f64| ChanceRow {
            row: Row { constraint: None, metric: metric.info(), upper, limit, scale: crate::tol::row_scale(limit) },
            sinkage: Sinkage::Other,
        };
        if rows.is_empty() {
            rows.push(extra(Metric::MaxSinkageM, true, default_max_sinkage_m));
        }
        rows.push(extra(Metric::DrawbarPullKn, false, 0.0));
        let independent =
            spec.constraints.iter().zip(dependent).filter(|(_, &d)| !d).map(|(c, _)| c.metric.name).collect();
        let total = draws.len();
        let terrains: Vec<Terrain> = draws.into_iter().filter(|t| t.check().is_ok()).collect();
        let mut model = ChanceModel {
            settings,
            rows,
            dependent: names,
            independent,
            distributions: Vec::new(),
            path: DrawModel::FullModel,
            inputs: Vec::new(),
            invalid: total - terrains.len(),
            terrains,
            dominators: Vec::new(),
            variant: spec.problem.variant,
            slip: spec.objective.slip,
            needs_main: false,
            split: true,
            bandwidth: 1e-3,
        };
        model.set_bandwidth(spec, settings.saa_level());
        model
    }

    /// The chance constraint of this model at a level.
    pub fn at(self: &Arc<Self>, level: f64) -> Chance {
        Chance::new(self.clone(), level)
    }

    /// The smoothed level-quantile of the joint violation at a design (≤ 0: the design holds on
    /// at least that share of the draws, up to the smoothing).
    pub fn quantile(self: &Arc<Self>, d: &Design, level: f64) -> f64 {
        self.at(level).value(d)
    }

    /// A surrogate's rows one by one: each limit's scaled violation on the surrogate's terrain
    /// plus its shift (their max is [`Chance::value`]'s surrogate row); every row refused where
    /// the model refuses the design there.
    pub(super) fn split_rows(&self, d: &Design, s: &super::Surrogate) -> Vec<f64> {
        match self.slip.evaluate(d, &s.terrain, self.variant) {
            Err(_) => vec![super::REFUSED_H + s.shift; self.rows.len()],
            Ok((p, _)) => self
                .rows
                .iter()
                .map(|r| {
                    let v = r.row.value(&p);
                    if v.is_nan() {
                        super::REFUSED_H + s.shift
                    } else {
                        v.min(super::REFUSED_H) + s.shift
                    }
                })
                .collect(),
        }
    }
}

impl Chance {
    /// The rows the SQP sees, of this chance constraint, then of each of its `joined`: its row,
    /// or for a split surrogate one row per limit ([`Chance::rows_seen`] of them).
    pub fn values(&self, d: &Design) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.rows_seen());
        for c in std::iter::once(self).chain(&self.joined) {
            match (&c.surrogate, c.model.split) {
                (Some(s), true) => out.extend(c.model.split_rows(d, s)),
                _ => out.push(c.value_one(d)),
            }
        }
        out
    }

    /// How many rows [`Chance::values`] gives.
    pub fn rows_seen(&self) -> usize {
        std::iter::once(self)
            .chain(&self.joined)
            .map(|c| if c.surrogate.is_some() && c.model.split { c.model.rows.len() } else { 1 })
            .sum()
    }
}
