//! The chance row of a `reliability` section: the terrain draws, which limits depend on the
//! terrain ([`terrain_dependence`]), the smoothed sample quantile of the joint violation that the
//! solver sees as one constraint row ([`Chance`]), the fresh Monte Carlo that verifies a design
//! ([`Verifier`], in [`super::verify`]), and what a chance-constrained solve reports ([`Outcome`]). The solve loop that
//! uses them is [`super::reliability`] (docs/MODEL.md §5, "Chance constraints").

use std::sync::Arc;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::gsa::{self, Input};
use crate::model::{geometry, sinkage, Design, Terrain, TerrainField, Variant};
use crate::opt::formulation::{Formulation, Row};
pub use crate::opt::verify::Verifier;
use crate::problem::{reliability_settings as settings, ReliabilitySettings as Settings};
use crate::sweep::SlipPoint;
use crate::uncertainty::TerrainDist;

mod unit;

/// Scaled violation of a draw the full model refuses.
const REFUSED_H: f64 = 1.0e3;

/// One terrain-dependent limit inside the chance constraint: its row (always of a constraint)
/// and, for the sinkage path, which sinkage it reads.
#[derive(Clone, Copy, Debug)]
pub struct ChanceRow {
    pub row: Row,
    /// Which sinkage it limits (sinkage path).
    sinkage: Sinkage,
}

/// The sinkage a row of the sinkage path reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sinkage {
    Front,
    Main,
    Rear,
    Max,
    /// Not a sinkage: the full model is needed.
    Other,
}

impl Sinkage {
    fn of(metric: &str) -> Sinkage {
        match metric {
            "sinkage_front_m" => Sinkage::Front,
            "sinkage_main_m" => Sinkage::Main,
            "sinkage_rear_m" => Sinkage::Rear,
            "max_sinkage_m" => Sinkage::Max,
            _ => Sinkage::Other,
        }
    }
    fn pick(self, z_fi: f64, z_mp: f64, z_rs: f64) -> f64 {
        match self {
            Sinkage::Front => z_fi,
            Sinkage::Main => z_mp,
            Sinkage::Rear => z_rs,
            Sinkage::Max | Sinkage::Other => z_fi.max(z_mp).max(z_rs),
        }
    }
}

/// How the draws are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DrawModel {
    /// Sinkage steps of the model only, on (m_m, k_p).
    Sinkage,
    /// The full model on every draw.
    FullModel,
}

/// Everything of a chance constraint that does not depend on the level: the draws and the rows.
#[derive(Clone)]
pub struct ChanceModel {
    pub settings: Settings,
    pub rows: Vec<ChanceRow>,
    /// Constrained metrics that depend on the terrain (in the chance constraint), and those that do
    /// not (kept as ordinary limits).
    pub dependent: Vec<&'static str>,
    pub independent: Vec<&'static str>,
    pub distributions: Vec<TerrainDist>,
    pub path: DrawModel,
    inputs: Vec<Input>,
    /// The draws the model's terrain check accepts.
    terrains: Vec<Terrain>,
    /// Draws outside the model's domain: violations on every design.
    invalid: usize,
    /// Per accepted draw: how many accepted draws are weaker in both m_m and k_p (sinkage path with
    /// upper limits only; else empty).
    dominators: Vec<u32>,
    variant: Variant,
    slip: SlipPoint,
    /// A `sinkage_main_m` limit is in the chance constraint.
    needs_main: bool,
    /// The SQP sees a surrogate's joint violation as one row per limit (the max of smooth rows
    /// ≤ 0 as each row ≤ 0: no kink where the binding limit changes), not their max: a place's
    /// units ([`ChanceModel::of_unit`]).
    split: bool,
    /// Kernel bandwidth, in scaled-violation units.
    pub bandwidth: f64,
}

/// A chance constraint at one level β: the row the solver sees.
#[derive(Clone)]
pub struct Chance {
    pub model: Arc<ChanceModel>,
    /// The level the SAA enforces (≥ the target).
    pub level: f64,
    /// The accepted draws that can matter at this level (m_m, k_p), when pruning applies.
    kept: Option<Arc<Vec<(f64, f64)>>>,
    /// Rank margin of the pruning.
    keep_rank: usize,
    /// When set, the row is this deterministic stand-in instead of the quantile.
    pub surrogate: Option<Surrogate>,
    /// More chance constraints held with this one, the row their largest value: a place's
    /// covered units (`crate::place`), each its own draws at the same level.
    pub joined: Vec<Chance>,
}

/// How the chance-constrained problem is solved at one SAA level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Deterministic solves with the chance row replaced by its [`Surrogate`] at the last design,
    /// until the two agree there (sequential optimisation and reliability assessment).
    Surrogate,
    /// One solve with the kernel-smoothed quantile row itself at every model evaluation (the
    /// method before issue 23; kept as the reference the tests compare with).
    Quantile,
}

/// A deterministic stand-in for the chance row at a design x₀ (docs/MODEL.md §5, "Method"): the
/// joint violation h on one terrain t̄, the kernel-weighted mean of the draws at the smoothed
/// quantile of h(x₀), shifted by s = q(x₀) − h(x₀; t̄). At x₀ it has the value of the chance row
/// and, to first order in the spread of those draws, its gradient.
#[derive(Clone, Copy, Debug)]
pub struct Surrogate {
    pub terrain: Terrain,
    pub shift: f64,
}

