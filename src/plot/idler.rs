//! `idler`: the paper's Figs. 7, 9 and 10. Track entry angle and sinkage against idler diameter
//! (Fig. 9), tractive efficiency against entry angle at several slips (Fig. 10, traced by varying
//! the idler diameter), and tractive efficiency and sprocket torque against sprocket pitch
//! diameter (Fig. 7). Where the paper's text gives a number, it is drawn as a point. The scans are
//! computed before this module sees them ([`crate::sweep::diameters::wheel_scans`]).

use super::figure::{Cell, Figure, Marker, Panel, Series, LIMIT_COLOUR, SERIES_COLOURS};
use super::{Drawing, Kind};
use crate::error::{Error, Result};
use crate::model::{Design, ModelError, Performance};
use crate::problem::Problem;
use crate::sweep::diameters::{DiameterScan as Scan, WheelScans, ENTRY_ANGLE_SLIPS};
use crate::table::{fix, num};

fn curve(s: &Scan, get: fn(&Performance) -> f64) -> Vec<(f64, f64)> {
    s.diameters.iter().zip(&s.rows).map(|(&x, r)| (x, r.as_ref().map_or(f64::NAN, get))).collect()
}

/// "0.20–0.28 m refused: the sprocket is buried (…)": one line per kind of refusal.
fn refusals(what: &str, s: &Scan) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut kinds: Vec<String> = Vec::new();
    for e in s.refused.iter().map(|r| &r.error) {
        let k = match e {
            ModelError::Buried { wheel, .. } => format!("the {wheel} is buried (sinkage ≥ its radius)"),
            other => other.to_string(),
        };
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    for k in kinds {
        let xs: Vec<f64> = s
            .refused
            .iter()
            .filter(|r| match &r.error {
                ModelError::Buried { wheel, .. } => k.contains(wheel),
                other => other.to_string() == k,
            })
            .map(|r| r.diameter_m)
            .collect();
        let (lo, hi) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max));
        out.push(format!(
            "{what} {}–{} m ({} points) left out: the model refuses them, {k}.",
            fix(lo, 2),
            fix(hi, 2),
            xs.len()
        ));
    }
    out
}

/// (a): the entry angle against the idler diameter (Fig. 9), with the paper's 78° at 0.40 m.
fn entry_angle_panel(idler: &Scan, d: &Design, is_table6: bool) -> Panel {
    let mut a = Panel::new(
        "(a) Entry angle vs idler diameter (Fig. 9)",
        "idler diameter D_fi, m",
        "track entry angle θ_fi, deg",
    );
    a.y_include.push(0.0);
    a.series.push(
        Series::line("model: entry angle θ_fi", SERIES_COLOURS[0], curve(idler, |p| p.entry_angle_deg)).markers(
            Marker::nth(0),
            10,
            0,
        ),
    );
    if is_table6 {
        a.series.push(
            Series::points("paper's text: 78° at 0.40 m", LIMIT_COLOUR, Marker::OpenDiamond, vec![(0.40, 78.0)])
                .size(5),
        );
    }
    a.series.push(Series::vref(format!("the problem's D_fi = {} m", num(d.idler_diameter_m)), d.idler_diameter_m));
    a.legend = true;
    a
}

/// (b): the three sinkages against the idler diameter (Fig. 9), with the mat thickness.
fn sinkage_panel(idler: &Scan, d: &Design) -> Panel {
    let mut b = Panel::new("(b) Sinkage vs idler diameter (Fig. 9)", "idler diameter D_fi, m", "sinkage, mm");
    b.y_include.push(0.0);
    type Get = fn(&Performance) -> f64;
    let sinkages: [(&str, Get); 3] = [
        ("under the idler z_fi", |p| 1000.0 * p.sinkage_front_m),
        ("main part z_mp", |p| 1000.0 * p.sinkage_main_m),
        ("under the sprocket z_rs", |p| 1000.0 * p.sinkage_rear_m),
    ];
    for (k, (name, get)) in sinkages.iter().enumerate() {
        b.series.push(Series::line(*name, SERIES_COLOURS[k], curve(idler, *get)).markers(Marker::nth(k), 10, 3 * k));
    }
    b.series.push(Series::hlimit("mat thickness 100 mm", 100.0));
    b.series.push(Series::vref("the problem's D_fi", d.idler_diameter_m));
    b.legend = true;
    b
}

/// (c): efficiency against entry angle at several slips (Fig. 10), traced by the idler diameter.
fn efficiency_entry_panel(at_slips: &[Scan], is_table6: bool) -> Panel {
    let mut c = Panel::new(
        "(c) Efficiency vs entry angle (Fig. 10)",
        "track entry angle θ_fi, deg",
        "tractive efficiency η, %",
    );
    for (k, (s, sc)) in ENTRY_ANGLE_SLIPS.iter().zip(at_slips).enumerate() {
        let pts = sc
            .rows
            .iter()
            .map(|r| r.as_ref().map_or((f64::NAN, f64::NAN), |p| (p.entry_angle_deg, 100.0 * p.tractive_efficiency)))
            .collect();
        c.series.push(Series::line(format!("slip {} %", fix(100.0 * s, 0)), SERIES_COLOURS[k], pts).markers(
            Marker::nth(k),
            10,
            2 * k,
        ));
    }
    if is_table6 {
        c.series.push(
            Series::points(
                "paper's text: 70.5 % at 78°, 18 % slip",
                LIMIT_COLOUR,
                Marker::OpenDiamond,
                vec![(78.0, 70.5)],
            )
            .size(5),
        );
    }
    c.legend = true;
    c
}

