//! P(GO) cell by cell: the probability that a design can go on each cell of terrain rasters
//! (`trackopt map --raster`, docs/MODEL.md §5 "Rasters").
//!
//! # A cell
//!
//! Each cell is a terrain unit of its own ([`crate::map`]): each of the six terrain fields is a
//! truncated normal with the cell's mean (its raster, else the problem's terrain value) and SD
//! (its `FIELD_sd` raster, else the problem's distribution SD), truncated to the problem's
//! distribution bounds; a field of SD 0 stays at its mean. P(GO) is the share of `samples` draws
//! on which [`GoRule::verdict`] is GO. NaN in any input of a cell (nodata) gives NaN.
//!
//! # The draws of a cell
//!
//! They depend on the seed and the cell's index alone (for a raster, row × width + column), so a
//! tile, a single cell or the whole raster give the same value to the bit, on any thread count
//! and in any order. The generator is SplitMix64 used as a counter-based stream:
//!
//! - `mix64(z)`: `z ^= z >> 30; z *= 0xBF58476D1CE4E5B9; z ^= z >> 27; z *= 0x94D049BB133111EB;
//!   z ^= z >> 31` (wrapping 64-bit arithmetic), SplitMix64's output function;
//! - the cell's key `c = mix64(mix64(seed + γ) ^ index)`, γ = `0x9E3779B97F4A7C15`;
//! - the uniform of draw `k` (from 0) and field `j` (0–5, the order of [`TerrainField::ALL`]:
//!   bulk density, cohesion, friction angle, K, m_m, k_p): `x = mix64(c + (6k + j + 1)·γ)`, then
//!   `u = ((x >> 11) + 0.5) / 2⁵³`, in (0, 1);
//! - the field's value is the truncated normal's quantile of `u`
//!   ([`crate::stats::PreparedTruncatedNormal::inverse_cdf_fast`], AS 241).
//!
//! # The fast path, exact
//!
//! Most NO-GO draws on soft peat are decided by the sinkage alone. A draw first computes only
//! m_m and k_p and the end sinkages z_fi and z_rs, by the model's own functions in the model's
//! order ([`crate::model::evaluation::SlipFree::new`]): a buried idler or sprocket, or
//! max(z_fi, z_rs) above an upper `max_sinkage_m` limit of the rule (the largest sinkage is at
//! least this), is NO-GO whatever the other four fields are. Only the other draws draw the four
//! other fields. When every limit of the rule is the sinkage or a step 10–17 quantity (drawbar
//! pull, thrust, resistances, tractive efficiency), the verdict then comes from
//! [`SlipFree::new`] and [`SlipFree::traction`] alone, judged by the rule's own
//! [`GoRule::breaks`] and [`GoRule::breaks_drawbar_pull`]: the same refusals in the same order
//! and the same values as [`GoRule::verdict`], without the torque, powers and coefficients of
//! the full performance; any other rule runs [`GoRule::verdict`]. The verdicts are the same, draw
//! for draw (a test compares them); only the work differs.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::control::Stop;
use crate::error::{Error, Result};
use crate::map::GoRule;
use crate::model::{sinkage, Design, SlipFree, Terrain, TerrainField, Traction, Variant};
use crate::progress::Progress;
use crate::stats::{PreparedTruncatedNormal, TruncatedNormal};
use crate::tol::within_limits;
use crate::uncertainty::TerrainDist;

/// SplitMix64's increment γ (the golden ratio × 2⁶⁴).
pub const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (module documentation).
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of cell `index` under `seed`: `mix64(mix64(seed + γ) ^ index)`.
pub fn cell_key(seed: u64, index: u64) -> u64 {
    mix64(mix64(seed.wrapping_add(GAMMA)) ^ index)
}

