//! The QP subproblem of each step (Fletcher's Sℓ1QP, or the QP without slacks near feasibility),
//! posed for clarabel, and the least-squares correction of a converged point.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use super::scaled::*;

pub(super) struct QpSolution {
    pub(super) d: DVector<f64>,
    pub(super) lambda: DVector<f64>,
}

/// The QP without slacks is tried first at points whose scaled constraint values are all at most
/// this: at a feasible point (`p = 0` keeps its rows) and just outside, where the linearisation
/// is still met inside the radius in nearly every case. Further out it mostly is not, and the
/// infeasible QP would be a wasted solve. Only the cost depends on it, not the step.
pub(super) const NEARLY_FEASIBLE: f64 = 1e-3;

/// Solve the elastic QP subproblem with Clarabel. `Err` carries the reason
/// when neither the tight nor the relaxed solve produced a usable answer.
/// `solves` is incremented for each Clarabel call.
///
/// The QP is posed in `p = d/Δ` (and `τ = t/Δ`) with the objective divided
/// by `Δ`, so its data stay O(1) however small the radius: Clarabel's
/// absolute gap tolerance would otherwise stop early on tiny radii. The row
/// duals are unchanged by this scaling and are the multipliers `λ`.
/// Constraints that cannot become active inside the radius
/// (`g_j + Δ‖∇g_j‖₁ < 0`) are left out and get `λ_j = 0`.
///
/// At a feasible or [`NEARLY_FEASIBLE`] point the QP without elastic variables is solved first:
/// when it is feasible and its multipliers are all below ρ, (p, τ = 0) meets the KKT conditions
/// of the elastic QP (the multiplier of τ_j ≥ 0 is ρ − λ_j ≥ 0), so it is that QP's solution,
/// found with fewer variables and rows. Otherwise the elastic QP is solved.
pub(super) fn solve_qp(
    b: &DMatrix<f64>,
    it: &Iterate,
    rho: f64,
    delta: f64,
    qp_tolerance: f64,
    solves: &mut usize,
) -> Result<QpSolution, String> {
    let kept: Vec<usize> = (0..it.g.len()).filter(|&j| it.g[j] + delta * it.jac.row(j).lp_norm(1) >= 0.0).collect();
    if kept.iter().all(|&j| it.g[j] <= NEARLY_FEASIBLE) {
        if let Ok(sol) = solve_qp_form(b, it, &kept, None, delta, qp_tolerance, solves) {
            if sol.lambda.iter().all(|&l| l < rho) {
                return Ok(sol);
            }
        }
    }
    solve_qp_form(b, it, &kept, Some(rho), delta, qp_tolerance, solves)
}

