//! The `coverage` kind: the payload-coverage front of a place ([`crate::place`]), the objective
//! against the required `go_area_share` from 0 to 1, each point a verified solve, with the
//! given design and the deterministic optimum marked on the same place.

use super::figure::{Cell, Figure, Panel, Series};
use super::{Drawing, Kind, Marker, SERIES_COLOURS};
use crate::error::Result;
use crate::place::CoverageFront;

/// Draws a payload-coverage front.
pub fn draw(c: &CoverageFront) -> Result<Drawing> {
    let eta = c.objective == "tractive_efficiency";
    let (scale, unit) = if eta { (100.0, "%") } else { (1.0, c.unit) };
    let name = if eta { "tractive efficiency η".to_string() } else { format!("`{}`", c.objective) };
    let mut p = Panel::new(
        "Optimal objective against the share of the place it must go on",
        format!("required go_area_share (units with P(GO) ≥ {} by the interval's lower bound), %", c.confidence),
        format!("optimal {name}, {unit}"),
    );
    let solved: Vec<(f64, f64)> =
        c.points.iter().filter_map(|q| q.objective.map(|f| (100.0 * q.required_share, scale * f))).collect();
    // The front is a staircase: a required share between two points' shares needs the next one's
    // cover set.
    let mut steps = Vec::with_capacity(2 * solved.len());
    for (k, &(x, y)) in solved.iter().enumerate() {
        if k > 0 {
            steps.push((solved[k - 1].0, y));
        }
        steps.push((x, y));
    }
    p.series.push(Series::line("verified optimum for the required share", SERIES_COLOURS[0], steps));
    p.series.push(
        Series::points("a solve: the units covered, verified", SERIES_COLOURS[0], Marker::Circle, solved).no_legend(),
    );
    if let Some((share, f)) = c.deterministic {
        p.series.push(
            Series::points(
                format!("deterministic optimum (limits at the problem's terrain): goes on {:.1} %", 100.0 * share),
                SERIES_COLOURS[1],
                Marker::Diamond,
                vec![(100.0 * share, scale * f)],
            )
            .size(6),
        );
    }
    if let Some((share, f)) = c.given {
        p.series.push(
            Series::points(
                format!("given design (problem file): goes on {:.1} %", 100.0 * share),
                SERIES_COLOURS[2],
                Marker::Square,
                vec![(100.0 * share, scale * f)],
            )
            .size(6),
        );
    }
    if let Some(r) = c.requirement {
        p.series.push(Series::vlimit(format!("the problem's requirement, {:.0} %", 100.0 * r), 100.0 * r));
    }
    p.legend = true;
    let unmet: Vec<String> = c
        .points
        .iter()
        .filter(|q| q.objective.is_none())
        .map(|q| format!("{:.1} %", 100.0 * q.required_share))
        .collect();
    let mut notes = vec![format!(
        "Each point: the units in order of difficulty at the deterministic optimum ({}), the first k covered, one chance \
         constraint per unit, the optimum verified on fresh draws per unit.",
        c.order.join(", ")
    )];
    if !unmet.is_empty() {
        notes.push(format!("No verified design covers {}.", unmet.join(", ")));
    }
    let fig = Figure {
        kind: Kind::Coverage.into(),
        title: format!("Payload-coverage front: {}", c.name),
        cols: 1,
        cell: (900, 520),
        cells: vec![Cell::Panel(Box::new(p))],
        legend: vec![],
        notes,
    };
    super::figure::draw(&fig)
}
