//! trackopt's integration tests, in one test binary (issue 35): each file of `tests/it/` is a
//! module, so `cargo test --release` links one executable instead of one per file. Run a single
//! topic with `cargo test --release --test it solve::` (the module path filters the tests).
//!
//! Every test spawns the `trackopt` binary (`CARGO_BIN_EXE_trackopt`) or calls the library, reads
//! the repository through `CARGO_MANIFEST_DIR` and writes only under a temporary folder.

/// The independent optimum (grid + COBYLA) of tests/problems, shared with examples/robustness.rs.
#[path = "../oracle/mod.rs"]
mod oracle;

mod calibrate;
mod cli;
mod edges;
mod eq9_bound;
mod geojson;
mod gsa;
mod hardening;
mod hardening4;
mod honest_status;
mod html;
mod layering;
mod map;
mod paper_numbers;
mod place;
mod plots;
mod properties;
mod python_facade;
mod raster;
mod readme;
mod reliability;
mod report_layout;
mod reproduction;
mod results;
mod roundtrip;
mod schemas;
mod sensitivity;
mod solve;
mod sqp;
mod status;
mod surface;
mod surrogate;
mod widths;
