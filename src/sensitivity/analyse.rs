//! The sensitivity pipeline around a chosen design (docs/MODEL.md §5): the settings with their
//! defaults, range checks, the terrain distributions with the problem's overrides, then local and
//! one-at-a-time tables, Sobol, Morris and reliability under terrain uncertainty.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::Serialize;

use super::{local, one_at_a_time, parameters, LocalRow, OatRow, Param, Target, TerrainDist};
use crate::error::{Error, Result};
use crate::gsa::{self, MorrisConfig, ReliabilityConfig, SobolConfig};
use crate::model::{Design, Metric, MetricInfo, TerrainField};
use crate::opt::optimise;
use crate::opt::solve::ConstraintReport;
use crate::opt::spec::OptSpec;
use crate::problem::Problem;
use crate::progress::{Progress, Quiet};
use crate::sweep::SlipPoint;

/// Settings of the analysis. [`Settings::default`] holds the defaults, once;
/// [`Settings::from_problem`] applies the problem file's `sensitivity` section over them.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Saltelli base samples N (a power of two): N·(k + 2) model runs.
    pub samples: usize,
    /// Seed of all sampling.
    pub seed: u64,
    /// Morris trajectories (on an 8-level grid).
    pub morris_trajectories: usize,
    /// Monte Carlo samples for the reliability.
    pub reliability_samples: usize,
    /// Bootstrap resamples for the Sobol intervals.
    pub bootstrap: usize,
    /// The design analysed instead of solving again (`--design FILE`), named in the report.
    pub design: Option<DesignChoice>,
}

/// A design chosen by the caller, with where it came from (the report names it).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignChoice {
    pub design: Design,
    /// `--design`'s file, or what else gave it.
    pub source: String,
}

impl DesignChoice {
    /// The design of `--design FILE`, named by its file.
    pub fn from_file(d: &crate::problem::DesignFile) -> DesignChoice {
        DesignChoice { design: d.design, source: crate::error::printable(&d.file.display().to_string()).into_owned() }
    }
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            samples: 4096,
            seed: 1,
            morris_trajectories: 50,
            reliability_samples: 20_000,
            bootstrap: 200,
            design: None,
        }
    }
}

impl Settings {
    /// The defaults with the problem's `sensitivity` section applied (its shape was checked when
    /// the problem file was parsed, with line and column; its values are checked by [`analyse`]).
    pub fn from_problem(problem: &Problem) -> Settings {
        let d = Settings::default();
        let Some(s) = &problem.raw.sensitivity else { return d };
        Settings {
            samples: s.samples.unwrap_or(d.samples),
            seed: s.seed.unwrap_or(d.seed),
            morris_trajectories: s.morris_trajectories.unwrap_or(d.morris_trajectories),
            reliability_samples: s.reliability_samples.unwrap_or(d.reliability_samples),
            bootstrap: s.bootstrap.unwrap_or(d.bootstrap),
            design: None,
        }
    }
}

#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct SobolRow {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub metric: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    pub first: f64,
    pub first_ci: (f64, f64),
    pub total: f64,
    pub total_ci: (f64, f64),
}

#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct MorrisRow {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub metric: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    pub mu: f64,
    pub mu_star: f64,
    pub sigma: f64,
}

/// One limit's reliability. `*_p_accepted`: the probability that it holds among the terrain
/// draws the model accepts (no buried idler or sprocket), what the report shows per limit;
/// `*_p`: that it holds and the model accepts the draw (a refused draw counts as a failure).
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct ReliabilityRow {
    pub constraint: String,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// The metric does not vary with the terrain (it depends on the design only).
    pub terrain_independent: bool,
    pub chosen_p_accepted: Option<f64>,
    pub chosen_se_accepted: Option<f64>,
    pub given_p_accepted: Option<f64>,
    pub given_se_accepted: Option<f64>,
    pub chosen_p: f64,
    pub chosen_se: f64,
    pub given_p: Option<f64>,
    pub given_se: Option<f64>,
    /// The 95 % Wilson score intervals of `chosen_p` and `given_p` over the reliability draws
    /// (honest at a probability of 0 or 1, where the SE is 0).
    pub chosen_interval: Option<crate::stats::Interval>,
    pub given_interval: Option<crate::stats::Interval>,
}

