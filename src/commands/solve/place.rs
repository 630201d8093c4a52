//! The place section of a solve's report: what the place asks, the units covered and not, with
//! their verified P(GO), what covering the next unit costs, and the optimum beside the
//! deterministic optimum and the given design on the same place.

use crate::map::{MapDesign, Reach, Summary, UnitResult};
use crate::opt::spec::OptSpec;
use crate::place::{Goal, PlaceOutcome, Requirement};
use crate::report::{Doc, Item, Table};
use crate::table::{num, sig};

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x + 0.0)
}

/// The place's summary, first in the report.
pub fn summary(d: &mut Doc, p: &PlaceOutcome) {
    let asks = match (p.goal, p.requirement) {
        (Goal::MaxAreaShare, _) => "the largest `go_area_share`".to_string(),
        (_, Requirement::AreaShare(s)) => format!("`go_area_share` ≥ {}", num(s)),
        (_, Requirement::MinUnit(m)) => format!("`min_unit_p_go` ≥ {}", num(m)),
        (_, Requirement::Expected(e)) => format!("`expected_go_share` ≥ {}", num(e)),
    };
    let counted = p.units.iter().filter(|u| u.counted).count();
    let covered = p.units.iter().filter(|u| u.covered).count();
    let choice = if covered < p.units.len() {
        format!(
            " The solve held {covered} of the {} units (the shortest prefix of their order of difficulty at the \
             deterministic optimum that reaches the share); other cover sets of the same area were not searched.",
            p.units.len()
        )
    } else {
        String::new()
    };
    d.paragraph(format!(
        "**Place: {} of {} units counted, {} of the area** (`go_area_share`, verified on {} fresh draws per unit, \
         seed {}; a unit counts when the lower bound of its P(GO)'s 95 % interval is at least {}). The place asks \
         {asks}: {}. Expected GO share {}, least unit P(GO) {}.{choice}",
        counted,
        p.units.len(),
        pct(p.go_area_share),
        p.verify_samples,
        p.verify_seed,
        num(p.confidence),
        if p.meets_requirement { "met" } else { "**not met**" },
        pct(p.expected_go_share),
        sig(p.min_unit_p_go, 4),
    ));
}

/// The place's details: units, next unit, comparison, method.
pub fn doc(d: &mut Doc, spec: &OptSpec, p: &PlaceOutcome) {
    d.paragraph(format!(
        "Units: `{}` (relative to the problem file). GO is what `trackopt map --units` calls GO: {}. The limits that do not depend on the terrain \
         hold at the problem's design point as usual; `{}` is the objective.",
        p.units_file,
        p.go_rule,
        spec.objective.quantity.name()
    ));
    let mut t = Table::plain(&[
        "unit",
        "area, ha",
        "P(GO)",
        "95 % interval",
        "counted",
        "covered by the solve",
        "rule broken most",
    ]);
    for u in &p.units {
        t.row(vec![
            format!("`{}`", u.unit),
            u.area_ha.map_or("–".into(), |a| sig(a, 4)),
            format!("{:.4}", u.p_go),
            format!("{:.4} – {:.4}", u.p_go_low, u.p_go_high),
            if u.counted { "yes".into() } else { "**no**".to_string() },
            if u.covered { "yes".into() } else { "no".to_string() },
            u.most_broken.map_or("–".into(), |m| format!("`{m}` ({})", pct(u.most_broken_share))),
        ]);
    }
    d.table(t);
    let mut items = Vec::new();
    if let Some(n) = &p.next_unit {
        items.push(Item::new(match (n.objective, n.cost) {
            (Some(f), Some(c)) => format!(
                "Covering the next unit in the difficulty order, `{}` ({} ha), re-solved: `{}` {} (gives up {}), \
                 `go_area_share` {}.",
                n.unit,
                n.area_ha.map_or("–".into(), |a| sig(a, 4)),
                spec.objective.quantity.name(),
                sig(f, 5),
                sig(c, 3),
                n.go_area_share.map_or("–".into(), pct)
            ),
            _ => format!("Covering the next unit, `{}`, has no verified design.", n.unit),
        }));
    }
    if let Some(s) = p.largest_share {
        items.push(Item::new(format!("The largest `{}` a verified design reached: {}.", p.limited, pct(s))));
    }
    items.push(Item::new(format!(
        "Solved with one chance constraint per covered unit ({} draws per unit, seed {}, SAA level {:.4}, {} \
         verification round(s)); {} pipeline runs, {} model evaluations, {} QP solves.",
        p.samples, p.seed, p.saa_level, p.rounds, p.work.pipeline_runs, p.work.evaluations, p.work.qp_solves
    )));
    d.list(items);
    let mut c = Table::plain(&[
        "design",
        spec.objective.quantity.name(),
        "go_area_share",
        "expected_go_share",
        "min_unit_p_go",
    ]);
    for x in &p.compared {
        c.row(vec![
            x.label.to_string(),
            x.objective.map_or("–".into(), |f| sig(f, 5)),
            pct(x.go_area_share),
            pct(x.expected_go_share),
            sig(x.min_unit_p_go, 4),
        ]);
    }
    d.paragraph("The designs on the same place (the same verification draws):");
    d.table(c);
}

fn page_units(p: &PlaceOutcome) -> crate::report::map_page::PageUnits<'_> {
    crate::report::map_page::PageUnits {
        // As the problem file names it: the page reads the same from any folder.
        path: std::path::Path::new(&p.units_file),
        geojson: p.layer.geojson.is_some(),
        count: p.layer.specs.len(),
        shapes: &p.layer.shapes,
        area_sources: &p.layer.area_sources,
        crs: p.layer.crs.as_ref(),
    }
}

fn summary_of(units: &[UnitResult], confidence: f64) -> Summary {
    let s = crate::map::unit_shares(units, confidence);
    let none = Reach { field: "", lowest_go: None, highest_go: None };
    Summary {
        go_share: 0.0,
        area_go_share: s.area_go_share,
        area_go_share_low: s.area_go_share_low,
        confidence,
        area_mean_p_go: s.area_mean_p_go,
        reach: [none.clone(), none],
    }
}

/// `map.html` of `solve --out DIR` for a place: the map page of the place optimum, the
/// deterministic optimum and the given design, on the place's verification draws.
pub fn map_page(name: &str, p: &PlaceOutcome) -> String {
    use crate::report::map_page::{MapPage, PageLayer};
    let summaries: Vec<Summary> = p.maps.iter().map(|m| summary_of(&m.units, p.confidence)).collect();
    let designs: Vec<&MapDesign> = p.maps.iter().map(|m| &m.design).collect();
    crate::report::map_page::page(&MapPage {
        name,
        rule: &p.rule,
        samples: p.verify_samples,
        seed: p.verify_seed,
        confidence: p.confidence,
        layers: p
            .maps
            .iter()
            .zip(&summaries)
            .zip(designs)
            .map(|((m, s), design)| PageLayer { design, units: &m.units, summary: s })
            .collect(),
        units_layer: Some(page_units(p)),
    })
}

/// The plantation of the place optimum as an SVG (`None` without polygons).
pub fn plantation(p: &PlaceOutcome) -> Option<String> {
    p.maps.first().and_then(|m| crate::report::map_page::plantation_file(&page_units(p), &m.units))
}
