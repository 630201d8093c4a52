//! Many designs at once, given as columns: each design field a slice with one value per design,
//! only the metrics asked for computed into columns, with the problem's limits judged on every
//! row (feasible, and the margin of each limit), in parallel (rayon).
//!
//! ```
//! use trackopt::{evaluate_columns, ColumnOptions, Problem};
//!
//! let problem = Problem::from_path("problems/sepang-buildable.json")?;
//! let widths = [0.25, 0.30, 0.35];
//! let opts = ColumnOptions { metrics: Some(vec!["tractive_efficiency".into()]), ..Default::default() };
//! let many = evaluate_columns(&problem, &problem.design, &[("track_width_m", &widths[..])], &opts)?;
//! assert_eq!(many.rows, 3);
//! assert_eq!(many.metrics.len(), 1); // one metric asked for, one column filled
//! assert!(many.ok.iter().all(|&ok| ok));
//! assert_eq!(many.feasible.len(), 3);
//! # Ok::<(), trackopt::Error>(())
//! ```

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{tidy, Error, Result};
use crate::model::design::{
    DesignField, DESIGN_FIELDS, ROAD_WHEELS_RANGE, SPROCKET_TEETH_RANGE, SUPPORT_ROLLERS_RANGE,
};
use crate::model::{evaluate as evaluate_model, suggest_name, Design, MetricInfo, Operating, METRICS};
use crate::opt::spec::problem_limits;
use crate::problem::Problem;
use crate::tol::{row_scale as tol_row_scale, FEASIBILITY_TOL as TOL};

/// Scaled violation below which a limit counts as kept, wherever trackopt judges a limit (the
/// solver, the reports, [`evaluate_columns`]' `feasible`): a value `v` keeps `max` when
/// `v <= max + FEASIBILITY_TOL * row_scale(max)`.
pub const FEASIBILITY_TOL: f64 = TOL;

/// The scale of a limit's row: `|limit|`, or 0.01 for a zero limit (see [`FEASIBILITY_TOL`]).
///
/// ```
/// assert_eq!(trackopt::row_scale(-250.0), 250.0);
/// assert_eq!(trackopt::row_scale(0.0), 0.01);
/// ```
pub fn row_scale(limit: f64) -> f64 {
    tol_row_scale(limit)
}

/// The most designs one [`evaluate_columns`] call takes (2,000,000): evaluate more in chunks.
pub const MAX_COLUMN_ROWS: usize = 2_000_000;

/// Rows per parallel task.
const BLOCK: usize = 1024;

