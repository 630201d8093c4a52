//! `trackopt sensitivity`: what moves the result, what relaxing a limit buys, and whether the
//! design still works on weaker peat (docs/MODEL.md §5).
//!
//! At a fixed chosen design (the optimum by default): local derivatives and elasticities, the
//! one-at-a-time ±5/10 % table, the shadow prices of the solve, and under terrain uncertainty
//! (Table 1's means and SDs, truncated normals) Sobol first-order and total indices (Saltelli
//! sampling, bootstrap intervals), Morris μ*/σ, and the probability that each limit holds.

use std::path::{Path, PathBuf};

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::io::write_set;
use crate::model::{metric, TERRAIN_FIELDS};
use crate::opt::spec::OptSpec;
use crate::problem::Problem;
use crate::progress::Progress;
pub use crate::sensitivity::Sensitivity;
use crate::sensitivity::{SobolRow, Target};
use crate::sweep::SlipPoint;
use crate::table::{num, sig, Csv, Table};

/// Options of the command.
#[derive(Clone, Debug, Default)]
pub struct SensitivityOptions {
    /// The design (`--design`), samples and seed that override the problem.
    pub analysis: crate::api::SensitivityOptions,
    pub format: Format,
    pub out: Option<PathBuf>,
}

/// Runs the command: the analysis (its options checked first), printed as text or JSON, and with
/// `--out` the report, the JSON and CSVs written. Returns the output and the analysis (for figures).
pub fn run(problem: &Problem, opts: &SensitivityOptions, progress: &dyn Progress) -> Result<(String, Sensitivity)> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("sensitivity writes CSV files with --out DIR; use --format text or json".into()));
    }
    let s = crate::api::sensitivity(problem, &opts.analysis, progress)?;
    Ok((render(&s, opts)?, s))
}

/// Prints an analysis (text or JSON) and, with `--out`, writes the report, the JSON and CSVs.
pub fn render(s: &Sensitivity, opts: &SensitivityOptions) -> Result<String> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("sensitivity writes CSV files with --out DIR; use --format text or json".into()));
    }
    let json = to_json(s);
    let report = text(s);
    if let Some(dir) = &opts.out {
        let mut files = vec![("sensitivity.md", report.clone()), ("sensitivity.json", json.clone())];
        files.extend(csvs(s));
        write_set(dir, &files)?;
    }
    Ok(if opts.format == Format::Json { json } else { report })
}

fn opt(x: Option<f64>, d: usize) -> String {
    x.map_or("–".into(), |v| sig(v, d))
}

/// The CSV summaries written by `--out`.
pub fn csvs(s: &Sensitivity) -> Vec<(&'static str, String)> {
    let f = |x: f64| x.to_string();
    let o = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    let mut sobol =
        Csv::new(&["metric", "parameter", "first", "first_lo", "first_hi", "total", "total_lo", "total_hi"]);
    for r in &s.sobol {
        sobol.row([
            r.metric.to_string(),
            r.parameter.to_string(),
            f(r.first),
            f(r.first_ci.0),
            f(r.first_ci.1),
            f(r.total),
            f(r.total_ci.0),
            f(r.total_ci.1),
        ]);
    }
    let mut morris = Csv::new(&["metric", "parameter", "mu", "mu_star", "sigma"]);
    for r in &s.morris {
        morris.row([r.metric.to_string(), r.parameter.to_string(), f(r.mu), f(r.mu_star), f(r.sigma)]);
    }
    let mut rel = Csv::new(&["constraint", "lower", "upper", "chosen_p", "chosen_se", "given_p", "given_se"]);
    for r in &s.reliability {
        rel.row([
            r.constraint.clone(),
            o(r.lower),
            o(r.upper),
            f(r.chosen_p),
            f(r.chosen_se),
            o(r.given_p),
            o(r.given_se),
        ]);
    }
    if let Some((p, se)) = s.reliability_all_chosen {
        rel.row([
            "all".to_string(),
            String::new(),
            String::new(),
            f(p),
            f(se),
            o(s.reliability_all_given.map(|g| g.0)),
            o(s.reliability_all_given.map(|g| g.1)),
        ]);
    }
    let mut oat = Csv::new(&["parameter", "kind", "value", "change", "perturbed", "objective", "limits_hold"]);
    for r in &s.one_at_a_time {
        for c in &r.cells {
            oat.row([
                r.parameter.to_string(),
                r.kind.to_string(),
                f(r.value),
                f(c.change),
                f(c.value),
                o(c.metrics.as_ref().map(|m| m[0])),
                c.limits_hold.map_or(String::new(), |b| b.to_string()),
            ]);
        }
    }
    let (sobol, morris, rel, oat) = (sobol.finish(), morris.finish(), rel.finish(), oat.finish());
    vec![("sobol.csv", sobol), ("morris.csv", morris), ("reliability.csv", rel), ("one_at_a_time.csv", oat)]
}

