//! Optimisation: the trust-region SQP ([`sqp`]), the problem a file describes ([`spec`]) and the
//! pipeline that solves it ([`solve`]),
//! the footprint front ([`front`]), the given design judged against the limits ([`given`]),
//! the design warnings of a design ([`warnings`]) and chance-constrained design ([`reliability`]).

pub mod front;
pub mod given;
pub mod reliability;
pub mod solve;
pub mod spec;
pub mod sqp;
pub mod warnings;
