//! The optimisation problem a problem file describes, checked up front: variables with bounds
//! inside the model's domain, constraints and an objective on named metrics, solver settings.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::model::design::{ROAD_WHEELS_RANGE, SPROCKET_TEETH_RANGE};
use crate::model::{Design, Metric};
use crate::problem::{BoundSpec, Problem};

use super::chance::Chance;
pub use super::formulation::*;

/// A checked optimisation problem: its [`Formulation`] (which it dereferences to) and the chance
/// constraint of a `reliability` section.
#[derive(Clone, Debug)]
pub struct OptSpec {
    pub formulation: Formulation,
    /// The chance constraint of a `reliability` section ([`super::reliability`]).
    pub chance: Option<Chance>,
}

impl std::ops::Deref for OptSpec {
    type Target = Formulation;
    fn deref(&self) -> &Formulation {
        &self.formulation
    }
}

impl std::ops::DerefMut for OptSpec {
    fn deref_mut(&mut self) -> &mut Formulation {
        &mut self.formulation
    }
}

impl OptSpec {
    /// The same problem with another chance constraint (`None`: the deterministic problem).
    pub fn with_chance(&self, chance: Option<Chance>) -> OptSpec {
        OptSpec { formulation: self.formulation.clone(), chance }
    }
}

fn bound_err(file: &Path, field: String, msg: String) -> Error {
    Error::input(file, field, msg)
}

/// Checks one `{min, max}` pair and returns (min, max).
pub(crate) fn check_bound(
    file: &Path,
    path: &str,
    b: &BoundSpec,
    need_both: bool,
) -> Result<(Option<f64>, Option<f64>)> {
    for (k, v) in [("min", b.min), ("max", b.max)] {
        if let Some(v) = v {
            if !v.is_finite() {
                return Err(bound_err(file, format!("{path}.{k}"), format!("{v} is not a finite number")));
            }
        }
    }
    match (b.min, b.max) {
        (None, None) => Err(bound_err(file, path.into(), "give `min`, `max` or both".into())),
        (Some(lo), Some(hi)) if lo > hi => Err(bound_err(file, path.into(), format!("min = {lo} is above max = {hi}"))),
        (lo, hi) if need_both && (lo.is_none() || hi.is_none()) => {
            Err(bound_err(file, path.into(), "a variable needs both `min` and `max`".into()))
        }
        pair => Ok(pair),
    }
}

fn int_bound(file: &Path, path: &str, b: &BoundSpec, range: (u32, u32)) -> Result<IntRange> {
    if let Some(s) = b.step {
        return Err(bound_err(
            file,
            format!("{path}.step"),
            format!("{path}.step = {s}: an integer variable takes whole values already; remove `step`"),
        ));
    }
    let (lo, hi) = check_bound(file, path, b, true)?;
    let (lo, hi) = (lo.unwrap_or_default(), hi.unwrap_or_default());
    for (k, v) in [("min", lo), ("max", hi)] {
        if v.fract() != 0.0 {
            return Err(bound_err(file, format!("{path}.{k}"), format!("{v} is not a whole number")));
        }
        if v < f64::from(range.0) || v > f64::from(range.1) {
            return Err(bound_err(
                file,
                format!("{path}.{k}"),
                format!("{path}.{k} = {v} is outside the allowed range [{}, {}]", range.0, range.1),
            ));
        }
    }
    Ok(IntRange { lower: lo as u32, upper: hi as u32 })
}

/// What the `variables` section makes of the problem's design.
struct Variables {
    variables: Vec<Variable>,
    base: Design,
    road_wheels: IntRange,
    sprocket_teeth: Option<IntRange>,
}

/// The design variables of `variables` (a range of equal ends fixes the field in the base
/// design), the integer ranges of road wheels and sprocket teeth, and the base design.
/// The finest grid step of a variable (`step`) or of `solver.round`: 10⁻⁶ (a micrometre). A
/// finer one orders nothing and loses the rounded design to floating-point noise.
pub const MIN_STEP: f64 = 1e-6;