/// The whole analysis.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Sensitivity {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    /// Where the chosen design comes from: `optimum`, `place optimum`, `file`, or the
    /// `--design` path.
    pub design_source: String,
    /// The problem's objective when it is a design field (the payload `weight_kn`), which no
    /// terrain moves: `metrics[0]` is then `tractive_efficiency`, analysed in its place.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[serde(default, deserialize_with = "crate::version::de::opt_static_str")]
    pub objective_field: Option<crate::version::Name>,
    pub design: Design,
    pub slip: String,
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub metrics: Vec<crate::version::Name>,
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
    /// All limits at once at the chosen design (`None` when the problem has no limits: no
    /// reliability is computed then).
    pub reliability_all_chosen: Option<(f64, f64)>,
    pub reliability_all_given: Option<(f64, f64)>,
    /// Share of terrain samples the model accepts at the chosen / given design (the rest bury the
    /// idler or sprocket, and count as breaking every limit); `None` without limits.
    pub accepted_chosen: Option<f64>,
    pub accepted_given: Option<f64>,
    /// Metrics with zero variance over the terrain samples (they depend on the design only).
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub terrain_independent: Vec<crate::version::Name>,
    pub model_evaluations: usize,
}

/// The largest Saltelli N `sensitivity` runs: 2¹⁶ (N·(k + 2) = 524,288 model runs per analysis).
pub const MAX_SAMPLES: usize = 1 << 16;

/// The largest N × bootstrap resamples (the Sobol intervals' cost): 2²⁴.
pub const MAX_BOOTSTRAP_WORK: usize = 1 << 24;

fn gsa_err(e: gsa::GsaError) -> Error {
    Error::Argument(format!("sensitivity: {e}"))
}

/// The whole analysis at its settings (no progress report).
pub fn analyse(problem: &Problem, settings: &Settings) -> Result<Sensitivity> {
    analyse_with_progress(problem, settings, &Quiet)
}

/// [`analyse`], reporting the number of model runs so far to `progress`.
pub fn analyse_with_progress(problem: &Problem, settings: &Settings, progress: &dyn Progress) -> Result<Sensitivity> {
    let limit = crate::control::problem_time_limit(problem)?;
    progress.begin("sensitivity", None);
    let result = crate::control::watched(progress, limit, |stop| {
        let r = run(problem, settings, &|n| progress.set(n as u64), stop);
        // What a stopped run computed is not an answer (its model runs were refused).
        stop.check("the sensitivity analysis").and(r)
    });
    progress.finish();
    result
}

/// A metric's limits (lower, upper), either open.
type Bounds = (Option<f64>, Option<f64>);

