//! The scores of a fit: per quantity (start, fitted, leave-one-out, reference, and the runs test
//! of the residuals in slip order), per data row, the resistance the measurements imply, the
//! fitted parameters with their spread over the folds, and the weight trade-off sweep.

use serde::Serialize;

use super::fit;
use super::loo::{leave_one_out, Fold};
use super::multistart::multi_start;
use super::spec::{Observation, Setup};
use super::{Evaluator, FittedParameter, Point, PointValue, QuantityFit, ResistanceCheck, RunsTest, BOUND_TOLERANCE};
use crate::model::{Bound, Performance};
use crate::stats::{error_stats, normal_cdf};
use crate::validate::Scores;

pub(super) fn wald_wolfowitz(residuals: &[f64]) -> RunsTest {
    let signs: Vec<bool> = residuals.iter().filter(|r| **r != 0.0).map(|r| *r > 0.0).collect();
    let n1 = signs.iter().filter(|s| **s).count();
    let n2 = signs.len() - n1;
    let runs = if signs.is_empty() { 0 } else { 1 + signs.windows(2).filter(|w| w[0] != w[1]).count() };
    let (a, b, n) = (n1 as f64, n2 as f64, signs.len() as f64);
    let expected = if n > 0.0 { 2.0 * a * b / n + 1.0 } else { f64::NAN };
    let var = if n > 1.0 { 2.0 * a * b * (2.0 * a * b - n) / (n * n * (n - 1.0)) } else { f64::NAN };
    let z = if var > 0.0 { (runs as f64 - expected) / var.sqrt() } else { f64::NAN };
    let p = if z.is_finite() { 2.0 * normal_cdf(-z.abs()) } else { f64::NAN };
    let signs = residuals
        .iter()
        .map(|r| {
            if *r > 0.0 {
                '+'
            } else if *r < 0.0 {
                '-'
            } else {
                '0'
            }
        })
        .collect();
    RunsTest { signs, positive: n1, negative: n2, runs, expected_runs: expected, z, p_two_sided: p }
}

/// RMSE per measured quantity (report units) of predictions `perf[k]` for row k.
pub(super) fn rmse_by_quantity(setup: &Setup, perf: &[Performance]) -> Vec<(&'static str, f64)> {
    setup
        .measured
        .iter()
        .map(|&m| {
            let (pred, meas): (Vec<f64>, Vec<f64>) = setup
                .observations
                .iter()
                .zip(perf)
                .filter_map(|(o, p)| {
                    o.measured[m as usize].map(|v| (m.report_scale() * m.get(p), m.report_scale() * v))
                })
                .unzip();
            (m.name(), error_stats(&pred, &meas).rmse)
        })
        .collect()
}

/// One weight of a trade-off sweep: in-sample and leave-one-out RMSE of each quantity (report
/// units).
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TradeoffRow {
    pub weight: f64,
    #[serde(deserialize_with = "crate::version::de::vec_named")]
    pub rmse: Vec<(crate::version::Name, f64)>,
    #[serde(deserialize_with = "crate::version::de::vec_named")]
    pub loo_rmse: Vec<(crate::version::Name, f64)>,
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub on_bounds: Vec<crate::version::Name>,
    /// Every quantity with a reference has a smaller in-sample RMSE than the reference.
    pub beats_reference: Option<bool>,
    /// The same with the leave-one-out RMSE.
    pub loo_beats_reference: Option<bool>,
}

/// The trade-off sweep.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Tradeoff {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub quantity: crate::version::Name,
    pub rows: Vec<TradeoffRow>,
}