/// The coarsest `solver.round`: 0.1 m (it applies to every continuous variable without a `step`).
pub const MAX_ROUND_M: f64 = 0.1;

/// A variable's own grid step, checked: in [[`MIN_STEP`], the width of the range it divides].
fn check_step(file: &Path, path: &str, step: f64, width: f64) -> Result<f64> {
    if !(step.is_finite() && (MIN_STEP..=width).contains(&step)) {
        return Err(bound_err(
            file,
            path.into(),
            format!(
                "{path} = {step} is outside the allowed range [{MIN_STEP:e}, {}] (the width of the range it divides)",
                crate::table::num(width)
            ),
        ));
    }
    Ok(step)
}

/// `solver.round`, checked once: in [[`MIN_STEP`], [`MAX_ROUND_M`]] metres.
fn check_round(file: &Path, round: Option<f64>) -> Result<Option<f64>> {
    match round {
        Some(r) if !(r.is_finite() && (MIN_STEP..=MAX_ROUND_M).contains(&r)) => Err(Error::input(
            file,
            "solver.round",
            format!(
                "solver.round = {r} is outside the allowed range [{MIN_STEP:e}, {MAX_ROUND_M}] m{}",
                if r >= 1.0 { crate::error::METRES_HINT } else { "" }
            ),
        )),
        r => Ok(r),
    }
}

fn design_variables(
    file: &Path,
    vars: &BTreeMap<String, BoundSpec>,
    design: Design,
    round: Option<f64>,
) -> Result<Variables> {
    let mut base = design;
    let mut variables = Vec::new();
    let mut road_wheels = IntRange { lower: base.road_wheels, upper: base.road_wheels };
    let mut sprocket_teeth = base.sprocket_teeth.map(|z| IntRange { lower: z, upper: z });
    let mut teeth_var = false;
    let mut drs_var = false;
    for (name, b) in vars {
        let path = format!("variables.{name}");
        match name.as_str() {
            "road_wheels" => road_wheels = int_bound(file, &path, b, ROAD_WHEELS_RANGE)?,
            "sprocket_teeth" => {
                sprocket_teeth = Some(int_bound(file, &path, b, SPROCKET_TEETH_RANGE)?);
                teeth_var = true;
            }
            _ => {
                let field = Design::field(name).ok_or_else(|| {
                    let mut valid: Vec<&str> = crate::model::design::DESIGN_FIELDS.iter().map(|f| f.name).collect();
                    valid.extend(["road_wheels", "sprocket_teeth"]);
                    Error::input(
                        file,
                        &path,
                        format!("`{name}` is not a design variable; valid names: {}", valid.join(", ")),
                    )
                })?;
                let (lo, hi) = check_bound(file, &path, b, true)?;
                let (lo, hi) = (lo.unwrap_or_default(), hi.unwrap_or_default());
                for (k, v) in [("min", lo), ("max", hi)] {
                    if !field.range.contains(v) {
                        return Err(Error::input(
                            file,
                            format!("{path}.{k}"),
                            format!(
                                "{path}.{k} = {v} is outside the allowed range {}{}",
                                field.range,
                                crate::error::metres_hint(name, v)
                            ),
                        ));
                    }
                }
                if name == "sprocket_pitch_diameter_m" {
                    drs_var = true;
                }
                if lo == hi {
                    (field.set)(&mut base, lo);
                } else {
                    let step = match (b.step, round) {
                        (Some(s), _) => Some(check_step(file, &format!("{path}.step"), s, hi - lo)?),
                        (None, Some(r)) if r > hi - lo => {
                            return Err(Error::input(
                                file,
                                format!("{path}.step"),
                                format!(
                                    "solver.round = {r} is wider than {path}'s range [{}, {}] ({} wide); give {path} \
                                     its own `step` in [{MIN_STEP:e}, {}]",
                                    crate::table::num(lo),
                                    crate::table::num(hi),
                                    crate::table::num(hi - lo),
                                    crate::table::num(hi - lo)
                                ),
                            ))
                        }
                        (None, Some(r)) => Some(r),
                        (None, None) => None,
                    };
                    variables.push(Variable { field, lower: lo, upper: hi, step });
                }
            }
        }
    }
    if teeth_var && drs_var {
        return Err(Error::input(
            file,
            "variables.sprocket_pitch_diameter_m",
            "with `sprocket_teeth` as a variable the pitch diameter follows from the teeth (D = T_p/sin(π/z)); \
             remove `sprocket_pitch_diameter_m`",
        ));
    }
    if drs_var {
        // The diameter is free: forget the teeth of the base design.
        base.sprocket_teeth = None;
        sprocket_teeth = None;
    }
    Ok(Variables { variables, base, road_wheels, sprocket_teeth })
}

