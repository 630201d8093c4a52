//! Optimisation: the trust-region SQP ([`sqp`]), the problem a file describes ([`spec`]) and the
//! pipeline that solves it ([`solve`]: the NLP the searches see in [`nlp`], the search inside one
//! integer branch in [`multistart`], the integer layer in [`integer`], the shadow prices in
//! [`pricing`], and what a solve returns in [`solution`]),
//! the footprint front ([`front`]), the given design judged against the limits ([`given`]),
//! the design warnings of a design ([`warnings`]) and chance-constrained design ([`reliability`]).

pub mod build;
pub mod chance;
pub mod formulation;
pub mod front;
pub mod given;
pub mod integer;
pub mod multistart;
pub mod nlp;
pub mod pricing;
pub mod reliability;
pub mod round;
pub mod solution;
pub mod solve;
pub mod spec;
pub mod sqp;
pub mod verify;
pub mod warnings;

use crate::error::Result;
use crate::progress::Progress;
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

/// [`optimise`], reported to `progress` run by run: each pipeline run begins its own count of
/// the integer branches (total: the spec's branch count) and steps once per branch it decides, so
/// a chance-constrained solve, which runs the pipeline several times (the deterministic optimum,
/// then each surrogate solve), shows each run against its own total, never more steps than the
/// total it announced.
pub fn optimise_reporting(spec: &OptSpec, progress: &dyn Progress) -> Result<Optimum> {
    let total = Some(spec.branches().len() as u64);
    let run = |label: &str| progress.begin(label, total);
    let step = || progress.step();
    let out = if spec.chance.is_some() {
        reliability::solve_runs(spec, &step, &run)
    } else {
        run("integer branches");
        solve::solve_once(spec, &step)
    };
    progress.finish();
    out
}