/// One form of the QP of [`solve_qp`] over the `kept` constraints: elastic with penalty ρ when
/// `elastic` is `Some(ρ)`, else with the linearised constraints as hard rows.
pub(super) fn solve_qp_form(
    b: &DMatrix<f64>,
    it: &Iterate,
    kept: &[usize],
    elastic: Option<f64>,
    delta: f64,
    qp_tolerance: f64,
    solves: &mut usize,
) -> Result<QpSolution, String> {
    let nf = it.u.len();
    let m = kept.len();
    let me = if elastic.is_some() { m } else { 0 };
    let nv = nf + me;
    let rows = m + me + 2 * nf;

    // P: upper triangle of blockdiag(ΔB, 0), column-wise.
    let mut pcol = vec![0usize];
    let mut prow = Vec::new();
    let mut pval = Vec::new();
    for j in 0..nf {
        for i in 0..=j {
            let v = 0.5 * delta * (b[(i, j)] + b[(j, i)]);
            if v != 0.0 || i == j {
                prow.push(i);
                pval.push(v);
            }
        }
        pcol.push(prow.len());
    }
    for _ in 0..me {
        pcol.push(prow.len());
    }
    let p = CscMatrix::new(nv, nv, pcol, prow, pval);

    let mut q: Vec<f64> = it.grad.iter().copied().collect();
    q.extend(std::iter::repeat_n(elastic.unwrap_or(0.0), me));

    // A and b: rows [0,m) linearised constraints J p - τ <= -g/Δ (no τ when not elastic),
    // [m,m+me) -τ <= 0, then [m+me, m+me+nf) p <= hi, [m+me+nf, m+me+2nf) -p <= -lo.
    let box0 = m + me;
    let mut acol = vec![0usize];
    let mut arow = Vec::new();
    let mut aval = Vec::new();
    for k in 0..nf {
        for (r, &j) in kept.iter().enumerate() {
            let v = it.jac[(j, k)];
            if v != 0.0 {
                arow.push(r);
                aval.push(v);
            }
        }
        arow.push(box0 + k);
        aval.push(1.0);
        arow.push(box0 + nf + k);
        aval.push(-1.0);
        acol.push(arow.len());
    }
    for r in 0..me {
        arow.push(r);
        aval.push(-1.0);
        arow.push(m + r);
        aval.push(-1.0);
        acol.push(arow.len());
    }
    let a = CscMatrix::new(rows, nv, acol, arow, aval);

    let mut rhs = Vec::with_capacity(rows);
    rhs.extend(kept.iter().map(|&j| -it.g[j] / delta));
    rhs.extend(std::iter::repeat_n(0.0, me));
    rhs.extend(it.u.iter().map(|u| ((1.0 - u) / delta).clamp(0.0, 1.0)));
    rhs.extend(it.u.iter().map(|u| (u / delta).clamp(0.0, 1.0)));
    let cones = [SupportedConeT::NonnegativeConeT(rows)];
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(finite(&p.nzval) && finite(&q) && finite(&a.nzval) && finite(&rhs)) {
        return Err("non-finite QP data".to_string());
    }

    let mut last_err = String::new();
    for tight in [true, false] {
        let tol = if tight { qp_tolerance } else { qp_tolerance.max(1e-8) };
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        *solves += 1;
        let mut solver = match DefaultSolver::new(&p, &q, &a, &rhs, &cones, settings) {
            Ok(s) => s,
            Err(e) => return Err(format!("clarabel setup: {e}")),
        };
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                if sol.x.len() == nv && sol.z.len() == rows && sol.x.iter().chain(sol.z.iter()).all(|v| v.is_finite()) {
                    let d = DVector::from_iterator(nf, sol.x[..nf].iter().map(|v| v * delta));
                    let mut lambda = DVector::zeros(it.g.len());
                    for (r, &j) in kept.iter().enumerate() {
                        lambda[j] = sol.z[r].max(0.0);
                    }
                    return Ok(QpSolution { d, lambda });
                }
                last_err = format!("{:?} with non-finite or malformed output", sol.status);
            }
            SolverStatus::Unsolved
            | SolverStatus::PrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::AlmostDualInfeasible
            | SolverStatus::MaxIterations
            | SolverStatus::MaxTime
            | SolverStatus::NumericalError
            | SolverStatus::InsufficientProgress
            | SolverStatus::CallbackTerminated => {
                last_err = format!("{:?}", sol.status);
            }
        }
    }
    Err(last_err)
}

/// Linearised violation Σ max(0, g_j + ∇g_jᵀd).
pub(super) fn linear_violation(it: &Iterate, d: &DVector<f64>) -> f64 {
    violation(&it.linearised(d))
}

/// Second-order correction without a QP: the minimum-norm change `c` of
/// the free components (not on a bound at `u + d`) with
/// `J_A c = -g_A(u + d)` for the constraints active in the QP; returns
/// `d + c`, or `None` if there is nothing to correct or the system is
/// singular.
pub(super) fn least_squares_correction(
    it: &Iterate,
    d: &DVector<f64>,
    g_trial: &DVector<f64>,
    lambda: &DVector<f64>,
    active_tol: f64,
) -> Option<DVector<f64>> {
    let lin = it.linearised(d);
    let active: Vec<usize> = (0..g_trial.len())
        .filter(|&j| lambda[j] > active_tol || lin[j] >= -1e-9 * (1.0 + it.g[j].abs()) || g_trial[j] > 0.0)
        .collect();
    let free: Vec<usize> = (0..d.len())
        .filter(|&k| {
            let ut = it.u[k] + d[k];
            ut > active_tol && ut < 1.0 - active_tol
        })
        .collect();
    let na = active.len();
    if na == 0 || free.len() < na {
        return None;
    }
    // c = J_AFᵀ y with the normal equations (J_AF J_AFᵀ) y = -g_A(trial), by Cholesky.
    let j_af = DMatrix::from_fn(na, free.len(), |a, k| it.jac[(active[a], free[k])]);
    let normal = &j_af * j_af.transpose();
    let chol = normal.clone().cholesky()?;
    // A pivot l_ii² at rounding level of M_ii: numerically singular.
    let l = chol.l_dirty();
    if (0..na).any(|i| l[(i, i)] * l[(i, i)] <= 1e-14 * normal[(i, i)].max(1e-300)) {
        return None;
    }
    let y = chol.solve(&DVector::from_fn(na, |a, _| -g_trial[active[a]]));
    let c = j_af.tr_mul(&y);
    let mut out = d.clone();
    for (&k, ck) in free.iter().zip(c.iter()) {
        out[k] += ck;
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}