/// The constraints of `constraints`, each a metric with a lower and/or upper limit.
fn constraints(file: &Path, cons: &BTreeMap<String, BoundSpec>, base: &Design) -> Result<Vec<Constraint>> {
    let mut constraints = Vec::new();
    for (name, b) in cons {
        let path = format!("constraints.{name}");
        if crate::problem::place_metric(name) {
            return Err(Error::input(
                file,
                &path,
                format!(
                    "`{name}` is a metric of a place: it needs a `place` section (the units the design must go on)"
                ),
            ));
        }
        let m = name.parse::<Metric>().map_err(|e| Error::input(file, &path, e.to_string()))?.info();
        if m.id == Metric::SteerabilityMargin && base.tread_m.is_none() {
            return Err(Error::input(file, &path, "needs design.tread_m (the track centre distance)"));
        }
        if let Some(s) = b.step {
            return Err(Error::input(
                file,
                format!("{path}.step"),
                format!("{path}.step = {s}: `step` is for continuous variables, not for limits; remove it"),
            ));
        }
        let (lower, upper) = check_bound(file, &path, b, false)?;
        for (k, v) in [("min", lower), ("max", upper)] {
            if let Some(v) = v {
                check_plausible(file, &format!("{path}.{k}"), m, v)?;
            }
        }
        constraints.push(Constraint { metric: m, lower, upper });
    }
    Ok(constraints)
}

/// The largest limit that is plausible for a metric in metres, from the model's own input
/// ranges: a sinkage up to the largest idler or sprocket (`idler_diameter_m` ≤ 5 m: deeper, the
/// track is buried under its own wheels), any other length up to the longest input length
/// (`contact_length_m` ≤ 10 m). A limit beyond it (in either sign) would limit nothing; it is
/// almost always millimetres given for metres.
pub fn plausible_limit_m(metric: Metric) -> f64 {
    let hi = |name: &str| Design::field(name).map_or(f64::INFINITY, |f| f.range.hi);
    if metric.info().name.contains("sinkage") {
        hi("idler_diameter_m")
    } else {
        hi("contact_length_m")
    }
}

/// Refuses a limit on a metric in metres beyond [`plausible_limit_m`], with the millimetres hint.
fn check_plausible(file: &Path, path: &str, m: &crate::model::MetricInfo, v: f64) -> Result<()> {
    if m.unit != "m" {
        return Ok(());
    }
    let most = plausible_limit_m(m.id);
    if v.abs() > most {
        return Err(Error::input(
            file,
            path,
            format!(
                "{path} = {v} m is implausible for {} (at most {most} m, from the model's input ranges){}",
                m.name,
                crate::error::METRES_HINT
            ),
        ));
    }
    Ok(())
}

/// The limits of a problem file's `constraints` (none without that section), checked as `solve`
/// checks them, for the commands that judge one design against them (`eval`, `sweep`) whether or
/// not the problem has an objective; with a `place`, its metrics left out. Every error names its
/// field.
pub fn problem_limits(problem: &Problem) -> Result<Vec<Constraint>> {
    // A place's metrics are judged on its units (`solve`, `map`), not on one design's terrain.
    let mut problem = problem.clone();
    strip_place_metrics(&mut problem);
    match &problem.raw.constraints {
        None => Ok(Vec::new()),
        Some(cons) => constraints(&problem.file, cons, &problem.design),
    }
}

