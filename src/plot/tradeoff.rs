//! `tradeoff`: the best tractive efficiency at each footprint 2BL (a proxy for track mass and
//! cost), with designs marked on it.
//!
//! [`tradeoff`] draws any front as plain data; the optimiser feeds it its own. For a problem
//! without an objective the `tradeoff` kind draws [`crate::opt::front::grid_front`]: a plain grid
//! search over B × L × e with the other fields at the problem's values, keeping designs with max
//! sinkage ≤ 100 mm and mean pressure ≤ 17 kPa, computed before this module draws it. The figure
//! says so.

use super::figure::{Cell, Figure, Marker, Panel, Series, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::{Design, Performance};
pub use crate::opt::front::{GridFront, FOOTPRINT_STEP_M2, LENGTHS, MAX_GROUND_PRESSURE_KPA, MAX_SINKAGE_M, OFFSETS, WIDTHS};
use crate::problem::Problem;
use crate::table::{fix, num};

/// A design marked on the trade-off figure.
#[derive(Clone, Debug, PartialEq)]
pub struct TradeoffMarker {
    pub label: String,
    /// 2BL, m².
    pub footprint_m2: f64,
    /// Tractive efficiency, fraction.
    pub eta: f64,
    /// Whether it keeps the limits; an infeasible design is drawn as an open marker.
    pub feasible: bool,
}

/// Draws a trade-off figure: the front (footprint m², η fraction; plotted in %) as a line with a
/// marker at each point, and the marked designs. `front_label` names the front in the legend
/// and `notes` say how it was made.
pub fn tradeoff(
    title: &str,
    front_label: &str,
    points: &[(f64, f64)],
    markers: &[TradeoffMarker],
    notes: &[String],
) -> Result<Drawing> {
    let mut all = points.iter().copied().chain(markers.iter().map(|m| (m.footprint_m2, m.eta)));
    if let Some(p) = all.find(|p| !(p.0.is_finite() && p.1.is_finite())) {
        return Err(Error::Argument(format!("tradeoff: point ({}, {}) is not finite", p.0, p.1)));
    }
    let mut p =
        Panel::new("Best tractive efficiency against footprint", "footprint 2BL, m²", "tractive efficiency η, %");
    p.series.push(
        Series::line(front_label, SERIES_COLOURS[0], points.iter().map(|&(f, e)| (f, 100.0 * e)).collect()).markers(
            Marker::Circle,
            1,
            0,
        ),
    );
    for (k, m) in markers.iter().enumerate() {
        let marker = match (m.feasible, k % 2) {
            (true, 0) => Marker::Diamond,
            (true, _) => Marker::Square,
            (false, 0) => Marker::OpenDiamond,
            (false, _) => Marker::OpenCircle,
        };
        p.series.push(
            Series::points(m.label.clone(), SERIES_COLOURS[1 + k % 6], marker, vec![(m.footprint_m2, 100.0 * m.eta)])
                .size(6),
        );
    }
    p.legend = true;
    let fig = Figure {
        kind: Kind::Tradeoff.into(),
        title: title.to_string(),
        cols: 1,
        cell: (900, 520),
        cells: vec![Cell::Panel(Box::new(p))],
        legend: vec![],
        notes: notes.to_vec(),
    };
    super::figure::draw(&fig)
}

/// The `tradeoff` kind of a problem without an objective: its grid-search `front`
/// ([`crate::opt::front::grid_front`]) with the problem's design marked, `perf` being that
/// design's performance at the problem's slip.
pub fn plot(problem: &Problem, front: &GridFront, perf: &Performance) -> Result<Drawing> {
    let d = problem.design;
    let which =
        if d == Design::table6() { format!("{} (the paper's Table 6)", problem.name) } else { problem.name.clone() };
    let mut broken = Vec::new();
    if perf.max_sinkage_m > MAX_SINKAGE_M + 1e-12 {
        let at = if perf.sinkage_rear_m >= perf.sinkage_front_m.max(perf.sinkage_main_m) {
            "at the rear"
        } else if perf.sinkage_front_m >= perf.sinkage_main_m {
            "at the front"
        } else {
            "under the road wheels"
        };
        broken.push(format!("sinkage {} mm {at} > 100 mm", fix(1000.0 * perf.max_sinkage_m, 1)));
    }
    if perf.ground_pressure_kpa > MAX_GROUND_PRESSURE_KPA + 1e-12 {
        broken.push(format!("mean pressure {} kPa > 17 kPa", fix(perf.ground_pressure_kpa, 1)));
    }
    let feasible = broken.is_empty();
    let label = format!(
        "{which}: 2BL = {} m², η = {} %{}",
        num(perf.footprint_m2),
        fix(100.0 * perf.tractive_efficiency, 2),
        if feasible { ", keeps the limits".to_string() } else { format!(", INFEASIBLE: {}", broken.join(", ")) }
    );
    let markers = [TradeoffMarker { label, footprint_m2: perf.footprint_m2, eta: perf.tractive_efficiency, feasible }];
    let w_min = d.weight_kn / MAX_GROUND_PRESSURE_KPA;
    let mut notes = vec![
        format!(
            "Grid search, not the optimiser: B {}–{} m step {} m, L {}–{} m step {} m, e {}–{} m step {} m \
             ({} designs: {} keep the limits; the model refuses {} for track lift-off, |6e/L| > 1, and {} for a \
             buried wheel); every other field as {}; η at slip {} %. The solver's front (trackopt solve) will \
             replace it.",
            fix(WIDTHS.0, 2),
            fix(WIDTHS.1, 2),
            fix((WIDTHS.1 - WIDTHS.0) / (WIDTHS.2 - 1) as f64, 2),
            fix(LENGTHS.0, 2),
            fix(LENGTHS.1, 2),
            fix((LENGTHS.1 - LENGTHS.0) / (LENGTHS.2 - 1) as f64, 3),
            fix(OFFSETS.0, 2).replace('-', "−"),
            fix(OFFSETS.1, 2),
            fix((OFFSETS.1 - OFFSETS.0) / (OFFSETS.2 - 1) as f64, 2),
            front.evaluated,
            front.feasible,
            front.lift_off,
            front.refused,
            problem.name,
            fix(100.0 * problem.operating.slip, 1)
        ),
        format!(
            "Limits: max sinkage (idler, road wheels, sprocket) ≤ 100 mm and mean pressure ≤ 17 kPa, so 2BL ≥ W/17 \
             = {} m² at W = {} kN. Each point is the best design with 2BL at most its abscissa.",
            fix(w_min, 3),
            num(d.weight_kn)
        ),
    ];
    if front.points.is_empty() {
        notes.push("No design on the grid keeps the limits: the front is empty.".into());
    }
    // The best grid design at the problem's own footprint, for comparison.
    if let Some(k) = front.points.iter().rposition(|p| p.0 <= perf.footprint_m2 + 1e-9) {
        let (f, eta) = front.points[k];
        let b = front.designs[k];
        notes.push(format!(
            "Best grid design with 2BL ≤ {} m²: B = {} m, L = {} m, e = {} m, η = {} %.",
            num(f),
            num(b.track_width_m),
            num(b.contact_length_m),
            num(b.cg_offset_m).replace('-', "−"),
            fix(100.0 * eta, 2)
        ));
    }
    tradeoff(
        &format!("Efficiency–footprint trade-off of {} (grid search)", problem.name),
        "best η with 2BL ≤ footprint (grid search over B × L × e)",
        &front.points,
        &markers,
        &notes,
    )
}

/// The solver's front is drawn for `{"maximize": "tractive_efficiency"}` only.
pub fn check_front_objective(spec: &crate::opt::spec::OptSpec) -> Result<()> {
    if !spec.objective.quantity.is(crate::model::Metric::TractiveEfficiency)
        || spec.objective.sense != crate::opt::spec::Sense::Maximize
    {
        return Err(Error::input(
            &spec.problem.file,
            "objective",
            "the solver's trade-off front needs {\"maximize\": \"tractive_efficiency\"}",
        ));
    }
    Ok(())
}

/// The `tradeoff` kind for an optimisation problem, from solved data: the solver's front
/// (`trackopt solve` under a sweep of footprint limits 2BL ≤ F, every other variable, limit and
/// the objective as in the problem; see [`crate::opt::front`]), with the unconstrained optimum
/// `best` and the problem's own design `given` marked.
pub fn plot_front(
    spec: &crate::opt::spec::OptSpec,
    best: &crate::opt::solve::Optimum,
    given: &crate::opt::given::Given,
    limits: &[f64],
    front: &[crate::opt::front::FrontPoint],
) -> Result<Drawing> {
    use crate::opt::solve::Status;
    let problem = &spec.problem;
    check_front_objective(spec)?;
    let g = given;
    let mut markers = vec![TradeoffMarker {
        label: format!(
            "optimum: 2BL = {} m², η = {} % (B {} m, L {} m)",
            num(best.performance.footprint_m2),
            fix(100.0 * best.objective, 2),
            num(best.design.track_width_m),
            num(best.design.contact_length_m)
        ),
        footprint_m2: best.performance.footprint_m2,
        eta: best.objective,
        feasible: best.status != Status::Infeasible,
    }];
    if let Ok(p) = &g.performance {
        let which = if g.design == Design::table6() { "the paper's Table 6" } else { "the problem's design" };
        let broken: Vec<String> =
            g.broken.iter().map(|b| format!("{} = {}", b.name, crate::table::sig(b.value, 4))).collect();
        markers.push(TradeoffMarker {
            label: format!(
                "{which}: 2BL = {} m², η = {} %{}",
                num(p.footprint_m2),
                fix(100.0 * p.tractive_efficiency, 2),
                if broken.is_empty() {
                    ", keeps the limits".to_string()
                } else {
                    format!(", INFEASIBLE: {}", broken.join(", "))
                }
            ),
            footprint_m2: p.footprint_m2,
            eta: p.tractive_efficiency,
            feasible: broken.is_empty(),
        });
    }
    let points: Vec<(f64, f64)> = front.iter().map(|p| (p.footprint_limit_m2, p.objective)).collect();
    let notes = vec![format!(
        "Each point: trackopt solve of {} with the extra limit 2BL ≤ footprint ({} limits from W/17 = {} m² to {} m²), \
         every other variable, limit and the objective as in the problem; η at slip {} %.",
        problem.name,
        limits.len(),
        fix(spec.base.weight_kn / MAX_GROUND_PRESSURE_KPA, 3),
        fix(*limits.last().unwrap_or(&0.0), 3),
        fix(100.0 * best.slip, 1),
    )];
    tradeoff(
        &format!("Efficiency–footprint trade-off of {} (optimiser)", problem.name),
        "best η with 2BL ≤ footprint (trackopt solve)",
        &points,
        &markers,
        &notes,
    )
}
