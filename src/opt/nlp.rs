//! The optimisation problem as the searches see it: [`Evaluator`] maps a point of the unit box to a
//! design, evaluates it once and gives the objective and one scaled `Row` per limit (the chance
//! row of a `reliability` section included), as the SQP's [`NlpProblem`] and as the swarm's penalty cost.

use super::spec::OptSpec;
use super::sqp::NlpProblem;
use crate::model::{Design, Metric, Performance};
use argmin::core::CostFunction;
use nalgebra::DVector;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Penalty weight on the scaled constraint violation in the swarm and simplex phases (an exact
/// penalty: larger than any scaled multiplier of these problems).
pub(super) const PENALTY: f64 = 100.0;
/// Cost of a point the model refuses (lift-off, buried wheel, pitch ≥ sprocket).
pub(super) const REFUSED_COST: f64 = 1.0e6;
pub(super) use super::formulation::Row;

/// The model seen by the optimisers for one integer branch: continuous x ↦ (objective, rows).
#[derive(Clone)]
pub struct Evaluator<'a> {
    pub(super) spec: &'a OptSpec,
    pub(super) road_wheels: u32,
    pub(super) teeth: Option<u32>,
    /// A relaxation: the sprocket teeth are a continuous last coordinate of x over this range.
    pub(super) relaxed_teeth: Option<(f64, f64)>,
    pub(super) rows: Vec<Row>,
    /// Objective scale: minimised value is sign·objective/scale.
    pub(super) fscale: f64,
    pub(super) sign: f64,
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    pub(super) counter: &'a AtomicUsize,
}