/// With a `place` section, the place's metrics are not the optimiser's ([`crate::place`] holds
/// them): they leave `constraints`, and `{"maximize": "go_area_share"}` becomes the efficiency
/// that breaks its ties. Without one they stay, and are refused naming `place`.
fn strip_place_metrics(problem: &mut Problem) {
    if problem.raw.place.is_none() {
        return;
    }
    if let Some(c) = problem.raw.constraints.as_mut() {
        c.retain(|name, _| !crate::problem::place_metric(name));
    }
    if let Some(o) = problem.raw.objective.as_mut() {
        if o.maximize.as_deref().is_some_and(crate::problem::place_metric)
            || o.minimize.as_deref().is_some_and(crate::problem::place_metric)
        {
            o.maximize = Some("tractive_efficiency".into());
            o.minimize = None;
        }
    }
}

/// What an objective names: a metric, or a design field that is one of the variables (a
/// design field held fixed would be a constant).
fn objective_quantity(file: &Path, key: &str, name: &str, variables: &[Variable], base: &Design) -> Result<Quantity> {
    if let Some(f) = Design::field(name) {
        if !variables.iter().any(|v| v.field.name == name) {
            return Err(Error::input(
                file,
                key,
                format!(
                    "`{name}` is a design field but not a variable: give it a range under `variables` \
                     (an objective of a fixed design field is a constant)"
                ),
            ));
        }
        return Ok(Quantity::Field(f));
    }
    if crate::problem::place_metric(name) {
        return Err(Error::input(
            file,
            key,
            format!("`{name}` is a metric of a place: it needs a `place` section (the units the design must go on)"),
        ));
    }
    let m = name
        .parse::<Metric>()
        .map_err(|e| Error::input(file, key, format!("{e}; or a design field that is a variable (`weight_kn`)")))?
        .info();
    if m.id == Metric::SteerabilityMargin && base.tread_m.is_none() {
        return Err(Error::input(file, key, "needs design.tread_m (the track centre distance)"));
    }
    Ok(Quantity::Metric(m))
}

