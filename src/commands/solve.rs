//! `trackopt solve`: the constrained optimum, reported like the paper's Table 6.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{to_json, Format};
use crate::error::{Error, Result};
use crate::io::write_atomic;
use crate::model::{Design, Performance};
use crate::opt::given::Broken;
use crate::opt::given::{given, Given};
use crate::opt::solve::{solve, BranchReport, ConstraintReport, Solution, SolverStats, Status, VariableReport};
use crate::opt::spec::{OptSpec, Sense};
use crate::problem::{DesignSpec, Problem};
use crate::progress::Progress;
use crate::report::{design_tables, performance_tables};
use crate::sensitivity::{local_at_optimum, LocalRow};
use crate::table::{num, sig, Csv, Table};

/// Options of `solve`.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    pub format: Format,
    /// Folder for report.md, result.json and design.csv.
    pub out: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct ObjectiveOut {
    name: &'static str,
    sense: &'static str,
    value: f64,
    slip: f64,
}

#[derive(Serialize)]
struct GivenOut<'a> {
    design: DesignSpec,
    performance: Option<&'a Performance>,
    objective: Option<f64>,
    broken_limits: &'a [Broken],
    error: Option<String>,
}

/// A natural step for a shadow-price statement in a metric's unit: (step, label).
fn natural_step(unit: &str) -> (f64, &'static str) {
    match unit {
        "m" => (0.001, "1 mm"),
        "kPa" => (1.0, "1 kPa"),
        "kN" => (0.1, "0.1 kN"),
        "kW" => (1.0, "1 kW"),
        "m²" => (0.01, "0.01 m²"),
        _ => (0.01, "0.01"),
    }
}

#[derive(Serialize)]
struct SensitivityOut<'a> {
    /// The metrics differentiated: the objective first, then each constrained metric.
    metrics: Vec<&'static str>,
    local: &'a [LocalRow],
}

#[derive(Serialize)]
struct SolveOut<'a> {
    name: &'a str,
    status: Status,
    status_reason: &'a str,
    objective: ObjectiveOut,
    /// Valid problem input as it is (one sprocket field): `--design result.json` reads it back.
    design: DesignSpec,
    performance: &'a Performance,
    constraints: &'a [ConstraintReport],
    variables: &'a [VariableReport],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    conflicts: Vec<Conflict>,
    integer_branches: &'a [BranchReport],
    given_design: GivenOut<'a>,
    sensitivity: SensitivityOut<'a>,
    solver: &'a SolverStats,
}

#[derive(Serialize)]
struct Conflict {
    name: String,
    violation: f64,
}

/// What `solve` produced: the printed output, [`Error::Infeasible`] when no design keeps every
/// limit (the output then reports the least-violation design), and the solution with its problem
/// (for figures).
pub struct SolveRun {
    pub output: String,
    pub infeasible: Option<Error>,
    pub spec: OptSpec,
    pub solution: Solution,
}

/// Runs `solve`, reporting each integer branch searched to `progress`.
pub fn run(problem: Problem, opts: &SolveOptions, progress: &dyn Progress) -> Result<SolveRun> {
    let spec = OptSpec::from_problem(problem)?;
    if opts.format == Format::Csv {
        return Err(Error::Argument("solve has no CSV output on stdout; use --out DIR for design.csv".into()));
    }
    progress.begin("integer branches", Some(spec.branches().len() as u64));
    let started = Instant::now();
    let sol = solve(&spec, &|| progress.step());
    progress.finish();
    let sol = sol.map_err(Error::Runtime)?;
    let wall = started.elapsed();
    let g = given(&spec);
    let sens = local_at_optimum(&spec, &sol);
    let json = json(&spec, &sol, &g, &sens);
    let report = text(&spec, &sol, &g, &sens, Some(wall));
    if let Some(dir) = &opts.out {
        // The folder first: problem.json's relative paths are worked out from where it is.
        std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
        write_outputs(dir, &report, &json, &sol, &problem_json(&spec.problem, &sol.design, dir))?;
    }
    let infeasible = (sol.status == Status::Infeasible).then(|| infeasible(&sol));
    let output = if opts.format == Format::Json { json } else { report };
    Ok(SolveRun { output, infeasible, spec, solution: sol })
}