impl std::fmt::Debug for Chance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Chance {{ target: {}, level: {}, samples: {}, path: {:?}, rows: {:?} }}",
            self.model.settings.target,
            self.level,
            self.model.settings.samples,
            self.model.path,
            self.model.rows.iter().map(|r| r.row.metric.name).collect::<Vec<_>>()
        )
    }
}

/// Design-dependent constants of the sinkage steps.
struct SinkagePre {
    p_fi: f64,
    p_rs: f64,
    d_h: f64,
    r_fi: f64,
    r_rs: f64,
    l: f64,
    n: u32,
    s_r: f64,
    /// s_r(n + 1)/(2L): the weight of the rear sinkage in z_mp; h is monotone when ≤ 1.
    w: f64,
}

impl SinkagePre {
    fn new(d: &Design) -> SinkagePre {
        // The same steps as `model::evaluate_unchecked` (docs/MODEL.md §3, steps 1–5 and 9).
        let d = d.with_sprocket_resolved();
        let (b, l) = (d.track_width_m, d.contact_length_m);
        let sigma = sinkage::mean_pressure_kpa(d.weight_kn, b, l); // Eq. 1 (σ = W/(2BL))
        let d_h = sinkage::hydraulic_diameter_m(b, l); // Eq. 1
        let (p_fi, p_rs) = sinkage::end_pressures_kpa(sigma, d.cg_offset_m, l);
        let s_r = sinkage::road_wheel_spacing_m(d.road_wheel_diameter_m, d.road_wheel_gap_m); // Eq. 35
        SinkagePre {
            p_fi,
            p_rs,
            d_h,
            r_fi: d.idler_diameter_m / 2.0,
            r_rs: d.sprocket_pitch_diameter_m / 2.0,
            l,
            n: d.road_wheels,
            s_r,
            w: s_r * (f64::from(d.road_wheels) + 1.0) / (2.0 * l),
        }
    }

    /// (z_fi, z_mp, z_rs) on (m_m, k_p), m: Eq. 1–2 (ends), Eq. 5 (trim), Eq. 3–4 (main part).
    fn sinkages(&self, m_m: f64, k_p: f64) -> (f64, f64, f64) {
        let z_fi = sinkage::sinkage_m(self.p_fi, m_m, k_p, self.d_h);
        let z_rs = sinkage::sinkage_m(self.p_rs, m_m, k_p, self.d_h);
        let th = geometry::trim_angle_rad(z_fi, z_rs, self.l);
        let z_mp = sinkage::main_sinkage_m(z_fi, self.n, self.s_r, th).max(0.0);
        (z_fi, z_mp, z_rs)
    }
}

/// Integrated biweight kernel: the exceedance weight of a draw at t = (h − q)/b, 0 for t ≤ −1 and
/// 1 for t ≥ 1, C² in between.
fn exceedance(t: f64) -> f64 {
    if t <= -1.0 {
        0.0
    } else if t >= 1.0 {
        1.0
    } else {
        0.5 + 15.0 / 16.0 * (t - 2.0 * t.powi(3) / 3.0 + t.powi(5) / 5.0)
    }
}

/// Biweight density, the derivative of [`exceedance`].
fn biweight(t: f64) -> f64 {
    if t.abs() >= 1.0 {
        0.0
    } else {
        15.0 / 16.0 * (1.0 - t * t).powi(2)
    }
}

/// The smoothed quantile: the q at which the smoothed count of h_i above q equals `allowed`
/// (allowed > 0), with bandwidth b. `h` is reordered.
pub fn smoothed_quantile(h: &mut [f64], allowed: f64, b: f64) -> f64 {
    let n = h.len();
    if n == 0 {
        return f64::NEG_INFINITY;
    }
    let idx = (allowed.ceil() as usize).clamp(1, n);
    if (idx as f64) < allowed {
        // Fewer draws than allowed exceedances: every draw may exceed.
        return h.iter().copied().fold(f64::INFINITY, f64::min) - b;
    }
    let (_, q0, _) = h.select_nth_unstable_by(idx - 1, |a, b| b.total_cmp(a));
    let q0 = *q0;
    let mut above = 0.0;
    let mut near = Vec::new();
    for &v in h.iter() {
        if v >= q0 + 2.0 * b {
            above += 1.0;
        } else if v > q0 - 2.0 * b {
            near.push(v);
        }
    }
    let g = |q: f64| above + near.iter().map(|&v| exceedance((v - q) / b)).sum::<f64>() - allowed;
    let dg = |q: f64| -near.iter().map(|&v| biweight((v - q) / b)).sum::<f64>() / b;
    // G(q0 − b) ≥ 0 ≥ G(q0 + b): safeguarded Newton on the bracket.
    let (mut lo, mut hi) = (q0 - b, q0 + b);
    let mut q = q0;
    for _ in 0..100 {
        let gq = g(q);
        if gq > 0.0 {
            lo = q;
        } else {
            hi = q;
        }
        let d = dg(q);
        let mut next = if d < 0.0 { q - gq / d } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - q).abs() <= 1e-15 * (1.0 + q.abs()) || hi - lo <= 1e-15 * (1.0 + q.abs()) {
            return next;
        }
        q = next;
    }
    q
}

