//! The tornado as a typed result: the ±10 % cells of the one-at-a-time table
//! ([`super::one_at_a_time`]) for one metric, each input's bar with its lowered and raised input
//! and the metric there. `trackopt solve` puts the tornado at the optimum in its JSON
//! (`sensitivity.tornado` of `result.json`); `tornado.svg` draws the same numbers
//! ([`crate::plot::tornado`] only draws a [`Tornado`]).

use serde::{Deserialize, Serialize};

use super::{one_at_a_time, oat_at_optimum, OatCell, OatRow, Param, Target};
use crate::error::{Error, Result};
use crate::model::{Design, Metric, TerrainField};
use crate::problem::Problem;
use crate::sweep::SlipPoint;

/// The relative change of a tornado's inputs: each is moved by ∓10 % of its value (of its box
/// width when the value is 0), one at a time.
pub const TORNADO_CHANGE: f64 = 0.10;

/// The design fields that the tornado of a problem without an objective moves
/// ([`tornado_of_problem`]), with the six terrain fields.
pub const PROBLEM_TORNADO_FIELDS: [&str; 8] = [
    "track_width_m",
    "contact_length_m",
    "grouser_height_m",
    "idler_diameter_m",
    "sprocket_pitch_diameter_m",
    "track_pitch_m",
    "road_wheel_diameter_m",
    "cg_offset_m",
];

/// One end of a tornado bar: the input moved, and the metric there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TornadoEnd {
    /// The relative change of the input: −0.10 (lowered) or +0.10 (raised).
    pub change: f64,
    /// The moved input, in the parameter's unit (its name's suffix).
    pub input: f64,
    /// The metric at the moved input, in the metric's unit; `None` where the model refuses it.
    pub output: Option<f64>,
    /// The moved input leaves the optimiser's box of this variable.
    pub outside_bounds: bool,
}

/// One input's bar of a tornado.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TornadoRow {
    /// The field moved (`track_width_m`, `cohesion_kpa`).
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    /// `design` or `terrain`.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub kind: crate::version::Name,
    /// The input's own value, in its unit.
    pub value: f64,
    /// The input lowered by [`TORNADO_CHANGE`].
    pub low: TornadoEnd,
    /// The input raised by [`TORNADO_CHANGE`].
    pub high: TornadoEnd,
    /// The larger of |output − baseline| at the two ends, in the metric's unit (0 when the model
    /// refuses both): the tornado's order.
    pub effect: f64,
}

/// A one-at-a-time sensitivity of one metric at one design, ±10 % per input: what
/// `tornado.svg` draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Tornado {
    /// The metric (the objective at an optimum).
    pub metric: Metric,
    /// The metric at the design itself, in its unit.
    pub baseline: f64,
    /// The relative change of every input, [`TORNADO_CHANGE`].
    pub change: f64,
    /// One row per input, largest effect first (ties in the table's order: the free design
    /// variables, then the terrain fields).
    pub rows: Vec<TornadoRow>,
}

impl Tornado {
    /// The tornado of metric 0 of a one-at-a-time table: its −10 % and +10 % cells, with
    /// `baseline` the metric at the unmoved design. A row without both cells has no bar.
    pub fn from_oat(metric: Metric, baseline: f64, table: &[OatRow]) -> Tornado {
        let end = |r: &OatRow, change: f64| {
            r.cells.iter().find(|c| (c.change - change).abs() < 1e-12).map(|c: &OatCell| TornadoEnd {
                change: c.change,
                input: c.value,
                output: c.metrics.as_ref().and_then(|m| m.first().copied()),
                outside_bounds: c.outside_bounds,
            })
        };
        let mut rows: Vec<TornadoRow> = table
            .iter()
            .filter_map(|r| {
                let (low, high) = (end(r, -TORNADO_CHANGE)?, end(r, TORNADO_CHANGE)?);
                let effect = [low.output, high.output].iter().flatten().map(|v| (v - baseline).abs()).fold(0.0, f64::max);
                Some(TornadoRow { parameter: r.parameter, kind: r.kind, value: r.value, low, high, effect })
            })
            .collect();
        // Stable: equal effects keep the table's order.
        rows.sort_by(|a, b| b.effect.total_cmp(&a.effect));
        Tornado { metric, baseline, change: TORNADO_CHANGE, rows }
    }
}