/// The analysis: checks, distributions, the chosen design, local tables, then the global analyses.
fn run(
    problem: &Problem,
    settings: &Settings,
    progress: &(dyn Fn(usize) + Sync),
    stop: &crate::control::Stop,
) -> Result<Sensitivity> {
    let file = problem.file.clone();
    check_sizes(settings, &file)?;

    // Distributions: defaults, then overrides (one source for `sensitivity` and `reliability`).
    let dists = crate::uncertainty::distributions(problem)?;
    let inputs = crate::uncertainty::inputs(&dists, &file)?;

    // The chosen design, its slip, its metrics.
    let has_objective = problem.raw.objective.is_some();
    let mut spec = if has_objective { Some(OptSpec::from_problem(problem.clone())?) } else { None };
    if let Some(s) = spec.as_mut() {
        s.stop = stop.clone();
    }
    let chosen = chosen_design(problem, settings, spec.as_ref())?;
    stop.check("the sensitivity analysis's solve")?;
    let design = chosen.design;
    let slip = spec.as_ref().map_or(SlipPoint::Fixed(problem.operating.slip), |s| s.objective.slip);
    let (metrics, limits) = metrics_and_limits(problem, spec.as_ref())?;
    let target = Target { design, terrain: problem.terrain, variant: problem.variant, slip, metrics: metrics.clone() };
    let params = local_parameters(spec.as_ref());
    let local_rows = local(&target, &params);
    let tolerant: Vec<Bounds> = limits.iter().map(|&l| crate::tol::with_tolerance(l)).collect();
    let oat = one_at_a_time(&target, &params, &tolerant);

    let global = global_analyses(&target, &inputs, &limits, problem.design, settings, progress, stop)?;
    let (sobol_rows, morris_rows) = index_rows(&metrics, &global);
    let independent = terrain_independent(&target, problem, &metrics, &global.sobol.variance);
    let mut reliability = reliability_rows(&metrics, &limits, &global, settings.reliability_samples);
    for r in &mut reliability {
        r.terrain_independent = independent.contains(&r.constraint.as_str());
    }
    let rel_samples = settings.reliability_samples;
    let (rel, given_rel) = (&global.chosen, &global.given);
    Ok(Sensitivity {
        schema_version: crate::version::SchemaVersion::CURRENT,
        name: problem.name.clone(),
        design_source: chosen.source,
        objective_field: spec.as_ref().and_then(|s| match s.objective.quantity {
            crate::opt::spec::Quantity::Field(f) => Some(f.name),
            crate::opt::spec::Quantity::Metric(_) => None,
        }),
        design,
        slip: match slip {
            SlipPoint::Fixed(s) => format!("{s}"),
            SlipPoint::PeakOver(a, b) => format!("peak over [{a}, {b}]"),
        },
        metrics: metrics.iter().map(|m| m.name).collect(),
        distributions: dists,
        local: local_rows,
        one_at_a_time: oat,
        shadow_prices: chosen.shadow_prices,
        samples: settings.samples,
        seed: settings.seed,
        sobol: sobol_rows,
        sobol_sampling: format!("{:?}", global.sobol.sampling),
        morris: morris_rows,
        morris_trajectories: settings.morris_trajectories,
        reliability,
        reliability_samples: rel_samples,
        reliability_all_chosen: rel.as_ref().map(|r| (r.all.p, r.all.se)),
        reliability_all_given: given_rel.as_ref().map(|g| (g.all.p, g.all.se)),
        accepted_chosen: rel.as_ref().map(|r| 1.0 - r.failed as f64 / rel_samples as f64),
        accepted_given: given_rel.as_ref().map(|g| 1.0 - g.failed as f64 / rel_samples as f64),
        terrain_independent: independent,
        model_evaluations: global.evaluations + chosen.solve_evaluations,
    })
}

/// Checks the sizes of the settings, before anything is allocated or solved.
fn check_sizes(settings: &Settings, file: &Path) -> Result<()> {
    let Settings { samples, morris_trajectories: trajectories, reliability_samples: rel_samples, bootstrap, .. } =
        *settings;
    if !samples.is_power_of_two() || !(16..=MAX_SAMPLES).contains(&samples) {
        return Err(Error::parameter(
            "samples",
            samples,
            format!(
                "must be a power of two in [16, {MAX_SAMPLES}] (the limit bounds the run: N·(k + 2) model runs \
                 and N × bootstrap resamples)"
            ),
        ));
    }
    if samples.saturating_mul(bootstrap) > MAX_BOOTSTRAP_WORK {
        return Err(Error::input(
            file,
            "sensitivity.bootstrap",
            format!(
                "samples {samples} × bootstrap {bootstrap} = {} is more than the limit of {MAX_BOOTSTRAP_WORK}; \
                 lower one of them",
                samples.saturating_mul(bootstrap)
            ),
        ));
    }
    for (name, v, lo, hi) in [
        ("sensitivity.morris_trajectories", trajectories, 2, gsa::MAX_MORRIS_TRAJECTORIES),
        ("sensitivity.reliability_samples", rel_samples, 100, gsa::MAX_RELIABILITY_SAMPLES),
        ("sensitivity.bootstrap", bootstrap, 10, 100_000),
    ] {
        if v < lo || v > hi {
            return Err(Error::input(file, name, format!("{name} = {v} is outside the allowed range [{lo}, {hi}]")));
        }
    }
    Ok(())
}

/// The design analysed, where it comes from, and what solving for it found.
struct Chosen {
    design: Design,
    /// `optimum`, `file`, or the `--design` path.
    source: String,
    /// The active constraints at the optimum (empty when not solved).
    shadow_prices: Vec<ConstraintReport>,
    /// Model runs of the solve (0 when not solved).
    solve_evaluations: usize,
}

