//! trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
//! their running gear.
//!
//! - [`model`]: the paper's model as `MODEL.md` reads it, pure functions over typed inputs.
//! - [`problem`]: problem files, parsed and checked up front into typed errors ([`error`]).
//! - [`sweep`]: slip curves and the slip of peak efficiency.
//! - [`commands`]: each command of the `trackopt` binary as a function returning its output.
//! - [`plot`]: the paper's figures drawn from the model, as SVG.

pub mod calibrate;
pub mod commands;
pub mod data;
pub mod error;
pub mod gsa;
pub mod io;
pub mod model;
pub mod opt;
pub mod plot;
pub mod problem;
pub mod progress;
pub mod report;
pub mod sensitivity;
pub mod stats;
pub mod sweep;
pub mod table;
pub mod tol;
pub mod validate;

pub use error::{Error, Result};
