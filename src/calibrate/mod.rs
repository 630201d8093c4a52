//! `trackopt calibrate`: terrain (and unknown vehicle) parameters fitted to field measurements,
//! with leave-one-out cross-validation of how far the fit can be trusted.
//!
//! - [`spec`]: the `calibrate` section of a problem file and the measured data, checked.
//! - [`fit`]: bounded least squares (projected Levenberg–Marquardt) and the estimate's statistics.
//! - [`multistart`]: the weighted residuals and the fit from every starting point.
//! - [`loo`]: the leave-one-out folds (refitted, or linearised above [`EXACT_LOO_MAX_ROWS`] rows).
//! - [`scores`]: the scores per quantity and per row, the fitted parameters, the trade-off sweep.
//! - [`select`]: the selection-aware cross-validation and the correlation with a held parameter.
//! - [`verdict`]: the warnings and the verdict against the reference.
//! - [`report`]: the Markdown report; [`plot`]: the measured-against-fitted curves as SVG.
//!
//! # Method
//! The weighted residual of quantity q in row k is w_q · w_k · (predicted − measured), in the
//! quantity's model unit (kN, fraction, m); the fit minimises their sum of squares over the box
//! of the fitted parameters. It starts from the problem's own values (clamped into the box) and
//! from `starts − 1` points of a scrambled Sobol sequence (seed [`SOBOL_SEED`]) over the box, and
//! keeps the best. Everything is deterministic.
//!
//! At the optimum, cov = s²(JᵀWJ)⁻¹ with s² = SSR/(n − p) (n weighted residuals, p parameters)
//! gives standard errors and correlations; they assume an interior optimum and a locally linear
//! model. Leave-one-out: each row in turn is dropped (all its quantities), the parameters are
//! refitted from the full fit's optimum (a warm start, not a fresh multi-start), and the dropped
//! row is predicted. Scores (RMSE, MAE, R², the t-test of Tables 4–5) are unweighted, per
//! quantity, in report units (kN, percentage points, mm).

pub mod fit;
pub mod loo;
pub mod multistart;
pub mod scores;
pub mod select;
pub mod spec;
pub mod verdict;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::model::{Bound, Design, Performance, SlipFree, Terrain, Variant};
use crate::problem::Problem;
use crate::validate::Scores;
use fit::{LmConfig, LmStatus};
use loo::{leave_one_out, loo_method};
pub use loo::{EXACT_LOO_MAX_ROWS, LOO_TRUST_RADIUS};
pub use multistart::start_points;
use multistart::{multi_start, residuals};
use scores::{data_points, fitted_parameters, quantity_fits, resistance_check, tradeoff};
pub use scores::{Tradeoff, TradeoffRow};
use spec::Parameter;
use verdict::{verdict, warnings};

/// Seed of the Sobol starting points.
pub const SOBOL_SEED: u32 = 6;
/// |correlation| above which two parameters are reported as hard to tell apart.
pub const CORRELATION_WARNING: f64 = 0.95;
/// Condition number of the unit-diagonal JᵀWJ above which it is reported as near-singular: a
/// condition index √κ above 30 (Belsley, Kuh & Welsch, *Regression Diagnostics*, Wiley 1980).
pub const CONDITION_WARNING: f64 = 900.0;
/// A parameter within this fraction of its box width from a bound is "on the bound".
pub const BOUND_TOLERANCE: f64 = 1e-6;
/// Relative SSR margin within which a start counts as having reached the best fit.
pub const SAME_OPTIMUM: f64 = 1e-6;

/// One fitted parameter.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct FittedParameter {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    /// `terrain`, `design` or `model`.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub kind: crate::version::Name,
    pub start: f64,
    pub value: f64,
    /// From cov = s²(JᵀWJ)⁻¹; left out of the JSON (never null) when JᵀWJ is singular.
    #[serde(default = "crate::version::de::nan", skip_serializing_if = "not_finite")]
    pub standard_error: f64,
    pub min: f64,
    pub max: f64,
    /// The bound the fit ends on, if any; in JSON its [`Bound::key`] (`min`, `max`) or `none`
    /// (never null).
    #[serde(serialize_with = "bound_word", deserialize_with = "bound_of_word")]
    #[schemars(schema_with = "bound_word_schema")]
    pub on_bound: Option<Bound>,
    /// Smallest and largest value over the leave-one-out fits.
    pub loo_min: f64,
    pub loo_max: f64,
}