/// The design analysed: the `--design` file's, else the optimum of `spec`, else the problem's.
fn chosen_design(problem: &Problem, settings: &Settings, spec: Option<&OptSpec>) -> Result<Chosen> {
    let mut shadow_prices = Vec::new();
    let mut solve_evals = 0;
    let (design, source) = match (&settings.design, spec) {
        (Some(c), _) => (c.design, c.source.clone()),
        // A place's optimum is the place solve's (judged on its units), not the problem's
        // deterministic one.
        (None, Some(s)) if problem.raw.place.is_some() => {
            let mut place = crate::place::PlaceProblem::of(problem)?.expect("a place section");
            place.set_stop(&s.stop);
            let solved = place.solve(&|| {})?;
            solve_evals = solved.outcome.work.evaluations;
            (solved.optimum.design, "place optimum".to_string())
        }
        (None, Some(s)) => {
            let sol = optimise(s, &|| {})?;
            solve_evals = sol.stats.evaluations;
            shadow_prices = sol.constraints.iter().filter(|c| c.active).cloned().collect();
            (sol.design, "optimum".to_string())
        }
        (None, None) => (problem.design, "file".to_string()),
    };
    Ok(Chosen { design, source, shadow_prices, solve_evaluations: solve_evals })
}

/// The metrics analysed (the objective first, then the limited ones and the extras) and their limits.
fn metrics_and_limits(problem: &Problem, spec: Option<&OptSpec>) -> Result<(Vec<&'static MetricInfo>, Vec<Bounds>)> {
    let file = &problem.file;
    // A design-field objective (the payload) moves with no terrain: the efficiency stands in.
    let objective: &'static MetricInfo =
        spec.and_then(|s| s.objective.quantity.metric()).unwrap_or(Metric::TractiveEfficiency.info());
    let mut metrics: Vec<&'static MetricInfo> = vec![objective];
    let mut limits: Vec<Bounds> = vec![(None, None)];
    match spec {
        Some(s) => {
            for c in &s.constraints {
                metrics.push(c.metric);
                limits.push((c.lower, c.upper));
            }
        }
        // Without an objective the given design is analysed against whatever limits the file has.
        None => {
            for (name, b) in problem.raw.constraints.iter().flatten() {
                if problem.raw.place.is_some() && crate::problem::place_metric(name) {
                    continue;
                }
                let path = format!("constraints.{name}");
                let m = name.parse::<Metric>().map_err(|e| Error::input(file, &path, e.to_string()))?.info();
                metrics.push(m);
                limits.push(crate::opt::spec::check_bound(file, &path, b, false)?);
            }
        }
    }
    // The given design's drawbar pull at the operating slip, beside its efficiency.
    let extras: &[Metric] = if spec.is_none() {
        &[Metric::TractiveEfficiency, Metric::DrawbarPullKn, Metric::MaxSinkageM]
    } else {
        &[Metric::TractiveEfficiency, Metric::MaxSinkageM]
    };
    for &extra in extras {
        if !metrics.iter().any(|m| m.id == extra) {
            metrics.push(extra.info());
            limits.push((None, None));
        }
    }
    Ok((metrics, limits))
}

/// The parameters of the local tables: the problem's variables, else five design fields and the terrain.
fn local_parameters(spec: Option<&OptSpec>) -> Vec<Param> {
    match spec {
        Some(s) => parameters(&s.variables),
        None => ["track_width_m", "contact_length_m", "grouser_height_m", "idler_diameter_m", "cg_offset_m"]
            .iter()
            .map(|n| Param::Design { field: crate::model::Design::field(n).expect("field"), bounds: None })
            .chain(TerrainField::ALL.map(|field| Param::Terrain { field }))
            .collect(),
    }
}

/// The global analyses at the chosen design, under terrain uncertainty.
struct Global {
    sobol: gsa::SobolResult,
    morris: gsa::MorrisResult,
    /// The metrics with a limit (indices into the metrics, the objective excluded).
    constrained: Vec<usize>,
    /// The reliability at the chosen design (`None` without limits) and at the given one (`None`
    /// when it is the chosen one).
    chosen: Option<gsa::ReliabilityResult>,
    given: Option<gsa::ReliabilityResult>,
    /// Model runs of these analyses.
    evaluations: usize,
}