/// (d): efficiency against the sprocket pitch diameter (Fig. 7).
fn efficiency_sprocket_panel(sprocket: &Scan, d: &Design, working: &str, is_table6: bool) -> Panel {
    let mut e = Panel::new(
        "(d) Efficiency vs sprocket diameter (Fig. 7)",
        "sprocket pitch diameter D_rs, m",
        "tractive efficiency η, %",
    );
    e.series.push(
        Series::line(
            format!("model, {working}"),
            SERIES_COLOURS[0],
            curve(sprocket, |p| 100.0 * p.tractive_efficiency),
        )
        .markers(Marker::nth(0), 10, 0),
    );
    if is_table6 {
        e.series.push(
            Series::points(
                "paper's text: 71.25 % at D_rs/T_p = 4",
                LIMIT_COLOUR,
                Marker::OpenDiamond,
                vec![(0.40, 71.25)],
            )
            .size(5),
        );
    }
    e.series.push(Series::vref(
        format!("the problem's D_rs = {} m", num(d.sprocket_pitch_diameter_m)),
        d.sprocket_pitch_diameter_m,
    ));
    e.legend = true;
    e
}

/// (e): the straight-running sprocket torque against the sprocket pitch diameter (Fig. 7).
fn torque_panel(sprocket: &Scan, d: &Design, working: &str) -> Panel {
    let mut f = Panel::new(
        "(e) Sprocket torque vs sprocket diameter (Fig. 7)",
        "sprocket pitch diameter D_rs, m",
        "sprocket torque Q, kN·m",
    );
    f.y_include.push(0.0);
    f.series.push(
        Series::line(
            format!("model (Eq. 29), {working}"),
            SERIES_COLOURS[1],
            curve(sprocket, |p| p.sprocket_torque_knm),
        )
        .markers(Marker::nth(1), 10, 0),
    );
    f.series.push(Series::vref("the problem's D_rs", d.sprocket_pitch_diameter_m));
    f.legend = true;
    f
}

/// The notes cell: the problem, what the model and the paper disagree on, and the refused diameters.
fn notes(problem: &Problem, working: &str, idler: &Scan, sprocket: &Scan) -> Vec<String> {
    let d = problem.design;
    let mut notes = vec![
        format!(
            "{}: e = {} m, W = {} kN, terrain {}, model `{}`; (a), (b), (d), (e) at the problem's {working}.",
            problem.name,
            num(d.cg_offset_m),
            num(d.weight_kn),
            problem.preset.as_ref().map_or("as given", |p| p.name),
            problem.variant.name()
        ),
        "Sinkage does not depend on the idler diameter in the model (Eq. 1–4): the paper's Fig. 9 has it falling. \
         Eq. 6 gives about 60° at 100 mm sinkage with a 0.40 m idler, not the paper's 78° (docs/MODEL.md §8)."
            .to_string(),
        "The paper's 4900 N·m (Figs. 7–8) is the torque in a turn, which the paper does not model; (e) is the \
         straight-running torque of Eq. 29."
            .to_string(),
    ];
    notes.extend(refusals("Idler diameters", idler));
    notes.extend(refusals("Sprocket diameters", sprocket));
    notes
}

/// Draws the idler figure of `problem` from its scans ([`crate::sweep::diameters::wheel_scans`]).
pub fn plot(problem: &Problem, scans: &WheelScans) -> Result<Drawing> {
    let slip = problem.operating.slip;
    let d = problem.design;
    let (idler, sprocket, at_slips) = (&scans.idler, &scans.sprocket, &scans.idler_at_slips);
    if at_slips.len() != ENTRY_ANGLE_SLIPS.len() {
        return Err(Error::Argument(format!(
            "idler figure: {} scans at the entry-angle slips, not {}",
            at_slips.len(),
            ENTRY_ANGLE_SLIPS.len()
        )));
    }
    let working = format!("slip {} %", fix(100.0 * slip, 1));
    let is_table6 = d == Design::table6();
    let notes = notes(problem, &working, idler, sprocket);
    let fig = Figure {
        kind: Kind::Idler.into(),
        title: format!("Idler and sprocket size: entry angle, sinkage, efficiency and torque, {}", problem.name),
        cols: 3,
        cell: (470, 340),
        cells: vec![
            Cell::Panel(Box::new(entry_angle_panel(idler, &d, is_table6))),
            Cell::Panel(Box::new(sinkage_panel(idler, &d))),
            Cell::Panel(Box::new(efficiency_entry_panel(at_slips, is_table6))),
            Cell::Panel(Box::new(efficiency_sprocket_panel(sprocket, &d, &working, is_table6))),
            Cell::Panel(Box::new(torque_panel(sprocket, &d, &working))),
            Cell::Legend { heading: "Notes".into(), entries: vec![], notes },
        ],
        legend: vec![],
        notes: vec![],
    };
    super::figure::draw(&fig)
}
