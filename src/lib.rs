//! trackopt: the terramechanics of segmented-rubber-track vehicles on peat, and an optimiser for
//! their running gear.
//!
//! The core is [`model`], the paper's model as `MODEL.md` reads it.

pub mod model;