/// The uniform in (0, 1) of draw `draw` and field `field` (0–5) of the cell of key `key`.
pub fn cell_uniform(key: u64, draw: u64, field: usize) -> f64 {
    let x = mix64(key.wrapping_add((draw.wrapping_mul(6).wrapping_add(field as u64 + 1)).wrapping_mul(GAMMA)));
    ((x >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
}

/// The per-cell inputs of a set of cells: for each field (order of [`TerrainField::ALL`]) its
/// mean and its SD per cell, each slice as long as the cells' indices; `None`: the problem's
/// value for every cell.
#[derive(Clone, Copy, Debug, Default)]
pub struct CellFields<'a> {
    pub mean: [Option<&'a [f64]>; 6],
    pub sd: [Option<&'a [f64]>; 6],
}

/// What every cell shares.
#[derive(Clone, Copy, Debug)]
pub struct CellModel<'a> {
    pub rule: &'a GoRule,
    /// A checked design.
    pub design: &'a Design,
    pub slip: f64,
    pub variant: Variant,
    /// The problem's terrain: every field without a mean raster, and the shear law.
    pub terrain: &'a Terrain,
    /// The problem's terrain distributions ([`crate::uncertainty::distributions`]): the SD of a
    /// field without an SD raster, and every field's truncation bounds.
    pub dists: &'a [TerrainDist],
}

/// Why a cell's value is refused, if it is: a mean outside the field's accepted range, an SD that
/// is negative or not finite. NaN (nodata) is not refused.
pub fn check_value(field: TerrainField, is_sd: bool, v: f64) -> Option<String> {
    if v.is_nan() {
        return None;
    }
    if is_sd {
        (!(v.is_finite() && v >= 0.0)).then(|| format!("{field}_sd = {v} must be finite and not negative"))
    } else {
        let r = field.range();
        (!r.contains(v)).then(|| format!("{field} = {v} is outside the allowed range {r}"))
    }
}

/// The sinkage test of the fast path (module documentation).
struct SinkageTest {
    d_h: f64,
    p_fi: f64,
    p_rs: f64,
    r_fi: f64,
    r_rs: f64,
    /// The upper `max_sinkage_m` limits of the rule.
    upper: Vec<f64>,
}

impl SinkageTest {
    fn new(rule: &GoRule, design: &Design) -> SinkageTest {
        // As SlipFree::new, steps 1–5, to the bit.
        let d = design.with_sprocket_resolved();
        let (b, l, w) = (d.track_width_m, d.contact_length_m, d.weight_kn);
        let sigma = sinkage::mean_pressure_kpa(w, b, l);
        let d_h = sinkage::hydraulic_diameter_m(b, l);
        let (p_fi, p_rs) = sinkage::end_pressures_kpa(sigma, d.cg_offset_m, l);
        let upper = rule.limits.iter().filter(|l| l.metric.name == "max_sinkage_m").filter_map(|l| l.upper).collect();
        SinkageTest { d_h, p_fi, p_rs, r_fi: d.idler_diameter_m / 2.0, r_rs: d.sprocket_pitch_diameter_m / 2.0, upper }
    }

    /// True when a terrain of these stiffnesses is NO-GO whatever its other fields.
    #[inline]
    fn no_go(&self, m_m: f64, k_p: f64) -> bool {
        let z_fi = sinkage::sinkage_m(self.p_fi, m_m, k_p, self.d_h);
        let z_rs = sinkage::sinkage_m(self.p_rs, m_m, k_p, self.d_h);
        if z_fi >= self.r_fi || z_rs >= self.r_rs {
            return true;
        }
        let z = z_fi.max(z_rs);
        self.upper.iter().any(|&h| !within_limits(z, None, Some(h)))
    }
}

/// Where the fast path reads a limit's metric: the slip-free part of the model or steps 10–17.
#[derive(Clone, Copy)]
enum Source {
    Sinkage,
    Traction(fn(&Traction) -> f64),
}

/// The source of a metric the fast path can judge without the full [`crate::model::Performance`];
/// `None`: the full verdict is needed. Each is the value [`SlipFree::at`] copies into the
/// performance of the same name.
fn source(metric: &str) -> Option<Source> {
    Some(match metric {
        "max_sinkage_m" => Source::Sinkage,
        "drawbar_pull_kn" => Source::Traction(|t| t.drawbar_pull_kn),
        "tractive_efficiency" => Source::Traction(|t| t.tractive_efficiency),
        "thrust_kn" => Source::Traction(|t| t.thrust_kn),
        "resistance_kn" => Source::Traction(|t| t.resistance_kn),
        "compaction_kn" => Source::Traction(|t| t.compaction_kn),
        "bulldozing_kn" => Source::Traction(|t| t.bulldozing_total_kn),
        "internal_kn" => Source::Traction(|t| t.internal_kn),
        "normal_reaction_kn" => Source::Traction(|t| t.normal_reaction_kn),
        _ => return None,
    })
}

/// The verdict GO or NO-GO of [`GoRule::verdict`] through [`SlipFree::new`] and
/// [`SlipFree::traction`] alone, for a rule whose limits all have a [`source`]: the same
/// refusals in the same order ([`SlipFree::at`] refuses nothing after `traction`), the same
/// values, judged by the rule's own [`GoRule::breaks`] and [`GoRule::breaks_drawbar_pull`].
struct Lean {
    sources: Vec<Source>,
}

impl Lean {
    fn of(rule: &GoRule) -> Option<Lean> {
        rule.limits.iter().map(|l| source(l.metric.name)).collect::<Option<Vec<_>>>().map(|sources| Lean { sources })
    }

    #[inline]
    fn go(&self, rule: &GoRule, d: &Design, t: &Terrain, slip: f64, variant: Variant) -> bool {
        if t.check().is_err() {
            return false;
        }
        let Ok(sf) = SlipFree::new(d, t, variant) else { return false };
        let z = sf.max_sinkage_m();
        for (l, s) in rule.limits.iter().zip(&self.sources) {
            if matches!(s, Source::Sinkage) && GoRule::breaks(l, z) {
                return false;
            }
        }
        let Ok(tr) = sf.traction(slip) else { return false };
        for (l, s) in rule.limits.iter().zip(&self.sources) {
            if let Source::Traction(get) = s {
                if GoRule::breaks(l, get(&tr)) {
                    return false;
                }
            }
        }
        !rule.breaks_drawbar_pull(tr.drawbar_pull_kn)
    }
}

const M_M: usize = TerrainField::MatStiffnessKnM3.index();
const K_P: usize = TerrainField::PeatStiffnessKnM3.index();
const _: () = assert!(M_M == 4 && K_P == 5);
/// The fields drawn after the sinkage test.
const OTHERS: [usize; 4] = [0, 1, 2, 3];

/// Cells per block: the unit of parallel work, progress and cancellation.
const BLOCK: usize = 64;

/// Whether draws take the fast path ([`p_go_cells`]) or the full verdict on every draw (for
/// the test that they agree).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    Fast,
    Full,
}

struct Shared<'a> {
    m: CellModel<'a>,
    test: SinkageTest,
    lean: Option<Lean>,
    samples: usize,
    seed: u64,
    path: Path,
}

