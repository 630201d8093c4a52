//! The wheel-size curves of the `idler` figure (the paper's Figs. 7, 9 and 10): the model over a
//! grid of idler diameters (at the problem's slip and at several slips) and of sprocket pitch
//! diameters, with each diameter the model refuses and why. [`crate::plot::idler`] draws them.

use serde::{Serialize, Serializer};

use super::linspace;
use crate::model::{evaluate, Design, ModelError, Operating, Performance};
use crate::problem::Problem;

/// Idler and sprocket pitch diameters swept, m.
pub const DIAMETER_RANGE: (f64, f64) = (0.20, 0.80);
/// Slips of the η-against-entry-angle curves (the paper's 5–20 %).
pub const ENTRY_ANGLE_SLIPS: [f64; 4] = [0.05, 0.10, 0.15, 0.20];
/// Points of the diameter grid.
pub const DIAMETER_POINTS: usize = 61;

/// A diameter the model refuses, and why (its message in the JSON).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Refusal {
    pub diameter_m: f64,
    #[serde(serialize_with = "as_message")]
    pub error: ModelError,
}

fn as_message<S: Serializer>(e: &ModelError, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_str(e)
}

/// The model over a grid of one diameter, every other field as the problem's.
#[derive(Clone, Debug, Serialize)]
pub struct DiameterScan {
    /// The slip of every point.
    pub slip: f64,
    /// The diameters, m.
    pub diameters: Vec<f64>,
    /// The performance at each diameter; `None` where the model refuses it (see `refused`).
    pub rows: Vec<Option<Performance>>,
    pub refused: Vec<Refusal>,
}

/// Which diameter a scan moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wheel {
    /// The idler diameter D_fi.
    Idler,
    /// The sprocket pitch diameter D_rs.
    Sprocket,
}

/// The model over [`DIAMETER_RANGE`] of `wheel`'s diameter at `slip`.
pub fn diameter_scan(problem: &Problem, wheel: Wheel, slip: f64) -> DiameterScan {
    let diameters = linspace(DIAMETER_RANGE.0, DIAMETER_RANGE.1, DIAMETER_POINTS);
    let mut refused = Vec::new();
    let rows = diameters
        .iter()
        .map(|&x| {
            let mut d: Design = problem.design;
            match wheel {
                Wheel::Idler => d.idler_diameter_m = x,
                Wheel::Sprocket => d.sprocket_pitch_diameter_m = x,
            }
            match evaluate(&d, &problem.terrain, &Operating { slip }, problem.variant) {
                Ok(p) => Some(p),
                Err(error) => {
                    refused.push(Refusal { diameter_m: x, error });
                    None
                }
            }
        })
        .collect();
    DiameterScan { slip, diameters, rows, refused }
}

/// The scans of the `idler` figure.
#[derive(Clone, Debug, Serialize)]
pub struct WheelScans {
    /// The idler diameter at the problem's slip.
    pub idler: DiameterScan,
    /// The sprocket pitch diameter at the problem's slip.
    pub sprocket: DiameterScan,
    /// The idler diameter at each of [`ENTRY_ANGLE_SLIPS`].
    pub idler_at_slips: Vec<DiameterScan>,
}

/// The scans of the `idler` figure of `problem`.
pub fn wheel_scans(problem: &Problem) -> WheelScans {
    let slip = problem.operating.slip;
    WheelScans {
        idler: diameter_scan(problem, Wheel::Idler, slip),
        sprocket: diameter_scan(problem, Wheel::Sprocket, slip),
        idler_at_slips: ENTRY_ANGLE_SLIPS.iter().map(|&s| diameter_scan(problem, Wheel::Idler, s)).collect(),
    }
}
