//! trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
//! their running gear.
//!
//! - [`model`]: the paper's model as `MODEL.md` reads it, pure functions over typed inputs.
//! - [`problem`]: problem files, parsed and checked up front into typed errors ([`error`]).

pub mod error;
pub mod model;
pub mod problem;

pub use error::{Error, Result};