/// A design field [`evaluate_columns`] takes as a column.
#[derive(Clone, Copy, Debug)]
pub struct ColumnField {
    /// The field's name, as in a problem file's `design`.
    pub name: &'static str,
    /// Whether it takes whole numbers only (`road_wheels`, `sprocket_teeth`, `support_rollers`).
    pub integer: bool,
    /// The model's accepted range, where it has one of its own (`tread_m` and
    /// `support_roller_diameter_m` are checked only when they matter).
    pub range: Option<(f64, f64)>,
    kind: Kind,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    /// A continuous field of [`DESIGN_FIELDS`]; the sprocket diameter also drops the teeth.
    Float(&'static DesignField),
    /// A whole-number field and its accepted range.
    Int((u32, u32), fn(&mut Design, u32)),
    SupportRollerDiameter,
    /// NaN means "not given".
    Tread,
}

/// Every design field [`evaluate_columns`] takes, in the order of a problem file's `design`.
pub fn column_fields() -> Vec<ColumnField> {
    let mut v: Vec<ColumnField> = DESIGN_FIELDS
        .iter()
        .map(|f| ColumnField {
            name: f.name,
            integer: false,
            range: Some((f.range.lo, f.range.hi)),
            kind: Kind::Float(f),
        })
        .collect();
    let int = |name, (lo, hi): (u32, u32), set| ColumnField {
        name,
        integer: true,
        range: Some((f64::from(lo), f64::from(hi))),
        kind: Kind::Int((lo, hi), set),
    };
    v.push(int("road_wheels", ROAD_WHEELS_RANGE, |d: &mut Design, x| d.road_wheels = x));
    v.push(int("sprocket_teeth", SPROCKET_TEETH_RANGE, |d: &mut Design, x| d.sprocket_teeth = Some(x)));
    v.push(int("support_rollers", SUPPORT_ROLLERS_RANGE, |d: &mut Design, x| d.support_rollers = x));
    v.push(ColumnField {
        name: "support_roller_diameter_m",
        integer: false,
        range: None,
        kind: Kind::SupportRollerDiameter,
    });
    v.push(ColumnField { name: "tread_m", integer: false, range: None, kind: Kind::Tread });
    v
}

/// The column field called `name`.
pub fn column_field(name: &str) -> Option<ColumnField> {
    column_fields().into_iter().find(|f| f.name == name)
}

/// The message for a name that is not a design field: "did you mean" when one is near, then
/// every valid name.
pub fn unknown_field_message(name: &str) -> String {
    let fields = column_fields();
    let hint =
        suggest_name(name, fields.iter().map(|f| f.name)).map_or(String::new(), |m| format!(" did you mean `{m}`?"));
    let valid: Vec<&str> = fields.iter().map(|f| f.name).collect();
    format!("unknown design field `{name}`;{hint} valid fields: {}", valid.join(", "))
}

impl ColumnField {
    /// Puts `v` into `d`; a whole-number field given a value that is not one is refused in the
    /// model's words.
    fn apply(&self, d: &mut Design, v: f64) -> std::result::Result<(), String> {
        match self.kind {
            Kind::Float(f) => {
                (f.set)(d, v);
                if f.name == "sprocket_pitch_diameter_m" {
                    d.sprocket_teeth = None;
                }
            }
            Kind::Int((lo, hi), set) => {
                if !(v.is_finite() && v.fract() == 0.0 && v >= 0.0 && v <= f64::from(u32::MAX)) {
                    return Err(tidy(&format!(
                        "design.{} = {v} is not a whole number in the allowed range [{lo}, {hi}]",
                        self.name
                    )));
                }
                set(d, v as u32);
            }
            Kind::SupportRollerDiameter => d.support_roller_diameter_m = v,
            Kind::Tread => d.tread_m = if v.is_nan() { None } else { Some(v) },
        }
        Ok(())
    }
}

/// The slip of every design of [`evaluate_columns`].
#[derive(Clone, Copy, Debug, Default)]
pub enum SlipColumn<'a> {
    /// The problem's `operating.slip`.
    #[default]
    Problem,
    /// One slip for every design, a fraction in (0, 1) (checked: refused as an error).
    One(f64),
    /// One slip per design (a slip outside (0, 1) refuses that design only).
    PerRow(&'a [f64]),
}

/// Options of [`evaluate_columns`].
#[derive(Clone, Debug, Default)]
pub struct ColumnOptions<'a> {
    /// The metrics to compute into columns, by name; `None`: every metric of [`METRICS`].
    pub metrics: Option<Vec<String>>,
    /// The slip.
    pub slip: SlipColumn<'a>,
    /// Also a column per limit of the problem's `constraints`: its margin.
    pub margins: bool,
}

