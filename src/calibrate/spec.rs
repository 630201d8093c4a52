//! The `calibrate` section of a problem file, the fitted parameters and the measured data, all
//! checked up front. Errors name the path in the problem file (`calibrate.fit.cohesion_kpa.max`)
//! or the row and column of the data file.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::data::DataTable;
use crate::error::{Error, Result};
use crate::model::design::DesignField;
use crate::model::{
    Design, Performance, Range, SlipFree, Terrain, TerrainField, Traction, Variant, VARIANT_PARAMETERS,
};
pub use crate::problem::schema::{CalibrateSpec, ColumnSpec, FitBounds, TradeoffSpec};
use crate::problem::Problem;

/// Default number of starting points of the multi-start fit (the problem's own values first,
/// then a scrambled Sobol sequence over the box).
pub const DEFAULT_STARTS: usize = 12;
/// Largest accepted number of starts.
pub const MAX_STARTS: usize = 1000;

/// Largest number of trade-off weights.
pub const MAX_TRADEOFF: usize = 50;

/// A measured quantity the model predicts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    DrawbarPullKn,
    TractiveEfficiency,
    MaxSinkageM,
}

/// Every quantity, in report order.
pub const QUANTITIES: [Quantity; 3] = [Quantity::DrawbarPullKn, Quantity::TractiveEfficiency, Quantity::MaxSinkageM];

impl Quantity {
    /// The column name (and the metric name of the model).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::DrawbarPullKn => "drawbar_pull_kn",
            Quantity::TractiveEfficiency => "tractive_efficiency",
            Quantity::MaxSinkageM => "max_sinkage_m",
        }
    }
    /// Words for reports.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::DrawbarPullKn => "drawbar pull",
            Quantity::TractiveEfficiency => "tractive efficiency",
            Quantity::MaxSinkageM => "max sinkage",
        }
    }
    /// Unit the reports use.
    pub fn report_unit(self) -> &'static str {
        match self {
            Quantity::DrawbarPullKn => "kN",
            Quantity::TractiveEfficiency => "points",
            Quantity::MaxSinkageM => "mm",
        }
    }
    /// Factor from the model's unit (kN, fraction, m) to the report unit (kN, points, mm).
    pub fn report_scale(self) -> f64 {
        match self {
            Quantity::DrawbarPullKn => 1.0,
            Quantity::TractiveEfficiency => 100.0,
            Quantity::MaxSinkageM => 1000.0,
        }
    }
    /// The model's prediction.
    pub fn get(self, p: &Performance) -> f64 {
        match self {
            Quantity::DrawbarPullKn => p.drawbar_pull_kn,
            Quantity::TractiveEfficiency => p.tractive_efficiency,
            Quantity::MaxSinkageM => p.max_sinkage_m,
        }
    }
    /// The same value from the slip-free part of the model and its traction terms at one slip
    /// ([`SlipFree::traction`], what the residuals of a calibration need).
    pub fn of(self, m: &SlipFree, t: &Traction) -> f64 {
        match self {
            Quantity::DrawbarPullKn => t.drawbar_pull_kn,
            Quantity::TractiveEfficiency => t.tractive_efficiency,
            Quantity::MaxSinkageM => m.max_sinkage_m(),
        }
    }
    /// Accepted measured values (model units).
    fn range(self) -> (Range, &'static str) {
        match self {
            Quantity::DrawbarPullKn => (Range::closed(-1.0e4, 1.0e4), "kN"),
            Quantity::TractiveEfficiency => {
                (Range::closed(0.0, 1.0), "a fraction (percentages need \"scale\": 0.01 in `columns`)")
            }
            Quantity::MaxSinkageM => (Range::closed(0.0, 10.0), "m"),
        }
    }
    fn by_name(name: &str) -> Option<Quantity> {
        QUANTITIES.into_iter().find(|q| q.name() == name)
    }
}

/// Design fields a calibration may fit (field reports often leave them out).
pub const FITTABLE_DESIGN_FIELDS: [&str; 4] =
    ["grouser_height_m", "transmission_efficiency", "idler_diameter_m", "sprocket_pitch_diameter_m"];