/// The reliability section of the text report (the problem has limits).
fn reliability_text(s: &Sensitivity, out: &mut String, all: (f64, f64), accepted: f64) {
    out.push_str(&format!(
        "## Reliability on uncertain peat\n\nProbability that each limit holds when the terrain is drawn from the distributions below \
         ({} Monte Carlo samples, seed {}), ± its standard error; beside it the problem file's own design (for the bundled \
         problems, the paper's Table 6).\n\n",
        s.reliability_samples, s.seed
    ));
    let mut t = Table::new(&["limit", "min", "max", "chosen design", "given design"]);
    let pm = |p: f64, se: f64| format!("{:.4} ± {:.4}", p, se);
    for r in &s.reliability {
        t.row([
            format!("`{}`", r.constraint),
            r.lower.map_or("–".into(), num),
            r.upper.map_or("–".into(), num),
            pm(r.chosen_p, r.chosen_se),
            r.given_p.zip(r.given_se).map_or("–".into(), |(p, se)| pm(p, se)),
        ]);
    }
    t.row([
        "model accepts the terrain (no buried idler or sprocket)".to_string(),
        String::new(),
        String::new(),
        format!("{accepted:.4}"),
        s.accepted_given.map_or("–".into(), |p| format!("{p:.4}")),
    ]);
    t.row([
        "**all at once**".to_string(),
        String::new(),
        String::new(),
        pm(all.0, all.1),
        s.reliability_all_given.map_or("–".into(), |(p, se)| pm(p, se)),
    ]);
    out.push_str(&t.render());
    let (p_all, _) = all;
    out.push('\n');
    if s.reliability.is_empty() {
        out.push_str("The problem has no limits, so there is nothing to hold.\n\n");
    } else if p_all < 0.9 && s.design_source != "file" {
        out.push_str(&format!(
            "**The chosen design holds every limit on only {:.1} % of sampled peat: it is an optimum for the design terrain, \
             not a robust one.** The design terrain (`sepang-undrained-design`: stiffness at mean − 1 SD) sits near the 16th \
             percentile of the stiffness distributions, so a design that uses its limits fully at that terrain fails on the \
             weaker part of the peat.\n\n",
            100.0 * p_all
        ));
    } else {
        out.push_str(&format!("The chosen design holds every limit on {:.1} % of sampled peat.\n\n", 100.0 * p_all));
    }
}