/// The short diagnosis of an infeasible solve: the limits that conflict at the least-violation
/// design.
fn infeasible(sol: &Solution) -> Error {
    let names: Vec<&str> = sol.conflicts.iter().map(|(n, _)| n.as_str()).collect();
    Error::Infeasible(if names.is_empty() {
        "no design keeps every limit; the report shows the least-violation design".into()
    } else {
        format!(
            "no design keeps every limit (conflicting: {}); the report shows the least-violation design",
            names.join(", ")
        )
    })
}

/// Writes report.md, result.json, design.csv and problem.json into `dir`, each atomically.
pub fn write_outputs(dir: &Path, report: &str, json: &str, sol: &Solution, problem: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), source })?;
    write_atomic(&dir.join("report.md"), report)?;
    write_atomic(&dir.join("result.json"), json)?;
    write_atomic(&dir.join("design.csv"), &design_csv(&sol.design))?;
    write_atomic(&dir.join("problem.json"), problem)?;
    Ok(())
}

/// `problem.json` of `solve --out DIR`: the problem as its file gives it, with the optimum as its
/// `design`, and its relative paths (terrain file, data files) rewritten to resolve from `dir`.
pub fn problem_json(problem: &Problem, optimum: &Design, dir: &Path) -> String {
    let mut raw = problem.raw.clone();
    raw.design = DesignSpec::from_design(optimum);
    let rebase = |p: &mut String| {
        if !Path::new(p.as_str()).is_absolute() {
            *p = crate::io::relative_from(dir, &problem.relative_path(p)).to_string_lossy().into_owned();
        }
    };
    if let crate::problem::TerrainSpec::Fields(f) = &mut raw.terrain {
        if let Some(file) = &mut f.file {
            rebase(file);
        }
    }
    if let Some(v) = &mut raw.validation {
        rebase(&mut v.data);
    }
    if let Some(c) = &mut raw.calibrate {
        rebase(&mut c.data);
    }
    to_json(&raw)
}

/// The optimum design as `field,value` CSV.
pub fn design_csv(d: &Design) -> String {
    let mut csv = Csv::new(&["field", "value"]);
    for f in &crate::model::design::DESIGN_FIELDS {
        csv.row([f.name.to_string(), (f.get)(d).to_string()]);
    }
    csv.row(["road_wheels".to_string(), d.road_wheels.to_string()]);
    if let Some(z) = d.sprocket_teeth {
        csv.row(["sprocket_teeth".to_string(), z.to_string()]);
    }
    csv.finish()
}

fn sense_name(s: Sense) -> &'static str {
    match s {
        Sense::Maximize => "maximize",
        Sense::Minimize => "minimize",
    }
}

/// The JSON report (MODEL.md section 9). Deterministic: no wall time.
pub fn json(spec: &OptSpec, sol: &Solution, g: &Given, sens: &[LocalRow]) -> String {
    to_json(&SolveOut {
        name: &spec.problem.name,
        status: sol.status,
        status_reason: &sol.status_reason,
        objective: ObjectiveOut {
            name: spec.objective.metric.name,
            sense: sense_name(spec.objective.sense),
            value: sol.objective,
            slip: sol.slip,
        },
        design: DesignSpec::from_design(&sol.design),
        performance: &sol.performance,
        constraints: &sol.constraints,
        variables: &sol.variables,
        conflicts: sol.conflicts.iter().map(|(n, v)| Conflict { name: n.clone(), violation: *v }).collect(),
        integer_branches: &sol.branches,
        given_design: GivenOut {
            design: DesignSpec::from_design(&g.design),
            performance: g.performance.as_ref().ok(),
            objective: g.performance.as_ref().ok().map(|p| (spec.objective.metric.get)(p)),
            broken_limits: &g.broken,
            error: g.performance.as_ref().err().cloned(),
        },
        sensitivity: SensitivityOut { metrics: sens_metrics(spec), local: sens },
        solver: &sol.stats,
    })
}

fn sens_metrics(spec: &OptSpec) -> Vec<&'static str> {
    std::iter::once(spec.objective.metric.name).chain(spec.constraints.iter().map(|c| c.metric.name)).collect()
}

fn limit(x: Option<f64>) -> String {
    x.map_or("–".into(), num)
}