/// Where a fitted parameter lives.
#[derive(Clone, Copy)]
pub enum Target {
    /// A numeric terrain field.
    Terrain(TerrainField),
    Design(&'static DesignField),
    /// Index into [`VARIANT_PARAMETERS`]: a parameter of the model variant (`model.…`), fittable
    /// when the problem's variant uses it.
    Model(usize),
}

/// One fitted parameter with its box.
#[derive(Clone)]
pub struct Parameter {
    pub name: &'static str,
    pub target: Target,
    pub min: f64,
    pub max: f64,
    /// The problem file's value (the start of the first fit).
    pub start: f64,
}

impl Parameter {
    pub fn kind(&self) -> &'static str {
        match self.target {
            Target::Terrain(_) => "terrain",
            Target::Design(_) => "design",
            Target::Model(_) => "model",
        }
    }
    /// Writes `value` into the design, the terrain or the model variant.
    pub fn apply(&self, value: f64, design: &mut Design, terrain: &mut Terrain, variant: &mut Variant) {
        match self.target {
            Target::Terrain(f) => *terrain.get_mut(f) = value,
            Target::Design(f) => (f.set)(design, value),
            Target::Model(k) => *variant.parameter_mut(k) = value,
        }
    }
}

/// All names that can be fitted, for error messages.
pub fn fittable_names() -> Vec<&'static str> {
    TerrainField::ALL
        .map(TerrainField::name)
        .into_iter()
        .chain(FITTABLE_DESIGN_FIELDS)
        .chain(VARIANT_PARAMETERS.map(|p| p.0))
        .collect()
}

/// The measurements, one entry per CSV row.
#[derive(Clone, Debug, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Observation {
    /// Line of the CSV file.
    pub line: usize,
    pub slip: f64,
    /// Row weight (1 when the file has no `weight` column).
    pub weight: f64,
    /// Measured value per quantity (order of [`QUANTITIES`]), model units.
    pub measured: [Option<f64>; 3],
    /// A reference prediction per quantity (e.g. the paper's), model units.
    pub reference: [Option<f64>; 3],
}

/// A checked calibration set-up.
pub struct Setup {
    pub spec: CalibrateSpec,
    pub data_path: PathBuf,
    pub parameters: Vec<Parameter>,
    /// Weight per quantity (order of [`QUANTITIES`]).
    pub weights: [f64; 3],
    pub observations: Vec<Observation>,
    /// Quantities with at least one measurement.
    pub measured: Vec<Quantity>,
    /// CSV columns the tool did not read (only with a `columns` mapping).
    pub unused_columns: Vec<String>,
    pub starts: usize,
    /// The swept quantity and its weights.
    pub tradeoff: Option<(Quantity, Vec<f64>)>,
    /// The run's stop request ([`crate::control`]): a stopped run's residuals are not evaluated.
    pub stop: crate::control::Stop,
}

fn input(problem: &Problem, field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::input(&problem.file, field, message)
}

/// Parses and checks the `calibrate` section of a problem and reads its data.
pub fn setup(problem: &Problem) -> Result<Setup> {
    // The section's shape was checked when the problem file was parsed (with line and column).
    let spec: CalibrateSpec = problem.raw.calibrate.clone().ok_or_else(|| {
        input(
            problem,
            "calibrate",
            "missing: `calibrate` needs {\"calibrate\": {\"data\": \"file.csv\", \"fit\": {NAME: {\"min\": …, \"max\": …}}}}",
        )
    })?;
    let parameters = parameters(problem, &spec)?;
    let mut weights = [1.0; 3];
    for (name, &w) in &spec.weights {
        let q = Quantity::by_name(name).ok_or_else(|| {
            input(
                problem,
                format!("calibrate.weights.{name}"),
                format!("unknown quantity `{name}`; valid names: {}", QUANTITIES.map(Quantity::name).join(", ")),
            )
        })?;
        if !(w.is_finite() && w > 0.0) {
            return Err(input(problem, format!("calibrate.weights.{name}"), format!("{w} must be a positive number")));
        }
        weights[q as usize] = w;
    }
    let starts = spec.starts.unwrap_or(DEFAULT_STARTS);
    if !(1..=MAX_STARTS).contains(&starts) {
        return Err(input(
            problem,
            "calibrate.starts",
            format!("{starts} is outside the allowed range [1, {MAX_STARTS}]"),
        ));
    }
    let data_path = problem.relative_path(&spec.data);
    let (observations, unused_columns) = read_observations(problem, &spec, &data_path)?;
    let measured: Vec<Quantity> =
        QUANTITIES.into_iter().filter(|&q| observations.iter().any(|o| o.measured[q as usize].is_some())).collect();
    if observations.len() > super::MAX_ROWS {
        return Err(Error::Data {
            file: data_path.clone(),
            row: None,
            column: None,
            message: format!(
                "{} data rows is more than calibrate's limit of {} rows (each model evaluation of the fit covers \
                 every row); thin or split the data",
                observations.len(),
                super::MAX_ROWS
            ),
        });
    }
    if observations.len() <= parameters.len() {
        return Err(input(
            problem,
            "calibrate.fit",
            format!(
                "{} fitted parameters need at least {} data rows (each leave-one-out fit needs as many rows as \
                 parameters); {} has {}",
                parameters.len(),
                parameters.len() + 1,
                spec.data,
                observations.len()
            ),
        ));
    }
    let tradeoff = match &spec.tradeoff {
        None => None,
        Some(t) => {
            let q = Quantity::by_name(&t.quantity).filter(|q| measured.contains(q)).ok_or_else(|| {
                input(
                    problem,
                    "calibrate.tradeoff.quantity",
                    format!(
                        "`{}` is not a measured quantity of {}; measured: {}",
                        t.quantity,
                        spec.data,
                        measured.iter().map(|q| q.name()).collect::<Vec<_>>().join(", ")
                    ),
                )
            })?;
            if t.weights.is_empty() || t.weights.len() > MAX_TRADEOFF {
                return Err(input(
                    problem,
                    "calibrate.tradeoff.weights",
                    format!("give 1 to {MAX_TRADEOFF} weights, not {}", t.weights.len()),
                ));
            }
            if let Some((k, w)) = t.weights.iter().enumerate().find(|(_, w)| !(w.is_finite() && **w > 0.0)) {
                return Err(input(
                    problem,
                    format!("calibrate.tradeoff.weights[{k}]"),
                    format!("{w} must be positive"),
                ));
            }
            Some((q, t.weights.clone()))
        }
    };
    Ok(Setup {
        spec,
        data_path,
        parameters,
        weights,
        observations,
        measured,
        unused_columns,
        starts,
        tradeoff,
        stop: crate::control::Stop::default(),
    })
}