impl<'a> Evaluator<'a> {
    /// The evaluator of branch (n, z).
    pub fn new(spec: &'a OptSpec, road_wheels: u32, teeth: Option<u32>, counter: &'a AtomicUsize) -> Evaluator<'a> {
        Evaluator::build(spec, road_wheels, teeth, None, counter)
    }

    /// The relaxation of the branches (n, z) with z in [z_lo, z_hi]: the teeth become a continuous
    /// variable ζ (the last coordinate of x), entering only through D_rs = T_p/sin(π/ζ) (Eq. 34).
    /// Every design of those branches is a point of this problem, so its optimum is at least as
    /// good as theirs.
    pub fn relaxed(
        spec: &'a OptSpec,
        road_wheels: u32,
        z_lo: u32,
        z_hi: u32,
        counter: &'a AtomicUsize,
    ) -> Evaluator<'a> {
        Evaluator::build(spec, road_wheels, None, Some((f64::from(z_lo), f64::from(z_hi))), counter)
    }

    pub(super) fn build(
        spec: &'a OptSpec,
        road_wheels: u32,
        teeth: Option<u32>,
        relaxed_teeth: Option<(f64, f64)>,
        counter: &'a AtomicUsize,
    ) -> Evaluator<'a> {
        let mut lower: Vec<f64> = spec.variables.iter().map(|v| v.lower).collect();
        let mut upper: Vec<f64> = spec.variables.iter().map(|v| v.upper).collect();
        if let Some((lo, hi)) = relaxed_teeth {
            lower.push(lo);
            upper.push(hi);
        }
        let mut e = Evaluator {
            spec,
            road_wheels,
            teeth,
            relaxed_teeth,
            rows: Vec::new(),
            fscale: 1.0,
            sign: spec.objective.sense.to_minimise(),
            lower,
            upper,
            counter,
        };
        // Scales from the centre of the box (or the base design), so that rows and the objective
        // are O(1).
        let centre: Vec<f64> = e.lower.iter().zip(&e.upper).map(|(l, u)| 0.5 * (l + u)).collect();
        let reference = e
            .performance(&centre)
            .map(|p| (e.design(&centre), p))
            .or_else(|| e.performance_of(&spec.base).map(|(p, _)| (spec.base, p)));
        for (k, c) in spec.constraints.iter().enumerate() {
            // A terrain-dependent limit of a reliability problem is held in probability instead.
            if spec.chance.as_ref().is_some_and(|ch| ch.covers(k)) {
                continue;
            }
            for (upper, limit) in [(false, c.lower), (true, c.upper)] {
                if let Some(limit) = limit {
                    e.rows.push(Row::of_limit(k, c.metric, upper, limit));
                }
            }
        }
        let ratio = Metric::CgOffsetRatio.info();
        e.rows.push(Row { constraint: None, upper: true, limit: 1.0, scale: 1.0, metric: ratio });
        e.rows.push(Row { constraint: None, upper: false, limit: -1.0, scale: 1.0, metric: ratio });
        if let Some((d, p)) = reference {
            e.fscale = spec.objective.quantity.value(&d, &p).abs().max(1e-3);
        }
        e
    }

    /// The design at continuous point x.
    pub fn design(&self, x: &[f64]) -> Design {
        let mut d = self.spec.base;
        for (v, &xi) in self.spec.variables.iter().zip(x) {
            (v.field.set)(&mut d, xi);
        }
        d.road_wheels = self.road_wheels;
        if self.teeth.is_some() {
            d.sprocket_teeth = self.teeth;
        }
        if self.relaxed_teeth.is_some() {
            // Eq. 34 with a continuous number of teeth ζ: D_rs = T_p / sin(π/ζ).
            let zeta = x[self.spec.variables.len()];
            d.sprocket_teeth = None;
            d.sprocket_pitch_diameter_m = d.track_pitch_m / (std::f64::consts::PI / zeta).sin();
        }
        d.with_sprocket_resolved()
    }

    /// The performance at x, at the objective's working slip; `None` if the model refuses x.
    pub fn performance(&self, x: &[f64]) -> Option<Performance> {
        self.performance_of(&self.design(x)).map(|(p, _)| p)
    }

    pub(super) fn performance_of(&self, d: &Design) -> Option<(Performance, f64)> {
        self.counter.fetch_add(1, Ordering::Relaxed);
        d.check().ok()?;
        let pr = &self.spec.problem;
        self.spec.objective.slip.evaluate(d, &pr.terrain, pr.variant).ok()
    }

    /// Objective value (in its own units) of a design and its performance.
    pub fn objective(&self, d: &Design, p: &Performance) -> f64 {
        self.spec.objective.quantity.value(d, p)
    }

    /// Largest scaled violation of a performance at x (0 when feasible), the chance row included.
    pub(super) fn violation(&self, x: &[f64], p: &Performance) -> f64 {
        self.rows.iter().map(|r| r.value(p)).fold(self.chance_row(x), f64::max).max(0.0)
    }

    /// The chance-constraint row at x (scaled, ≤ 0 holds; [`crate::reliability`]), or −∞ without one.
    pub(super) fn chance_row(&self, x: &[f64]) -> f64 {
        self.spec.chance.as_ref().map_or(f64::NEG_INFINITY, |c| c.value(&self.design(x)))
    }

    /// Exact-penalty cost on the unit cube (for the swarm and the simplex).
    pub(super) fn penalty(&self, u: &[f64]) -> f64 {
        let mut outside = 0.0;
        let x: Vec<f64> = u
            .iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(&ui, (l, h))| {
                let c = ui.clamp(0.0, 1.0);
                outside += (ui - c).abs();
                l + c * (h - l)
            })
            .collect();
        match self.performance(&x) {
            None => REFUSED_COST + outside,
            Some(p) => {
                let viol: f64 =
                    self.rows.iter().map(|r| r.value(&p).max(0.0)).sum::<f64>() + self.chance_row(&x).max(0.0);
                self.sign * self.objective(&self.design(&x), &p) / self.fscale + PENALTY * (viol + outside)
            }
        }
    }

    pub(super) fn to_x(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(self.lower.iter().zip(&self.upper)).map(|(&ui, (l, h))| l + ui.clamp(0.0, 1.0) * (h - l)).collect()
    }

    /// The point x (model units) on the unit cube: the inverse of `to_x`.
    pub(super) fn to_u(&self, x: &[f64]) -> Vec<f64> {
        x.iter().zip(self.lower.iter().zip(&self.upper)).map(|(&xi, (l, h))| (xi - l) / (h - l)).collect()
    }

    /// The SQP's multiplier λ of row j as a shadow price: the change of the optimal objective per
    /// unit increase of that row's limit (objective units per metric unit).
    pub(super) fn shadow_price(&self, j: usize, lambda: f64) -> f64 {
        let r = &self.rows[j];
        let per_b = if r.upper { -lambda / r.scale } else { lambda / r.scale };
        self.sign * self.fscale * per_b
    }
}

impl NlpProblem for Evaluator<'_> {
    fn dim(&self) -> usize {
        self.lower.len()
    }
    fn num_constraints(&self) -> usize {
        // One row per chance constraint: a place's covered units are each their own row.
        self.rows.len() + self.spec.chance.as_ref().map_or(0, super::chance::Chance::rows_seen)
    }
    fn stop_requested(&self) -> bool {
        self.spec.stop.stopped()
    }
    fn eval(&self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        let p = self.performance(x)?;
        for (gi, r) in g.iter_mut().zip(&self.rows) {
            *gi = r.value(&p);
        }
        if self.spec.chance.is_some() {
            let d = self.design(x);
            for (gi, v) in g[self.rows.len()..].iter_mut().zip(self.spec.chance.iter().flat_map(|c| c.values(&d))) {
                *gi = v;
            }
        }
        Some(self.sign * self.objective(&self.design(x), &p) / self.fscale)
    }
}

pub(super) struct PenaltyCost<'e, 'a>(pub(super) &'e Evaluator<'a>);

impl CostFunction for PenaltyCost<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, u: &DVector<f64>) -> Result<f64, argmin::core::Error> {
        // A stopped run evaluates no more points: each is refused (argmin's solvers unwrap a
        // cost error, so the swarm and the simplex run out their few remaining iterations on
        // this constant, and the search keeps what it had).
        if self.0.spec.stop.stopped() {
            return Ok(REFUSED_COST);
        }
        Ok(self.0.penalty(u.as_slice()))
    }
}
