//! `trackopt sensitivity`: what moves the result, what relaxing a limit buys, and whether the
//! design still works on weaker peat (MODEL.md section 6).
//!
//! At a fixed chosen design (the optimum by default): local derivatives and elasticities, the
//! one-at-a-time ±5/10 % table, the shadow prices of the solve, and under terrain uncertainty
//! (Table 1's means and SDs, truncated normals) Sobol first-order and total indices (Saltelli
//! sampling, bootstrap intervals), Morris μ*/σ, and the probability that each limit holds.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::gsa::{self, Input, MorrisConfig, ReliabilityConfig, SobolConfig};
use crate::io::write_atomic;
use crate::io::{parse_json, read_text};
use crate::model::{metric, Design, MetricInfo, TERRAIN_FIELDS};
use crate::opt::solve::{solve, ConstraintReport};
use crate::opt::spec::{OptSpec, SlipPoint};
use crate::problem::Problem;
use crate::sensitivity::{
    default_distributions, local, one_at_a_time, parameters, LocalRow, OatRow, Param, Target, TerrainDist,
};
pub use crate::sensitivity::{DistSpec, SensitivitySpec};
use crate::table::{num, sig, Table};

/// Options of the command.
#[derive(Clone, Debug, Default)]
pub struct SensitivityOptions {
    /// A `solve` result (`result.json`) whose `design` is analysed instead of solving again.
    pub design: Option<PathBuf>,
    pub samples: Option<usize>,
    pub seed: Option<u64>,
    pub format: Format,
    pub out: Option<PathBuf>,
    pub quiet: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct SobolRow {
    pub metric: &'static str,
    pub parameter: &'static str,
    pub first: f64,
    pub first_ci: (f64, f64),
    pub total: f64,
    pub total_ci: (f64, f64),
}

#[derive(Clone, Debug, Serialize)]
pub struct MorrisRow {
    pub metric: &'static str,
    pub parameter: &'static str,
    pub mu: f64,
    pub mu_star: f64,
    pub sigma: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct ReliabilityRow {
    pub constraint: String,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub chosen_p: f64,
    pub chosen_se: f64,
    pub given_p: Option<f64>,
    pub given_se: Option<f64>,
}

/// The whole analysis.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    pub name: String,
    /// Where the chosen design comes from: `optimum`, `file`, or the `--design` path.
    pub design_source: String,
    pub design: Design,
    pub slip: String,
    pub metrics: Vec<&'static str>,
    pub distributions: Vec<TerrainDist>,
    pub local: Vec<LocalRow>,
    pub one_at_a_time: Vec<OatRow>,
    pub shadow_prices: Vec<ConstraintReport>,
    pub samples: usize,
    pub seed: u64,
    pub sobol: Vec<SobolRow>,
    pub sobol_sampling: String,
    pub morris: Vec<MorrisRow>,
    pub morris_trajectories: usize,
    pub reliability: Vec<ReliabilityRow>,
    pub reliability_samples: usize,
    pub reliability_all_chosen: (f64, f64),
    pub reliability_all_given: Option<(f64, f64)>,
    /// Share of terrain samples the model accepts at the chosen / given design (the rest bury the
    /// idler or sprocket, and count as breaking every limit).
    pub accepted_chosen: f64,
    pub accepted_given: Option<f64>,
    /// Metrics with zero variance over the terrain samples (they depend on the design only).
    pub terrain_independent: Vec<&'static str>,
    pub model_evaluations: usize,
}

fn read_design(path: &Path) -> Result<Design> {
    #[derive(Deserialize)]
    struct WithDesign {
        design: Design,
    }
    let text = read_text(path)?;
    let d: WithDesign = {
        // Only the `design` key is read; the rest of a result.json is ignored.
        let v: serde_json::Value = parse_json(&text, path)?;
        serde_path_to_error::deserialize(&v).map_err(|e| Error::Json {
            file: path.to_path_buf(),
            line: 0,
            column: 0,
            path: e.path().to_string(),
            message: e.into_inner().to_string(),
        })?
    };
    d.design.check().map_err(|e| Error::model(path, e))?;
    Ok(d.design.with_sprocket_resolved())
}

fn gsa_err(e: gsa::GsaError) -> Error {
    Error::Argument(format!("sensitivity: {e}"))
}

/// Runs the analysis.
pub fn analyse(problem: Problem, opts: &SensitivityOptions, progress: &(dyn Fn(usize) + Sync)) -> Result<Sensitivity> {
    let file = problem.file.clone();
    // The section's shape was checked when the problem file was parsed (with line and column).
    let spec_raw: SensitivitySpec = problem.raw.sensitivity.clone().unwrap_or_default();
    let samples = opts.samples.or(spec_raw.samples).unwrap_or(4096);
    let seed = opts.seed.or(spec_raw.seed).unwrap_or(1);
    let trajectories = spec_raw.morris_trajectories.unwrap_or(50);
    let rel_samples = spec_raw.reliability_samples.unwrap_or(20_000);
    let bootstrap = spec_raw.bootstrap.unwrap_or(200);
    // Sizes are checked before anything is allocated or solved.
    if !samples.is_power_of_two() || !(16..=gsa::MAX_SOBOL_SAMPLES).contains(&samples) {
        return Err(Error::Argument(format!(
            "--samples {samples}: must be a power of two in [16, {}]",
            gsa::MAX_SOBOL_SAMPLES
        )));
    }
    for (name, v, lo, hi) in [
        ("sensitivity.morris_trajectories", trajectories, 2, gsa::MAX_MORRIS_TRAJECTORIES),
        ("sensitivity.reliability_samples", rel_samples, 100, gsa::MAX_RELIABILITY_SAMPLES),
        ("sensitivity.bootstrap", bootstrap, 10, 100_000),
    ] {
        if v < lo || v > hi {
            return Err(Error::input(&file, name, format!("{name} = {v} is outside the allowed range [{lo}, {hi}]")));
        }
    }

    // Distributions: defaults, then overrides.
    let mut dists = default_distributions(&problem.terrain, problem.preset.as_ref());
    for (name, o) in spec_raw.distributions.clone().unwrap_or_default() {
        let path = format!("sensitivity.distributions.{name}");
        let k = TERRAIN_FIELDS.iter().position(|f| *f == name).ok_or_else(|| {
            Error::input(
                &file,
                &path,
                format!("`{name}` is not a terrain parameter; valid: {}", TERRAIN_FIELDS.join(", ")),
            )
        })?;
        let d = &mut dists[k];
        d.mean = o.mean.unwrap_or(d.mean);
        d.sd = o.sd.unwrap_or(d.sd);
        d.lower = o.min.unwrap_or(d.lower);
        d.upper = o.max.unwrap_or(d.upper);
        let phys = crate::sensitivity::PHYSICAL[k];
        if !(d.sd >= 0.0 && d.sd.is_finite() && d.lower < d.upper && d.lower >= phys.0 && d.upper <= phys.1) {
            return Err(Error::input(
                &file,
                &path,
                format!(
                    "needs sd ≥ 0 and {} ≤ min < max ≤ {} (physical values); got sd {}, [{}, {}]",
                    phys.0, phys.1, d.sd, d.lower, d.upper
                ),
            ));
        }
    }
    let inputs: Vec<Input> = dists
        .iter()
        .map(|d| Input::trunc_normal(d.parameter, d.mean, d.sd, d.lower, d.upper))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::input(&file, "sensitivity.distributions", e))?;