/// Which constrained metrics of a problem depend on the terrain, by perturbation (see the module
/// documentation): one flag per `spec.constraints` entry.
pub fn terrain_dependence(spec: &Formulation) -> Vec<bool> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(0x7e11_ab1e);
    let vars = &spec.variables;
    let mut points: Vec<Vec<f64>> = vec![
        vars.iter().map(|v| (v.field.get)(&spec.problem.design).clamp(v.lower, v.upper)).collect(),
        vars.iter().map(|v| 0.5 * (v.lower + v.upper)).collect(),
    ];
    for _ in 0..6 {
        points.push(vars.iter().map(|v| v.lower + rng.random::<f64>() * (v.upper - v.lower)).collect());
    }
    let mid = |lo: u32, hi: u32| (lo + hi) / 2;
    let wheels = [spec.road_wheels.lower, mid(spec.road_wheels.lower, spec.road_wheels.upper), spec.road_wheels.upper];
    let teeth: Vec<Option<u32>> = match spec.sprocket_teeth {
        Some(r) => vec![Some(r.lower), Some(mid(r.lower, r.upper)), Some(r.upper)],
        None => vec![None],
    };
    // The problem's terrain, and a stiffer and stronger one (every field × 1.5, within the
    // model's domain) where a heavy design the problem's terrain buries still evaluates.
    let t_p = spec.problem.terrain;
    let mut t_s = t_p;
    for field in TerrainField::ALL {
        *t_s.get_mut(field) *= 1.5;
    }
    let bases: Vec<Terrain> = std::iter::once(t_p).chain(t_s.check().is_ok().then_some(t_s)).collect();
    let (variant, slip) = (spec.problem.variant, spec.objective.slip);
    let mut dependent = vec![false; spec.constraints.len()];
    for x in &points {
        for ((i, &n), t0) in wheels.iter().enumerate().flat_map(|w| bases.iter().map(move |t| (w, *t))) {
            let z = teeth[i.min(teeth.len() - 1)];
            let d = design_at(spec, x, n, z);
            if d.check().is_err() {
                continue;
            }
            let Ok((p0, _)) = slip.evaluate(&d, &t0, variant) else { continue };
            for field in TerrainField::ALL {
                for f in [0.8, 1.2] {
                    let mut t = t0;
                    *t.get_mut(field) *= f;
                    if t.check().is_err() {
                        continue;
                    }
                    let Ok((p, _)) = slip.evaluate(&d, &t, variant) else { continue };
                    for (j, c) in spec.constraints.iter().enumerate() {
                        let (a, b) = ((c.metric.get)(&p0), (c.metric.get)(&p));
                        if (a - b).abs() > 1e-12 * a.abs().max(1.0) {
                            dependent[j] = true;
                        }
                    }
                }
            }
        }
    }
    dependent
}

/// The design at continuous point x in branch (n, z) (as the solver builds it).
pub fn design_at(spec: &Formulation, x: &[f64], n: u32, z: Option<u32>) -> Design {
    let mut d = spec.base;
    for (v, &xi) in spec.variables.iter().zip(x) {
        (v.field.set)(&mut d, xi);
    }
    d.road_wheels = n;
    if z.is_some() {
        d.sprocket_teeth = z;
    }
    d.with_sprocket_resolved()
}

/// Builds the chance constraint of a spec whose problem has a `reliability` section.
pub fn chance(spec: &Formulation) -> Result<Option<Chance>> {
    let file = &spec.problem.file;
    let Some(settings) = settings(&spec.problem.raw, file)? else { return Ok(None) };
    let dists = crate::uncertainty::distributions(&spec.problem)?;
    let inputs = crate::uncertainty::inputs(&dists, file)?;
    let flags = terrain_dependence(spec);
    let mut rows = Vec::new();
    let (mut dependent, mut independent) = (Vec::new(), Vec::new());
    for (k, (c, &dep)) in spec.constraints.iter().zip(&flags).enumerate() {
        if !dep {
            independent.push(c.metric.name);
            continue;
        }
        dependent.push(c.metric.name);
        for (upper, limit) in [(false, c.lower), (true, c.upper)] {
            if let Some(limit) = limit {
                rows.push(ChanceRow {
                    row: Row::of_limit(k, c.metric, upper, limit),
                    sinkage: Sinkage::of(c.metric.name),
                });
            }
        }
    }
    let sinkage_only = rows.iter().all(|r| r.sinkage != Sinkage::Other);
    let path = if sinkage_only { DrawModel::Sinkage } else { DrawModel::FullModel };
    let draws = gsa::draw(&inputs, settings.samples, settings.seed, 11)
        .map_err(|e| Error::input(file, "reliability.samples", e.to_string()))?;
    let base = spec.problem.terrain;
    let mut terrains = Vec::with_capacity(draws.len());
    let mut invalid = 0;
    for x in draws {
        let t = base.with_values(&x);
        if t.check().is_ok() {
            terrains.push(t);
        } else {
            invalid += 1;
        }
    }
    let dominators = if path == DrawModel::Sinkage && rows.iter().all(|r| r.row.upper) {
        dominator_counts(&terrains)
    } else {
        Vec::new()
    };
    let needs_main = rows.iter().any(|r| r.sinkage == Sinkage::Main);
    let mut model = ChanceModel {
        settings,
        rows,
        dependent,
        independent,
        distributions: dists,
        path,
        inputs,
        terrains,
        invalid,
        dominators,
        variant: spec.problem.variant,
        slip: spec.objective.slip,
        needs_main,
        split: false,
        bandwidth: 1e-3,
    };
    let level = settings.saa_level();
    model.set_bandwidth(spec, level);
    Ok(Some(Chance::new(Arc::new(model), level)))
}