/// A number JSON cannot hold (serde_json would write null).
fn not_finite(x: &f64) -> bool {
    !x.is_finite()
}

/// `on_bound` as a word: `min`, `max` or `none`.
fn bound_word<S: serde::Serializer>(bound: &Option<Bound>, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(bound.map_or("none", Bound::key))
}

fn bound_of_word<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Option<Bound>, D::Error> {
    match <String as serde::Deserialize>::deserialize(d)?.as_str() {
        "none" => Ok(None),
        "min" => Ok(Some(Bound::Lower)),
        "max" => Ok(Some(Bound::Upper)),
        other => Err(serde::de::Error::custom(format!(
            "unknown on_bound `{}`; expected min, max or none",
            crate::error::excerpt(other)
        ))),
    }
}

fn bound_word_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "type": "string", "enum": ["min", "max", "none"] })
}

/// The Wald–Wolfowitz runs test on the signs of the residuals ordered by slip (normal
/// approximation): too few runs mean the residuals follow a pattern in slip, not noise.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct RunsTest {
    /// Signs of the residuals in slip order (`+` predicted above measured, `-` below, `0` exact).
    pub signs: String,
    pub positive: usize,
    pub negative: usize,
    pub runs: usize,
    pub expected_runs: f64,
    pub z: f64,
    pub p_two_sided: f64,
}

/// How well one quantity is fitted, in report units.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct QuantityFit {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub unit: crate::version::Name,
    /// Quantity weight of the fit.
    pub weight: f64,
    /// The problem's starting terrain and design; null when the model cannot evaluate them.
    pub start: Option<Scores>,
    pub fitted: Scores,
    /// Leave-one-out cross-validated predictions.
    pub loo: Scores,
    /// The `reference_*` column (e.g. the paper's prediction), on the rows that have it.
    pub reference: Option<Scores>,
    /// Runs test of the fitted residuals in slip order.
    pub runs: RunsTest,
}

/// One quantity at one measured row, report units.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct PointValue {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub name: crate::version::Name,
    pub measured: f64,
    /// The problem's starting model; left out (never null) when it cannot be evaluated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    pub fitted: f64,
    pub loo: f64,
    /// The row's `reference_*` value; left out (never null) when the row has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<f64>,
}

/// One measured row.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Point {
    /// Line in the data file.
    pub line: usize,
    pub slip: f64,
    pub weight: f64,
    pub values: Vec<PointValue>,
    /// Motion resistance the measured drawbar pull and efficiency imply,
    /// R = DP·(μ_t(1 − i)/η − 1) with the fitted μ_t, kN (Eq. 33 solved for the thrust). Left out
    /// (never null) where it is not defined: a row without both DP and η, or with η = 0 (the data
    /// refuse η outside [0, 1]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implied_resistance_kn: Option<f64>,
    /// The fitted model's motion resistance R_tm, kN.
    pub model_resistance_kn: f64,
    /// Thrust the measurements imply, F = μ_t(1 − i)·DP/η (Eq. 33), kN; left out where
    /// `implied_resistance_kn` is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub implied_thrust_kn: Option<f64>,
    /// The fitted model's thrust F_tt, kN.
    pub model_thrust_kn: f64,
}

/// The fitted model's resistance against what the data imply.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct ResistanceCheck {
    /// R_tm of the fitted model (Eq. 21–28), kN: the same at every slip.
    pub model_kn: f64,
    /// Its internal part R_in (Eq. 27), kN: fixed by weight and speed, no terrain parameter moves it.
    pub internal_kn: f64,
    pub compaction_kn: f64,
    pub bulldozing_kn: f64,
    /// (slip, implied resistance in kN) for every row with both DP and η measured, by slip.
    pub implied: Vec<(f64, f64)>,
}

/// Does the calibrated model beat the reference prediction under cross-validation?
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Verdict {
    pub reference: String,
    /// Per quantity with a reference: (name, LOO RMSE, reference RMSE, LOO better).
    pub quantities: Vec<(String, f64, f64, bool)>,
    /// Fitted parameters on a bound of their box.
    pub on_bounds: Vec<String>,
    pub beats: bool,
    pub statement: String,
    /// When it does not beat the reference: what in the model's structure stands in the way,
    /// each item computed from this calibration.
    pub evidence: Vec<String>,
    /// When it beats the reference or fits a model variant: what the data do not support, each
    /// item computed from this calibration.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub caveats: Vec<String>,
}