pub(super) fn tradeoff(ev: &Evaluator, setup: &Setup, quantities: &[QuantityFit]) -> Option<Tradeoff> {
    let (q, ws) = setup.tradeoff.as_ref()?;
    let slips: Vec<f64> = setup.observations.iter().map(|o| o.slip).collect();
    let rows = ws
        .iter()
        .filter_map(|&w| {
            let mut weights = setup.weights;
            weights[*q as usize] = w;
            let u = &multi_start(ev, setup, &weights)?.best.u;
            let perf = ev.performance(&ev.to_x(u), &slips)?;
            let rmse = rmse_by_quantity(setup, &perf);
            let folds = leave_one_out(ev, setup, &weights, u)?;
            let loo_perf: Vec<Performance> = folds.iter().map(|f| f.2).collect();
            let loo_rmse = rmse_by_quantity(setup, &loo_perf);
            let beats = |scores: &[(&'static str, f64)]| {
                let refs: Vec<(f64, f64)> = quantities
                    .iter()
                    .filter_map(|qf| {
                        let r = qf.reference.as_ref()?;
                        scores.iter().find(|x| x.0 == qf.name).map(|x| (x.1, r.rmse))
                    })
                    .collect();
                (!refs.is_empty()).then(|| refs.iter().all(|(a, b)| a < b))
            };
            let on_bounds = setup
                .parameters
                .iter()
                .zip(u)
                .filter(|(_, &u)| u <= BOUND_TOLERANCE || u >= 1.0 - BOUND_TOLERANCE)
                .map(|(p, _)| p.name)
                .collect();
            Some(TradeoffRow {
                weight: w,
                beats_reference: beats(&rmse),
                loo_beats_reference: beats(&loo_rmse),
                rmse,
                loo_rmse,
                on_bounds,
            })
        })
        .collect();
    Some(Tradeoff { quantity: q.name(), rows })
}

/// The fit of each measured quantity: start, fitted, leave-one-out and reference scores, and the
/// runs test of its residuals in slip order.
pub(super) fn quantity_fits(
    setup: &Setup,
    slips: &[f64],
    fitted: &[Performance],
    folds: &[Fold],
    start_perf: Option<&[Performance]>,
) -> Vec<QuantityFit> {
    let all: Vec<usize> = (0..setup.observations.len()).collect();
    let mut quantities = Vec::new();
    for &q in &setup.measured {
        let qi = q as usize;
        let s = q.report_scale();
        let rows: Vec<usize> = all.iter().copied().filter(|&k| setup.observations[k].measured[qi].is_some()).collect();
        let meas: Vec<f64> = rows.iter().map(|&k| s * setup.observations[k].measured[qi].unwrap_or(f64::NAN)).collect();
        let fit_v: Vec<f64> = rows.iter().map(|&k| s * q.get(&fitted[k])).collect();
        let loo_v: Vec<f64> = rows.iter().map(|&k| s * q.get(&folds[k].2)).collect();
        let start = start_perf.map(|sp| {
            let v: Vec<f64> = rows.iter().map(|&k| s * q.get(&sp[k])).collect();
            Scores::from(error_stats(&v, &meas))
        });
        let ref_rows: Vec<usize> =
            rows.iter().copied().filter(|&k| setup.observations[k].reference[qi].is_some()).collect();
        let reference = (!ref_rows.is_empty()).then(|| {
            let v: Vec<f64> =
                ref_rows.iter().map(|&k| s * setup.observations[k].reference[qi].unwrap_or(0.0)).collect();
            let m: Vec<f64> = ref_rows.iter().map(|&k| s * setup.observations[k].measured[qi].unwrap_or(0.0)).collect();
            Scores::from(error_stats(&v, &m))
        });
        // Residuals in slip order for the runs test.
        let mut ordered: Vec<(f64, f64)> =
            rows.iter().zip(fit_v.iter().zip(&meas)).map(|(&k, (f, m))| (slips[k], f - m)).collect();
        ordered.sort_by(|a, b| a.0.total_cmp(&b.0));
        let res: Vec<f64> = ordered.iter().map(|r| r.1).collect();
        quantities.push(QuantityFit {
            name: q.name(),
            unit: q.report_unit(),
            weight: setup.weights[qi],
            start,
            fitted: error_stats(&fit_v, &meas),
            loo: error_stats(&loo_v, &meas),
            reference,
            runs: wald_wolfowitz(&res),
        });
    }
    quantities
}

/// Every data row with its measured, start, fitted, leave-one-out and reference values, and the
/// resistance and thrust the measurements imply.
pub(super) fn data_points(
    setup: &Setup,
    mu_t: f64,
    fitted: &[Performance],
    folds: &[Fold],
    start_perf: Option<&[Performance]>,
) -> Vec<Point> {
    let n_rows = setup.observations.len();
    (0..n_rows)
        .map(|k| {
            let o: &Observation = &setup.observations[k];
            let values = setup
                .measured
                .iter()
                .filter_map(|&q| {
                    let (qi, s) = (q as usize, q.report_scale());
                    o.measured[qi].map(|m| PointValue {
                        name: q.name(),
                        measured: s * m,
                        start: start_perf.map(|sp| s * q.get(&sp[k])),
                        fitted: s * q.get(&fitted[k]),
                        loo: s * q.get(&folds[k].2),
                        reference: o.reference[qi].map(|v| s * v),
                    })
                })
                .collect();
            let thrust = match (o.measured[0], o.measured[1]) {
                (Some(dp), Some(te)) if te > 0.0 => Some(mu_t * (1.0 - o.slip) * dp / te),
                _ => None,
            }
            // A tiny η can overflow the quotient; an infinite thrust is not defined either.
            .filter(|f: &f64| f.is_finite());
            let implied = thrust.zip(o.measured[0]).map(|(f, dp)| f - dp);
            Point {
                line: o.line,
                slip: o.slip,
                weight: o.weight,
                values,
                implied_resistance_kn: implied,
                model_resistance_kn: fitted[k].resistance_kn,
                implied_thrust_kn: thrust,
                model_thrust_kn: fitted[k].thrust_kn,
            }
        })
        .collect()
}

/// The model's resistance beside the resistance the measurements imply, in slip order.
pub(super) fn resistance_check(points: &[Point], fitted: &[Performance]) -> ResistanceCheck {
    let mut implied: Vec<(f64, f64)> =
        points.iter().filter_map(|pt| pt.implied_resistance_kn.map(|r| (pt.slip, r))).collect();
    implied.sort_by(|a, b| a.0.total_cmp(&b.0));
    ResistanceCheck {
        model_kn: fitted[0].resistance_kn,
        internal_kn: fitted[0].internal_kn,
        compaction_kn: fitted[0].compaction_kn,
        bulldozing_kn: fitted[0].bulldozing_kn,
        implied,
    }
}

/// The fitted parameters with their standard errors, bounds and leave-one-out spread.
pub(super) fn fitted_parameters(
    setup: &Setup,
    u_best: &[f64],
    x: &[f64],
    unc: &fit::Uncertainty,
    folds: &[Fold],
) -> Vec<FittedParameter> {
    setup
        .parameters
        .iter()
        .enumerate()
        .map(|(i, par)| {
            let on_bound = if u_best[i] <= BOUND_TOLERANCE {
                Some(Bound::Lower)
            } else if u_best[i] >= 1.0 - BOUND_TOLERANCE {
                Some(Bound::Upper)
            } else {
                None
            };
            let fold_values = folds.iter().map(|f| f.1[i]);
            FittedParameter {
                name: par.name,
                kind: par.kind(),
                start: par.start,
                value: x[i],
                standard_error: unc.standard_errors[i],
                min: par.min,
                max: par.max,
                on_bound,
                loo_min: fold_values.clone().fold(f64::INFINITY, f64::min),
                loo_max: fold_values.fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_test_by_hand() {
        // + + − − +: n1 = 3, n2 = 2, 3 runs; E = 2·3·2/5 + 1 = 3.4, Var = 2·6·(12 − 5)/(25·4) = 0.84.
        let r = wald_wolfowitz(&[1.0, 2.0, -1.0, -0.5, 0.3]);
        assert_eq!((r.positive, r.negative, r.runs), (3, 2, 3));
        assert!((r.expected_runs - 3.4).abs() < 1e-12);
        assert!((r.z - (-0.4 / 0.84f64.sqrt())).abs() < 1e-12);
        assert!((r.p_two_sided - 2.0 * normal_cdf(-0.4 / 0.84f64.sqrt())).abs() < 1e-15);
    }
}
