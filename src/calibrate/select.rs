//! Two checks of a calibration with a model variant (docs/MODEL.md §7, "Model variants fitted to
//! the field data"):
//!
//! - **Selection-aware cross-validation** (`calibrate.select`): the variant itself is chosen by
//!   AICc inside each leave-one-out fold, on the fold's training rows only, so the choice of
//!   variant is cross-validated too. Each candidate is fitted to all rows (the multi-start of the
//!   main fit) and then refitted without each row from that optimum (warm start); in fold k the
//!   candidate with the smallest AICc on its n − 1 training rows predicts row k.
//! - **A parameter the fit holds** (`held_correlation`): with c_t fitted and μ_t held, the
//!   correlation of the two estimates if μ_t were freed at its value, from the Jacobian of the
//!   residuals at the fit over the parameters inside their box and μ_t.

use serde::Serialize;

use super::loo::refit_leave_one_out;
use super::multistart::{multi_start, residuals};
use super::scores::rmse_by_quantity;
use super::spec::{Parameter, Setup, Target};
use super::{fit, Evaluator, BOUND_TOLERANCE};
use crate::error::{Error, Result};
use crate::model::{Design, Performance, Variant, VARIANT_PARAMETERS};
use crate::problem::Problem;

/// One candidate variant of the selection.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Candidate {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub model: crate::version::Name,
    pub variant: Variant,
    /// Fitted parameters (terrain and design as the main fit, plus the variant's own).
    pub parameters: usize,
    /// AICc of its fit to all rows.
    pub aicc: f64,
    /// Its own leave-one-out RMSE per quantity (report units).
    #[serde(deserialize_with = "crate::version::de::vec_named")]
    pub loo_rmse: Vec<(&'static str, f64)>,
    /// Folds in which AICc chose it.
    pub chosen_in_folds: usize,
}

/// The selection-aware cross-validation.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Selection {
    pub candidates: Vec<Candidate>,
    /// The candidate AICc prefers on all rows.
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub chosen_on_all_rows: crate::version::Name,
    /// The candidate chosen in each fold (data row order).
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub chosen_per_fold: Vec<crate::version::Name>,
    /// Leave-one-out RMSE per quantity of the whole procedure (choose by AICc, then predict).
    #[serde(deserialize_with = "crate::version::de::vec_named")]
    pub loo_rmse: Vec<(&'static str, f64)>,
    /// Every quantity with a reference has a selection-aware RMSE below the reference's.
    pub beats_reference: Option<bool>,
}

/// AICc of a weighted least-squares fit: n ln(SSR/n) + 2k + 2k(k + 1)/(n − k − 1), with n the
/// residuals and k = p + 1 (the p parameters and the residual variance). Infinite when
/// n ≤ k + 1.
pub fn aicc(ssr: f64, n: usize, p: usize) -> f64 {
    let k = (p + 1) as f64;
    let n_f = n as f64;
    if n_f <= k + 1.0 || ssr <= 0.0 {
        return f64::INFINITY;
    }
    n_f * (ssr / n_f).ln() + 2.0 * k + 2.0 * k * (k + 1.0) / (n_f - k - 1.0)
}

/// The candidate's parameters: the main fit's terrain and design parameters, then the variant's
/// own, in the box `calibrate.fit` gives or else their whole accepted range.
fn candidate_parameters(setup: &Setup, v: &Variant) -> Vec<Parameter> {
    let mut out: Vec<Parameter> =
        setup.parameters.iter().filter(|p| !matches!(p.target, Target::Model(_))).cloned().collect();
    for (k, (name, _, range, _)) in VARIANT_PARAMETERS.iter().enumerate() {
        if v.uses(k) {
            let (min, max) = setup.spec.fit.get(*name).map_or((range.lo, range.hi), |b| (b.min, b.max));
            out.push(Parameter { name, target: Target::Model(k), min, max, start: v.parameter(k) });
        }
    }
    out
}

