//! trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
//! their running gear.
//!
//! Start at the front door ([`api`], re-exported here): read a [`Problem`], then call [`solve`]
//! or another entry point with its options; every result serialises to the JSON the command
//! line prints.
//!
//! The modules, in dependency order (each uses only modules above it; the `trackopt` binary,
//! `src/main.rs` with its argument types in `src/cli`, sits on top and is the only user of clap
//! and indicatif, which come with the default feature `cli`; `tests/it/layering.rs` checks this):
//!
//! - [`model`]: the paper's model as `docs/MODEL.md` reads it, pure functions over typed inputs.
//! - [`error`]: the typed error of every input, model and runtime failure, and its exit code.
//! - [`tol`]: the feasibility tolerance and its per-limit scaling, shared by solver and reports.
//! - [`fd`]: finite differences (stencils, step rules, noise floor) for the SQP, calibration and sensitivity.
//! - [`io`]: reading text, parsing JSON with line and column, writing files atomically.
//! - [`version`]: `schema_version`, the version of every JSON result, and how a reader checks it.
//! - [`geotiff`]: single-band GeoTIFF rasters read and written in pure Rust (grid, CRS, nodata).
//! - [`progress`]: the trait through which long runs report progress and are asked to stop.
//! - [`table`]: Markdown tables and number formatting for the text reports.
//! - [`stats`]: distributions and the prediction statistics of the paper's Tables 4–5.
//! - [`problem`]: problem files, their sections' serde types ([`problem::schema`]), resolved and checked.
//! - [`control`]: stopping a long run: the time limit and cancellation (Ctrl-C, `KeyboardInterrupt`).
//! - [`data`]: measured data files (CSV) with row and column in every error.
//! - [`mod@sweep`]: slip curves, the slip of peak efficiency, and the slip point of an evaluation.
//! - [`gsa`]: global sensitivity: Sobol, Morris and Monte Carlo reliability over sampled inputs.
//! - [`uncertainty`]: the terrain distributions of `sensitivity` and of chance constraints.
//! - [`opt`]: the optimisation problem, the SQP and the solve pipeline, the footprint front, and
//!   chance-constrained design ([`opt::reliability`]).
//! - [`map`]: go/no-go mobility maps over terrain and P(GO) per terrain unit of a plantation.
//! - [`raster`]: P(GO) cell by cell on a counter-based stream of draws (rasters, `trackopt.p_go`).
//! - [`gis`]: terrain units as GIS layers: GeoJSON and WKT polygons, their CRS and area, and the
//!   GeoJSON written back with P(GO).
//! - [`place`]: design for a place: the design (or payload) that goes on a share of a
//!   plantation's units, solved with a chance constraint per covered unit and verified per unit.
//! - [`mod@sensitivity`]: local, one-at-a-time and global sensitivity around a chosen design.
//! - [`validate`]: the model against field measurements (the paper's Tables 2–5).
//! - [`report`]: the text tables shared by the reports (Table 6 layout, performance, scores).
//! - [`plot`]: the paper's figures drawn as SVG from model results and solved data.
//! - [`mod@calibrate`]: fitting terrain and vehicle parameters to measurements, with cross-validation.
//! - [`api`]: the front door: [`Problem`] in, [`evaluate`], [`solve`], [`sensitivity()`],
//!   [`sweep()`] and [`calibrate()`] out, each with an options struct and a serialisable result.
//! - [`commands`]: each command of the `trackopt` binary as a function returning its output.

pub mod model;

pub mod control;
pub mod error;
pub mod fd;
pub mod io;
pub mod progress;
pub mod table;
pub mod tol;
pub mod version;

pub mod stats;

pub mod data;
pub mod problem;
pub mod sweep;

pub mod gsa;
pub mod uncertainty;

pub mod opt;

pub mod geotiff;
pub mod map;
pub mod raster;

pub mod gis;
pub mod place;

pub mod sensitivity;
pub mod validate;

pub mod report;

pub mod plot;

pub mod calibrate;

pub mod api;

pub mod commands;

pub use api::{
    calibrate, evaluate, parse_result, read_result, sensitivity, solve, sweep, CalibrateOptions, EvalOptions,
    Evaluation, SensitivityOptions, Solution, SolveOptions, SolveResult, Status, Sweep, SweepOptions,
};
pub use calibrate::Calibration;
pub use error::{Error, Result};
pub use problem::Problem;
pub use progress::{Progress, Quiet};
pub use sensitivity::{DesignChoice, Sensitivity};
pub use version::{SchemaVersion, SCHEMA_VERSION};