/// The run of the fit.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Method {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub algorithm: crate::version::Name,
    pub starts: usize,
    /// Starts whose fit ended within 10⁻⁶ relative of the best SSR.
    pub reached_best: usize,
    pub best_start: usize,
    /// Above [`multistart::SCREEN_ROWS`] rows: the rows of the thinned log the starts were
    /// screened on (every k-th row); the best screened end point was then refined on all rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub screened_rows: Option<usize>,
    pub status: LmStatus,
    pub iterations: usize,
    pub evaluations: usize,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub loo: crate::version::Name,
    pub loo_not_converged: usize,
}

/// Everything `calibrate` reports.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Calibration {
    /// The version of this JSON (`"MAJOR.MINOR"`, `crate::version`).
    #[serde(default)]
    pub schema_version: crate::version::SchemaVersion,
    pub name: String,
    pub notes: String,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: crate::version::Name,
    pub data: String,
    pub rows: usize,
    pub residuals: usize,
    pub unused_columns: Vec<String>,
    /// What the data's `reference_*` columns are.
    pub reference: Option<String>,
    pub method: Method,
    pub parameters: Vec<FittedParameter>,
    /// Correlation matrix of the estimates (order of `parameters`); null when singular.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// Condition number of JᵀWJ scaled to unit diagonal; left out of the JSON (never null) when
    /// infinite.
    #[serde(default = "crate::version::de::nan", skip_serializing_if = "not_finite")]
    pub condition_number: f64,
    /// The least-determined parameter combination (eigenvector of the smallest eigenvalue of the
    /// unit-diagonal JᵀWJ), as (name, component); reported when JᵀWJ is near-singular.
    #[serde(deserialize_with = "crate::version::de::vec_named")]
    pub weakest_direction: Vec<(crate::version::Name, f64)>,
    /// Parameters that do not change the fit at all.
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub no_effect: Vec<crate::version::Name>,
    /// Weighted sum of squared residuals at the optimum, its degrees of freedom and s².
    pub ssr: f64,
    pub dof: usize,
    pub residual_variance: f64,
    pub quantities: Vec<QuantityFit>,
    pub points: Vec<Point>,
    pub resistance: ResistanceCheck,
    pub verdict: Option<Verdict>,
    pub warnings: Vec<String>,
    /// In-sample RMSE for other weights of one quantity (when the problem asks for it).
    pub tradeoff: Option<Tradeoff>,
    /// The calibrated terrain and design.
    pub terrain: Terrain,
    pub design: Design,
    /// The starting terrain and design (the problem file's).
    pub start_terrain: Terrain,
    pub start_design: Design,
    /// The fitted model variant (the problem's, with any fitted model parameter written in).
    pub variant: Variant,
    /// The selection-aware cross-validation (`calibrate.select`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selection: Option<select::Selection>,
    /// c_t against the held μ_t (when c_t is fitted and μ_t is not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_correlation: Option<select::HeldCorrelation>,
    /// Per quantity: the slip of the row with the largest share of the leave-one-out squared
    /// error, and that share (only with a model variant).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[serde(deserialize_with = "crate::version::de::vec_named2")]
    pub dominant_rows: Vec<(crate::version::Name, f64, f64)>,
}

impl Calibration {
    /// The problem's own model variant: the fitted one with each fitted model parameter back at
    /// its start.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn start_variant(&self) -> Variant {
        let mut v = self.variant;
        for p in self.parameters.iter().filter(|p| p.kind == "model") {
            if let Some(k) = Variant::parameter_index(p.name) {
                *v.parameter_mut(k) = p.start;
            }
        }
        v
    }
}

/// Evaluates parameter vectors (in their own units) over the data's slips.
pub struct Evaluator<'a> {
    pub design: Design,
    pub terrain: Terrain,
    pub variant: Variant,
    pub parameters: &'a [Parameter],
}