impl ChanceModel {
    /// Bandwidth: half the spread of the order statistics ±√(N(1 − β)) ranks around the quantile,
    /// at the problem's design (its integers and variables clamped into the box), else the centre.
    fn set_bandwidth(&mut self, spec: &Formulation, level: f64) {
        self.bandwidth = 1e-3;
        let allowed = self.settings.samples as f64 * (1.0 - level) - self.invalid as f64;
        let x_given: Vec<f64> =
            spec.variables.iter().map(|v| (v.field.get)(&spec.problem.design).clamp(v.lower, v.upper)).collect();
        let n = spec.problem.design.road_wheels.clamp(spec.road_wheels.lower, spec.road_wheels.upper);
        let z =
            spec.sprocket_teeth.map(|r| spec.problem.design.sprocket_teeth.unwrap_or(r.lower).clamp(r.lower, r.upper));
        let d = design_at(spec, &x_given, n, z);
        if allowed >= 1.0 {
            let mut h = self.values_all(&d);
            let w = allowed.sqrt().ceil() as usize;
            let r = allowed.ceil() as usize;
            if r > w && r + w <= h.len() {
                h.sort_by(|a, b| b.total_cmp(a));
                let spread = 0.5 * (h[r - 1 - w] - h[r - 1 + w]);
                if spread.is_finite() && spread > 0.0 && h[r - 1 - w] < 0.5 * REFUSED_H {
                    self.bandwidth = spread.max(1e-6);
                }
            }
        }
    }
}

impl Chance {
    /// The same draws and rows at another target (its bandwidth and SAA level, as [`chance`] builds
    /// them for a `reliability` section with that target and the same other settings): the curve
    /// of [`super::reliability::curve`] draws the terrains once.
    pub fn at_target(&self, spec: &Formulation, target: f64) -> Chance {
        let mut m = (*self.model).clone();
        m.settings.target = target;
        let level = m.settings.saa_level();
        m.set_bandwidth(spec, level);
        Chance::new(Arc::new(m), level)
    }
}

/// For each terrain: how many others are weaker (lower or equal) in both m_m and k_p. O(N log N):
/// sort by m_m, then count with a Fenwick tree over k_p ranks.
fn dominator_counts(t: &[Terrain]) -> Vec<u32> {
    let n = t.len();
    let mut by_k: Vec<usize> = (0..n).collect();
    by_k.sort_by(|&a, &b| t[a].peat_stiffness_kn_m3.total_cmp(&t[b].peat_stiffness_kn_m3));
    let mut rank_k = vec![0usize; n];
    for (r, &i) in by_k.iter().enumerate() {
        rank_k[i] = r + 1;
    }
    let mut by_m: Vec<usize> = (0..n).collect();
    by_m.sort_by(|&a, &b| t[a].mat_stiffness_kn_m3.total_cmp(&t[b].mat_stiffness_kn_m3));
    let mut tree = vec![0u32; n + 1];
    let mut out = vec![0u32; n];
    for &i in &by_m {
        // Terrains before i in m_m order with a lower k_p rank.
        let mut s = 0;
        let mut r = rank_k[i];
        while r > 0 {
            s += tree[r];
            r &= r - 1;
        }
        out[i] = s;
        let mut r = rank_k[i];
        while r <= n {
            tree[r] += 1;
            r += r & r.wrapping_neg();
        }
    }
    out
}

/// Scaled upper limits on (z_fi, z_rs, max) as (1/scale, limit/scale), +∞-free: an absent limit
/// is (0, ∞) and never the largest.
#[derive(Clone, Copy, Debug)]
struct EndRows {
    front: (f64, f64),
    rear: (f64, f64),
    max: (f64, f64),
}

/// [`ChanceModel::sinkage_h`] for end-sinkage limits only, when z_mp lies between the ends.
#[inline]
fn end_h(pre: &SinkagePre, r: &EndRows, m_m: f64, k_p: f64) -> f64 {
    let z_fi = sinkage::sinkage_m(pre.p_fi, m_m, k_p, pre.d_h);
    let z_rs = sinkage::sinkage_m(pre.p_rs, m_m, k_p, pre.d_h);
    let burial = ((z_fi - pre.r_fi) / pre.r_fi).max((z_rs - pre.r_rs) / pre.r_rs);
    let lim = (z_fi * r.front.0 - r.front.1).max(z_rs * r.rear.0 - r.rear.1).max(z_fi.max(z_rs) * r.max.0 - r.max.1);
    burial.max(lim)
}

