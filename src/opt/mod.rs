//! Optimisation: the trust-region SQP ([`sqp`]), the problem a file describes ([`spec`]) and the
//! pipeline that solves it ([`solve`]: the NLP the searches see in [`nlp`], the search inside one
//! integer branch in [`multistart`], the integer layer in [`integer`], the shadow prices in
//! [`pricing`], and what a solve returns in [`solution`]),
//! the footprint front ([`front`]), the given design judged against the limits ([`given`]),
//! the design warnings of a design ([`warnings`]) and chance-constrained design ([`reliability`]).

pub mod chance;
pub mod formulation;
pub mod front;
pub mod given;
pub mod integer;
pub mod multistart;
pub mod nlp;
pub mod pricing;
pub mod reliability;
pub mod solution;
pub mod solve;
pub mod spec;
pub mod sqp;
pub mod warnings;

use crate::error::Result;
use solution::Optimum;
use spec::OptSpec;

/// Solves a spec: one run of the pipeline ([`solve::solve_once`]), or for a problem with a
/// `reliability` section the verified chance-constrained solve ([`reliability::solve`], itself
/// made of pipeline runs). `progress` is called once per decided integer branch.
pub fn optimise(spec: &OptSpec, progress: &(dyn Fn() + Sync)) -> Result<Optimum> {
    if spec.chance.is_some() {
        reliability::solve(spec, progress)
    } else {
        solve::solve_once(spec, progress)
    }
}
