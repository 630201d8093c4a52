//! The multi-start fit: the weighted residuals of a parameter vector over the data rows, the
//! starting points (the problem's values, then a scrambled Sobol sequence) and the fit from each.

use rayon::prelude::*;

use super::fit::{self, LmConfig, LmStatus};
use super::spec::{Parameter, Setup};
use super::{Evaluator, SAME_OPTIMUM, SOBOL_SEED};

/// Rows from which the residuals are evaluated on all cores.
pub const PARALLEL_ROWS: usize = 2048;

/// The weighted residual vector over the rows in `rows`: per row, its measured quantities in the
/// order of [`super::spec::QUANTITIES`].
pub(super) fn residuals(
    ev: &Evaluator,
    setup: &Setup,
    weights: &[f64; 3],
    rows: &[usize],
    u: &[f64],
) -> Option<Vec<f64>> {
    // A stopped run ends every fit at once (its result is thrown away).
    if setup.stop.stopped() {
        return None;
    }
    let model = ev.model(&ev.to_x(u))?;
    let row = |&k: &usize| -> Option<([f64; 3], usize)> {
        let o = &setup.observations[k];
        let t = model.traction(o.slip).ok()?;
        let (mut r, mut n) = ([0.0; 3], 0);
        for q in &setup.measured {
            if let Some(m) = o.measured[*q as usize] {
                r[n] = weights[*q as usize] * o.weight * (q.of(&model, &t) - m);
                n += 1;
            }
        }
        Some((r, n))
    };
    let per_row: Vec<([f64; 3], usize)> = if rows.len() >= PARALLEL_ROWS {
        rows.par_iter().with_min_len(PARALLEL_ROWS / 4).map(row).collect::<Option<_>>()?
    } else {
        rows.iter().map(row).collect::<Option<_>>()?
    };
    let mut r = Vec::with_capacity(per_row.iter().map(|x| x.1).sum());
    for (values, n) in &per_row {
        r.extend_from_slice(&values[..*n]);
    }
    Some(r)
}

/// Starting points in the unit box: the problem's values, then a scrambled Sobol sequence.
pub fn start_points(parameters: &[Parameter], starts: usize) -> Vec<Vec<f64>> {
    let mut out = vec![parameters.iter().map(|p| ((p.start - p.min) / (p.max - p.min)).clamp(0.0, 1.0)).collect()];
    for i in 1..starts {
        out.push(
            (0..parameters.len()).map(|d| f64::from(sobol_burley::sample(i as u32, d as u32, SOBOL_SEED))).collect(),
        );
    }
    out
}

/// Above this many rows the starts are screened on a thinned log: every k-th row in file order,
/// k = ⌈rows / SCREEN_ROWS⌉ (at most `SCREEN_ROWS` rows), and the best screened end point is then
/// refined on all rows. A multi-start over every row costs each start a full fit; the screened
/// starts only have to find the basin.
pub const SCREEN_ROWS: usize = 500;

/// The outcome of [`multi_start`].
pub(super) struct MultiStart {
    /// The best fit, on all rows.
    pub best: fit::LmResult,
    /// Index of its start.
    pub best_start: usize,
    /// Starts whose fit ended within [`SAME_OPTIMUM`] relative of the best SSR (on the screening
    /// rows when the starts were screened).
    pub reached_best: usize,
    /// Evaluations of the residual vector, over all starts (and the refinement).
    pub evaluations: usize,
    /// The rows the starts were screened on, when fewer than all ([`SCREEN_ROWS`]).
    pub screened_rows: Option<usize>,
}

/// Fits from every starting point and returns the best (None when no start can be evaluated);
/// above [`SCREEN_ROWS`] rows the starts are screened on a thinned log and the best screened end
/// point is refined on all rows.
pub(super) fn multi_start(ev: &Evaluator, setup: &Setup, weights: &[f64; 3]) -> Option<MultiStart> {
    let n = setup.observations.len();
    let all: Vec<usize> = (0..n).collect();
    let screen: Vec<usize> =
        if n > SCREEN_ROWS { (0..n).step_by(n.div_ceil(SCREEN_ROWS)).collect() } else { all.clone() };
    let f = |u: &[f64]| residuals(ev, setup, weights, &screen, u);
    let starts = start_points(ev.parameters, setup.starts);
    let runs: Vec<fit::LmResult> = starts.par_iter().map(|u0| fit::minimize(&f, u0, &LmConfig::default())).collect();
    let mut order: Vec<usize> = (0..runs.len()).filter(|&k| runs[k].status != LmStatus::NotEvaluable).collect();
    // By SSR, the first of equals first: the best is the first start with the smallest SSR.
    order.sort_by(|&a, &b| runs[a].ssr.total_cmp(&runs[b].ssr));
    let best_start = *order.first()?;
    let best_ssr = runs[best_start].ssr;
    let reached_best = runs.iter().filter(|r| r.ssr <= best_ssr * (1.0 + SAME_OPTIMUM) + 1e-300).count();
    let mut evaluations: usize = runs.iter().map(|r| r.evaluations).sum();
    if screen.len() == n {
        let best = runs.into_iter().nth(best_start)?;
        return Some(MultiStart { best, best_start, reached_best, evaluations, screened_rows: None });
    }
    // Refine on all rows, from the best screened end point that all rows can evaluate.
    let f_all = |u: &[f64]| residuals(ev, setup, weights, &all, u);
    for k in order {
        let best = fit::minimize(&f_all, &runs[k].u, &LmConfig::default());
        evaluations += best.evaluations;
        if best.status != LmStatus::NotEvaluable {
            return Some(MultiStart {
                best,
                best_start: k,
                reached_best,
                evaluations,
                screened_rows: Some(screen.len()),
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_begin_at_the_problem_values_and_stay_in_the_box() {
        let p = |start: f64| Parameter {
            name: "cohesion_kpa",
            target: super::super::spec::Target::Terrain(crate::model::TerrainField::CohesionKpa),
            min: 0.0,
            max: 4.0,
            start,
        };
        let s = start_points(&[p(1.0), p(9.0)], 8);
        assert_eq!(s[0], vec![0.25, 1.0]);
        assert_eq!(s.len(), 8);
        assert!(s.iter().flatten().all(|u| (0.0..=1.0).contains(u)));
        assert_eq!(s, start_points(&[p(1.0), p(9.0)], 8), "deterministic");
    }
}