impl OptSpec {
    /// Builds the optimisation problem of a checked problem file. Every error names its field.
    pub fn from_problem(mut problem: Problem) -> Result<OptSpec> {
        strip_place_metrics(&mut problem);
        let file = problem.file.clone();
        let raw = &problem.raw;
        let vars = raw.variables.clone().unwrap_or_default();
        let cons = raw.constraints.clone().unwrap_or_default();
        let obj = raw.objective.clone().ok_or_else(|| {
            Error::input(&file, "objective", "missing: `solve` needs {\"maximize\": METRIC} or {\"minimize\": METRIC}")
        })?;

        let round = check_round(&file, raw.solver.as_ref().and_then(|s| s.round))?;
        let Variables { variables, base, road_wheels, sprocket_teeth } =
            design_variables(&file, &vars, problem.design, round)?;
        let constraints = constraints(&file, &cons, &base)?;

        let (name, sense) = match (&obj.maximize, &obj.minimize) {
            (Some(n), None) => (n, Sense::Maximize),
            (None, Some(n)) => (n, Sense::Minimize),
            _ => return Err(Error::input(&file, "objective", "give exactly one of `maximize` and `minimize`")),
        };
        let key = if sense == Sense::Maximize { "objective.maximize" } else { "objective.minimize" };
        let m = objective_quantity(&file, key, name, &variables, &base)?;
        let slip_ok = |s: f64| s.is_finite() && s > 0.0 && s < 1.0;
        let slip = match (obj.slip, obj.peak_over_slip) {
            (Some(_), Some(_)) => {
                return Err(Error::input(&file, "objective", "give `slip` or `peak_over_slip`, not both"));
            }
            (_, Some([lo, hi])) => {
                if !(slip_ok(lo) && slip_ok(hi) && lo < hi) {
                    return Err(Error::input(
                        &file,
                        "objective.peak_over_slip",
                        format!("[{lo}, {hi}] must be two slips in (0, 1), the first below the second"),
                    ));
                }
                if !m.is(Metric::TractiveEfficiency) || sense != Sense::Maximize {
                    return Err(Error::input(
                        &file,
                        "objective.peak_over_slip",
                        "only with {\"maximize\": \"tractive_efficiency\"}",
                    ));
                }
                SlipPoint::PeakOver(lo, hi)
            }
            (s, None) => {
                // Without its own slip the objective works at the problem's `operating.slip`
                // (itself 0.10 by default).
                let s = s.unwrap_or(problem.operating.slip);
                if !slip_ok(s) {
                    return Err(Error::input(
                        &file,
                        "objective.slip",
                        format!("objective.slip = {s} is outside the allowed range (0, 1)"),
                    ));
                }
                SlipPoint::Fixed(s)
            }
        };

        let d = Settings::default();
        let sv = raw.solver.clone().unwrap_or_default();
        let settings = Settings {
            seed: sv.seed.unwrap_or(d.seed),
            particles: sv.particles.unwrap_or(d.particles),
            swarm_iterations: sv.swarm_iterations.unwrap_or(d.swarm_iterations),
            simplex_iterations: sv.simplex_iterations.unwrap_or(d.simplex_iterations),
            sqp_iterations: sv.sqp_iterations.unwrap_or(d.sqp_iterations),
            kkt_tolerance: sv.kkt_tolerance.unwrap_or(d.kkt_tolerance),
            verify_shadow_prices: true,
            exhaustive: sv.exhaustive.unwrap_or(d.exhaustive),
            time_limit_s: sv.time_limit_s,
        };
        if let Some(t) = settings.time_limit_s {
            crate::control::time_limit(t, "solver.time_limit_s")
                .map_err(|m| Error::input(&file, "solver.time_limit_s", m))?;
        }
        let limits: [(&str, f64, f64, f64); 5] = [
            ("solver.particles", settings.particles as f64, 2.0, 10_000.0),
            ("solver.swarm_iterations", settings.swarm_iterations as f64, 0.0, 100_000.0),
            ("solver.simplex_iterations", settings.simplex_iterations as f64, 0.0, 100_000.0),
            ("solver.sqp_iterations", settings.sqp_iterations as f64, 0.0, 10_000.0),
            // No looser than the feasibility test the solver's points are judged by.
            ("solver.kkt_tolerance", settings.kkt_tolerance, 1e-14, crate::tol::FEASIBILITY_TOL),
        ];
        for (path, v, lo, hi) in limits {
            if !(v >= lo && v <= hi) {
                return Err(Error::input(
                    &file,
                    path,
                    format!("{path} = {v} is outside the allowed range [{lo}, {hi}]"),
                ));
            }
        }
        let formulation = Formulation {
            problem,
            variables,
            base,
            road_wheels,
            sprocket_teeth,
            constraints,
            objective: Objective { quantity: m, sense, slip },
            settings,
            stop: crate::control::Stop::default(),
        };
        let chance = super::chance::chance(&formulation)?;
        let spec = OptSpec { formulation, chance };
        // Each knob is bounded above; their product is bounded here.
        let work = spec.work();
        if work > MAX_SOLVER_WORK {
            let s = &spec.settings;
            let knob = spec.largest_work_knob();
            return Err(Error::input(
                &file,
                knob,
                format!(
                    "the solve would take about {work:.3e} model evaluations ({} integer branches × (solver.particles {} × \
                     solver.swarm_iterations {} + solver.simplex_iterations {} + (64 + 8 × {} variables + 3 × solver.sqp_iterations {}) \
                     × {} evaluations per SQP iteration)), more than the limit of {MAX_SOLVER_WORK:.0e}; {knob} is the largest \
                     share of it: lower it",
                    spec.branches().len(),
                    s.particles,
                    s.swarm_iterations,
                    s.simplex_iterations,
                    spec.variables.len(),
                    s.sqp_iterations,
                    spec.per_sqp_iteration()
                ),
            ));
        }
        Ok(spec)
    }
}