    // The chosen design, its slip, its metrics.
    let has_objective = problem.raw.objective.is_some();
    let spec = if has_objective { Some(OptSpec::from_problem(problem.clone())?) } else { None };
    let mut shadow_prices = Vec::new();
    let mut solve_evals = 0;
    let (design, source) = match (&opts.design, &spec) {
        (Some(p), _) => (read_design(p)?, p.display().to_string()),
        (None, Some(s)) => {
            let sol = solve(s, &|| {}).map_err(Error::Runtime)?;
            solve_evals = sol.stats.evaluations;
            shadow_prices = sol.constraints.iter().filter(|c| c.active).cloned().collect();
            (sol.design, "optimum".to_string())
        }
        (None, None) => (problem.design, "file".to_string()),
    };
    let slip = spec.as_ref().map_or(SlipPoint::Fixed(problem.operating.slip), |s| s.objective.slip);
    let objective: &'static MetricInfo =
        spec.as_ref().map_or(metric("tractive_efficiency").expect("exists"), |s| s.objective.metric);
    let mut metrics: Vec<&'static MetricInfo> = vec![objective];
    let mut limits: Vec<(Option<f64>, Option<f64>)> = vec![(None, None)];
    if let Some(s) = &spec {
        for c in &s.constraints {
            metrics.push(c.metric);
            limits.push((c.lower, c.upper));
        }
    }
    for extra in ["tractive_efficiency", "max_sinkage_m"] {
        if !metrics.iter().any(|m| m.name == extra) {
            metrics.push(metric(extra).expect("exists"));
            limits.push((None, None));
        }
    }
    let target = Target { design, terrain: problem.terrain, variant: problem.variant, slip, metrics: metrics.clone() };
    let params: Vec<Param> = match &spec {
        Some(s) => parameters(&s.variables),
        None => ["track_width_m", "contact_length_m", "grouser_height_m", "idler_diameter_m", "cg_offset_m"]
            .iter()
            .map(|n| Param::Design { field: crate::model::Design::field(n).expect("field"), bounds: None })
            .chain((0..6).map(|index| Param::Terrain { index }))
            .collect(),
    };
    let local_rows = local(&target, &params);
    let tolerant: Vec<(Option<f64>, Option<f64>)> = limits.iter().map(|&l| crate::tol::with_tolerance(l)).collect();
    let oat = one_at_a_time(&target, &params, &tolerant);

