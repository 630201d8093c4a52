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
use crate::model::{metric, TerrainField};
use crate::opt::spec::OptSpec;
use crate::problem::Problem;
use crate::progress::Progress;
use crate::report::{Cell, Column, Doc, Figure, HtmlOptions, Table, TextOptions};
pub use crate::sensitivity::Sensitivity;
use crate::sensitivity::{SobolRow, Target};
use crate::sweep::SlipPoint;
use crate::table::{num, sig, Csv};

/// Options of the command.
#[derive(Clone, Debug, Default)]
pub struct SensitivityOptions {
    /// The design (`--design`), samples and seed that override the problem.
    pub analysis: crate::api::SensitivityOptions,
    pub format: Format,
    /// How the text report is written (`--wide`).
    pub text: TextOptions,
    pub out: Option<PathBuf>,
}

/// Runs the command: the analysis (its options checked first), printed as text or JSON, and with
/// `--out` the reports, the JSON and CSVs written ([`outputs`]). Returns the output and the
/// analysis (for figures).
pub fn run(problem: &Problem, opts: &SensitivityOptions, progress: &dyn Progress) -> Result<(String, Sensitivity)> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("sensitivity writes CSV files with --out DIR; use --format text or json".into()));
    }
    let s = crate::api::sensitivity(problem, &opts.analysis, progress)?;
    if let Some(dir) = &opts.out {
        write_set(dir, &outputs(problem, &s, dir)?)?;
    }
    let out = match opts.format {
        Format::Json => to_json(&s),
        _ => doc(&s, Vec::new()).text(&opts.text),
    };
    Ok((out, s))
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
    // chosen_p/given_p: the limit holds and the model accepts the draw; *_accepted: the limit
    // holds among the accepted draws.
    let mut rel = Csv::new(&[
        "constraint",
        "lower",
        "upper",
        "chosen_p_accepted",
        "chosen_se_accepted",
        "given_p_accepted",
        "given_se_accepted",
        "chosen_p",
        "chosen_se",
        "given_p",
        "given_se",
    ]);
    for r in &s.reliability {
        rel.row([
            r.constraint.clone(),
            o(r.lower),
            o(r.upper),
            o(r.chosen_p_accepted),
            o(r.chosen_se_accepted),
            o(r.given_p_accepted),
            o(r.given_se_accepted),
            f(r.chosen_p),
            f(r.chosen_se),
            o(r.given_p),
            o(r.given_se),
        ]);
    }
    if let Some((p, se)) = s.reliability_all_chosen {
        let e = String::new;
        rel.row([
            "all".to_string(),
            e(),
            e(),
            e(),
            e(),
            e(),
            e(),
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

/// The reliability section of the report (the problem has limits).
fn reliability_section(doc: &mut Doc, s: &Sensitivity, all: (f64, f64), accepted: f64) {
    doc.paragraph(format!(
        "The terrain is drawn from the distributions below ({} Monte Carlo samples, seed {}); beside the chosen \
         design, the problem file's own (for the bundled problems, the paper's Table 6). Some draws bury the idler or \
         sprocket, and the model refuses them: their share is its own row. Each limit's row is the probability that it \
         holds among the draws the model accepts, ± its standard error; the last row, every limit at once, counts a \
         refused draw as a failure.",
        s.reliability_samples, s.seed
    ));
    let mut t = Table::new(vec![
        Column::text("limit"),
        Column::number("min"),
        Column::number("max"),
        Column::number("chosen design"),
        Column::number("given design"),
    ]);
    let pm = |p: f64, se: f64| format!("{:.4} ± {:.4}", p, se);
    let pm_opt = |p: Option<f64>, se: Option<f64>| p.zip(se).map_or("–".into(), |(p, se)| pm(p, se));
    for r in &s.reliability {
        let label = if r.terrain_independent {
            format!("`{}` (does not depend on the terrain)", r.constraint)
        } else {
            format!("`{}`", r.constraint)
        };
        t.row([
            label,
            r.lower.map_or("–".into(), num),
            r.upper.map_or("–".into(), num),
            pm_opt(r.chosen_p_accepted, r.chosen_se_accepted),
            pm_opt(r.given_p_accepted, r.given_se_accepted),
        ]);
    }
    t.row([
        "share of draws the model refuses (buried idler or sprocket)".to_string(),
        String::new(),
        String::new(),
        format!("{:.4}", 1.0 - accepted),
        s.accepted_given.map_or("–".into(), |p| format!("{:.4}", 1.0 - p)),
    ]);
    t.row([
        "**every limit at once, refused draws counted as failures**".to_string(),
        String::new(),
        String::new(),
        pm(all.0, all.1),
        s.reliability_all_given.map_or("–".into(), |(p, se)| pm(p, se)),
    ]);
    doc.table(t);
    let (p_all, _) = all;
    if s.reliability.is_empty() {
        doc.paragraph("The problem has no limits, so there is nothing to hold.");
    } else if p_all < 0.9 && s.design_source != "file" {
        doc.paragraph(format!(
            "**The chosen design holds every limit on only {:.1} % of sampled peat: it is an optimum for the design \
             terrain, not a robust one.** The design terrain (`sepang-undrained-design`: stiffness at mean − 1 SD) sits \
             near the 16th percentile of the stiffness distributions, so a design that uses its limits fully at that \
             terrain fails on the weaker part of the peat.",
            100.0 * p_all
        ));
    } else {
        doc.paragraph(format!("The chosen design holds every limit on {:.1} % of sampled peat.", 100.0 * p_all));
    }
}

/// The report document (figures, when given, go after the one-at-a-time table).
pub fn doc(s: &Sensitivity, figures: Vec<Figure>) -> Doc {
    let obj = s.metrics[0];
    let mut doc = Doc::new(format!("trackopt sensitivity: {}", s.name));
    doc.paragraph(format!(
        "Design: {} (road wheels {}, sprocket teeth {}). Slip {}. {}",
        s.design_source,
        s.design.road_wheels,
        s.design.sprocket_teeth.map_or("–".into(), |z| z.to_string()),
        s.slip,
        match s.objective_field {
            None => format!("Objective `{obj}`."),
            Some(f) => format!(
                "Objective `{f}`, a design variable no terrain moves: the tables analyse `{obj}` in its place."
            ),
        }
    ));
    // Reliability first: the plain answer.
    doc.section("Reliability on uncertain peat");
    match (s.reliability_all_chosen, s.accepted_chosen) {
        (Some(all), Some(accepted)) => reliability_section(&mut doc, s, all, accepted),
        _ => {
            doc.paragraph(
                "The problem has no limits (no `constraints`), so there is nothing to hold and no reliability table; \
                 below is the sensitivity of the given design's metrics to the terrain.",
            );
        }
    }
    doc.heading(3, "Terrain distributions (truncated normals)");
    let mut t = Table::new(vec![
        Column::text("parameter"),
        Column::number("mean"),
        Column::number("SD"),
        Column::number("min"),
        Column::number("max"),
    ]);
    for d in &s.distributions {
        t.row([format!("`{}`", d.parameter), sig(d.mean, 4), sig(d.sd, 3), sig(d.lower, 3), sig(d.upper, 3)]);
    }
    doc.table(t);

    if !s.shadow_prices.is_empty() {
        doc.section("Shadow prices of the binding limits");
        doc.paragraph(
            "Change of the optimal objective per unit increase of the limit: clarabel's dual, and a re-solve with the \
             limit moved.",
        );
        let mut t = Table::new(vec![
            Column::text("limit"),
            Column::number("value"),
            Column::number("shadow price (dual)"),
            Column::number("re-solve"),
        ]);
        for c in &s.shadow_prices {
            t.row([format!("`{}`", c.name), sig(c.value, 5), sig(c.multiplier, 5), opt(c.resolve_multiplier, 5)]);
        }
        doc.table(t);
    }

    doc.section("Global sensitivity: Sobol indices");
    doc.paragraph(format!(
        "Saltelli sampling, N = {} ({} runs per analysis), {} points; 95 % bootstrap intervals. S1: share of the \
         variance explained by the parameter alone; ST: including its interactions.",
        s.samples,
        s.samples * (TerrainField::ALL.len() + 2),
        s.sobol_sampling
    ));
    let shown: Vec<usize> = (0..s.metrics.len()).filter(|&m| !s.terrain_independent.contains(&s.metrics[m])).collect();
    if !s.terrain_independent.is_empty() {
        doc.paragraph(format!(
            "Left out of the tables (they do not depend on the terrain): {}.",
            s.terrain_independent.iter().map(|m| format!("`{m}`")).collect::<Vec<_>>().join(", ")
        ));
    }
    // One table per metric, so that it fits a terminal however many metrics there are.
    for &m in &shown {
        doc.heading(3, format!("`{}`", s.metrics[m]));
        let mut t = Table::new(vec![
            Column::text("parameter"),
            Column::number("S1"),
            Column::number("S1 95 % interval"),
            Column::number("ST"),
            Column::number("ST 95 % interval"),
        ]);
        for p in TerrainField::ALL {
            let r = &s.sobol[m * TerrainField::ALL.len() + p.index()];
            t.row([
                format!("`{p}`"),
                format!("{:.3}", r.first),
                format!("[{:.3}, {:.3}]", r.first_ci.0, r.first_ci.1),
                format!("{:.3}", r.total),
                format!("[{:.3}, {:.3}]", r.total_ci.0, r.total_ci.1),
            ]);
        }
        doc.table(t);
    }
    // The most influential parameters for the objective (or, when the objective does not depend on
    // the terrain, for the first metric that does).
    if let Some(&m) = shown.first() {
        let name = s.metrics[m];
        let mut ranked: Vec<&SobolRow> = s.sobol.iter().filter(|r| r.metric == name).collect();
        ranked.sort_by(|a, b| b.total.partial_cmp(&a.total).unwrap_or(std::cmp::Ordering::Equal));
        doc.paragraph(format!(
            "Most influential for `{name}` (by total index): {}.{}",
            ranked.iter().take(3).map(|r| format!("`{}` ({:.3})", r.parameter, r.total)).collect::<Vec<_>>().join(", "),
            if name == obj { String::new() } else { format!(" The objective `{obj}` does not depend on the terrain.") }
        ));
    }

    doc.section("Global sensitivity: Morris elementary effects");
    doc.paragraph(format!(
        "{} trajectories on an 8-level grid. μ*: mean |effect| (importance); σ: spread (non-linearity or \
         interaction).",
        s.morris_trajectories
    ));
    for &m in &shown {
        doc.heading(3, format!("`{}`", s.metrics[m]));
        let mut t = Table::new(vec![Column::text("parameter"), Column::number("μ*"), Column::number("σ")]);
        for p in TerrainField::ALL {
            let r = &s.morris[m * TerrainField::ALL.len() + p.index()];
            t.row([format!("`{p}`"), sig(r.mu_star, 3), sig(r.sigma, 3)]);
        }
        doc.table(t);
    }

    one_at_a_time_section(&mut doc, s);
    for f in figures {
        doc.figure(f);
    }

    local_section(&mut doc, s);
    doc
}

/// The one-at-a-time table (tornado order).
fn one_at_a_time_section(doc: &mut Doc, s: &Sensitivity) {
    let obj = s.metrics[0];
    doc.section("One at a time (tornado order)");
    doc.paragraph(format!(
        "Each parameter at −10, −5, +5 and +10 % of its value (of its box width when it is 0); `{obj}` at each, ✗ \
         where a limit breaks, (out) where a design variable leaves its box."
    ));
    let mut t = Table::new(vec![
        Column::text("parameter"),
        Column::number("value"),
        Column::number("−10 %"),
        Column::number("−5 %"),
        Column::number("+5 %"),
        Column::number("+10 %"),
        Column::number("largest change"),
    ]);
    for r in &s.one_at_a_time {
        let mut row: Vec<Cell> = vec![format!("`{}` ({})", r.parameter, r.kind).into(), sig(r.value, 4).into()];
        for c in &r.cells {
            let v = c.metrics.as_ref().map_or("refused".into(), |m| sig(m[0], 5));
            let v = format!("{v}{}", if c.outside_bounds { " (out)" } else { "" });
            row.push(if c.limits_hold == Some(false) { Cell::broken(v) } else { v.into() });
        }
        row.push(sig(r.effect, 3).into());
        t.row(row);
    }
    doc.table(t);
}

/// The local derivatives and elasticities.
fn local_section(doc: &mut Doc, s: &Sensitivity) {
    let obj = s.metrics[0];
    doc.section("Local sensitivity");
    doc.paragraph("Derivatives and elasticities (x/f)·∂f/∂x at the chosen design.");
    let mut cols = vec![Column::text("parameter"), Column::number("difference")];
    cols.extend(s.metrics.iter().map(|m| Column::number(format!("∂`{m}`/∂x"))));
    cols.push(Column::number(format!("elasticity of `{obj}`")));
    let mut t = Table::new(cols);
    for r in &s.local {
        let mut row = vec![format!("`{}` ({})", r.parameter, r.kind), r.difference.to_string()];
        row.extend(r.derivative.iter().map(|d| opt(*d, 3)));
        row.push(opt(r.elasticity[0], 3));
        t.row(row);
    }
    doc.table(t);
    let worst = s.local.iter().map(|r| r.step_disagreement).filter(|d| d.is_finite()).fold(0.0, f64::max);
    doc.paragraph(format!(
        "Worst relative disagreement between steps h and 10h: {}. Model runs: {}.",
        sig(worst, 2),
        s.model_evaluations
    ));
}

/// The Markdown report (`sensitivity.md`).
pub fn text(s: &Sensitivity) -> String {
    doc(s, Vec::new()).markdown()
}

/// The files `sensitivity --out DIR` writes, by name: sensitivity.md, sensitivity.html (the
/// tornado inline, the problem and the analysis embedded), sensitivity.json and the CSVs.
pub fn outputs(problem: &Problem, s: &Sensitivity, dir: &Path) -> Result<Vec<(&'static str, String)>> {
    let json = to_json(s);
    let tornado = tornado(problem, s)?;
    let html = doc(
        s,
        vec![tornado.figure("The one-at-a-time table as a tornado: each bar spans the objective's change over ±10 %.")],
    )
    .html(&HtmlOptions {
        problem: Some(to_json(&super::solve::rebased(problem, dir))),
        result: Some(json.clone()),
        rerun: Some("trackopt sensitivity sensitivity.html".into()),
        provenance: [super::solve::provenance(problem), vec![format!("sampling seed {}", s.seed)]].concat(),
    });
    let mut files = vec![("sensitivity.md", text(s)), ("sensitivity.html", html), ("sensitivity.json", json)];
    files.extend(csvs(s));
    Ok(files)
}

/// The tornado chart of the one-at-a-time table, at the analysed design.
fn tornado(problem: &Problem, s: &Sensitivity) -> Result<crate::plot::Drawing> {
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
    crate::plot::tornado::draw(&crate::sensitivity::Tornado::from_oat(m.id, baseline, &s.one_at_a_time), &s.name, &at)
}

/// `sensitivity --plots DIR`: the tornado chart of the one-at-a-time table.
pub fn plots(problem: &Problem, s: &Sensitivity, dir: &Path) -> Result<String> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
    Ok(tornado(problem, s)?.write(&dir.join("tornado.svg"))?.describe())
}