impl Formulation {
    /// The solve's work in model evaluations, as the budget counts it: per integer branch the
    /// swarm (particles × iterations), the simplex (one per iteration) and the SQP runs, each
    /// iteration a central-difference gradient (2v evaluations for v variables), the
    /// finite-difference Hessian of the Lagrangian (v(v + 3)/2) and the trial point with its
    /// second-order correction (2): the multistart's short probes (8 × 8 iterations), one restart
    /// per variable from the far side of the box (counted at 8 iterations: it starts next to a
    /// converged optimum), and up to 3 polished starts of sqp_iterations (`Starts::BRANCH` in
    /// `opt::solve`). The relaxations of the integer
    /// search and the cross-seeded starts are not counted: they cost less than the branches they
    /// skip.
    pub fn work(&self) -> f64 {
        let s = &self.settings;
        let v = self.variables.len() as f64;
        let per_iteration = self.per_sqp_iteration() as f64;
        let iterations = 64.0 + 8.0 * v + 3.0 * s.sqp_iterations as f64;
        let per_branch =
            s.particles as f64 * s.swarm_iterations as f64 + s.simplex_iterations as f64 + iterations * per_iteration;
        self.branches().len() as f64 * per_branch
    }

    /// The setting that most inflates [`Formulation::work`] against the defaults, for the message
    /// that refuses too large a solve: the number of integer branches (`variables.road_wheels`,
    /// or `variables.sprocket_teeth` when it has the wider range) when the defaults alone would
    /// exceed [`MAX_SOLVER_WORK`], else the solver knob whose setting adds the most evaluations
    /// above the default settings (for the swarm's term, particles × iterations, the factor that
    /// is further above its default).
    pub fn largest_work_knob(&self) -> &'static str {
        let d = Settings::default();
        let at_defaults = Formulation { settings: Settings { seed: self.settings.seed, ..d }, ..self.clone() };
        if at_defaults.work() > MAX_SOLVER_WORK {
            let teeth = self.sprocket_teeth.map_or(1, |r| r.upper - r.lower + 1);
            let wheels = self.road_wheels.upper - self.road_wheels.lower + 1;
            return if teeth > wheels { "variables.sprocket_teeth" } else { "variables.road_wheels" };
        }
        let s = &self.settings;
        let v = self.variables.len() as f64;
        let per_iteration = self.per_sqp_iteration() as f64;
        let sqp = |iters: usize| (64.0 + 8.0 * v + 3.0 * iters as f64) * per_iteration;
        let swarm = |p: usize, i: u64| p as f64 * i as f64;
        // Each term's evaluations beyond its value at the defaults.
        let candidates = [
            (
                if s.particles as f64 / d.particles as f64 >= s.swarm_iterations as f64 / d.swarm_iterations as f64 {
                    "solver.particles"
                } else {
                    "solver.swarm_iterations"
                },
                swarm(s.particles, s.swarm_iterations) - swarm(d.particles, d.swarm_iterations),
            ),
            ("solver.simplex_iterations", s.simplex_iterations as f64 - d.simplex_iterations as f64),
            ("solver.sqp_iterations", sqp(s.sqp_iterations) - sqp(d.sqp_iterations)),
        ];
        candidates.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map_or("solver.particles", |c| c.0)
    }

    /// Model evaluations of one SQP iteration (at most): gradient 2v, Hessian v(v + 3)/2, trial
    /// point and correction 2, for v continuous variables.
    pub fn per_sqp_iteration(&self) -> usize {
        let v = self.variables.len();
        2 * v + v * (v + 3) / 2 + 2
    }

    /// The integer branches (road wheels × sprocket teeth), in a fixed order.
    pub fn branches(&self) -> Vec<(u32, Option<u32>)> {
        let teeth: Vec<Option<u32>> = match self.sprocket_teeth {
            Some(r) => r.values().map(Some).collect(),
            None => vec![None],
        };
        self.road_wheels.values().flat_map(|n| teeth.iter().map(move |&z| (n, z))).collect()
    }
}
