//! Optimisation: the trust-region SQP ([`sqp`]) and, on top of it, the design optimiser.

pub mod sqp;
