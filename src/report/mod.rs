//! Reports: the document every report is built as ([`Doc`]), its writers (terminal text and
//! Markdown in [`mod@write`], a self-contained HTML page in [`html`]), and the tables the reports share:
//! the design laid out like the paper's Table 6 and the performance grouped like the paper
//! (sinkage, angles, slips, thrust, resistance, power).

pub mod calibration;
pub mod doc;
pub mod html;
pub mod map_page;
pub mod write;

pub use doc::{Block, Cell, Column, Doc, Figure, Inline, Item, Keep, Table};
pub use html::HtmlOptions;
pub use write::TextOptions;

use crate::model::{Design, Metric, Performance, Terrain, TerrainField};
use crate::table::{num, sig};

/// The performance metrics shown in reports, grouped like the paper.
pub const PERFORMANCE_SECTIONS: &[(&str, &[Metric])] = &[
    (
        "Pressure and sinkage (Eq. 1–4)",
        &[
            Metric::GroundPressureKpa,
            Metric::PressureFrontKpa,
            Metric::PressureRearKpa,
            Metric::PeakGroundPressureKpa,
            Metric::MeanMaximumPressureKpa,
            Metric::SinkageFrontM,
            Metric::SinkageMainM,
            Metric::SinkageRearM,
            Metric::MaxSinkageM,
        ],
    ),
    (
        "Angles and contact arcs (Eq. 5–7)",
        &[
            Metric::TrimAngleDeg,
            Metric::EntryAngleDeg,
            Metric::ExitAngleDeg,
            Metric::ArcLengthFrontM,
            Metric::ArcLengthRearM,
        ],
    ),
    ("Slip (Eq. 8–11)", &[Metric::Slip, Metric::SlipFront, Metric::SlipMain, Metric::SlipRear]),
    (
        "Thrust (Eq. 12–20)",
        &[Metric::GrouserAngleDeg, Metric::ThrustFrontKn, Metric::ThrustMainKn, Metric::ThrustRearKn, Metric::ThrustKn],
    ),
    (
        "Motion resistance (Eq. 21–28)",
        &[
            Metric::CompactionKn,
            Metric::BulldozingKn,
            Metric::InternalKn,
            Metric::ResistanceKn,
            Metric::MotionResistanceCoeff,
        ],
    ),
    (
        "Drawbar pull, power and efficiency (Eq. 29–33)",
        &[
            Metric::DrawbarPullKn,
            Metric::DrawbarPullCoeff,
            Metric::EnginePowerKw,
            Metric::DrawbarPowerKw,
            Metric::TractiveEfficiency,
            Metric::SprocketTorqueKnm,
            Metric::SprocketSpeedRpm,
            Metric::SprocketPowerKw,
        ],
    ),
    (
        "Sprocket and road wheels (Eq. 34–36)",
        &[
            Metric::SpeedFluctuation,
            Metric::SprocketToPitch,
            Metric::RoadWheelSpacingM,
            Metric::WheelSpacingToPitch,
            Metric::MaxRoadWheels,
            Metric::RoadWheelSpareSlots,
            Metric::RoadWheelFitM,
            Metric::FootprintM2,
            Metric::CgOffsetRatio,
            Metric::TurningResistanceKnm,
        ],
    ),
];

/// Formats a metric value for a report (4 significant figures, plain notation).
pub fn format_metric(value: f64) -> String {
    sig(value, 4)
}

/// Performance tables, one per physical piece (a level-3 heading each), one value column per
/// (label, performance). `broken(metric, column)` marks a cell that breaks a limit.
pub fn performance_tables(doc: &mut Doc, columns: &[(&str, &Performance)], broken: &dyn Fn(Metric, usize) -> bool) {
    for (title, names) in PERFORMANCE_SECTIONS {
        doc.heading(3, *title);
        let mut cols = vec![
            Column::text("quantity"),
            Column::text("metric").wide(),
            Column::text("unit"),
            Column::text("equation").wide(),
        ];
        cols.extend(columns.iter().map(|(l, _)| Column::number(*l)));
        let mut t = Table::new(cols);
        for id in *names {
            let m = id.info();
            let mut row: Vec<Cell> =
                vec![m.description.into(), format!("`{}`", m.name).into(), m.unit.into(), m.equation.into()];
            for (k, (_, p)) in columns.iter().enumerate() {
                let v = format_metric((m.get)(p));
                row.push(if broken(*id, k) { Cell::broken(v) } else { v.into() });
            }
            t.row(row);
        }
        doc.table(t);
    }
}