impl ChanceModel {
    /// The rows as [`EndRows`] when every row is an upper limit on z_fi, z_rs or the largest sinkage.
    fn end_rows(&self) -> Option<EndRows> {
        let none = (0.0, f64::INFINITY);
        let mut r = EndRows { front: none, rear: none, max: none };
        for row in &self.rows {
            if !row.row.upper {
                return None;
            }
            let v = (1.0 / row.row.scale, row.row.limit / row.row.scale);
            let slot = match row.sinkage {
                Sinkage::Front => &mut r.front,
                Sinkage::Rear => &mut r.rear,
                Sinkage::Max => &mut r.max,
                Sinkage::Main | Sinkage::Other => return None,
            };
            if slot.1.is_finite() {
                // Two limits on one sinkage: keep the general loop.
                return None;
            }
            *slot = v;
        }
        Some(r)
    }

    /// h on every accepted draw, for a design.
    fn values_all(&self, d: &Design) -> Vec<f64> {
        match self.path {
            DrawModel::Sinkage => {
                let pre = SinkagePre::new(d);
                self.terrains
                    .iter()
                    .map(|t| self.sinkage_h(&pre, t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3))
                    .collect()
            }
            DrawModel::FullModel => {
                use rayon::prelude::*;
                self.terrains.par_iter().map(|t| self.full_h(d, t)).collect()
            }
        }
    }

    /// h of a design on one terrain.
    fn h_on(&self, d: &Design, t: &Terrain) -> f64 {
        match self.path {
            DrawModel::Sinkage => self.sinkage_h(&SinkagePre::new(d), t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3),
            DrawModel::FullModel => self.full_h(d, t),
        }
    }

    fn sinkage_h(&self, pre: &SinkagePre, m_m: f64, k_p: f64) -> f64 {
        let z_fi = sinkage::sinkage_m(pre.p_fi, m_m, k_p, pre.d_h);
        let z_rs = sinkage::sinkage_m(pre.p_rs, m_m, k_p, pre.d_h);
        // z_mp = z_fi + w·(z_rs − z_fi) lies between the end sinkages when w ≤ 1 (Eq. 3–5), so the
        // largest sinkage needs it only when w > 1 or when `sinkage_main_m` itself is limited.
        let z_mp = if self.needs_main || pre.w > 1.0 {
            let th = geometry::trim_angle_rad(z_fi, z_rs, pre.l);
            sinkage::main_sinkage_m(z_fi, pre.n, pre.s_r, th).max(0.0)
        } else {
            0.0
        };
        // Burial: the model refuses z ≥ R.
        let mut h = ((z_fi - pre.r_fi) / pre.r_fi).max((z_rs - pre.r_rs) / pre.r_rs);
        for r in &self.rows {
            h = h.max(r.row.scaled(r.sinkage.pick(z_fi, z_mp, z_rs)));
        }
        h
    }

    fn full_h(&self, d: &Design, t: &Terrain) -> f64 {
        match self.slip.evaluate(d, t, self.variant) {
            Err(_) => REFUSED_H,
            Ok((p, _)) => {
                let h = self.rows.iter().map(|r| r.row.value(&p)).fold(f64::NEG_INFINITY, f64::max);
                if h.is_nan() {
                    REFUSED_H
                } else {
                    h.min(REFUSED_H)
                }
            }
        }
    }

    /// Violations the level allows among the accepted draws: N(1 − β) less the draws outside the
    /// model's domain.
    fn allowed(&self, level: f64) -> f64 {
        self.settings.samples as f64 * (1.0 - level) - self.invalid as f64
    }
}

impl Chance {
    fn new(model: Arc<ChanceModel>, level: f64) -> Chance {
        let allowed = model.allowed(level).max(0.0);
        let keep_rank = allowed.ceil() as usize + 50.max((6.0 * allowed.sqrt()).ceil() as usize);
        let kept = (!model.dominators.is_empty()).then(|| {
            Arc::new(
                model
                    .terrains
                    .iter()
                    .zip(&model.dominators)
                    .filter(|(_, &c)| (c as usize) < keep_rank)
                    .map(|(t, _)| (t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3))
                    .collect::<Vec<_>>(),
            )
        });
        Chance { model, level, kept, keep_rank, surrogate: None, joined: Vec::new() }
    }

    /// Chance constraints held jointly: the row is the largest of theirs (`None` for none).
    pub fn all_of(mut chances: Vec<Chance>) -> Option<Chance> {
        if chances.is_empty() {
            return None;
        }
        let mut first = chances.remove(0);
        first.joined.extend(chances);
        Some(first)
    }

    /// The chance row itself (no surrogate).
    pub fn exact(&self) -> Chance {
        Chance { surrogate: None, joined: self.joined.iter().map(Chance::exact).collect(), ..self.clone() }
    }