/// The text report: Table 6 layout with the optimum beside the given design.
pub fn text(spec: &OptSpec, sol: &Solution, g: &Given, sens: &[LocalRow], wall: Option<std::time::Duration>) -> String {
    let o = &spec.objective;
    let mut out = format!("# trackopt solve: {}\n\n", spec.problem.name);
    out.push_str(&format!(
        "**Status: {}** ({}). {} `{}` at slip {} = **{}** ({}).\n\n",
        match sol.status {
            Status::Optimal => "optimal",
            Status::Feasible => "feasible",
            Status::Infeasible => "INFEASIBLE",
        },
        sol.status_reason,
        if o.sense == Sense::Maximize { "Maximise" } else { "Minimise" },
        o.metric.name,
        num(sol.slip),
        sig(sol.objective, 6),
        o.metric.unit,
    ));
    if !sol.conflicts.is_empty() {
        out.push_str("Constraints that conflict (violated at the least-violation design):\n\n");
        for (n, v) in &sol.conflicts {
            out.push_str(&format!("- `{n}`: violated by {}\n", sig(*v, 4)));
        }
        out.push('\n');
    }
    let given_label = "given design (problem file)";
    out.push_str(
        "The right-hand column evaluates the problem file's own `design` (for the bundled problems, the paper's \
         Table 6) with the same model, terrain and slip; ✗ marks a limit it breaks.\n\n",
    );
    out.push_str("## Design (laid out like the paper's Table 6)\n\n");
    out.push_str(&design_tables(&[("optimum", &sol.design), (given_label, &g.design)]));
    out.push_str("## Performance at the optimum\n\n");
    match &g.performance {
        Ok(gp) => {
            let broken: Vec<&str> = g.broken.iter().map(|b| b.name.as_str()).collect();
            out.push_str(&performance_tables(&[("optimum", &sol.performance), (given_label, gp)], &|name, col| {
                if col == 1 && broken.contains(&name) {
                    " ✗".into()
                } else {
                    String::new()
                }
            }));
            if !g.broken.is_empty() {
                out.push_str("The given design breaks these limits:\n\n");
                for b in &g.broken {
                    out.push_str(&format!(
                        "- `{}` = {} (limits {} … {})\n",
                        b.name,
                        sig(b.value, 4),
                        limit(b.lower),
                        limit(b.upper)
                    ));
                }
                out.push('\n');
            }
        }
        Err(e) => {
            out.push_str(&performance_tables(&[("optimum", &sol.performance)], &|_, _| String::new()));
            out.push_str(&format!("The given design cannot be evaluated: {e}\n\n"));
        }
    }

    out.push_str("## Constraints\n\nShadow price: change of the optimal objective per unit increase of the binding limit, from clarabel's duals, beside the same number from re-solving with the limit moved.\n\n");
    let mut t = Table::new(&["metric", "value", "min", "max", "margin", "active", "shadow price", "re-solve check"]);
    for c in &sol.constraints {
        t.row([
            format!("`{}`", c.name),
            sig(c.value, 6),
            limit(c.lower),
            limit(c.upper),
            sig(c.margin, 3),
            if c.active { "yes".into() } else { "no".into() },
            if c.active { sig(c.multiplier, 6) } else { "0".into() },
            c.resolve_multiplier
                .map_or("–".into(), |v| format!("{} (±{})", sig(v, 6), sig(c.resolve_step.unwrap_or(0.0), 2))),
        ]);
    }
    out.push_str(&t.render());
    let priced: Vec<&ConstraintReport> = sol.constraints.iter().filter(|c| c.active).collect();
    if !priced.is_empty() {
        out.push_str("\nWhat relaxing a binding limit buys (shadow price × a natural step; re-solve in brackets):\n\n");
        for c in priced {
            let m = crate::model::metric(&c.name).expect("constraint metrics exist");
            let (step, label) = natural_step(m.unit);
            // Relaxing means raising an upper limit or lowering a lower one.
            let upper_binds =
                c.upper.is_some_and(|u| (c.value - u).abs() <= (c.value - c.lower.unwrap_or(f64::NEG_INFINITY)).abs());
            let dir = if upper_binds { 1.0 } else { -1.0 };
            out.push_str(&format!(
                "- {} {label} of `{}` changes `{}` by {}{}\n",
                if upper_binds { "Raising the upper limit by" } else { "Lowering the lower limit by" },
                c.name,
                o.metric.name,
                sig(dir * step * c.multiplier, 4),
                c.resolve_multiplier.map_or(String::new(), |r| format!(" ({})", sig(dir * step * r, 4))),
            ));
        }
    }
    out.push_str("\n## Continuous variables\n\n");
    let mut t = Table::new(&["variable", "optimum", "min", "max", "at bound", "bound shadow price"]);
    for v in &sol.variables {
        t.row([
            format!("`{}`", v.name),
            sig(v.value, 6),
            num(v.lower),
            num(v.upper),
            v.at_bound.unwrap_or("–").to_string(),
            if v.at_bound.is_some() { sig(v.multiplier, 4) } else { "0".into() },
        ]);
    }
    out.push_str(&t.render());
    out.push_str("\n## Integer branches\n\n");
    out.push_str(
        "Pruned: ruled out by a proof. Bounded: skipped because a relaxation with continuous teeth, solved by local \
         multistart, cannot beat the optimum (a heuristic; `solver.exhaustive: true` searches these). Starts: SQP \
         starts run in the branch, and how many reached its best point.\n\n",
    );
    let mut t =
        Table::new(&["road wheels", "sprocket teeth", "status", "objective", "starts at best", "evaluations", "note"]);
    for b in &sol.branches {
        t.row([
            b.road_wheels.to_string(),
            b.sprocket_teeth.map_or("–".into(), |z| z.to_string()),
            format!("{:?}", b.status).to_lowercase(),
            b.objective.map_or("–".into(), |v| sig(v, 6)),
            if b.starts > 0 { format!("{}/{}", b.starts_agreeing, b.starts) } else { "–".into() },
            b.evaluations.to_string(),
            b.reason.clone(),
        ]);
    }
    out.push_str(&t.render());
    out.push_str(&local_text(spec, sens));
    let s = &sol.stats;
    out.push_str(&format!(
        "\n## Solver\n\n- seed {}; {} of {} integer branches searched (particle swarm, Nelder–Mead, multistart SQP), {} pruned by proof, {} skipped by the heuristic relaxation bound ({} relaxations solved{})\n- SQP starts in the winning branch: {} of {} reached the optimum (within 1e-7 relative)\n- model evaluations {}, QP solves (clarabel) {}\n- SQP at the optimum: {}, {} iterations, KKT residual {}\n",
        s.seed,
        s.branches_searched,
        sol.branches.len(),
        s.branches_pruned,
        s.branches_bounded,
        s.relaxations,
        if s.exhaustive { "; solver.exhaustive" } else { "" },
        s.starts_at_optimum,
        s.starts,
        s.evaluations,
        s.qp_solves,
        s.sqp_status,
        s.sqp_iterations,
        s.kkt_residual.map_or("–".into(), |k| format!("{k:.2e}")),
    ));
    if let Some(w) = wall {
        out.push_str(&format!("- wall time {:.1} ms\n", 1e3 * w.as_secs_f64()));
    }
    out
}

