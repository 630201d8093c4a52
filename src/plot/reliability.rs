//! The `reliability` kind: the price of reliability, the optimal objective against the target of
//! a chance constraint ([`crate::opt::reliability`]) from 0.5 to 0.99, each point a verified
//! chance-constrained `solve`, with the deterministic optimum and the given design's reliability
//! marked.

use super::figure::{Cell, Figure, Panel, Series};
use super::{Drawing, Kind, Marker, SERIES_COLOURS};
use crate::error::Result;
use crate::model::Metric;
use crate::opt::reliability::Curve;
use crate::opt::spec::OptSpec;

/// Draws a price-of-reliability curve of `spec` (the problem at its own target).
pub fn draw(spec: &OptSpec, c: &Curve) -> Result<Drawing> {
    let m = spec.objective.quantity;
    let eta = m.is(Metric::TractiveEfficiency);
    let (scale, unit) = if eta { (100.0, "%") } else { (1.0, m.unit()) };
    let name = if eta { "tractive efficiency η".to_string() } else { format!("`{}`", m.name()) };
    let mut p = Panel::new(
        "Optimal objective against the reliability target",
        "target: probability that every terrain-dependent limit holds, %",
        format!("optimal {name}, {unit}"),
    );
    let line: Vec<(f64, f64)> =
        c.points.iter().filter_map(|q| q.objective.map(|f| (100.0 * q.target, scale * f))).collect();
    p.series.push(Series::line("chance-constrained optimum (verified)", SERIES_COLOURS[0], line).markers(
        Marker::Circle,
        1,
        0,
    ));
    if let Some((pd, fd)) = c.deterministic {
        p.series.push(
            Series::points(
                format!("deterministic optimum (limits at the design terrain): holds on {:.1} %", 100.0 * pd),
                SERIES_COLOURS[1],
                Marker::Diamond,
                vec![(100.0 * pd, scale * fd)],
            )
            .size(6),
        );
    }
    if let Some(g) = &c.given {
        let breaks = if g.broken.is_empty() {
            String::new()
        } else {
            format!(" (and it breaks {} on any terrain)", g.broken.join(", "))
        };
        p.series.push(
            Series::points(
                format!(
                    "given design (problem file): terrain-dependent limits hold on {:.1} %{breaks}",
                    100.0 * g.achieved
                ),
                SERIES_COLOURS[2],
                Marker::Square,
                vec![(100.0 * g.achieved, scale * g.objective)],
            )
            .size(6),
        );
    }
    if let Some(t) = c.problem_target {
        p.series.push(Series::vlimit(format!("the problem's target, {:.0} %", 100.0 * t), 100.0 * t));
    }
    p.legend = true;
    let unmet: Vec<String> =
        c.points.iter().filter(|q| q.objective.is_none()).map(|q| format!("{:.1} %", 100.0 * q.target)).collect();
    let ch = spec.chance.as_ref().expect("a reliability section");
    let set = ch.model.settings;
    let mut notes = vec![
        format!(
            "Each point: a chance-constrained solve (sample-average approximation on {} terrain draws, seed {}, smoothed \
             quantile), verified by a fresh Monte Carlo of {} draws (seed {}); terrain from the sensitivity distributions.",
            set.samples,
            set.seed,
            set.verify_samples,
            set.verify_seed()
        ),
        "Below the deterministic optimum's own reliability the chance constraint allows more than the limits at the \
         design terrain do (that terrain is the stiffness mean − 1 SD)."
            .to_string(),
    ];
    if !unmet.is_empty() {
        notes.push(format!("No design meets the target at {}.", unmet.join(", ")));
    }
    let fig = Figure {
        kind: Kind::Reliability.into(),
        title: format!("Price of reliability: {}", spec.problem.name),
        cols: 1,
        cell: (900, 520),
        cells: vec![Cell::Panel(Box::new(p))],
        legend: vec![],
        notes,
    };
    super::figure::draw(&fig)
}
