//! trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
//! their running gear.
//!
//! The library's API is small: the front door ([`api`], re-exported here) and the model
//! ([`model`]). Read a [`Problem`], then call [`solve`] (or a [`Solver`]), [`evaluate`],
//! [`sensitivity()`], [`sweep()`], [`calibrate()`], [`validate()`] or [`map()`] with its options;
//! every result serialises to the JSON the command line prints, and reads back. [`metrics()`]
//! lists what a problem can name; [`reproduce()`] checks the paper's numbers. The pure terramechanics functions are in [`model`]. Every
//! other module is private to the crate (the feature `internal` opens them to the crate's own
//! tests and benches; it is not an API).
//!
//! ```
//! use trackopt::{Problem, Solver, Status};
//!
//! let problem = Problem::from_path("problems/sepang-max-te.json")?;
//! let solution = Solver::new(&problem).seed(1).solve()?;
//! assert_eq!(solution.status(), Status::HeuristicOptimal);
//! println!("η = {:.4} with {} road wheels", solution.objective(), solution.design().road_wheels);
//! # Ok::<(), trackopt::Error>(())
//! ```
//!
//! The modules, in dependency order (each uses only modules above it; the command line,
//! `src/cli` behind the default feature `cli`, sits on top and is the only user of clap and
//! indicatif; the `trackopt` binary, `src/main.rs`, calls it; `tests/it/layering.rs` checks this):
//!
//! - [`model`]: the paper's model as `docs/MODEL.md` reads it, pure functions over typed inputs.
//! - `error`: the typed error of every input, model and runtime failure, and its exit code.
//! - `tol`: the feasibility tolerance and its per-limit scaling, shared by solver and reports.
//! - `fd`: finite differences (stencils, step rules, noise floor) for the SQP, calibration and sensitivity.
//! - `io`: reading text, parsing JSON with line and column, writing files atomically.
//! - `version`: `schema_version`, the version of every JSON result, and how a reader checks it.
//! - `geotiff`: single-band GeoTIFF rasters read and written in pure Rust (grid, CRS, nodata).
//! - `progress`: the trait through which long runs report progress and are asked to stop.
//! - `table`: Markdown tables and number formatting for the text reports.
//! - `stats`: distributions and the prediction statistics of the paper's Tables 4–5.
//! - `problem`: problem files, their sections' serde types (`problem::schema`), resolved and checked.
//! - `control`: stopping a long run: the time limit and cancellation (Ctrl-C, `KeyboardInterrupt`).
//! - `data`: measured data files (CSV) with row and column in every error.
//! - `sweep`: slip curves, the slip of peak efficiency, the slip point of an evaluation, and the
//!   curves the figures draw (slip, track size, idler and sprocket size).
//! - `gsa`: global sensitivity: Sobol, Morris and Monte Carlo reliability over sampled inputs.
//! - `uncertainty`: the terrain distributions of `sensitivity` and of chance constraints.
//! - `opt`: the optimisation problem, the SQP and the solve pipeline, the footprint front, and
//!   chance-constrained design (`opt::reliability`).
//! - `map`: go/no-go mobility maps over terrain and P(GO) per terrain unit of a plantation.
//! - `raster`: P(GO) cell by cell on a counter-based stream of draws (rasters, `trackopt.p_go`).
//! - `gis`: terrain units as GIS layers: GeoJSON and WKT polygons, their CRS and area, and the
//!   GeoJSON written back with P(GO).
//! - `place`: design for a place: the design (or payload) that goes on a share of a
//!   plantation's units, solved with a chance constraint per covered unit and verified per unit.
//! - `mapping`: a whole map run (`map`'s grid and units): its options checked into a plan before
//!   any model run, the data every output of `trackopt map` draws, and its typed result.
//! - `sensitivity`: local, one-at-a-time and global sensitivity around a chosen design, and the
//!   tornado (`sensitivity.tornado` of a solve's JSON).
//! - `validate`: the model against field measurements (the paper's Tables 2–5).
//! - `reproduce`: the paper's numbers beside trackopt's, each with its difference and verdict.
//! - `calibrate`: fitting terrain and vehicle parameters to measurements, with cross-validation.
//! - `report`: the text tables shared by the reports (Table 6 layout, performance, scores).
//! - `plot`: the paper's figures drawn as SVG from the results of the layers above; `plot` and
//!   `report` compute nothing (they name only result types of the analysis layers).
//! - [`api`]: the front door: [`Problem`] in, [`evaluate`], [`solve`], [`sensitivity()`],
//!   [`sweep()`], [`calibrate()`], [`validate()`], [`map()`] and [`reproduce()`] out, each with its
//!   options and a serialisable result.
//! - `commands`: each command of the `trackopt` binary as a function returning its output.