impl Evaluator<'_> {
    /// The design, terrain and model variant with `x` written in.
    pub fn apply(&self, x: &[f64]) -> (Design, Terrain, Variant) {
        let (mut d, mut t, mut v) = (self.design, self.terrain, self.variant);
        for (p, &x) in self.parameters.iter().zip(x) {
            p.apply(x, &mut d, &mut t, &mut v);
        }
        (d, t, v)
    }

    /// The model with `x` written in, its slip-free part computed ([`SlipFree`]), or None when
    /// it refuses the inputs.
    pub fn model(&self, x: &[f64]) -> Option<SlipFree> {
        let (d, t, v) = self.apply(x);
        d.check().ok()?;
        t.check().ok()?;
        v.check().ok()?;
        SlipFree::new(&d, &t, v).ok()
    }

    /// The model at each slip, or None when it refuses the inputs.
    pub fn performance(&self, x: &[f64], slips: &[f64]) -> Option<Vec<Performance>> {
        let m = self.model(x)?;
        slips.iter().map(|&s| m.at(s).ok()).collect()
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        self.parameters.iter().zip(u).map(|(p, &u)| p.min + u * (p.max - p.min)).collect()
    }
}

/// The curves of a calibration's figure (`fit.svg`, [`crate::plot::calibration`]): the fitted
/// and the starting model on a slip grid spanning the data.
#[derive(Clone, Debug, Serialize)]
pub struct FitCurves {
    /// The slips of the grid: 201 from below the smallest measured slip (from half the top at
    /// most) to 5 % above the largest.
    pub grid: Vec<f64>,
    /// The fitted model at each slip (`None` when the model refuses any of them).
    pub fitted: Option<Vec<Performance>>,
    /// The starting model (the problem's own terrain and variant) at each slip.
    pub start: Option<Vec<Performance>>,
}

/// The fitted and the starting model of `c` on a slip grid spanning the data (from its smallest
/// slip: below it, toward zero slip, η falls steeply negative where no data say anything).
pub fn fit_curves(c: &Calibration) -> FitCurves {
    let hi = c.points.iter().map(|p| p.slip).fold(0.0, f64::max);
    let top = (hi * 1.05).clamp(0.02, 0.99);
    let lo = c.points.iter().map(|p| p.slip).fold(top, f64::min).min(top / 2.0);
    let n = 200;
    let grid: Vec<f64> = (0..=n).map(|k| lo + (top - lo) * k as f64 / n as f64).collect();
    let ev = Evaluator { design: c.design, terrain: c.terrain, variant: c.variant, parameters: &[] };
    let fitted = ev.performance(&[], &grid);
    let start = crate::sweep::sweep(&c.start_design, &c.start_terrain, c.start_variant(), &grid).ok();
    FitCurves { grid, fitted, start }
}

/// The most data rows `calibrate` accepts: the multi-start fit itself is linear in the rows, but
/// each of its model evaluations covers every row.
pub const MAX_ROWS: usize = 20_000;

/// Runs the calibration of a problem with a `calibrate` section.
pub fn calibrate(problem: &Problem) -> Result<Calibration> {
    calibrate_with_progress(problem, &crate::progress::Quiet)
}

/// [`calibrate`], reporting its stages to `progress`: the multi-start fit, the leave-one-out
/// refits, and the weight trade-off when the problem asks for one.
///
/// It stops when `progress` asks ([`crate::Error::Interrupted`]) or at
/// `solver.time_limit_s` ([`crate::Error::TimeLimit`]): every fit's residuals are
/// refused from then on.
pub fn calibrate_with_progress(problem: &Problem, progress: &dyn crate::progress::Progress) -> Result<Calibration> {
    let mut setup = spec::setup(problem)?;
    let limit = crate::control::problem_time_limit(problem)?;
    progress.begin("calibrate: fit, leave-one-out, trade-off", Some(2 + u64::from(setup.tradeoff.is_some())));
    let cal = crate::control::watched(progress, limit, |stop| {
        setup.stop = stop.clone();
        let cal = calibrate_setup(problem, &setup, progress);
        // What a stopped run computed is not an answer, whatever it says.
        stop.check("the calibration").and(cal)
    });
    progress.finish();
    cal
}