    /// The same chance constraint whose row is the [`Surrogate`] at design `d` (the quantile of
    /// h(d) over all accepted draws, the kernel-weighted mean terrain of the draws around it).
    pub fn surrogate_at(&self, d: &Design) -> Chance {
        let m = &self.model;
        let mut c = self.exact();
        c.joined = self.joined.iter().map(|j| j.surrogate_at(d)).collect();
        let allowed = m.allowed(self.level);
        if allowed <= 0.0 || m.terrains.is_empty() {
            return c;
        }
        let b = m.bandwidth;
        let h = m.values_all(d);
        let mut sorted = h.clone();
        let q = smoothed_quantile(&mut sorted, allowed, b);
        let mut acc = [0.0; 6];
        let mut wsum = 0.0;
        let mut nearest = (f64::INFINITY, 0);
        for (i, (t, &hi)) in m.terrains.iter().zip(&h).enumerate() {
            let w = biweight((hi - q) / b);
            if w > 0.0 {
                wsum += w;
                for (a, v) in acc.iter_mut().zip(t.values()) {
                    *a += w * v;
                }
            }
            if (hi - q).abs() < nearest.0 {
                nearest = ((hi - q).abs(), i);
            }
        }
        let mut mean = m.terrains[nearest.1];
        if wsum > 0.0 {
            for (f, a) in TerrainField::ALL.into_iter().zip(&acc) {
                *mean.get_mut(f) = a / wsum;
            }
        }
        // The mean of draws the model accepts is a terrain it accepts (a box); a refused mean
        // (the quantile among buried draws) falls back to the nearest draw.
        let terrain =
            if mean.check().is_ok() && m.h_on(d, &mean) < 0.5 * REFUSED_H { mean } else { m.terrains[nearest.1] };
        let shift = q - m.h_on(d, &terrain);
        c.surrogate = shift.is_finite().then_some(Surrogate { terrain, shift });
        c
    }

    /// The same chance constraint at another level (the same draws).
    pub fn at_level(&self, level: f64) -> Chance {
        let mut c = Chance::new(self.model.clone(), level);
        c.joined = self.joined.iter().map(|j| j.at_level(level)).collect();
        c
    }

    /// Whether constraint k of the spec is held in probability (not as an ordinary limit).
    pub fn covers(&self, k: usize) -> bool {
        self.model.rows.iter().any(|r| r.row.constraint == Some(k))
    }

    /// Draws the pruning keeps (of the accepted ones), or all.
    pub fn draws_evaluated(&self) -> usize {
        self.kept.as_ref().map_or(self.model.terrains.len(), |k| k.len())
    }

    /// The constraint row g ≤ 0: the smoothed level-quantile of the scaled joint violation h over
    /// the N draws.
    pub fn value(&self, d: &Design) -> f64 {
        self.joined.iter().map(|j| j.value_one(d)).fold(self.value_one(d), f64::max)
    }

    /// The row of this chance constraint alone (not its `joined`).
    fn value_one(&self, d: &Design) -> f64 {
        let m = &self.model;
        let allowed = m.allowed(self.level);
        if allowed <= 0.0 {
            // More draws outside the model's domain than violations allowed.
            return REFUSED_H;
        }
        if let Some(s) = &self.surrogate {
            return m.h_on(d, &s.terrain) + s.shift;
        }
        let b = m.bandwidth;
        if let Some(kept) = &self.kept {
            let pre = SinkagePre::new(d);
            if pre.w <= 1.0 {
                let mut h: Vec<f64> = match m.end_rows() {
                    Some(rows) => {
                        // Only end-sinkage limits (z_mp between the ends): the loop without branches.
                        kept.iter().map(|&(mm, kp)| end_h(&pre, &rows, mm, kp)).collect()
                    }
                    None => kept.iter().map(|&(mm, kp)| m.sinkage_h(&pre, mm, kp)).collect(),
                };
                let q = smoothed_quantile(&mut h, allowed, b);
                // Exact while fewer than keep_rank kept draws reach the kernel (module docs).
                if h.iter().filter(|&&v| v > q - b).count() < self.keep_rank {
                    return q;
                }
            }
        }
        let mut h = m.values_all(d);
        smoothed_quantile(&mut h, allowed, b)
    }

    /// What binds at a design: the metric most often largest among the draws inside the kernel
    /// around the quantile, and the draw nearest the quantile.
    pub fn binding(&self, d: &Design) -> Binding {
        let m = &self.model;
        let q = self.exact().value(d);
        let b = m.bandwidth;
        let pre = SinkagePre::new(d);
        let per_row = |t: &Terrain| -> (f64, Option<usize>) {
            // (h, the row attaining it; None = burial or refusal)
            let vals: Option<Vec<f64>> = match m.path {
                DrawModel::Sinkage => {
                    let (z_fi, z_mp, z_rs) = pre.sinkages(t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3);
                    let buried = ((z_fi - pre.r_fi) / pre.r_fi).max((z_rs - pre.r_rs) / pre.r_rs);
                    let v: Vec<f64> = m.rows.iter().map(|r| r.row.scaled(r.sinkage.pick(z_fi, z_mp, z_rs))).collect();
                    if v.iter().all(|&x| x < buried) {
                        return (buried, None);
                    }
                    Some(v)
                }
                DrawModel::FullModel => {
                    m.slip.evaluate(d, t, m.variant).ok().map(|(p, _)| m.rows.iter().map(|r| r.row.value(&p)).collect())
                }
            };
            match vals {
                None => (REFUSED_H, None),
                Some(v) => {
                    v.iter()
                        .enumerate()
                        .fold((f64::NEG_INFINITY, None), |acc, (j, &x)| if x > acc.0 { (x, Some(j)) } else { acc })
                }
            }
        };
        let mut counts = vec![0usize; m.rows.len() + 1];
        let mut nearest: Option<(f64, usize)> = None;
        for (i, t) in m.terrains.iter().enumerate() {
            let (h, row) = per_row(t);
            if (h - q).abs() < b {
                counts[row.map_or(m.rows.len(), |j| j)] += 1;
            }
            if nearest.is_none_or(|(dist, _)| (h - q).abs() < dist) {
                nearest = Some(((h - q).abs(), i));
            }
        }
        let best = (0..counts.len()).max_by_key(|&j| (counts[j], usize::MAX - j)).unwrap_or(m.rows.len());
        let (metric, quantile_value) = if best < m.rows.len() && counts[best] > 0 {
            let r = &m.rows[best].row;
            let v = if r.upper { r.limit + q * r.scale } else { r.limit - q * r.scale };
            (Some(r.metric.name), Some(v))
        } else if m.rows.is_empty() || counts[m.rows.len()] > 0 {
            (None, None)
        } else {
            (m.rows.first().map(|r| r.row.metric.name), None)
        };
        let terrain = nearest.map(|(_, i)| m.terrains[i]);
        let quantile_terrain = terrain
            .map(|t| {
                let fields: &[TerrainField] = match m.path {
                    DrawModel::Sinkage => &[TerrainField::MatStiffnessKnM3, TerrainField::PeatStiffnessKnM3],
                    DrawModel::FullModel => &TerrainField::ALL,
                };
                fields
                    .iter()
                    // A place's unit models keep no distributions list (their draws are the unit's).
                    .filter_map(|&f| {
                        let (dist, v) = (m.distributions.get(f.index())?, t.get(f));
                        Some(QuantileParam { parameter: f.name(), value: v, percentile: 100.0 * trunc_cdf(dist, v) })
                    })
                    .collect()
            })
            .unwrap_or_default();
        Binding { metric, quantile: q, quantile_value, quantile_terrain }
    }

