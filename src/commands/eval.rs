//! `trackopt eval`: one design at one slip.

use super::{to_json, Format};
use crate::api::{evaluate, Evaluation};
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::report::{design_tables, performance_tables, terrain_table};

/// Options of `eval`.
#[derive(Clone, Debug, Default)]
pub struct EvalOptions {
    /// The slip override (`--slip`).
    pub eval: crate::api::EvalOptions,
    pub format: Format,
}

/// Runs `eval`.
pub fn run(problem: &Problem, opts: &EvalOptions) -> Result<String> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("eval has no CSV output; use --format text or json".into()));
    }
    let e = evaluate(problem, &opts.eval)?;
    Ok(match opts.format {
        Format::Json => to_json(&e),
        _ => text(problem, &e),
    })
}

fn text(problem: &Problem, e: &Evaluation) -> String {
    let p = &e.performance;
    let mut out = format!(
        "## trackopt eval: {}\n\nModel `{}`, slip {:.2} %, terrain {}.\n\n",
        e.name,
        e.model,
        100.0 * p.slip,
        problem.preset.as_ref().map_or("as given".to_string(), |p| format!("from preset `{}`", p.name)),
    );
    out.push_str(&design_tables(&[("value", &e.design)]));
    out.push_str("### Terrain\n\n");
    out.push_str(&terrain_table(&e.terrain));
    out.push('\n');
    out.push_str(&performance_tables(&[("value", p)], &|_, _| String::new()));
    out
}