/// One limit of the problem's `constraints`, judged on every row.
#[derive(Clone, Debug, Serialize)]
pub struct LimitColumn {
    /// The limited metric.
    pub metric: &'static str,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// The distance to the nearer limit, in the metric's unit, negative when broken (NaN for a
    /// refused design); empty unless [`ColumnOptions::margins`].
    pub margin: Vec<f64>,
}

/// The result of [`evaluate_columns`]: columns of `rows` values each.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnEvaluation {
    pub rows: usize,
    /// The metrics asked for, in the order asked, each with one value per design (NaN for a
    /// refused design).
    pub metrics: Vec<(&'static str, Vec<f64>)>,
    /// False where the model refuses the design.
    pub ok: Vec<bool>,
    /// Per design: 0 when accepted, else `k + 1` for the message `messages[k]` of the refusal
    /// (designs refused for the same reason share it).
    pub reason: Vec<u32>,
    /// The distinct messages of the refusals.
    pub messages: Vec<String>,
    /// True where the design is accepted and keeps every limit of the problem's `constraints`
    /// within the feasibility tolerance ([`FEASIBILITY_TOL`]), as `trackopt solve` judges it.
    pub feasible: Vec<bool>,
    /// The problem's limits.
    pub limits: Vec<LimitColumn>,
}

/// The metric called `name`, or an error naming it with "did you mean".
pub fn metric_by_name(name: &str) -> Result<&'static MetricInfo> {
    METRICS
        .iter()
        .find(|m| m.name == name)
        .ok_or_else(|| Error::Argument(format!("metrics: {}", crate::model::unknown_metric_message(name))))
}

/// `n` copies of `v`, allocated fallibly (an allocation that fails is an error, not an abort).
fn filled<T: Clone>(n: usize, v: T) -> Result<Vec<T>> {
    let mut out = Vec::new();
    out.try_reserve_exact(n).map_err(|_| {
        Error::Argument(format!("designs: cannot allocate the results of {n} designs; evaluate them in smaller chunks"))
    })?;
    out.resize(n, v);
    Ok(out)
}

/// The columns of one block of rows.
struct Block<'a> {
    metrics: Vec<&'a mut [f64]>,
    margins: Vec<&'a mut [f64]>,
    ok: &'a mut [bool],
    feasible: &'a mut [bool],
    /// The refused rows of the block (their position in it) and their messages.
    refused: Vec<(usize, String)>,
}

/// The arguments of [`evaluate_columns`], checked.
struct Checked<'a> {
    fields: Vec<(ColumnField, &'a [f64])>,
    rows: usize,
    slip: f64,
    slips: Option<&'a [f64]>,
    wanted: Vec<&'static MetricInfo>,
}

/// Checks the columns, the slip and the metrics of [`evaluate_columns`].
fn check_args<'a>(problem: &Problem, columns: &[(&str, &'a [f64])], opts: &ColumnOptions<'a>) -> Result<Checked<'a>> {
    let mut fields: Vec<(ColumnField, &[f64])> = Vec::with_capacity(columns.len());
    let mut rows: Option<usize> = None;
    for &(name, values) in columns {
        let field = column_field(name).ok_or_else(|| Error::Input {
            file: problem.file.clone(),
            field: format!("designs.{name}"),
            message: format!("designs: {}", unknown_field_message(name)),
        })?;
        if fields.iter().any(|(f, _)| f.name == name) {
            return Err(Error::Argument(format!("designs: `{name}` is given twice")));
        }
        match rows {
            Some(n) if n != values.len() => {
                return Err(Error::Argument(format!(
                    "designs.{name} has {} values, the other fields {n}: every field needs one value per design",
                    values.len()
                )))
            }
            _ => rows = Some(values.len()),
        }
        fields.push((field, values));
    }
    let given = |n: &str| fields.iter().any(|(f, _)| f.name == n);
    if given("sprocket_teeth") && given("sprocket_pitch_diameter_m") {
        return Err(Error::Argument(
            "designs: give `sprocket_teeth` or `sprocket_pitch_diameter_m`, not both".to_string(),
        ));
    }
    let (slip, slips) = match opts.slip {
        SlipColumn::Problem => (problem.operating.slip, None),
        SlipColumn::One(s) => {
            Operating { slip: s }.check().map_err(|e| Error::Argument(format!("slip: {e}")))?;
            (s, None)
        }
        SlipColumn::PerRow(s) => {
            if let Some(n) = rows.filter(|&n| n != s.len()) {
                return Err(Error::Argument(format!(
                    "slip has {} values and the designs {n}: give one slip, or one per design",
                    s.len()
                )));
            }
            (problem.operating.slip, Some(s))
        }
    };
    let n_rows = rows.or(slips.map(<[f64]>::len)).unwrap_or(1);
    if n_rows > MAX_COLUMN_ROWS {
        return Err(Error::Argument(format!(
            "designs: {n_rows} designs is more than the {MAX_COLUMN_ROWS} one call takes; evaluate them in chunks of at most {MAX_COLUMN_ROWS}"
        )));
    }
    let wanted: Vec<&'static MetricInfo> = match &opts.metrics {
        None => METRICS.iter().collect(),
        Some(names) => {
            let mut v: Vec<&'static MetricInfo> = Vec::with_capacity(names.len());
            for name in names {
                let m = metric_by_name(name)?;
                if !v.iter().any(|x| x.name == m.name) {
                    v.push(m);
                }
            }
            v
        }
    };
    Ok(Checked { fields, rows: n_rows, slip, slips, wanted })
}