    /// The verification draws: `verify_samples` fresh terrains with seed `seed + 1`, drawn once
    /// per solve (the draws [`gsa::reliability`] makes with that seed).
    pub fn verifier(&self) -> Result<Verifier> {
        let m = &self.model;
        let draws = gsa::draw(&m.inputs, m.settings.verify_samples, m.settings.verify_seed(), gsa::RELIABILITY_STREAM)
            .map_err(|e| Error::Runtime(format!("reliability verification: {e}")))?;
        Ok(Verifier::new(draws))
    }
}

/// CDF of a truncated normal distribution at v.
fn trunc_cdf(d: &TerrainDist, v: f64) -> f64 {
    use crate::stats::normal_cdf;
    if d.sd <= 0.0 {
        return if v >= d.mean { 1.0 } else { 0.0 };
    }
    let f = |x: f64| normal_cdf((x - d.mean) / d.sd);
    let (a, b) = (f(d.lower), f(d.upper));
    ((f(v) - a) / (b - a)).clamp(0.0, 1.0)
}

/// A terrain parameter of the draw at the quantile.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct QuantileParam {
    #[serde(deserialize_with = "crate::version::de::static_str")]
    pub parameter: crate::version::Name,
    pub value: f64,
    /// Its percentile in the parameter's distribution.
    pub percentile: f64,
}

/// What binds the chance constraint at a design.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Binding {
    /// The terrain-dependent metric most often largest around the quantile (`None`: burial).
    #[serde(default, deserialize_with = "crate::version::de::opt_static_str")]
    pub metric: Option<crate::version::Name>,
    /// The smoothed level-quantile of the scaled joint violation (≤ 0 holds).
    pub quantile: f64,
    /// The binding metric's value at that quantile, in its unit.
    pub quantile_value: Option<f64>,
    /// The draw nearest the quantile.
    pub quantile_terrain: Vec<QuantileParam>,
}