impl Shared<'_> {
    /// P(GO) of one cell of these means and SDs (NaN: nodata).
    fn cell(&self, mean: [f64; 6], sd: [f64; 6], index: u64) -> std::result::Result<f64, String> {
        if mean.iter().chain(&sd).any(|v| v.is_nan()) {
            return Ok(f64::NAN);
        }
        let mut q: [Option<PreparedTruncatedNormal>; 6] = [None; 6];
        let mut fixed = *self.m.terrain;
        for f in TerrainField::ALL {
            let k = f.index();
            let d = &self.m.dists[k];
            let t = TruncatedNormal::new(mean[k], sd[k], d.lower, d.upper).map_err(|e| format!("{f}: {e}"))?;
            let p = t.prepare();
            if sd[k] == 0.0 {
                *fixed.get_mut(f) = p.inverse_cdf_fast(0.5);
            } else {
                q[k] = Some(p);
            }
        }
        let (md, slip, variant, rule) = (self.m.design, self.m.slip, self.m.variant, self.m.rule);
        if q.iter().all(Option::is_none) {
            return Ok(if rule.verdict(md, &fixed, slip, variant).0 == 0 { 1.0 } else { 0.0 });
        }
        let key = cell_key(self.seed, index);
        let mut go = 0u64;
        for k in 0..self.samples as u64 {
            let mut t = fixed;
            for j in [M_M, K_P] {
                if let Some(p) = &q[j] {
                    *t.get_mut(TerrainField::ALL[j]) = p.inverse_cdf_fast(cell_uniform(key, k, j));
                }
            }
            if self.path == Path::Fast && self.test.no_go(t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3) {
                continue;
            }
            for j in OTHERS {
                if let Some(p) = &q[j] {
                    *t.get_mut(TerrainField::ALL[j]) = p.inverse_cdf_fast(cell_uniform(key, k, j));
                }
            }
            let is_go = match (&self.lean, self.path) {
                (Some(lean), Path::Fast) => lean.go(rule, md, &t, slip, variant),
                _ => rule.verdict(md, &t, slip, variant).0 == 0,
            };
            go += u64::from(is_go);
        }
        Ok(go as f64 / self.samples as f64)
    }
}