/// The tornado of the objective at a solver's optimum (or least-violation design): the free
/// design variables (integers held) and the terrain fields, from [`oat_at_optimum`], with the
/// optimum's objective as the baseline. `None` for a design-field objective (the payload), which
/// no terrain moves.
pub fn tornado_at_optimum(spec: &crate::opt::spec::OptSpec, sol: &crate::opt::solve::Optimum) -> Option<Tornado> {
    let metric = spec.objective.quantity.metric()?;
    Some(Tornado::from_oat(metric.id, sol.objective, &oat_at_optimum(spec, sol)))
}

/// The tornado of a problem at its own design (the `tornado` figure of a problem without an
/// objective): the tractive efficiency at the problem's slip with each of
/// [`PROBLEM_TORNADO_FIELDS`] and the six terrain fields moved by ±10 %.
pub fn tornado_of_problem(problem: &Problem) -> Result<Tornado> {
    let slip = problem.operating.slip;
    let baseline = crate::model::evaluate(&problem.design, &problem.terrain, &problem.operating, problem.variant)
        .map_err(|e| Error::model(&problem.file, e))?
        .tractive_efficiency;
    let target = Target {
        design: problem.design,
        terrain: problem.terrain,
        variant: problem.variant,
        slip: SlipPoint::Fixed(slip),
        metrics: vec![Metric::TractiveEfficiency.info()],
    };
    let mut params = Vec::new();
    for field in PROBLEM_TORNADO_FIELDS {
        let f = Design::field(field).ok_or_else(|| Error::Runtime(format!("unknown design field {field}")))?;
        params.push(Param::Design { field: f, bounds: None });
    }
    params.extend(TerrainField::ALL.map(|field| Param::Terrain { field }));
    let table = one_at_a_time(&target, &params, &[(None, None)]);
    Ok(Tornado::from_oat(Metric::TractiveEfficiency, baseline, &table))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table6() -> Problem {
        Problem::from_file(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-table6.json"))
            .unwrap()
    }

    #[test]
    fn the_problem_tornado_is_the_model_at_the_moved_inputs() {
        let p = table6();
        let t = tornado_of_problem(&p).unwrap();
        assert_eq!(t.rows.len(), 14, "8 design fields and 6 terrain fields");
        assert!(t.rows.windows(2).all(|w| w[0].effect >= w[1].effect), "ranked by effect");
        let b = t.rows.iter().find(|r| r.parameter == "track_width_m").unwrap();
        assert!((b.low.input - 0.27).abs() < 1e-12 && (b.high.input - 0.33).abs() < 1e-12);
        let d = Design { track_width_m: 0.27, ..p.design };
        let eta = crate::model::evaluate(&d, &p.terrain, &p.operating, p.variant).unwrap().tractive_efficiency;
        assert_eq!(b.low.output, Some(eta));
        let base = crate::model::evaluate(&p.design, &p.terrain, &p.operating, p.variant).unwrap();
        assert_eq!(t.baseline, base.tractive_efficiency);
        let effect = [b.low.output, b.high.output].iter().flatten().map(|v| (v - t.baseline).abs()).fold(0.0, f64::max);
        assert_eq!(b.effect, effect);
    }

    #[test]
    fn a_row_without_both_ends_has_no_bar_and_a_refused_end_no_output() {
        let cell = |change: f64, metrics: Option<Vec<f64>>| OatCell {
            change,
            value: 1.0 + change,
            metrics,
            limits_hold: None,
            outside_bounds: false,
        };
        let row = |name: &'static str, cells: Vec<OatCell>| OatRow {
            parameter: name,
            kind: "design",
            value: 1.0,
            cells,
            effect: 0.0,
        };
        let table = [
            row("half", vec![cell(-0.10, Some(vec![0.5]))]),
            row("refused", vec![cell(-0.10, None), cell(0.10, Some(vec![0.9]))]),
            row("both", vec![cell(-0.10, Some(vec![0.7])), cell(0.10, Some(vec![0.85]))]),
        ];
        let t = Tornado::from_oat(Metric::TractiveEfficiency, 0.8, &table);
        let names: Vec<&str> = t.rows.iter().map(|r| r.parameter).collect();
        assert_eq!(names, ["both", "refused"]);
        assert_eq!(t.rows[1].low.output, None);
        assert!((t.rows[0].effect - 0.1).abs() < 1e-12 && (t.rows[1].effect - 0.1).abs() < 1e-12);
    }
}