// Without `internal`, an inner module's item that only the tests, the benches or another face
// reach is unused inside the crate; with it (the tests' build, and clippy on all targets) every
// item is public and these lints judge nothing either way.
#![cfg_attr(not(feature = "internal"), allow(dead_code, unused_imports))]

pub mod model;

pub mod api;

/// The library's inner modules: `pub(crate)`, so not part of its API. The feature `internal`
/// (never a default; the crate's own tests and benches turn it on through a dev-dependency on
/// the crate itself) makes them public and hidden from the documentation, so that the tests can
/// reach below the front door.
macro_rules! internal_modules {
    ($($name:ident),* $(,)?) => {
        $(
            #[cfg(feature = "internal")]
            #[doc(hidden)]
            pub mod $name;
            #[cfg(not(feature = "internal"))]
            pub(crate) mod $name;
        )*
    };
}

internal_modules!(
    control,
    error,
    fd,
    io,
    version,
    progress,
    table,
    tol,
    stats,
    data,
    problem,
    sweep,
    gsa,
    uncertainty,
    opt,
    geotiff,
    map,
    raster,
    gis,
    place,
    mapping,
    sensitivity,
    validate,
    reproduce,
    calibrate,
    report,
    plot,
    commands,
);

/// The README's Rust example, run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;

/// The command line (`src/cli`): clap and indicatif, behind the default feature `cli`.
#[cfg(feature = "cli")]
mod cli;

/// The whole `trackopt` command line: parses `std::env::args`, runs the command and returns its
/// exit code. The binary (`src/main.rs`) is this call; it is not part of the library's API.
#[cfg(feature = "cli")]
#[doc(hidden)]
pub use cli::main as cli_main;

pub use api::{bundled_problems, write_bundled, BundledProblem};
pub use api::{
    calibrate, evaluate, parse_result, read_result, sensitivity, solve, sweep, CalibrateOptions, CoverageFront,
    EvalOptions, Evaluation, MapResult, SensitivityOptions, Solution, SolveOptions, SolveResult, Solver, Status,
    StatusReason, Sweep, SweepOptions,
};
pub use api::{
    check_confidence, frame_columns, map_frame, Cell, Cells, Crs, Frame, FrameColumn, FrameMap, FrameOptions,
    FrameShapes, UnitResult, DEFAULT_SEED, MAX_SAMPLES, P_GO_LEVEL,
};
pub use api::{
    column_field, column_fields, evaluate_columns, metric_by_name, row_scale, unknown_field_message, ColumnEvaluation,
    ColumnField, ColumnOptions, LimitColumn, SlipColumn, FEASIBILITY_TOL, MAX_COLUMN_ROWS,
};
pub use api::{
    design_from_json, excerpt, parse_json_text, problem_file_schema, read_design, tidy, validate, DesignFile,
    StopReason, Validation, VALUE_NAME,
};
pub use api::{map, AxisSpec, MapDesign, MapField, MapOptions, DEFAULT_CONFIDENCE, DEFAULT_SAMPLES};
pub use api::{metrics, MetricEntry, Metrics, PlaceMetricEntry};
pub use api::{optimisation, FreeVariable, Goal, Limit, ObjectiveSummary, Optimisation};
pub use api::{p_go_of_cells, CellOptions, CellPGo};
pub use api::{reproduce, CheckNumbers, PaperCheck, Reproduction, ReproductionSection};
pub use calibrate::Calibration;
pub use error::{Error, Result};
pub use problem::Problem;
pub use progress::{Progress, Quiet};
pub use sensitivity::{DesignChoice, Sensitivity};
pub use version::{SchemaVersion, SCHEMA_VERSION};