/// P(GO) of each cell `indices[i]`, with its inputs at position `i` of `fields` (module
/// documentation). NaN in any input of a cell gives NaN. Refuses (exit 2) `samples` outside
/// [1, [`MAX_SAMPLES`]], a slice of another length than `indices`, and a value that
/// [`check_value`] refuses (naming its position and index); stops with the
/// stop's error ([`Stop::check`]) when `stop` is requested (a time limit, Ctrl-C).
pub fn p_go_cells(
    model: &CellModel,
    fields: &CellFields,
    samples: usize,
    seed: u64,
    indices: &[u64],
    progress: &dyn Progress,
    stop: &Stop,
) -> Result<Vec<f64>> {
    p_go_cells_with(model, fields, samples, seed, indices, progress, stop, Path::Fast)
}

/// [`p_go_cells`] on either path ([`Path`]): the same values (the full path is the tests' check of
/// the fast one, hence the one argument more).
#[allow(clippy::too_many_arguments)]
pub(crate) fn p_go_cells_with(
    model: &CellModel,
    fields: &CellFields,
    samples: usize,
    seed: u64,
    indices: &[u64],
    progress: &dyn Progress,
    stop: &Stop,
    path: Path,
) -> Result<Vec<f64>> {
    crate::map::check_samples(samples)?;
    if model.dists.len() != 6 {
        return Err(Error::Argument(format!("{} terrain distributions, expected 6", model.dists.len())));
    }
    let n = indices.len();
    for f in TerrainField::ALL {
        for (is_sd, s) in [(false, fields.mean[f.index()]), (true, fields.sd[f.index()])] {
            let Some(s) = s else { continue };
            let name = if is_sd { format!("{f}_sd") } else { f.to_string() };
            if s.len() != n {
                return Err(Error::Argument(format!("{name}: {} values for {n} cells", s.len())));
            }
            if let Some((i, m)) = s.iter().enumerate().find_map(|(i, &v)| check_value(f, is_sd, v).map(|m| (i, m))) {
                return Err(Error::Argument(format!("cell {i} (index {}): {m}", indices[i])));
            }
        }
    }
    let shared = Shared {
        m: *model,
        test: SinkageTest::new(model.rule, model.design),
        lean: Lean::of(model.rule),
        samples,
        seed,
        path,
    };
    let done = AtomicU64::new(0);
    progress.begin("P(GO) of the cells", Some(n as u64));
    let blocks: Vec<Vec<f64>> = indices
        .par_chunks(BLOCK)
        .enumerate()
        .map(|(b, idx)| {
            stop.check("the P(GO) of the cells")?;
            let out = idx
                .iter()
                .enumerate()
                .map(|(i, &index)| {
                    let at = b * BLOCK + i;
                    let mut mean = [0.0; 6];
                    let mut sd = [0.0; 6];
                    for f in TerrainField::ALL {
                        let k = f.index();
                        mean[k] = fields.mean[k].map_or(model.terrain.get(f), |s| s[at]);
                        sd[k] = fields.sd[k].map_or(model.dists[k].sd, |s| s[at]);
                    }
                    shared.cell(mean, sd, index).map_err(|m| Error::Argument(format!("cell {at} (index {index}): {m}")))
                })
                .collect::<Result<Vec<f64>>>()?;
            progress.set(done.fetch_add(idx.len() as u64, Ordering::Relaxed) + idx.len() as u64);
            Ok(out)
        })
        .collect::<Result<_>>()?;
    progress.finish();
    Ok(blocks.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Limit;
    use crate::model::{metric, preset};
    use crate::progress::Quiet;

    #[test]
    fn the_generator_is_splitmix64() {
        // SplitMix64 from state 0: its first output is 0xE220A8397B1DCDAF (Vigna's reference).
        assert_eq!(mix64(GAMMA), 0xE220_A839_7B1D_CDAF);
        let k = cell_key(1, 5);
        assert_eq!(k, mix64(mix64(1u64.wrapping_add(GAMMA)) ^ 5));
        let u = cell_uniform(k, 2, 3);
        let x = mix64(k.wrapping_add(16u64.wrapping_mul(GAMMA)));
        assert_eq!(u, ((x >> 11) as f64 + 0.5) / 2f64.powi(53));
        assert!((0..1000).all(|d| (0..6).all(|j| (0.0..1.0).contains(&cell_uniform(k, d, j)))));
        assert_ne!(cell_key(1, 5), cell_key(1, 6));
        assert_ne!(cell_key(1, 5), cell_key(2, 5));
    }

    #[test]
    fn the_fast_path_gives_the_full_verdicts() {
        let rule =
            GoRule::new(vec![Limit { metric: metric("max_sinkage_m").unwrap(), lower: None, upper: Some(0.1) }], true);
        let p = preset("sepang-undrained-design").unwrap();
        let dists = crate::uncertainty::default_distributions(&p.terrain, Some(&p));
        let design = Design::table6();
        let m = CellModel {
            rule: &rule,
            design: &design,
            slip: 0.1,
            variant: Variant::default(),
            terrain: &p.terrain,
            dists: &dists,
        };
        // Stiffness from very soft (buried) to firm, with SDs wide enough to reach every rule.
        let n = 400;
        let mm: Vec<f64> = (0..n).map(|i| 2.0 + 80.0 * (i as f64) / n as f64).collect();
        let kp: Vec<f64> = (0..n).map(|i| 60.0 + 400.0 * ((i * 7 % n) as f64) / n as f64).collect();
        let sd: Vec<f64> = (0..n).map(|i| 5.0 + (i % 10) as f64).collect();
        let mut fields = CellFields::default();
        fields.mean[M_M] = Some(&mm);
        fields.mean[K_P] = Some(&kp);
        fields.sd[M_M] = Some(&sd);
        let idx: Vec<u64> = (0..n as u64).collect();
        let s = Stop::new();
        let fast = p_go_cells_with(&m, &fields, 128, 3, &idx, &Quiet, &s, Path::Fast).unwrap();
        let full = p_go_cells_with(&m, &fields, 128, 3, &idx, &Quiet, &s, Path::Full).unwrap();
        assert_eq!(fast, full);
        // The map reaches NO-GO, GO and cells in between.
        assert!(fast.contains(&0.0) && fast.contains(&1.0) && fast.iter().any(|p| *p > 0.0 && *p < 1.0));
        // Draw by draw, too: every draw's sinkage test agrees with the verdict where it decides.
        let test = SinkageTest::new(&rule, &design);
        let mut decided = 0;
        for i in 0..20_000 {
            let mut t = p.terrain;
            t.mat_stiffness_kn_m3 = 100.0 * cell_uniform(9, i, 4);
            t.peat_stiffness_kn_m3 = 1e-6 + 600.0 * cell_uniform(9, i, 5);
            if test.no_go(t.mat_stiffness_kn_m3, t.peat_stiffness_kn_m3) {
                decided += 1;
                assert_ne!(rule.verdict(&design, &t, 0.1, Variant::default()).0, 0, "{t:?}");
            }
        }
        assert!(decided > 1000, "{decided}");
        // The lean verdict against the full one on random terrains of every field, for rules of
        // the sinkage, a step 10–17 quantity and both bounds.
        let rules = [
            rule.clone(),
            GoRule::new(
                vec![
                    Limit { metric: metric("tractive_efficiency").unwrap(), lower: Some(0.5), upper: None },
                    Limit { metric: metric("max_sinkage_m").unwrap(), lower: Some(0.02), upper: Some(0.12) },
                    Limit { metric: metric("drawbar_pull_kn").unwrap(), lower: Some(2.0), upper: Some(12.0) },
                ],
                false,
            ),
        ];
        let (mut go, mut no) = (0, 0);
        for r in &rules {
            let lean = Lean::of(r).expect("sources for every limit");
            for i in 0..20_000u64 {
                let mut t = p.terrain;
                for f in TerrainField::ALL {
                    let (lo, hi) = crate::uncertainty::PHYSICAL[f.index()];
                    let hi = hi.min([4.0, 6.0, 45.0, 0.2, 80.0, 500.0][f.index()]);
                    *t.get_mut(f) = lo + (hi - lo) * cell_uniform(17, i, f.index());
                }
                let full = r.verdict(&design, &t, 0.1, Variant::default()).0 == 0;
                assert_eq!(lean.go(r, &design, &t, 0.1, Variant::default()), full, "{t:?}");
                if full {
                    go += 1;
                } else {
                    no += 1;
                }
            }
        }
        assert!(go > 2000 && no > 2000, "{go} {no}");
        let other = GoRule::new(
            vec![Limit { metric: metric("sprocket_torque_knm").unwrap(), lower: None, upper: Some(5.0) }],
            false,
        );
        assert!(Lean::of(&other).is_none());
    }

    #[test]
    fn nodata_refusals_and_cancel() {
        let rule =
            GoRule::new(vec![Limit { metric: metric("max_sinkage_m").unwrap(), lower: None, upper: Some(0.1) }], true);
        let p = preset("sepang-drained").unwrap();
        let dists = crate::uncertainty::default_distributions(&p.terrain, None);
        let design = Design::table6();
        let m = CellModel {
            rule: &rule,
            design: &design,
            slip: 0.1,
            variant: Variant::default(),
            terrain: &p.terrain,
            dists: &dists,
        };
        let s = Stop::new();
        let mm = [30.0, f64::NAN];
        let mut fields = CellFields::default();
        fields.mean[M_M] = Some(&mm);
        let v = p_go_cells(&m, &fields, 16, 1, &[0, 1], &Quiet, &s).unwrap();
        assert!((0.0..=1.0).contains(&v[0]) && v[1].is_nan());
        let bad = [30.0, -1.0];
        fields.mean[M_M] = Some(&bad);
        let e = p_go_cells(&m, &fields, 16, 1, &[0, 7], &Quiet, &s).unwrap_err().to_string();
        assert!(e.contains("cell 1 (index 7): mat_stiffness_kn_m3 = -1 is outside the allowed range"), "{e}");
        fields.mean[M_M] = Some(&mm[..1]);
        assert!(p_go_cells(&m, &fields, 16, 1, &[0, 1], &Quiet, &s).is_err());
        assert!(p_go_cells(&m, &CellFields::default(), 0, 1, &[0], &Quiet, &s).is_err());
        let stop = Stop::new();
        stop.request(crate::control::StopReason::Interrupted);
        let e = p_go_cells(&m, &CellFields::default(), 4, 1, &[0], &Quiet, &stop);
        assert!(matches!(e, Err(Error::Interrupted(_))), "{e:?}");
    }
}