fn calibrate_setup(
    problem: &Problem,
    setup: &spec::Setup,
    progress: &dyn crate::progress::Progress,
) -> Result<Calibration> {
    let ev = Evaluator {
        design: problem.design,
        terrain: problem.terrain,
        variant: problem.variant,
        parameters: &setup.parameters,
    };
    let p = setup.parameters.len();
    let n_rows = setup.observations.len();
    let all: Vec<usize> = (0..n_rows).collect();

    // Multi-start fit.
    let f_all = |u: &[f64]| residuals(&ev, setup, &setup.weights, &all, u);
    let fit_all = multi_start(&ev, setup, &setup.weights).ok_or_else(|| {
        Error::input(
            &problem.file,
            "calibrate.fit",
            "the model cannot be evaluated at any starting point (every start buries the idler or the sprocket, \
             or breaks a design limit); narrow the bounds",
        )
    })?;
    progress.step();
    let best = &fit_all.best;
    let x = ev.to_x(&best.u);
    let n_res = best.residuals.len();

    // Statistics of the estimate: J in the parameters' units.
    let (mut j, _) = fit::jacobian(&f_all, &best.u, &best.residuals, LmConfig::default().fd_step);
    for (i, par) in setup.parameters.iter().enumerate() {
        let width = par.max - par.min;
        for k in 0..n_res {
            j[(k, i)] /= width;
        }
    }
    let unc = fit::uncertainty(&j, best.ssr);

    // Leave-one-out, warm-started from the full fit.
    let folds = leave_one_out(&ev, setup, &setup.weights, &best.u)
        .ok_or_else(|| Error::Runtime("a leave-one-out fit ended where the model cannot be evaluated".into()))?;
    progress.step();

    // Predictions at the data.
    let slips: Vec<f64> = setup.observations.iter().map(|o| o.slip).collect();
    let fitted =
        ev.performance(&x, &slips).ok_or_else(|| Error::Runtime("the fitted model cannot be evaluated".into()))?;
    let start_perf = crate::sweep::sweep(&problem.design, &problem.terrain, problem.variant, &slips).ok();
    let (design, terrain, variant) = ev.apply(&x);

    let quantities = quantity_fits(setup, &slips, &fitted, &folds, start_perf.as_deref());
    let points = data_points(setup, design.transmission_efficiency, &fitted, &folds, start_perf.as_deref());
    let resistance = resistance_check(&points, &fitted);
    let parameters = fitted_parameters(setup, &best.u, &x, &unc, &folds);

    let loo_not_converged = folds.iter().filter(|f| f.0.status == LmStatus::MaxIterations).count();
    let method = Method {
        algorithm: "projected Levenberg-Marquardt (box-constrained, active set), central-difference Jacobian",
        starts: setup.starts,
        reached_best: fit_all.reached_best,
        best_start: fit_all.best_start,
        screened_rows: fit_all.screened_rows,
        status: best.status,
        iterations: best.iterations,
        evaluations: fit_all.evaluations,
        loo: loo_method(n_rows),
        loo_not_converged,
    };

    let correlation = unc.correlation.as_ref().map(|c| (0..p).map(|i| (0..p).map(|k| c[(i, k)]).collect()).collect());
    let mut cal = Calibration {
        schema_version: crate::version::SchemaVersion::CURRENT,
        name: problem.name.clone(),
        notes: problem.notes.clone(),
        model: problem.variant.name(),
        data: setup.spec.data.clone(),
        rows: n_rows,
        residuals: n_res,
        unused_columns: setup.unused_columns.clone(),
        reference: setup.spec.reference.clone(),
        method,
        parameters,
        correlation,
        condition_number: unc.condition_number,
        weakest_direction: if unc.condition_number > CONDITION_WARNING {
            setup.parameters.iter().zip(&unc.weakest_direction).map(|(p, &v)| (p.name, v)).collect()
        } else {
            Vec::new()
        },
        no_effect: unc.no_effect.iter().map(|&i| setup.parameters[i].name).collect(),
        ssr: best.ssr,
        dof: n_res - p,
        residual_variance: unc.residual_variance,
        quantities,
        points,
        resistance,
        verdict: None,
        warnings: Vec::new(),
        tradeoff: None,
        terrain,
        design,
        start_terrain: problem.terrain,
        start_design: problem.design,
        variant,
        selection: None,
        held_correlation: None,
        dominant_rows: Vec::new(),
    };
    if !problem.variant.is_reading_only() {
        cal.held_correlation = select::held_correlation(&ev, setup, &best.u);
        let loo: Vec<Performance> = folds.iter().map(|f| f.2).collect();
        cal.dominant_rows = select::dominant_rows(setup, &loo);
    }
    let references: Vec<(&'static str, f64)> =
        cal.quantities.iter().filter_map(|q| q.reference.as_ref().map(|r| (q.name, r.rmse))).collect();
    cal.selection = select::selection(problem, setup, &references)?;
    cal.tradeoff = tradeoff(&ev, setup, &cal.quantities);
    if cal.tradeoff.is_some() {
        progress.step();
    }
    cal.warnings = warnings(&cal);
    cal.verdict = verdict(&cal, setup.spec.reference.as_deref());
    Ok(cal)
}