/// The reliability part of a solve.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Outcome {
    pub target: f64,
    /// Verified probability that every limit holds jointly, and its standard error.
    pub achieved: f64,
    pub achieved_se: f64,
    /// Two-sided confidence level of `achieved_interval` (`reliability.confidence`).
    pub confidence: f64,
    /// The Wilson score interval of `achieved` at `confidence`.
    pub achieved_interval: crate::stats::Interval,
    pub verify_samples: usize,
    pub verify_seed: u64,
    /// The optimum without the chance constraint (the terrain-dependent limits at the problem's
    /// terrain), and the objective given up for the reliability (≥ 0 when the target costs).
    pub deterministic_objective: Option<f64>,
    pub cost: Option<f64>,
    /// The verified probability of that deterministic optimum.
    pub deterministic_achieved: Option<f64>,
    /// The lower bound of `achieved_interval` is at least the target.
    pub meets_target: bool,
    pub samples: usize,
    pub seed: u64,
    /// The level the SAA enforced at the end, and the solves it took.
    pub saa_level: f64,
    pub solves: usize,
    /// Runs of the solve pipeline in all: the deterministic optimum and every solve of every level.
    pub pipeline_runs: usize,
    /// How each level was solved.
    pub solve_method: Method,
    /// The chance row (the smoothed quantile of the scaled joint violation) at the returned design.
    pub chance_row_at_optimum: f64,
    pub method: DrawModel,
    /// Draws evaluated per chance-constraint evaluation (after the exact pruning).
    pub draws_evaluated: usize,
    pub bandwidth: f64,
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub terrain_dependent: Vec<crate::version::Name>,
    #[serde(deserialize_with = "crate::version::de::vec_static_str")]
    pub terrain_independent: Vec<crate::version::Name>,
    pub binding: Binding,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::opt::reliability::*;
    use crate::opt::spec::OptSpec;
    use crate::problem::ProblemFile;

    #[test]
    fn smoothed_quantile_is_near_the_order_statistic() {
        // 1000 values 0.000, 0.001, …, 0.999: 50 allowed exceedances put the quantile near 0.95.
        let mut h: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0).collect();
        let q = smoothed_quantile(&mut h, 50.0, 0.005);
        assert!((q - 0.9495).abs() < 1e-3, "{q}");
        // The smoothed count at q is 50.
        let count: f64 = h.iter().map(|&v| exceedance((v - q) / 0.005)).sum();
        assert!((count - 50.0).abs() < 1e-9, "{count}");
    }

    #[test]
    fn kernel_is_a_cdf() {
        assert_eq!(exceedance(-1.0), 0.0);
        assert_eq!(exceedance(1.0), 1.0);
        assert!((exceedance(0.0) - 0.5).abs() < 1e-15);
        // Derivative by central difference.
        let t = 0.3;
        let d = (exceedance(t + 1e-6) - exceedance(t - 1e-6)) / 2e-6;
        assert!((d - biweight(t)).abs() < 1e-8);
    }

    #[test]
    fn dominator_counts_match_brute_force() {
        let base = crate::model::preset("sepang-undrained-design").unwrap().terrain;
        let mut t = Vec::new();
        let mut s = 12345u64;
        for _ in 0..300 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let a = (s >> 11) as f64 / (1u64 << 53) as f64;
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let b = (s >> 11) as f64 / (1u64 << 53) as f64;
            t.push(Terrain { mat_stiffness_kn_m3: 1.0 + 30.0 * a, peat_stiffness_kn_m3: 100.0 + 200.0 * b, ..base });
        }
        let c = dominator_counts(&t);
        for i in 0..t.len() {
            let brute = (0..t.len())
                .filter(|&j| {
                    j != i
                        && t[j].mat_stiffness_kn_m3 <= t[i].mat_stiffness_kn_m3
                        && t[j].peat_stiffness_kn_m3 <= t[i].peat_stiffness_kn_m3
                })
                .count();
            assert_eq!(c[i] as usize, brute);
        }
    }

    fn robust_max_te(target: f64) -> OptSpec {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-max-te.json");
        let mut raw: ProblemFile = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        raw.reliability = Some(ReliabilitySpec {
            target,
            samples: Some(5000),
            seed: Some(3),
            verify_samples: None,
            confidence: None,
        });
        OptSpec::from_problem(crate::problem::Problem::from_raw(raw, &path).unwrap()).unwrap()
    }

    #[test]
    fn pruning_is_exact() {
        use rand::{Rng, SeedableRng};
        for target in [0.6, 0.95] {
            let spec = robust_max_te(target);
            let ch = spec.chance.clone().unwrap();
            assert_eq!(ch.model.path, DrawModel::Sinkage);
            assert!(ch.draws_evaluated() < ch.model.terrains.len());
            let all = Chance { kept: None, ..ch.clone() };
            let mut rng = rand::rngs::StdRng::seed_from_u64(9);
            for _ in 0..40 {
                let x: Vec<f64> =
                    spec.variables.iter().map(|v| v.lower + rng.random::<f64>() * (v.upper - v.lower)).collect();
                let d = design_at(&spec, &x, rng.random_range(4..=9), Some(rng.random_range(9..=16)));
                // The same draws enter the kernel; only the order of the sums differs.
                let (a, b) = (ch.value(&d), all.value(&d));
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{target}: {a} vs {b}, {d:?}");
            }
        }
    }

    #[test]
    fn only_the_sinkage_limit_depends_on_the_terrain() {
        let spec = robust_max_te(0.95);
        let dep: Vec<&str> = spec
            .constraints
            .iter()
            .zip(terrain_dependence(&spec))
            .filter(|(_, d)| *d)
            .map(|(c, _)| c.metric.name)
            .collect();
        assert_eq!(dep, ["max_sinkage_m"]);
    }

    #[test]
    fn sinkage_steps_match_the_model() {
        let base = crate::model::preset("sepang-undrained-design").unwrap().terrain;
        for (e, n) in [(0.2, 7), (-0.25, 4), (0.0, 9)] {
            let d = Design { cg_offset_m: e, road_wheels: n, ..Design::table6() };
            let pre = SinkagePre::new(&d);
            for (m, k) in [(13.6, 171.54), (5.0, 120.0), (30.0, 300.0), (1.0, 60.0)] {
                let t = Terrain { mat_stiffness_kn_m3: m, peat_stiffness_kn_m3: k, ..base };
                let (zf, zm, zr) = pre.sinkages(m, k);
                let buried = zf >= pre.r_fi || zr >= pre.r_rs;
                match crate::model::evaluate_unchecked(&d, &t, 0.1, Variant::Default) {
                    Ok(p) => {
                        assert!(!buried);
                        assert_eq!((zf, zm, zr), (p.sinkage_front_m, p.sinkage_main_m, p.sinkage_rear_m));
                    }
                    Err(e) => assert!(buried && matches!(e, crate::model::ModelError::Buried { .. }), "{e}"),
                }
            }
        }
    }
}
