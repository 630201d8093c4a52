//! `tradeoff`: the best tractive efficiency at each footprint 2BL (a proxy for track mass and
//! cost), with designs marked on it.
//!
//! [`tradeoff`] draws any front as plain data; the optimiser can feed it its own. [`grid_front`]
//! is the stand-in the `tradeoff` kind draws today: a plain grid search over B × L × e with the
//! other fields at the problem's values, keeping designs with max sinkage ≤ 100 mm and mean
//! pressure ≤ 17 kPa. The figure says so.

use super::figure::{Cell, Figure, Marker, Panel, Series, SERIES_COLOURS};
use super::{linspace, Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::{evaluate, evaluate_unchecked, Design, ModelError, Operating, Performance};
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

/// Limits of the grid search (docs/MODEL.md §6).
pub const MAX_SINKAGE_M: f64 = 0.10;
pub const MAX_GROUND_PRESSURE_KPA: f64 = 17.0;
/// The grid: B and L over the paper's ranges, e over ±0.30 m.
pub const WIDTHS: (f64, f64, usize) = (0.20, 0.40, 21);
pub const LENGTHS: (f64, f64, usize) = (1.30, 2.20, 37);
pub const OFFSETS: (f64, f64, usize) = (-0.30, 0.30, 61);
/// Footprint limits of the front, m², every 0.02.
pub const FOOTPRINT_STEP_M2: f64 = 0.02;

/// The grid-search front.
#[derive(Clone, Debug)]
pub struct GridFront {
    /// (footprint limit 2BL, m²; best η, fraction) for each limit that some design meets.
    pub points: Vec<(f64, f64)>,
    /// The best design at each point.
    pub designs: Vec<Design>,
    pub evaluated: usize,
    pub feasible: usize,
    /// Designs the model refuses because the track lifts off (|6e/L| > 1).
    pub lift_off: usize,
    /// Designs the model refuses otherwise (a buried idler or sprocket).
    pub refused: usize,
}

/// Whether a performance keeps the grid search's limits.
pub fn keeps_limits(p: &Performance) -> bool {
    p.max_sinkage_m <= MAX_SINKAGE_M + 1e-12 && p.ground_pressure_kpa <= MAX_GROUND_PRESSURE_KPA + 1e-12
}

/// The best η at the problem's slip for each footprint limit 2BL ≤ F, by grid search over B × L × e.
pub fn grid_front(problem: &Problem) -> Result<GridFront> {
    problem.terrain.check().map_err(|e| Error::model(&problem.file, e))?;
    let slip = problem.operating.slip;
    let mut candidates: Vec<(f64, f64, Design)> = Vec::new();
    let (mut evaluated, mut lift_off, mut refused) = (0, 0, 0);
    for b in linspace(WIDTHS.0, WIDTHS.1, WIDTHS.2) {
        for l in linspace(LENGTHS.0, LENGTHS.1, LENGTHS.2) {
            for e in linspace(OFFSETS.0, OFFSETS.1, OFFSETS.2) {
                evaluated += 1;
                let d = Design { track_width_m: b, contact_length_m: l, cg_offset_m: e, ..problem.design };
                match d.check() {
                    Ok(()) => {}
                    Err(ModelError::LiftOff { .. }) => {
                        lift_off += 1;
                        continue;
                    }
                    Err(_) => {
                        refused += 1;
                        continue;
                    }
                }
                match evaluate_unchecked(&d, &problem.terrain, slip, problem.variant) {
                    Ok(p) if keeps_limits(&p) => candidates.push((p.footprint_m2, p.tractive_efficiency, d)),
                    Ok(_) => {}
                    Err(_) => refused += 1,
                }
            }
        }
    }
    let feasible = candidates.len();
    let lo = 2.0 * WIDTHS.0 * LENGTHS.0;
    let hi = 2.0 * WIDTHS.1 * LENGTHS.1;
    let n = ((hi - lo) / FOOTPRINT_STEP_M2 + 1e-9).floor() as usize;
    let (mut points, mut designs) = (Vec::new(), Vec::new());
    for k in 0..=n {
        let f = ((lo + k as f64 * FOOTPRINT_STEP_M2) * 1e9).round() / 1e9;
        let best =
            candidates.iter().filter(|c| c.0 <= f + 1e-9).fold(
                None,
                |best: Option<&(f64, f64, Design)>, c| match best {
                    Some(b) if b.1 >= c.1 => Some(b),
                    _ => Some(c),
                },
            );
        if let Some(b) = best {
            points.push((f, b.1));
            designs.push(b.2);
        }
    }
    Ok(GridFront { points, designs, evaluated, feasible, lift_off, refused })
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

/// The `tradeoff` kind: [`grid_front`] with the problem's design marked.
pub fn plot(problem: &Problem) -> Result<Drawing> {
    let front = grid_front(problem)?;
    let op = Operating { slip: problem.operating.slip };
    let perf = evaluate(&problem.design, &problem.terrain, &op, problem.variant)
        .map_err(|e| Error::model(&problem.file, e))?;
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