/// The local-sensitivity section of the report.
fn local_text(spec: &OptSpec, sens: &[LocalRow]) -> String {
    let names = sens_metrics(spec);
    let mut out = format!(
        "\n## Local sensitivity at the optimum\n\nCentral differences (one-sided at a bound, marked) with a step of 1e-5 × the variable's box width \
         (terrain: × its value), checked against a 10× step; integers held. Derivative of the objective `{}`, and the \
         elasticity (x/f)·∂f/∂x of the objective and of each constrained metric.\n\n",
        names[0]
    );
    let mut header = vec!["parameter".to_string(), "value".into(), "difference".into(), format!("∂{}/∂x", names[0])];
    header.extend(names.iter().map(|n| format!("elasticity of `{n}`")));
    let mut t = Table::new(&header);
    let opt = |x: Option<f64>| x.map_or("–".into(), |v| sig(v, 3));
    for r in sens {
        let mut row = vec![
            format!("`{}` ({})", r.parameter, r.kind),
            sig(r.value, 4),
            r.difference.to_string(),
            opt(r.derivative[0]),
        ];
        row.extend(r.elasticity.iter().map(|e| opt(*e)));
        t.row(row);
    }
    out.push_str(&t.render());
    let worst = sens.iter().map(|r| r.step_disagreement).filter(|d| d.is_finite()).fold(0.0, f64::max);
    out.push_str(&format!("\nWorst relative disagreement between the two step sizes: {}.\n", sig(worst, 2)));
    out
}