/// One row of the Table 6 layout: label, symbol, unit and how to read it off a design.
type DesignRow = (&'static str, &'static str, &'static str, fn(&Design) -> String);

const VEHICLE_ROWS: &[DesignRow] = &[
    ("Total weight including payload", "W", "kN", |d| num(d.weight_kn)),
    ("Travelling speed", "v_t", "km/h", |d| num(d.speed_kmh)),
    ("Transmission efficiency", "μ_t", "-", |d| num(d.transmission_efficiency)),
    ("Centre of gravity behind contact mid-point", "e", "m", |d| num(d.cg_offset_m)),
    ("Centre of gravity, x coordinate (sprocket at 0)", "x_cg", "m", |d| num(d.cg_offset_m - d.contact_length_m / 2.0)),
    ("Centre of gravity, y coordinate", "y_cg", "m", |d| num(d.cg_height_m)),
    ("Sprocket pitch diameter", "D_rs", "m", |d| num(d.sprocket_pitch_diameter_m)),
    ("Sprocket teeth", "z", "-", |d| d.sprocket_teeth.map_or("–".into(), |z| z.to_string())),
    ("Idler diameter", "D_fi", "m", |d| num(d.idler_diameter_m)),
    ("Idler centre, x coordinate", "x_cfi", "m", |d| num(-d.contact_length_m)),
    ("Idler centre, y coordinate", "y_cfi", "m", |d| {
        num(crate::model::geometry::idler_center_y_m(d.idler_diameter_m, d.sprocket_pitch_diameter_m))
    }),
    ("Number of road wheels (each side)", "n", "-", |d| d.road_wheels.to_string()),
    ("Road-wheel diameter", "D_r", "m", |d| num(d.road_wheel_diameter_m)),
    ("Road-wheel gap", "G", "m", |d| num(d.road_wheel_gap_m)),
    ("Road-wheel spacing", "S_r", "m", |d| num(d.road_wheel_diameter_m + d.road_wheel_gap_m)),
    ("Number of supporting rollers (each side)", "n_s", "-", |d| d.support_rollers.to_string()),
    ("Supporting rollers diameter", "D_s", "m", |d| {
        if d.support_rollers == 0 {
            "–".into()
        } else {
            num(d.support_roller_diameter_m)
        }
    }),
];

const TRACK_ROWS: &[DesignRow] = &[
    ("Track total length (each side)", "L_c", "m", |d| {
        num(crate::model::geometry::track_length_m(d.contact_length_m, d.idler_diameter_m, d.sprocket_pitch_diameter_m))
    }),
    ("Track pitch", "T_p", "m", |d| num(d.track_pitch_m)),
    ("Track width", "B", "m", |d| num(d.track_width_m)),
    ("Track ground contact length", "L", "m", |d| num(d.contact_length_m)),
    ("Road-wheel spacing to track pitch", "S_r/T_p", "-", |d| {
        num((d.road_wheel_diameter_m + d.road_wheel_gap_m) / d.track_pitch_m)
    }),
    ("Sprocket speed fluctuation", "δ", "%", |d| {
        sig(100.0 * crate::model::geometry::speed_fluctuation(d.track_pitch_m, d.sprocket_pitch_diameter_m), 3)
    }),
    ("Grouser height", "H", "m", |d| num(d.grouser_height_m)),
];

/// The design laid out like the paper's Table 6: vehicle parameters, then track parameters, each
/// one table `parameter | symbol | <one column per design> | unit` under a level-3 heading.
pub fn design_tables(doc: &mut Doc, columns: &[(&str, &Design)]) {
    for (title, rows) in [("Vehicle parameters", VEHICLE_ROWS), ("Track parameters", TRACK_ROWS)] {
        doc.heading(3, title);
        let mut cols = vec![Column::text("parameter"), Column::text("symbol")];
        cols.extend(columns.iter().map(|(l, _)| Column::number(*l)));
        cols.push(Column::text("unit"));
        let mut t = Table::new(cols);
        for (label, symbol, unit, get) in rows {
            let mut row = vec![label.to_string(), symbol.to_string()];
            row.extend(columns.iter().map(|(_, d)| get(d)));
            row.push(if *unit == "-" { "–".to_string() } else { unit.to_string() });
            t.row(row);
        }
        doc.table(t);
    }
}

/// The terrain as a table.
pub fn terrain_table(terrain: &Terrain) -> Table {
    let mut t = Table::plain(&["parameter", "value"]);
    for f in TerrainField::ALL {
        t.row([format!("`{f}`"), sig(terrain.get(f), 5)]);
    }
    t.row(["`shear_law`".to_string(), terrain.shear_law.name().to_string()]);
    t
}

/// An empty table of prediction statistics (the columns of the paper's Tables 4–5 and more).
pub fn scores_header() -> Table {
    Table::plain(&["quantity", "prediction", "n", "mean", "SD", "SE", "t", "p (two-sided)", "RMSE", "MAE", "R²"])
}

/// One row of a [`scores_header`] table.
pub fn scores_row(t: &mut Table, quantity: &str, who: &str, s: &crate::stats::ErrorStats) {
    t.row([
        quantity.to_string(),
        who.to_string(),
        s.n.to_string(),
        sig(s.mean, 4),
        sig(s.sd, 4),
        sig(s.se, 4),
        sig(s.t, 4),
        sig(s.p_two_sided, 3),
        sig(s.rmse, 4),
        sig(s.mae, 4),
        sig(s.r2, 4),
    ]);
}

impl From<crate::table::Table> for Table {
    /// A legacy text table as a document table (every column always shown).
    fn from(t: crate::table::Table) -> Table {
        let (header, rows) = t.into_parts();
        let mut out = Table::plain(&header);
        for r in rows {
            out.row(r);
        }
        out
    }
}