    // The global analyses at the fixed design.
    let evals = AtomicUsize::new(0);
    let model_at = |d: Design| {
        let target = &target;
        let evals = &evals;
        move |x: &[f64]| {
            evals.fetch_add(1, Ordering::Relaxed);
            let mut t = target.terrain;
            for (k, v) in x.iter().enumerate() {
                *t.value_mut(k) = *v;
            }
            target.eval(&d, &t)
        }
    };
    let nm = metrics.len();
    let sob = gsa::sobol(
        &inputs,
        nm,
        model_at(design),
        &SobolConfig { samples, bootstrap, confidence: 0.95, seed, sampling: gsa::Sampling::Sobol },
        progress,
    )
    .map_err(gsa_err)?;
    let mor = gsa::morris(
        &inputs,
        nm,
        model_at(design),
        &MorrisConfig { trajectories, levels: 8, seed: seed.wrapping_add(1), clip: 0.005 },
        progress,
    )
    .map_err(gsa_err)?;
    let con_limits: Vec<(Option<f64>, Option<f64>)> = limits.iter().skip(1).copied().collect();
    let constrained: Vec<usize> = (1..nm).filter(|&k| limits[k] != (None, None)).collect();
    let rel_model = |d: Design| {
        let f = model_at(d);
        let constrained = constrained.clone();
        move |x: &[f64]| f(x).map(|v| constrained.iter().map(|&k| v[k]).collect::<Vec<f64>>())
    };
    // A limit holds within the solver's feasibility tolerance (scaled like the solver's rows), so
    // that an optimum sitting on a limit is not counted as breaking it by rounding.
    let rel_limits: Vec<(Option<f64>, Option<f64>)> =
        constrained.iter().map(|&k| crate::tol::with_tolerance(con_limits[k - 1])).collect();
    let rcfg = ReliabilityConfig { samples: rel_samples, seed: seed.wrapping_add(2) };
    let rel = gsa::reliability(&inputs, &rel_limits, rel_model(design), &rcfg, progress).map_err(gsa_err)?;
    let given_rel = if design != problem.design && !constrained.is_empty() {
        Some(gsa::reliability(&inputs, &rel_limits, rel_model(problem.design), &rcfg, progress).map_err(gsa_err)?)
    } else {
        None
    };

    let mut sobol_rows = Vec::new();
    let mut morris_rows = Vec::new();
    for (m, metric) in metrics.iter().enumerate() {
        for (k, name) in TERRAIN_FIELDS.iter().enumerate() {
            let s = sob.indices[m][k];
            sobol_rows.push(SobolRow {
                metric: metric.name,
                parameter: name,
                first: s.first,
                first_ci: s.first_ci,
                total: s.total,
                total_ci: s.total_ci,
            });
            let mo = mor.indices[m][k];
            morris_rows.push(MorrisRow {
                metric: metric.name,
                parameter: name,
                mu: mo.mu,
                mu_star: mo.mu_star,
                sigma: mo.sigma,
            });
        }
    }
    let reliability = constrained
        .iter()
        .enumerate()
        .map(|(j, &k)| ReliabilityRow {
            constraint: metrics[k].name.to_string(),
            lower: limits[k].0,
            upper: limits[k].1,
            chosen_p: rel.constraints[j].p,
            chosen_se: rel.constraints[j].se,
            given_p: given_rel.as_ref().map(|g| g.constraints[j].p),
            given_se: given_rel.as_ref().map(|g| g.constraints[j].se),
        })
        .collect();
    Ok(Sensitivity {
        name: problem.name.clone(),
        design_source: source,
        design,
        slip: match slip {
            SlipPoint::Fixed(s) => format!("{s}"),
            SlipPoint::PeakOver(a, b) => format!("peak over [{a}, {b}]"),
        },
        metrics: metrics.iter().map(|m| m.name).collect(),
        distributions: dists,
        local: local_rows,
        one_at_a_time: oat,
        shadow_prices,
        samples,
        seed,
        sobol: sobol_rows,
        sobol_sampling: format!("{:?}", sob.sampling),
        morris: morris_rows,
        morris_trajectories: trajectories,
        reliability,
        reliability_samples: rel_samples,
        reliability_all_chosen: (rel.all.p, rel.all.se),
        reliability_all_given: given_rel.as_ref().map(|g| (g.all.p, g.all.se)),
        accepted_chosen: 1.0 - rel.failed as f64 / rel_samples as f64,
        accepted_given: given_rel.as_ref().map(|g| 1.0 - g.failed as f64 / rel_samples as f64),
        terrain_independent: {
            // Zero variance up to rounding, relative to the metric's value at the chosen design.
            let at = target.eval(&design, &problem.terrain).unwrap_or_else(|| vec![0.0; nm]);
            metrics
                .iter()
                .zip(&sob.variance)
                .zip(&at)
                .filter(|((_, v), f)| v.sqrt() <= 1e-9 * f.abs().max(1e-12))
                .map(|((m, _), _)| m.name)
                .collect()
        },
        model_evaluations: evals.load(Ordering::Relaxed) + solve_evals,
    })
}