/// Runs Sobol, Morris and the reliabilities (chosen, then `given` design) over the terrain inputs.
fn global_analyses(
    target: &Target,
    inputs: &[gsa::Input],
    limits: &[Bounds],
    given: Design,
    settings: &Settings,
    progress: &(dyn Fn(usize) + Sync),
    stop: &crate::control::Stop,
) -> Result<Global> {
    // After a stop every model run is refused at once, and the analysis's error (too many
    // failures) is the stop's.
    let gsa_err = |e| match stop.reason() {
        Some(r) => crate::control::stopped_error(r, "the sensitivity analysis"),
        None => gsa_err(e),
    };
    let Settings {
        samples, seed, morris_trajectories: trajectories, reliability_samples: rel_samples, bootstrap, ..
    } = *settings;
    let design = target.design;
    let evals = AtomicUsize::new(0);
    let model_at = |d: Design| {
        let evals = &evals;
        move |x: &[f64]| {
            if stop.stopped() {
                return None;
            }
            evals.fetch_add(1, Ordering::Relaxed);
            target.eval(&d, &target.terrain.with_values(x))
        }
    };
    let nm = target.metrics.len();
    let sob = gsa::sobol(
        inputs,
        nm,
        model_at(design),
        &SobolConfig { samples, bootstrap, confidence: 0.95, seed, sampling: gsa::Sampling::Sobol, stop: stop.clone() },
        progress,
    )
    .map_err(gsa_err)?;
    let mor = gsa::morris(
        inputs,
        nm,
        model_at(design),
        &MorrisConfig { trajectories, levels: 8, seed: seed.wrapping_add(1), clip: 0.005 },
        progress,
    )
    .map_err(gsa_err)?;
    let con_limits: Vec<Bounds> = limits.iter().skip(1).copied().collect();
    let constrained: Vec<usize> = (1..nm).filter(|&k| limits[k] != (None, None)).collect();
    let rel_model = |d: Design| {
        let f = model_at(d);
        let constrained = constrained.clone();
        move |x: &[f64]| f(x).map(|v| constrained.iter().map(|&k| v[k]).collect::<Vec<f64>>())
    };
    // A limit holds within the solver's feasibility tolerance (scaled like the solver's rows), so
    // that an optimum sitting on a limit is not counted as breaking it by rounding.
    let rel_limits: Vec<Bounds> = constrained.iter().map(|&k| crate::tol::with_tolerance(con_limits[k - 1])).collect();
    let rcfg = ReliabilityConfig { samples: rel_samples, seed: seed.wrapping_add(2) };
    // Without limits there is nothing to hold: no reliability.
    let rel = if constrained.is_empty() {
        None
    } else {
        Some(gsa::reliability(inputs, &rel_limits, rel_model(design), &rcfg, progress).map_err(gsa_err)?)
    };
    let given_rel = if design != given && rel.is_some() {
        Some(gsa::reliability(inputs, &rel_limits, rel_model(given), &rcfg, progress).map_err(gsa_err)?)
    } else {
        None
    };
    let evaluations = evals.load(Ordering::Relaxed);
    Ok(Global { sobol: sob, morris: mor, constrained, chosen: rel, given: given_rel, evaluations })
}

