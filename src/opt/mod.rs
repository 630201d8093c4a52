//! Optimisation: the trust-region SQP ([`sqp`]), the problem a file describes ([`spec`]) and the
//! pipeline that solves it ([`solve`]).

pub mod front;
pub mod solve;
pub mod spec;
pub mod sqp;