/// Runs the selection-aware cross-validation over `calibrate.select`; None without it.
pub fn selection(
    problem: &Problem,
    setup: &Setup,
    reference_rmse: &[(&'static str, f64)],
) -> Result<Option<Selection>> {
    let Some(candidates) = setup.spec.select.as_ref() else { return Ok(None) };
    let n = setup.observations.len();
    let mut fitted = Vec::with_capacity(candidates.len());
    for (c, v) in candidates.iter().enumerate() {
        let params = candidate_parameters(setup, v);
        let ev = Evaluator { design: problem.design, terrain: problem.terrain, variant: *v, parameters: &params };
        let refused = || {
            Error::input(
                &problem.file,
                format!("calibrate.select[{c}]"),
                format!("the model `{}` cannot be fitted: no start or fold can be evaluated", v.name()),
            )
        };
        let full = &multi_start(&ev, setup, &setup.weights).ok_or_else(refused)?.best;
        let folds = refit_leave_one_out(&ev, setup, &setup.weights, &full.u).ok_or_else(refused)?;
        let loo: Vec<Performance> = folds.iter().map(|f| f.2).collect();
        let p = params.len();
        let fold_aicc: Vec<f64> = folds.iter().map(|f| aicc(f.0.ssr, f.0.residuals.len(), p)).collect();
        fitted.push((v, p, aicc(full.ssr, full.residuals.len(), p), rmse_by_quantity(setup, &loo), loo, fold_aicc));
    }
    let argmin =
        |score: &dyn Fn(usize) -> f64| (0..fitted.len()).fold(0, |b, c| if score(c) < score(b) { c } else { b });
    let chosen: Vec<usize> = (0..n).map(|k| argmin(&|c| fitted[c].5[k])).collect();
    let on_all = argmin(&|c| fitted[c].2);
    let picked: Vec<Performance> = (0..n).map(|k| fitted[chosen[k]].4[k]).collect();
    let loo_rmse = rmse_by_quantity(setup, &picked);
    let refs: Vec<(f64, f64)> = reference_rmse
        .iter()
        .filter_map(|(name, r)| loo_rmse.iter().find(|x| x.0 == *name).map(|x| (x.1, *r)))
        .collect();
    Ok(Some(Selection {
        candidates: fitted
            .iter()
            .enumerate()
            .map(|(c, (v, p, a, rmse, ..))| Candidate {
                model: v.name(),
                variant: **v,
                parameters: *p,
                aicc: *a,
                loo_rmse: rmse.clone(),
                chosen_in_folds: chosen.iter().filter(|&&x| x == c).count(),
            })
            .collect(),
        chosen_on_all_rows: fitted[on_all].0.name(),
        chosen_per_fold: chosen.iter().map(|&c| fitted[c].0.name()).collect(),
        loo_rmse,
        beats_reference: (!refs.is_empty()).then(|| refs.iter().all(|(a, b)| a < b)),
    }))
}

/// The correlation of the running-gear loss fraction c_t with the transmission efficiency μ_t if
/// μ_t were fitted as well, at the fit `u_best`: from the Jacobian of the weighted residuals over
/// the parameters inside their box and μ_t (one-sided at μ_t's bound), cov = s²(JᵀJ)⁻¹. None
/// unless c_t is fitted and μ_t is not, or when that JᵀJ is singular.
pub fn held_correlation(ev: &Evaluator, setup: &Setup, u_best: &[f64]) -> Option<HeldCorrelation> {
    let c_t = ev.parameters.iter().position(|p| matches!(p.target, Target::Model(0)))?;
    if ev.parameters.iter().any(|p| p.name == "transmission_efficiency") {
        return None;
    }
    let field = Design::field("transmission_efficiency")?;
    let mu_t = (field.get)(&ev.design);
    // The free parameters (inside their box) and μ_t over its accepted range.
    let inside: Vec<usize> =
        (0..u_best.len()).filter(|&i| u_best[i] > BOUND_TOLERANCE && u_best[i] < 1.0 - BOUND_TOLERANCE).collect();
    if !inside.contains(&c_t) {
        return None;
    }
    let mut params: Vec<Parameter> = inside.iter().map(|&i| ev.parameters[i].clone()).collect();
    params.push(Parameter {
        name: field.name,
        target: Target::Design(field),
        min: field.range.lo,
        max: field.range.hi,
        start: mu_t,
    });
    // The parameters on a bound stay at their fitted values, written into the base.
    let x_best = ev.to_x(u_best);
    let (mut design, mut terrain, mut variant) = (ev.design, ev.terrain, ev.variant);
    for (i, p) in ev.parameters.iter().enumerate() {
        p.apply(x_best[i], &mut design, &mut terrain, &mut variant);
    }
    let ext = Evaluator { design, terrain, variant, parameters: &params };
    let mut u: Vec<f64> = inside.iter().map(|&i| u_best[i]).collect();
    u.push((mu_t - field.range.lo) / (field.range.hi - field.range.lo));
    let all: Vec<usize> = (0..setup.observations.len()).collect();
    let f = |u: &[f64]| residuals(&ext, setup, &setup.weights, &all, u);
    let r = f(&u)?;
    let ssr: f64 = r.iter().map(|x| x * x).sum();
    let (mut j, _) = fit::jacobian(&f, &u, &r, fit::LmConfig::default().fd_step);
    for (i, p) in params.iter().enumerate() {
        let width = p.max - p.min;
        for k in 0..r.len() {
            j[(k, i)] /= width;
        }
    }
    let unc = fit::uncertainty(&j, ssr);
    let corr = unc.correlation?;
    let k_ct = inside.iter().position(|&i| i == c_t)?;
    Some(HeldCorrelation {
        fitted: ev.parameters[c_t].name,
        held: field.name,
        held_value: mu_t,
        correlation: corr[(k_ct, params.len() - 1)],
        over: params.iter().map(|p| p.name).collect(),
    })
}

/// See [`held_correlation`].
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct HeldCorrelation {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub fitted: crate::version::Name,
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub held: crate::version::Name,
    pub held_value: f64,
    /// Correlation of the two estimates had both been fitted.
    pub correlation: f64,
    /// The parameters of that correlation matrix.
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub over: Vec<crate::version::Name>,
}

/// The largest share of one row in the leave-one-out sum of squared errors of each quantity:
/// (quantity, slip of that row, share in [0, 1]).
pub fn dominant_rows(setup: &Setup, loo: &[Performance]) -> Vec<(&'static str, f64, f64)> {
    setup
        .measured
        .iter()
        .filter_map(|&q| {
            let errs: Vec<(f64, f64)> = setup
                .observations
                .iter()
                .zip(loo)
                .filter_map(|(o, p)| o.measured[q as usize].map(|m| (o.slip, (q.get(p) - m).powi(2))))
                .collect();
            let total: f64 = errs.iter().map(|e| e.1).sum();
            let worst = errs.iter().copied().fold((f64::NAN, 0.0), |a, e| if e.1 > a.1 { e } else { a });
            (total > 0.0).then(|| (q.name(), worst.0, worst.1 / total))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aicc_by_hand() {
        // n = 36, p = 6 (k = 7), SSR = 7.2: 36 ln 0.2 + 14 + 2·7·8/28 = −57.9398 + 14 + 4 = −39.9398.
        assert!((aicc(7.2, 36, 6) - (36.0 * 0.2f64.ln() + 18.0)).abs() < 1e-12);
        assert!((aicc(7.2, 36, 6) + 39.9398).abs() < 1e-4);
        assert_eq!(aicc(1.0, 5, 3), f64::INFINITY);
    }
}