fn parameters(problem: &Problem, spec: &CalibrateSpec) -> Result<Vec<Parameter>> {
    if spec.fit.is_empty() {
        return Err(input(problem, "calibrate.fit", "give at least one parameter to fit"));
    }
    let mut out = Vec::new();
    for (name, b) in &spec.fit {
        let field = format!("calibrate.fit.{name}");
        let (static_name, target, range, start) = if let Ok(f) = name.parse::<TerrainField>() {
            (f.name(), Target::Terrain(f), f.range(), problem.terrain.get(f))
        } else if let Some(f) = FITTABLE_DESIGN_FIELDS.iter().find(|f| *f == name).and_then(|f| Design::field(f)) {
            (f.name, Target::Design(f), f.range, (f.get)(&problem.design))
        } else if let Some(k) = Variant::parameter_index(name) {
            let (pname, _, range, switch) = VARIANT_PARAMETERS[k];
            if !problem.variant.uses(k) {
                return Err(input(
                    problem,
                    field,
                    format!("`{pname}` is a parameter of the model variant with {switch}; the problem's `model` is `{}`, which does not use it", problem.variant.name()),
                ));
            }
            (pname, Target::Model(k), range, problem.variant.parameter(k))
        } else {
            return Err(input(
                problem,
                field,
                format!("unknown parameter `{name}`; fittable names: {}", fittable_names().join(", ")),
            ));
        };
        for (which, v) in [("min", b.min), ("max", b.max)] {
            if !range.contains(v) {
                return Err(input(
                    problem,
                    format!("{field}.{which}"),
                    format!("{v} is outside the model's accepted range {range} for {static_name}"),
                ));
            }
        }
        if b.min >= b.max {
            return Err(input(problem, field, format!("min {} must be below max {}", b.min, b.max)));
        }
        if static_name == "sprocket_pitch_diameter_m" && problem.design.sprocket_teeth.is_some() {
            return Err(input(
                problem,
                field,
                "the design gives the sprocket by `sprocket_teeth`; give `sprocket_pitch_diameter_m` instead to fit it",
            ));
        }
        out.push(Parameter { name: static_name, target, min: b.min, max: b.max, start });
    }
    // Report order: terrain fields as in TerrainField::ALL, then the design fields, then the model's.
    let order = fittable_names();
    out.sort_by_key(|p| order.iter().position(|n| *n == p.name));
    Ok(out)
}

/// Canonical column names the reader knows.
fn canonical_columns() -> Vec<String> {
    let mut v = vec!["slip".to_string(), "weight".to_string()];
    v.extend(QUANTITIES.iter().map(|q| q.name().to_string()));
    v.extend(QUANTITIES.iter().map(|q| format!("reference_{}", q.name())));
    v
}