/// Runs the command: prints text or JSON, and with `--out` writes the report, the JSON and CSVs.
pub fn run(problem: Problem, opts: &SensitivityOptions) -> Result<String> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("sensitivity writes CSV files with --out DIR; use --format text or json".into()));
    }
    let bar = if !opts.quiet && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} sensitivity: {pos} model runs {elapsed}")
                .expect("static"),
        );
        Some(b)
    } else {
        None
    };
    let s = analyse(problem, opts, &|n| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    render(&s, opts)
}

/// Prints an analysis (text or JSON) and, with `--out`, writes the report, the JSON and CSVs.
pub fn render(s: &Sensitivity, opts: &SensitivityOptions) -> Result<String> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("sensitivity writes CSV files with --out DIR; use --format text or json".into()));
    }
    let json = to_json(s);
    let report = text(s);
    if let Some(dir) = &opts.out {
        std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
        write_atomic(&dir.join("sensitivity.md"), &report)?;
        write_atomic(&dir.join("sensitivity.json"), &json)?;
        for (name, csv) in csvs(s) {
            write_atomic(&dir.join(name), &csv)?;
        }
    }
    Ok(if opts.format == Format::Json { json } else { report })
}

fn opt(x: Option<f64>, d: usize) -> String {
    x.map_or("–".into(), |v| sig(v, d))
}

/// The CSV summaries written by `--out`.
pub fn csvs(s: &Sensitivity) -> Vec<(&'static str, String)> {
    let mut sobol = String::from("metric,parameter,first,first_lo,first_hi,total,total_lo,total_hi\n");
    for r in &s.sobol {
        sobol.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            r.metric, r.parameter, r.first, r.first_ci.0, r.first_ci.1, r.total, r.total_ci.0, r.total_ci.1
        ));
    }
    let mut morris = String::from("metric,parameter,mu,mu_star,sigma\n");
    for r in &s.morris {
        morris.push_str(&format!("{},{},{},{},{}\n", r.metric, r.parameter, r.mu, r.mu_star, r.sigma));
    }
    let mut rel = String::from("constraint,lower,upper,chosen_p,chosen_se,given_p,given_se\n");
    let o = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    for r in &s.reliability {
        rel.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.constraint,
            o(r.lower),
            o(r.upper),
            r.chosen_p,
            r.chosen_se,
            o(r.given_p),
            o(r.given_se)
        ));
    }
    rel.push_str(&format!(
        "all,,,{},{},{},{}\n",
        s.reliability_all_chosen.0,
        s.reliability_all_chosen.1,
        o(s.reliability_all_given.map(|g| g.0)),
        o(s.reliability_all_given.map(|g| g.1))
    ));
    let mut oat = String::from("parameter,kind,value,change,perturbed,objective,limits_hold\n");
    for r in &s.one_at_a_time {
        for c in &r.cells {
            oat.push_str(&format!(
                "{},{},{},{},{},{},{}\n",
                r.parameter,
                r.kind,
                r.value,
                c.change,
                c.value,
                o(c.metrics.as_ref().map(|m| m[0])),
                c.limits_hold.map_or(String::new(), |b| b.to_string())
            ));
        }
    }
    vec![("sobol.csv", sobol), ("morris.csv", morris), ("reliability.csv", rel), ("one_at_a_time.csv", oat)]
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
        format!("{:.4}", s.accepted_chosen),
        s.accepted_given.map_or("–".into(), |p| format!("{p:.4}")),
    ]);
    t.row([
        "**all at once**".to_string(),
        String::new(),
        String::new(),
        pm(s.reliability_all_chosen.0, s.reliability_all_chosen.1),
        s.reliability_all_given.map_or("–".into(), |(p, se)| pm(p, se)),
    ]);
    out.push_str(&t.render());
    let (p_all, _) = s.reliability_all_chosen;
    out.push('\n');
    if s.reliability.is_empty() {
        out.push_str("The problem has no limits, so there is nothing to hold.\n\n");
    } else if p_all < 0.9 {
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
