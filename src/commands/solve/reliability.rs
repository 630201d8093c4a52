//! The reliability details of a chance-constrained solve: the chance constraint, the verified
//! probability, what the reliability costs, the binding limit at its quantile and the method.

use crate::opt::reliability::{DrawModel, Method, Outcome};
use crate::opt::spec::OptSpec;
use crate::report::{Doc, Item};
use crate::table::{limits_text, sig};
/// The reliability details of a chance-constrained solve.
pub fn doc(d: &mut Doc, spec: &OptSpec, o: &Outcome) {
    let obj = spec.objective.quantity;
    d.paragraph(format!(
        "Chance constraint: every terrain-dependent limit ({}) must hold jointly on at least **{:.1} %** of the peat, \
         the terrain drawn from the `sensitivity` distributions; a draw that buries the idler or sprocket counts as a \
         violation. The other limits ({}) hold as usual, and `{}` is evaluated at the problem's own terrain.\n\n",
        if o.terrain_dependent.is_empty() {
            "none: only burial".to_string()
        } else {
            o.terrain_dependent.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        },
        100.0 * o.target,
        if o.terrain_independent.is_empty() {
            "none".to_string()
        } else {
            o.terrain_independent.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        },
        obj.name()
    ));
    let mut items = Vec::new();
    let verdict = if o.meets_target {
        if o.achieved >= o.target {
            "meets the target".to_string()
        } else {
            "meets the target within sampling error (less than 3 standard errors below it)".to_string()
        }
    } else {
        "**does not meet the target**: its verified probability is more than 3 standard errors below it".to_string()
    };
    items.push(Item::new(format!(
        "**Verified: the design holds every limit on {:.2} % ± {:.2} % of the peat** (fresh Monte Carlo, {} draws, \
         seed {}); it {verdict}.\n",
        100.0 * o.achieved,
        100.0 * o.achieved_se,
        o.verify_samples,
        o.verify_seed
    )));
    match (o.deterministic_objective, o.cost) {
        (Some(det), Some(c)) => items.push(Item::new(format!(
            "Without the chance constraint (the terrain-dependent limits at the problem's terrain) the optimum is \
             `{}` = {}{}; the reliability costs {}{} of `{}`.\n",
            obj.name(),
            sig(det, 6),
            o.deterministic_achieved
                .map_or(String::new(), |p| format!(", which holds on {:.2} % of the peat", 100.0 * p)),
            sig(c, 4),
            if obj.unit() == "-" { String::new() } else { format!(" {}", obj.unit()) },
            obj.name()
        ))),
        _ => items.push(Item::new("Without the chance constraint the problem has no feasible design.")),
    }
    let b = &o.binding;
    let terrain = b
        .quantile_terrain
        .iter()
        .map(|q| format!("`{}` = {} (its {:.1}th percentile)", q.parameter, sig(q.value, 4), q.percentile))
        .collect::<Vec<_>>()
        .join(", ");
    match (b.metric, b.quantile_value) {
        (Some(m), Some(v)) => items.push(Item::new(format!(
            "Binding: `{m}`, at the {:.1} % quantile of the terrain draws: there it is {} (limit {}), so {:.1} % of \
             the draws keep it and the other {:.1} % break it. One draw on that quantile: {terrain}.\n",
            100.0 * o.saa_level,
            sig(v, 5),
            binding_limit_text(spec, m),
            100.0 * o.saa_level,
            100.0 * (1.0 - o.saa_level),
        ))),
        (Some(m), None) => items.push(Item::new(format!("Binding: `{m}`. The draw at the quantile: {terrain}."))),
        (None, _) => items.push(Item::new(format!(
            "Binding: burial of the idler or sprocket (the model refuses the draw). The draw at the quantile: {terrain}."
        ))),
    }
    items.push(Item::new(format!(
        "Method: sample-average approximation on {} common terrain draws (seed {}), a kernel-smoothed quantile \
         (bandwidth {} in scaled violation) as one smooth constraint row, enforced at the level {:.4} (the target plus \
         two standard errors of the sample estimate{}); {}. Draws evaluated by {}, {} per evaluation{}.\n",
        o.samples,
        o.seed,
        sig(o.bandwidth, 3),
        o.saa_level,
        if o.solves > 1 { ", raised after a verification that fell short" } else { "" },
        match o.solve_method {
            Method::Surrogate => format!(
                "{} deterministic solve{} with that row replaced by its surrogate (the joint violation on the \
                 kernel-weighted mean of the draws at the quantile, shifted to the quantile), rebuilt at each new design \
                 until the two agreed there, after the solve without the chance constraint ({} level{})",
                o.pipeline_runs - 1,
                if o.pipeline_runs == 2 { "" } else { "s" },
                o.solves,
                if o.solves == 1 { "" } else { "s" }
            ),
            Method::Quantile => format!(
                "{} solve{} with the chance constraint",
                o.solves,
                if o.solves == 1 { "" } else { "s" }
            ),
        },
        match o.method {
            DrawModel::Sinkage => "the sinkage steps of the model alone (they depend on the terrain only through m_m and k_p)",
            DrawModel::FullModel => "the full model",
        },
        o.draws_evaluated,
        if o.draws_evaluated < o.samples {
            " after the exact pruning of draws stiffer in both m_m and k_p than the quantile can reach"
        } else {
            ""
        },
    )));
    d.list(items);
}

/// The limit of a constrained metric as text, without its unit ("≤ 0.1").
fn binding_limit_text(spec: &OptSpec, metric: &str) -> String {
    spec.constraints
        .iter()
        .find(|c| c.metric.name == metric)
        .map(|c| limits_text(c.lower, c.upper, "-"))
        .unwrap_or_default()
}
