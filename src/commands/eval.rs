//! `trackopt eval`: one design at one slip.

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::model::{evaluate, Design, Performance, Terrain};
use crate::problem::Problem;
use crate::report::{design_tables, performance_tables, terrain_table};

/// Options of `eval` that override the problem file.
#[derive(Clone, Debug, Default)]
pub struct EvalOptions {
    pub slip: Option<f64>,
    pub format: Format,
}

/// The JSON shape of `eval` (docs/MODEL.md §4).
#[derive(Serialize)]
pub struct EvalOutput<'a> {
    pub name: &'a str,
    pub model: &'static str,
    pub design: &'a Design,
    pub terrain: &'a Terrain,
    pub performance: Performance,
}

/// Applies the slip override to a problem (the model variant is overridden on the problem itself).
pub fn apply(problem: &mut Problem, slip: Option<f64>) -> Result<()> {
    if let Some(s) = slip {
        problem.operating.slip = s;
        problem.operating.check().map_err(|e| Error::Argument(format!("--slip: {e}")))?;
    }
    Ok(())
}

/// Runs `eval`.
pub fn run(mut problem: Problem, opts: &EvalOptions) -> Result<String> {
    apply(&mut problem, opts.slip)?;
    let p = evaluate(&problem.design, &problem.terrain, &problem.operating, problem.variant)
        .map_err(|e| Error::model(&problem.file, e))?;
    Ok(match opts.format {
        Format::Json => to_json(&EvalOutput {
            name: &problem.name,
            model: problem.variant.name(),
            design: &problem.design,
            terrain: &problem.terrain,
            performance: p,
        }),
        Format::Csv => return Err(Error::Argument("eval has no CSV output; use --format text or json".into())),
        Format::Text => text(&problem, &p),
    })
}

fn text(problem: &Problem, p: &Performance) -> String {
    let mut out = format!(
        "## trackopt eval: {}\n\nModel `{}`, slip {:.2} %, terrain {}.\n\n",
        problem.name,
        problem.variant.name(),
        100.0 * problem.operating.slip,
        problem.preset.as_ref().map_or("as given".to_string(), |p| format!("from preset `{}`", p.name)),
    );
    out.push_str(&design_tables(&[("value", &problem.design)]));
    out.push_str("### Terrain\n\n");
    out.push_str(&terrain_table(&problem.terrain));
    out.push('\n');
    out.push_str(&performance_tables(&[("value", p)], &|_, _| String::new()));
    out
}