/// Evaluates designs given as columns: design `i` is `base` with value `i` of every column in its
/// field, on the problem's terrain with its model variant, at the slip of `opts.slip`. Only the
/// metrics of `opts.metrics` are kept; `feasible` judges the problem's `constraints` on every row.
///
/// A design the model refuses is not an error: it has `ok` false, its message in `reason`, and
/// NaN in every metric. Errors (naming the argument: `designs.FIELD`, `metrics`, `slip`): an unknown
/// field or metric (with "did you mean"), columns of different lengths, both sprocket fields, a
/// single slip outside (0, 1), more than [`MAX_COLUMN_ROWS`] rows.
pub fn evaluate_columns(
    problem: &Problem,
    base: &Design,
    columns: &[(&str, &[f64])],
    opts: &ColumnOptions<'_>,
) -> Result<ColumnEvaluation> {
    let Checked { fields, rows: n, slip, slips, wanted } = check_args(problem, columns, opts)?;
    let limits = problem_limits(problem)?;
    let mut metric_cols: Vec<Vec<f64>> = wanted.iter().map(|_| filled(n, 0.0)).collect::<Result<_>>()?;
    let mut margin_cols: Vec<Vec<f64>> =
        if opts.margins { limits.iter().map(|_| filled(n, 0.0)).collect::<Result<_>>()? } else { Vec::new() };
    let mut ok = filled(n, false)?;
    let mut feasible = filled(n, false)?;
    let blocks = n.div_ceil(BLOCK);
    let mut by_block: Vec<Block<'_>> = Vec::with_capacity(blocks);
    {
        let mut metric_chunks: Vec<_> = metric_cols.iter_mut().map(|c| c.chunks_mut(BLOCK)).collect();
        let mut margin_chunks: Vec<_> = margin_cols.iter_mut().map(|c| c.chunks_mut(BLOCK)).collect();
        for (ok, feasible) in ok.chunks_mut(BLOCK).zip(feasible.chunks_mut(BLOCK)) {
            by_block.push(Block {
                metrics: metric_chunks.iter_mut().filter_map(Iterator::next).collect(),
                margins: margin_chunks.iter_mut().filter_map(Iterator::next).collect(),
                ok,
                feasible,
                refused: Vec::new(),
            });
        }
    }
    let (terrain, variant) = (problem.terrain, problem.variant);
    by_block.par_iter_mut().enumerate().for_each(|(b, block)| {
        for j in 0..block.ok.len() {
            let i = b * BLOCK + j;
            let mut d = *base;
            let applied = fields.iter().try_for_each(|(f, values)| f.apply(&mut d, values[i]));
            let slip = slips.map_or(slip, |s| s[i]);
            let result = applied.and_then(|()| {
                evaluate_model(&d, &terrain, &Operating { slip }, variant).map_err(|e| tidy(&e.to_string()))
            });
            match result {
                Ok(p) => {
                    for (col, m) in block.metrics.iter_mut().zip(&wanted) {
                        col[j] = (m.get)(&p);
                    }
                    let mut keeps = true;
                    for (k, c) in limits.iter().enumerate() {
                        let v = (c.metric.get)(&p);
                        keeps &= crate::tol::within_limits(v, c.lower, c.upper);
                        if let Some(col) = block.margins.get_mut(k) {
                            let below = c.upper.map_or(f64::INFINITY, |h| h - v);
                            let above = c.lower.map_or(f64::INFINITY, |l| v - l);
                            col[j] = below.min(above);
                        }
                    }
                    block.ok[j] = true;
                    block.feasible[j] = keeps;
                }
                Err(reason) => {
                    for col in block.metrics.iter_mut().chain(block.margins.iter_mut()) {
                        col[j] = f64::NAN;
                    }
                    block.refused.push((j, reason));
                }
            }
        }
    });
    // The refusals' messages, each distinct one once (moved, never copied).
    let mut reason = filled(n, 0u32)?;
    let mut index: std::collections::HashMap<String, u32> = std::collections::HashMap::new();
    for (b, block) in by_block.into_iter().enumerate() {
        for (j, r) in block.refused {
            let next = index.len() as u32 + 1;
            reason[b * BLOCK + j] = *index.entry(r).or_insert(next);
        }
    }
    let mut messages = vec![String::new(); index.len()];
    for (m, k) in index {
        messages[k as usize - 1] = m;
    }
    let mut margin_cols = margin_cols.into_iter();
    let limits = limits
        .iter()
        .map(|c| LimitColumn {
            metric: c.metric.name,
            lower: c.lower,
            upper: c.upper,
            margin: margin_cols.next().unwrap_or_default(),
        })
        .collect();
    Ok(ColumnEvaluation {
        rows: n,
        metrics: wanted.iter().map(|m| m.name).zip(metric_cols).collect(),
        ok,
        reason,
        messages,
        feasible,
        limits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buildable() -> Problem {
        Problem::from_path(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/sepang-buildable.json"))
            .expect("problem")
    }

    #[test]
    fn only_the_metrics_asked_for_and_the_limits_judged() {
        let p = buildable();
        let widths = [0.2, 0.3, 0.4];
        let wheels = [5.0, 4.5, 6.0];
        let opts = ColumnOptions {
            metrics: Some(vec!["max_sinkage_m".into(), "tractive_efficiency".into()]),
            margins: true,
            ..Default::default()
        };
        let r = evaluate_columns(&p, &p.design, &[("track_width_m", &widths), ("road_wheels", &wheels)], &opts)
            .expect("evaluates");
        assert_eq!(r.metrics.iter().map(|m| m.0).collect::<Vec<_>>(), ["max_sinkage_m", "tractive_efficiency"]);
        assert_eq!(r.ok, [true, false, true]);
        assert_eq!(r.reason[1], 1);
        assert!(r.messages[0].contains("road_wheels = 4.5 is not a whole number"), "{}", r.messages[0]);
        assert!(!r.limits.is_empty());
        for (i, &ok) in r.ok.iter().enumerate() {
            let all_kept =
                r.limits.iter().all(|l| l.margin[i] >= -1e-7 * row_scale(l.upper.or(l.lower).unwrap_or(0.0)));
            assert_eq!(r.feasible[i], ok && all_kept, "row {i}");
        }
    }

    #[test]
    fn refusals_name_the_argument() {
        let p = buildable();
        let x = [0.3];
        let e = evaluate_columns(&p, &p.design, &[("track_widht_m", &x)], &ColumnOptions::default()).unwrap_err();
        assert!(e.message().contains("did you mean `track_width_m`?"), "{}", e.message());
        let opts = ColumnOptions { metrics: Some(vec!["tractive_eficiency".into()]), ..Default::default() };
        let e = evaluate_columns(&p, &p.design, &[], &opts).unwrap_err();
        assert!(e.message().contains("did you mean `tractive_efficiency`?"), "{}", e.message());
        let opts = ColumnOptions { slip: SlipColumn::One(1.5), ..Default::default() };
        let e = evaluate_columns(&p, &p.design, &[], &opts).unwrap_err();
        assert!(e.message().starts_with("slip: "), "{}", e.message());
    }
}