fn read_observations(problem: &Problem, spec: &CalibrateSpec, path: &Path) -> Result<(Vec<Observation>, Vec<String>)> {
    let canonical = canonical_columns();
    for (name, c) in &spec.columns {
        if !canonical.contains(name) {
            return Err(input(
                problem,
                format!("calibrate.columns.{name}"),
                format!("unknown column name `{name}`; valid names: {}", canonical.join(", ")),
            ));
        }
        if !(c.scale.is_finite() && c.scale != 0.0) {
            return Err(input(
                problem,
                format!("calibrate.columns.{name}.scale"),
                format!("{} must be a finite non-zero number", c.scale),
            ));
        }
    }
    let table = DataTable::read(path)?;
    let data_err = |row: Option<usize>, column: Option<&str>, message: String| Error::Data {
        file: path.to_path_buf(),
        row,
        column: column.map(str::to_owned),
        message,
    };
    // Where each canonical column is read from, and with which factor.
    let source = |name: &str| -> (String, f64) {
        spec.columns.get(name).map_or((name.to_string(), 1.0), |c| (c.column.clone(), c.scale))
    };
    let read: Vec<String> = canonical.iter().map(|n| source(n).0).collect();
    let unused: Vec<String> = table.columns.iter().filter(|c| !read.contains(c)).cloned().collect();
    let column = |name: &str| -> Option<(usize, String, f64)> {
        let (col, scale) = source(name);
        table.column(&col).map(|k| (k, col, scale))
    };
    let Some((slip_k, slip_col, slip_scale)) = column("slip") else {
        return Err(data_err(
            None,
            Some(&source("slip").0),
            format!("missing column `{}`; columns are: {}", source("slip").0, table.columns.join(", ")),
        ));
    };
    if spec.columns.is_empty() {
        if let Some(c) = unused.first() {
            return Err(data_err(
                None,
                Some(c),
                format!(
                    "unknown column `{c}`; valid columns: {} (or map the file's own names with `calibrate.columns`)",
                    canonical.join(", ")
                ),
            ));
        }
    }
    for (name, c) in &spec.columns {
        if table.column(&c.column).is_none() {
            return Err(data_err(
                None,
                Some(&c.column),
                format!(
                    "missing column `{}` (named by calibrate.columns.{name}); columns are: {}",
                    c.column,
                    table.columns.join(", ")
                ),
            ));
        }
    }
    let quantity_cols: Vec<Option<(usize, String, f64)>> = QUANTITIES.iter().map(|q| column(q.name())).collect();
    let reference_cols: Vec<Option<(usize, String, f64)>> =
        QUANTITIES.iter().map(|q| column(&format!("reference_{}", q.name()))).collect();
    if quantity_cols.iter().all(Option::is_none) {
        return Err(data_err(
            None,
            None,
            format!(
                "no measured quantity: give at least one of the columns {}",
                QUANTITIES.map(Quantity::name).join(", ")
            ),
        ));
    }
    let weight_col = column("weight");
    if table.rows.is_empty() {
        return Err(data_err(None, None, "no data rows".into()));
    }
    let mut out = Vec::with_capacity(table.rows.len());
    for (row, &line) in table.rows.iter().zip(&table.lines) {
        let slip = row[slip_k]
            .map(|v| v * slip_scale)
            .ok_or_else(|| data_err(Some(line), Some(&slip_col), "empty cell: every row needs a slip".into()))?;
        if !(slip > 0.0 && slip < 1.0) {
            return Err(data_err(Some(line), Some(&slip_col), format!("slip {slip} is outside (0, 1)")));
        }
        let weight = match &weight_col {
            None => 1.0,
            Some((k, col, scale)) => {
                let w =
                    row[*k].map(|v| v * scale).ok_or_else(|| data_err(Some(line), Some(col), "empty weight".into()))?;
                if !(w.is_finite() && w > 0.0) {
                    return Err(data_err(Some(line), Some(col), format!("weight {w} must be positive and finite")));
                }
                w
            }
        };
        let mut measured = [None; 3];
        let mut reference = [None; 3];
        for (k, q) in QUANTITIES.iter().enumerate() {
            for (cols, dest) in [(&quantity_cols, &mut measured), (&reference_cols, &mut reference)] {
                if let Some((c, col, scale)) = &cols[k] {
                    if let Some(v) = row[*c] {
                        let v = v * scale;
                        let (range, what) = q.range();
                        if !range.contains(v) {
                            return Err(data_err(
                                Some(line),
                                Some(col),
                                format!("{v} is outside {range}: {} is {what}", q.name()),
                            ));
                        }
                        dest[k] = Some(v);
                    }
                }
            }
        }
        if measured.iter().all(Option::is_none) {
            return Err(data_err(Some(line), None, "no measured value in this row".into()));
        }
        out.push(Observation { line, slip, weight, measured, reference });
    }
    Ok((out, if spec.columns.is_empty() { Vec::new() } else { unused }))
}