/// The text report.
pub fn text(s: &Sensitivity) -> String {
    let obj = s.metrics[0];
    let mut out = format!(
        "# trackopt sensitivity: {}\n\nDesign: {} (road wheels {}, sprocket teeth {}). Slip {}. Objective `{obj}`.\n\n",
        s.name,
        s.design_source,
        s.design.road_wheels,
        s.design.sprocket_teeth.map_or("–".into(), |z| z.to_string()),
        s.slip
    );
    // Reliability first: the plain answer.
    match (s.reliability_all_chosen, s.accepted_chosen) {
        (Some(all), Some(accepted)) => reliability_text(s, &mut out, all, accepted),
        _ => out.push_str(
            "## Reliability on uncertain peat\n\nThe problem has no limits (no `constraints`), so there is nothing to \
             hold and no reliability table; below is the sensitivity of the given design's metrics to the terrain.\n\n",
        ),
    }
    out.push_str("### Terrain distributions (truncated normals)\n\n");
    let mut t = Table::new(&["parameter", "mean", "SD", "min", "max"]);
    for d in &s.distributions {
        t.row([format!("`{}`", d.parameter), sig(d.mean, 4), sig(d.sd, 3), sig(d.lower, 3), sig(d.upper, 3)]);
    }
    out.push_str(&t.render());

    if !s.shadow_prices.is_empty() {
        out.push_str("\n## Shadow prices of the binding limits\n\nChange of the optimal objective per unit increase of the limit: clarabel's dual, and a re-solve with the limit moved.\n\n");
        let mut t = Table::new(&["limit", "value", "shadow price (dual)", "re-solve"]);
        for c in &s.shadow_prices {
            t.row([format!("`{}`", c.name), sig(c.value, 5), sig(c.multiplier, 5), opt(c.resolve_multiplier, 5)]);
        }
        out.push_str(&t.render());
    }

    out.push_str(&format!(
        "\n## Global sensitivity: Sobol indices\n\nSaltelli sampling, N = {} ({} runs per analysis), {} points; 95 % bootstrap intervals. \
         S1: share of the variance explained by the parameter alone; ST: including its interactions.\n\n",
        s.samples,
        s.samples * (TERRAIN_FIELDS.len() + 2),
        s.sobol_sampling
    ));
    let shown: Vec<usize> = (0..s.metrics.len()).filter(|&m| !s.terrain_independent.contains(&s.metrics[m])).collect();
    if !s.terrain_independent.is_empty() {
        out.push_str(&format!(
            "Left out of the tables (they do not depend on the terrain): {}.\n\n",
            s.terrain_independent.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    let mut header = vec!["parameter".to_string()];
    for &m in &shown {
        header.push(format!("`{}` S1", s.metrics[m]));
        header.push(format!("`{}` ST", s.metrics[m]));
    }
    let mut t = Table::new(&header);
    for (k, p) in TERRAIN_FIELDS.iter().enumerate() {
        let mut row = vec![format!("`{p}`")];
        for &m in &shown {
            let r = &s.sobol[m * TERRAIN_FIELDS.len() + k];
            row.push(format!("{:.3} [{:.3}, {:.3}]", r.first, r.first_ci.0, r.first_ci.1));
            row.push(format!("{:.3} [{:.3}, {:.3}]", r.total, r.total_ci.0, r.total_ci.1));
        }
        t.row(row);
    }
    out.push_str(&t.render());
    // The most influential parameters for the objective (or, when the objective does not depend on
    // the terrain, for the first metric that does).
    if let Some(&m) = shown.first() {
        let name = s.metrics[m];
        let mut ranked: Vec<&SobolRow> = s.sobol.iter().filter(|r| r.metric == name).collect();
        ranked.sort_by(|a, b| b.total.partial_cmp(&a.total).unwrap_or(std::cmp::Ordering::Equal));
        out.push_str(&format!(
            "\nMost influential for `{name}` (by total index): {}.{}\n",
            ranked.iter().take(3).map(|r| format!("`{}` ({:.3})", r.parameter, r.total)).collect::<Vec<_>>().join(", "),
            if name == obj { String::new() } else { format!(" The objective `{obj}` does not depend on the terrain.") }
        ));
    }

    out.push_str(&format!(
        "\n## Global sensitivity: Morris elementary effects\n\n{} trajectories on an 8-level grid. μ*: mean |effect| (importance); σ: spread (non-linearity or interaction).\n\n",
        s.morris_trajectories
    ));
    let mut header = vec!["parameter".to_string()];
    for &m in &shown {
        header.push(format!("`{}` μ*", s.metrics[m]));
        header.push(format!("`{}` σ", s.metrics[m]));
    }
    let mut t = Table::new(&header);
    for (k, p) in TERRAIN_FIELDS.iter().enumerate() {
        let mut row = vec![format!("`{p}`")];
        for &m in &shown {
            let r = &s.morris[m * TERRAIN_FIELDS.len() + k];
            row.push(sig(r.mu_star, 3));
            row.push(sig(r.sigma, 3));
        }
        t.row(row);
    }
    out.push_str(&t.render());

    out.push_str(&format!(
        "\n## One at a time (tornado order)\n\nEach parameter at −10, −5, +5 and +10 % of its value (of its box width when it is 0); `{obj}` at each, \
         ✗ where a limit breaks, (out) where a design variable leaves its box.\n\n"
    ));
    let mut t = Table::new(&["parameter", "value", "−10 %", "−5 %", "+5 %", "+10 %", "largest change"]);
    for r in &s.one_at_a_time {
        let mut row = vec![format!("`{}` ({})", r.parameter, r.kind), sig(r.value, 4)];
        for c in &r.cells {
            let v = c.metrics.as_ref().map_or("refused".into(), |m| sig(m[0], 5));
            let mark = match c.limits_hold {
                Some(false) => " ✗",
                _ => "",
            };
            row.push(format!("{v}{mark}{}", if c.outside_bounds { " (out)" } else { "" }));
        }
        row.push(sig(r.effect, 3));
        t.row(row);
    }
    out.push_str(&t.render());

    out.push_str("\n## Local sensitivity\n\nDerivatives and elasticities (x/f)·∂f/∂x at the chosen design.\n\n");
    let mut header = vec!["parameter".to_string(), "difference".into()];
    header.extend(s.metrics.iter().map(|m| format!("∂`{m}`/∂x")));
    header.push(format!("elasticity of `{obj}`"));
    let mut t = Table::new(&header);
    for r in &s.local {
        let mut row = vec![format!("`{}` ({})", r.parameter, r.kind), r.difference.to_string()];
        row.extend(r.derivative.iter().map(|d| opt(*d, 3)));
        row.push(opt(r.elasticity[0], 3));
        t.row(row);
    }
    out.push_str(&t.render());
    let worst = s.local.iter().map(|r| r.step_disagreement).filter(|d| d.is_finite()).fold(0.0, f64::max);
    out.push_str(&format!(
        "\nWorst relative disagreement between steps h and 10h: {}. Model runs: {}.\n",
        sig(worst, 2),
        s.model_evaluations
    ));
    out
}

/// `sensitivity --plots DIR`: the tornado chart of the one-at-a-time table.
pub fn plots(problem: &Problem, s: &Sensitivity, dir: &Path) -> Result<String> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
    let m = metric(s.metrics[0]).expect("analysed metrics exist");
    let slip = match &problem.raw.objective {
        Some(_) => OptSpec::from_problem(problem.clone())?.objective.slip,
        None => SlipPoint::Fixed(problem.operating.slip),
    };
    let target =
        Target { design: s.design, terrain: problem.terrain, variant: problem.variant, slip, metrics: vec![m] };
    let baseline = target
        .eval(&s.design, &problem.terrain)
        .map(|v| v[0])
        .ok_or_else(|| Error::Runtime("the chosen design cannot be evaluated".into()))?;
    let at = if s.design_source.ends_with(".json") {
        "at the given design".to_string()
    } else {
        format!("at the {} design", s.design_source)
    };
    let summary =
        super::plot::tornado_from_rows(m, &s.name, baseline, &s.one_at_a_time, &at, &dir.join("tornado.svg"))?;
    Ok(summary.describe())
}
