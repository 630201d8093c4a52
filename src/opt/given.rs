//! The problem file's own design judged against the optimisation's limits: what the optimum is
//! compared with in every report and figure.

use serde::Serialize;

use super::spec::OptSpec;
use crate::model::{Design, Metric, Performance};

/// A limit of the problem that the given (paper's) design breaks.
#[derive(Clone, Debug, Serialize)]
pub struct Broken {
    pub name: Metric,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

/// The problem file's own design evaluated at the working slip, with the limits it breaks.
#[derive(Clone, Debug)]
pub struct Given {
    pub design: Design,
    pub performance: std::result::Result<Performance, String>,
    pub broken: Vec<Broken>,
}

/// Evaluates the problem file's design against the problem's limits, at the objective's slip
/// point (for a peak over a slip range: the given design's own peak).
pub fn given(spec: &OptSpec) -> Given {
    let pr = &spec.problem;
    let performance = pr
        .design
        .check()
        .and_then(|()| spec.objective.slip.evaluate(&pr.design, &pr.terrain, pr.variant))
        .map(|(p, _)| p)
        .map_err(|e| e.to_string());
    let broken = match &performance {
        Ok(p) => spec
            .constraints
            .iter()
            .filter_map(|c| {
                let v = (c.metric.get)(p);
                let bad = !crate::tol::within_limits(v, c.lower, c.upper);
                bad.then_some(Broken { name: c.metric.id, value: v, lower: c.lower, upper: c.upper })
            })
            .collect(),
        Err(_) => Vec::new(),
    };
    Given { design: pr.design, performance, broken }
}
