//! Text reports: the design laid out like the paper's Table 6 and the performance grouped like
//! the paper (sinkage, angles, slips, thrust, resistance, power). Shared by `eval` and `solve`.

use crate::model::{Design, Metric, Performance, Terrain, TERRAIN_FIELDS};
use crate::table::{num, sig, Table};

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

/// Performance tables, one column per (label, performance), one section per physical piece.
/// `mark(name, column)` may return a marker appended to a cell (e.g. a broken limit).
pub fn performance_tables(columns: &[(&str, &Performance)], mark: &dyn Fn(&str, usize) -> String) -> String {
    let mut out = String::new();
    for (title, names) in PERFORMANCE_SECTIONS {
        out.push_str(&format!("### {title}\n\n"));
        let mut header = vec!["quantity", "metric", "unit", "equation"];
        header.extend(columns.iter().map(|(l, _)| *l));
        let mut t = Table::new(&header);
        for id in *names {
            let m = id.info();
            let mut row =
                vec![m.description.to_string(), format!("`{}`", m.name), m.unit.to_string(), m.equation.to_string()];
            for (k, (_, p)) in columns.iter().enumerate() {
                row.push(format!("{}{}", format_metric((m.get)(p)), mark(m.name, k)));
            }
            t.row(row);
        }
        out.push_str(&t.render());
        out.push('\n');
    }
    out
}

/// The design laid out like the paper's Table 6 (vehicle parameters, then track parameters), one
/// column per design.
pub fn design_tables(columns: &[(&str, &Design)]) -> String {
    type Row = (&'static str, &'static str, fn(&Design) -> String);
    let vehicle: &[Row] = &[
        ("Total weight including payload, kN", "W", |d| num(d.weight_kn)),
        ("Travelling speed, km/h", "v_t", |d| num(d.speed_kmh)),
        ("Transmission efficiency", "μ_t", |d| num(d.transmission_efficiency)),
        ("Centre of gravity behind contact mid-point, m", "e", |d| num(d.cg_offset_m)),
        ("Centre of gravity, x coordinate (sprocket at 0), m", "x_cg", |d| {
            num(d.cg_offset_m - d.contact_length_m / 2.0)
        }),
        ("Centre of gravity, y coordinate, m", "y_cg", |d| num(d.cg_height_m)),
        ("Sprocket pitch diameter, m", "D_rs", |d| num(d.sprocket_pitch_diameter_m)),
        ("Sprocket teeth", "z", |d| d.sprocket_teeth.map_or("–".into(), |z| z.to_string())),
        ("Idler diameter, m", "D_fi", |d| num(d.idler_diameter_m)),
        ("Idler centre, x coordinate, m", "x_cfi", |d| num(-d.contact_length_m)),
        ("Idler centre, y coordinate, m", "y_cfi", |d| {
            num(crate::model::geometry::idler_center_y_m(d.idler_diameter_m, d.sprocket_pitch_diameter_m))
        }),
        ("Number of road wheels (each side)", "n", |d| d.road_wheels.to_string()),
        ("Road-wheel diameter, m", "D_r", |d| num(d.road_wheel_diameter_m)),
        ("Road-wheel gap, m", "G", |d| num(d.road_wheel_gap_m)),
        ("Road-wheel spacing, m", "S_r", |d| num(d.road_wheel_diameter_m + d.road_wheel_gap_m)),
        ("Number of supporting rollers (each side)", "n_s", |d| d.support_rollers.to_string()),
        ("Supporting rollers diameter, m", "D_s", |d| {
            if d.support_rollers == 0 {
                "–".into()
            } else {
                num(d.support_roller_diameter_m)
            }
        }),
    ];
    let track: &[Row] = &[
        ("Track total length (each side), m", "L_c", |d| {
            num(crate::model::geometry::track_length_m(
                d.contact_length_m,
                d.idler_diameter_m,
                d.sprocket_pitch_diameter_m,
            ))
        }),
        ("Track pitch, m", "T_p", |d| num(d.track_pitch_m)),
        ("Track width, m", "B", |d| num(d.track_width_m)),
        ("Track ground contact length, m", "L", |d| num(d.contact_length_m)),
        ("Road-wheel spacing to track pitch", "S_r/T_p", |d| {
            num((d.road_wheel_diameter_m + d.road_wheel_gap_m) / d.track_pitch_m)
        }),
        ("Sprocket speed fluctuation, %", "δ", |d| {
            sig(100.0 * crate::model::geometry::speed_fluctuation(d.track_pitch_m, d.sprocket_pitch_diameter_m), 3)
        }),
        ("Grouser height, m", "H", |d| num(d.grouser_height_m)),
    ];
    let mut out = String::new();
    for (title, rows) in [("Vehicle parameters", vehicle), ("Track parameters", track)] {
        out.push_str(&format!("### {title}\n\n"));
        let mut header = vec!["parameter", "symbol"];
        header.extend(columns.iter().map(|(l, _)| *l));
        let mut t = Table::new(&header);
        for (label, symbol, get) in rows {
            let mut row = vec![label.to_string(), symbol.to_string()];
            row.extend(columns.iter().map(|(_, d)| get(d)));
            t.row(row);
        }
        out.push_str(&t.render());
        out.push('\n');
    }
    out
}

/// The terrain as a table.
pub fn terrain_table(terrain: &Terrain) -> String {
    let mut t = Table::new(&["parameter", "value"]);
    for (name, v) in TERRAIN_FIELDS.iter().zip(terrain.values()) {
        t.row([format!("`{name}`"), sig(v, 5)]);
    }
    t.row(["`shear_law`".to_string(), terrain.shear_law.name().to_string()]);
    t.render()
}

/// An empty table of prediction statistics (the columns of the paper's Tables 4–5 and more).
pub fn scores_header() -> Table {
    Table::new(&["quantity", "prediction", "n", "mean", "SD", "SE", "t", "p (two-sided)", "RMSE", "MAE", "R²"])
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