/// The Sobol and Morris rows, by metric then terrain parameter.
fn index_rows(metrics: &[&'static MetricInfo], global: &Global) -> (Vec<SobolRow>, Vec<MorrisRow>) {
    let (sob, mor) = (&global.sobol, &global.morris);
    let mut sobol_rows = Vec::new();
    let mut morris_rows = Vec::new();
    for (m, metric) in metrics.iter().enumerate() {
        for f in TerrainField::ALL {
            let s = sob.indices[m][f.index()];
            sobol_rows.push(SobolRow {
                metric: metric.name,
                parameter: f.name(),
                first: s.first,
                first_ci: s.first_ci,
                total: s.total,
                total_ci: s.total_ci,
            });
            let mo = mor.indices[m][f.index()];
            morris_rows.push(MorrisRow {
                metric: metric.name,
                parameter: f.name(),
                mu: mo.mu,
                mu_star: mo.mu_star,
                sigma: mo.sigma,
            });
        }
    }
    (sobol_rows, morris_rows)
}

/// One reliability row per limited metric, at the chosen and the given design.
fn reliability_rows(
    metrics: &[&'static MetricInfo],
    limits: &[Bounds],
    global: &Global,
    draws: usize,
) -> Vec<ReliabilityRow> {
    let (rel, given_rel) = (&global.chosen, &global.given);
    // p is a count of the draws over their number: the count is recovered exactly.
    let wilson = |p: f64| {
        let n = draws as u64;
        crate::stats::wilson_interval(((p * draws as f64).round() as u64).min(n), n, 0.95)
    };
    global
        .constrained
        .iter()
        .enumerate()
        .map(|(j, &k)| ReliabilityRow {
            constraint: metrics[k].name.to_string(),
            lower: limits[k].0,
            upper: limits[k].1,
            terrain_independent: false,
            chosen_p_accepted: rel.as_ref().and_then(|r| r.constraints_accepted.as_ref()).map(|c| c[j].p),
            chosen_se_accepted: rel.as_ref().and_then(|r| r.constraints_accepted.as_ref()).map(|c| c[j].se),
            given_p_accepted: given_rel.as_ref().and_then(|r| r.constraints_accepted.as_ref()).map(|c| c[j].p),
            given_se_accepted: given_rel.as_ref().and_then(|r| r.constraints_accepted.as_ref()).map(|c| c[j].se),
            chosen_p: rel.as_ref().map_or(f64::NAN, |r| r.constraints[j].p),
            chosen_se: rel.as_ref().map_or(f64::NAN, |r| r.constraints[j].se),
            given_p: given_rel.as_ref().map(|g| g.constraints[j].p),
            given_se: given_rel.as_ref().map(|g| g.constraints[j].se),
            chosen_interval: rel.as_ref().map(|r| wilson(r.constraints[j].p)),
            given_interval: given_rel.as_ref().map(|g| wilson(g.constraints[j].p)),
        })
        .collect()
}

/// The metrics with zero variance over the terrain samples (`variance`, from Sobol).
fn terrain_independent(
    target: &Target,
    problem: &Problem,
    metrics: &[&'static MetricInfo],
    variance: &[f64],
) -> Vec<&'static str> {
    // Zero variance up to rounding, relative to the metric's value at the chosen design.
    let at = target.eval(&target.design, &problem.terrain).unwrap_or_else(|| vec![0.0; metrics.len()]);
    metrics
        .iter()
        .zip(variance)
        .zip(&at)
        .filter(|((_, v), f)| v.sqrt() <= 1e-9 * f.abs().max(1e-12))
        .map(|((m, _), _)| m.name)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::read_text;
    use std::path::Path;

    fn problem(section: &str) -> Problem {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-table6.json");
        let mut v: serde_json::Value = serde_json::from_str(&read_text(&path).unwrap()).unwrap();
        v["sensitivity"] = serde_json::from_str(section).unwrap();
        Problem::from_json(&v.to_string(), &path).unwrap()
    }

    #[test]
    fn the_section_applies_over_the_defaults() {
        let d = Settings::default();
        assert_eq!(Settings::from_problem(&problem("{}")), d);
        let s = Settings::from_problem(&problem(r#"{"samples": 64, "bootstrap": 20}"#));
        assert_eq!(s, Settings { samples: 64, bootstrap: 20, ..d });
    }

    #[test]
    fn the_schema_documents_the_defaults() {
        // The defaults are typed once, in `Settings::default`; the schema's descriptions must agree.
        let schema = serde_json::to_string(&schemars::schema_for!(crate::problem::SensitivitySpec)).unwrap();
        let d = Settings::default();
        for (field, default) in [
            ("samples", d.samples),
            ("seed", d.seed as usize),
            ("morris_trajectories", d.morris_trajectories),
            ("reliability_samples", d.reliability_samples),
            ("bootstrap", d.bootstrap),
        ] {
            assert!(schema.contains(&format!("default {default}")), "{field}: default {default} not in {schema}");
        }
    }

    #[test]
    fn bad_sizes_are_refused_before_any_work() {
        let p = problem("{}");
        let e = analyse(&p, &Settings { samples: 100, ..Settings::default() }).unwrap_err();
        assert!(e.to_string().contains("samples = 100: must be a power of two"), "{e}");
        assert_eq!(e.exit_code(), 2);
        let e = analyse(&p, &Settings { bootstrap: 1, ..Settings::default() }).unwrap_err();
        assert!(e.to_string().contains("sensitivity.bootstrap = 1 is outside the allowed range [10, 100000]"), "{e}");
    }
}
