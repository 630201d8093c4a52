//! The problem file's own design judged against the optimisation's limits: what the optimum is
//! compared with in every report and figure.

use serde::Serialize;

use super::spec::{Constraint, OptSpec};
use crate::model::{Design, Metric, Performance};

/// A limit of the problem that the given (paper's) design breaks.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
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
        Ok(p) => broken_limits(&spec.constraints, p),
        Err(_) => Vec::new(),
    };
    Given { design: pr.design, performance, broken }
}

/// The limits among `constraints` that the performance `p` breaks (within the feasibility
/// tolerance, as `solve` judges them).
pub fn broken_limits(constraints: &[Constraint], p: &Performance) -> Vec<Broken> {
    constraints
        .iter()
        .filter_map(|c| {
            let v = (c.metric.get)(p);
            let bad = !crate::tol::within_limits(v, c.lower, c.upper);
            bad.then_some(Broken { name: c.metric.id, value: v, lower: c.lower, upper: c.upper })
        })
        .collect()
}

/// One limit of a problem judged at one design: the metric's value, its limits, the margin (the
/// distance to the nearer limit, negative when broken) and whether it holds within the
/// feasibility tolerance (`crate::tol`, as `solve` judges it).
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct LimitCheck {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub unit: crate::version::Name,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub margin: f64,
    pub holds: bool,
}

/// Each of `constraints` judged at the performance `p`, in the problem's order.
pub fn check_limits(constraints: &[Constraint], p: &Performance) -> Vec<LimitCheck> {
    constraints
        .iter()
        .map(|c| {
            let value = (c.metric.get)(p);
            let margin = [c.lower.map(|l| value - l), c.upper.map(|u| u - value)]
                .into_iter()
                .flatten()
                .fold(f64::INFINITY, f64::min);
            LimitCheck {
                name: c.metric.name,
                unit: c.metric.unit,
                value,
                lower: c.lower,
                upper: c.upper,
                margin,
                holds: crate::tol::within_limits(value, c.lower, c.upper),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table6_breaks_only_its_sinkage_limit() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let p = crate::problem::Problem::from_file(&root.join("problems/sepang-max-te.json")).unwrap();
        let limits = super::super::spec::problem_limits(&p).unwrap();
        let perf = crate::model::evaluate(&p.design, &p.terrain, &p.operating, p.variant).unwrap();
        let checks = check_limits(&limits, &perf);
        assert_eq!(checks.len(), limits.len());
        let broken: Vec<&str> = checks.iter().filter(|c| !c.holds).map(|c| c.name).collect();
        assert_eq!(broken, ["max_sinkage_m"]);
        let z = checks.iter().find(|c| c.name == "max_sinkage_m").unwrap();
        // 0.1 − 0.1405 m (the README's "the given design breaks" line).
        assert!((z.margin - (0.1 - perf.max_sinkage_m)).abs() < 1e-15 && z.margin < -0.04, "{z:?}");
    }
}
