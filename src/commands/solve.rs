//! `trackopt solve`: the constrained optimum, reported like the paper's Table 6.

use std::path::Path;

use super::{to_json, Format};
use crate::api::{sensitivity_metrics, Reach, Solution};
use crate::error::{Error, Result};
use crate::io::write_set;
use crate::model::{Design, Metric};
use crate::opt::given::Given;
use crate::opt::solve::{BranchReport, BranchStatus, ConstraintReport, Optimum, Status, VariableReport};
use crate::opt::spec::OptSpec;
use crate::opt::warnings::{warnings, Warning};
use crate::problem::{DesignSpec, Problem};
use crate::progress::Progress;
use crate::report::{design_tables, performance_tables};
use crate::sensitivity::LocalRow;
use crate::table::{num, sig, Csv, Table};

/// Options of `solve`.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// What overrides the problem's `solver` section (`--seed`).
    pub solve: crate::api::SolveOptions,
    pub format: Format,
    /// Folder for report.md, result.json, design.csv and problem.json.
    pub out: Option<std::path::PathBuf>,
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

/// What `solve` produced: the printed output, [`Error::Infeasible`] when no design keeps every
/// limit (the output then reports the least-violation design), and the solution (for figures).
pub struct SolveRun {
    pub output: String,
    pub infeasible: Option<Error>,
    pub solution: Solution,
}

/// Runs `solve`, reporting each integer branch searched to `progress`.
pub fn run(problem: &Problem, opts: &SolveOptions, progress: &dyn Progress) -> Result<SolveRun> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("solve has no CSV output on stdout; use --out DIR for design.csv".into()));
    }
    let sol = crate::api::solve(problem, &opts.solve, progress)?;
    let json = to_json(&sol);
    let report = text(&sol, Some(sol.wall_time()));
    if let Some(dir) = &opts.out {
        // problem.json's relative paths are worked out from where the folder will be.
        let problem = problem_json(&sol.spec().problem, sol.design(), dir);
        write_outputs(dir, &report, &json, sol.design(), &problem)?;
    }
    let infeasible = sol.infeasibility();
    let output = if opts.format == Format::Json { json } else { report };
    Ok(SolveRun { output, infeasible, solution: sol })
}

/// Writes report.md, result.json, design.csv and problem.json into `dir` as one set ([`write_set`]).
pub fn write_outputs(dir: &Path, report: &str, json: &str, optimum: &Design, problem: &str) -> Result<()> {
    write_set(
        dir,
        &[
            ("report.md", report.to_string()),
            ("result.json", json.to_string()),
            ("design.csv", design_csv(optimum)),
            ("problem.json", problem.to_string()),
        ],
    )
}

/// `problem.json` of `solve --out DIR`: the problem as its file gives it, with the optimum as its
/// `design`, and its relative paths (terrain file, data files) rewritten to resolve from `dir`.
pub fn problem_json(problem: &Problem, optimum: &Design, dir: &Path) -> String {
    let mut raw = problem.raw.clone();
    raw.design = DesignSpec::from(optimum);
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

fn limit(x: Option<f64>) -> String {
    x.map_or("–".into(), num)
}

/// The text report: the headline first (status, objective against the given design, binding
/// limits with their prices, what the given design breaks, warnings, the integer choice), then the
/// Table 6 layout with the optimum beside the given design, then the details.
pub fn text(solution: &Solution, wall: Option<std::time::Duration>) -> String {
    let (spec, sol, g, sens) = (solution.spec(), solution.optimum(), solution.given(), solution.local_sensitivity());
    let mut out = headline(spec, sol, g, solution.reachable());
    out.push_str("## Design (laid out like the paper's Table 6)\n\n");
    out.push_str(
        "`given` is the problem file's own `design` (for the bundled problems, the paper's Table 6), \
         evaluated with the same model, terrain and slip; ✗ marks a limit it breaks.\n\n",
    );
    out.push_str(&design_tables(&[(chosen(sol), &sol.design), (GIVEN, &g.design)]));
    out.push_str(&performance_text(sol, g));
    out.push_str(&constraints_text(spec, sol));
    if let Some(r) = &sol.reliability {
        out.push_str(&crate::opt::reliability::text(spec, r));
    }
    out.push_str(&variables_text(sol));
    out.push_str(&branches_text(sol));
    out.push_str(&local_text(spec, sens));
    out.push_str(&solver_text(sol, !spec.variables.is_empty(), wall));
    out
}

/// The column header of the reported design: the optimum, or for an infeasible problem the
/// least-violation design.
fn chosen(sol: &Optimum) -> &'static str {
    if sol.status == Status::Infeasible {
        "least violation"
    } else {
        "optimum"
    }
}

/// The column header of the given design.
const GIVEN: &str = "given";

/// The metric's short symbol for the headline.
fn symbol(name: &str) -> &str {
    match name {
        "tractive_efficiency" => "η",
        "drawbar_pull_kn" => "DP",
        "drawbar_pull_coeff" => "DP/W",
        "engine_power_kw" => "P_e",
        "footprint_m2" => "2BL",
        other => other,
    }
}

/// A change of the objective in words and its unit: efficiency in points (hundredths), other
/// metrics in their unit.
fn objective_change(spec: &OptSpec, delta: f64) -> String {
    let m = spec.objective.metric;
    if m.id == Metric::TractiveEfficiency {
        format!("{} points", signed(100.0 * delta, 3))
    } else if m.unit == "-" {
        signed(delta, 3)
    } else {
        format!("{} {}", signed(delta, 3), m.unit)
    }
}

fn signed(x: f64, figures: usize) -> String {
    let s = sig(x, figures);
    if x > 0.0 {
        format!("+{s}")
    } else {
        s
    }
}

/// A limit as the problem gives it, with its unit.
fn limit_with_unit(v: f64, unit: &str) -> String {
    if unit == "-" {
        num(v)
    } else {
        format!("{} {unit}", num(v))
    }
}

/// A metric value with its unit.
fn with_unit(v: f64, unit: &str) -> String {
    if unit == "-" {
        sig(v, 4)
    } else {
        format!("{} {unit}", sig(v, 4))
    }
}

/// "η 0.7944 (given design 0.7511, +4.33 points)".
fn objective_line(spec: &OptSpec, sol: &Optimum, g: &Given) -> String {
    let m = spec.objective.metric;
    let here = format!("{} {}", symbol(m.name), with_unit(sol.objective, m.unit));
    let against = match &g.performance {
        Ok(gp) => {
            let gv = (m.get)(gp);
            let rel = if gv != 0.0 {
                format!(", {} %", signed(100.0 * (sol.objective - gv) / gv.abs(), 3))
            } else {
                String::new()
            };
            let rel = if m.id == Metric::TractiveEfficiency { String::new() } else { rel };
            format!(" (given design {}, {}{rel})", with_unit(gv, m.unit), objective_change(spec, sol.objective - gv))
        }
        Err(_) => " (the given design cannot be evaluated)".into(),
    };
    let sense = spec.objective.sense.word();
    format!("- **{here}**{against}: {sense} `{}` at slip {}\n", m.name, num(sol.slip))
}

/// The first screen of the report.
fn headline(spec: &OptSpec, sol: &Optimum, g: &Given, reachable: &[Reach]) -> String {
    let mut out = format!("# trackopt solve: {}\n\n", spec.problem.name);
    // The reason is on the first screen when the status is not `optimal`; for `optimal` the
    // multistart evidence is on the integer-choice line.
    out.push_str(&match sol.status {
        Status::Optimal => "**Status: optimal.**\n\n".to_string(),
        Status::Feasible => format!("**Status: feasible** ({}).\n\n", sol.status_reason),
        Status::Infeasible => format!("**Status: INFEASIBLE** ({}).\n\n", sol.status_reason),
    });
    if sol.status == Status::Infeasible {
        out.push_str(&cannot_be_met(sol, reachable));
        // The duals at a point that breaks limits price nothing: no binding-limit list.
        let line = objective_line(spec, sol, g).replacen("**", "", 2);
        out.push_str(&format!("- at the least-violation design, {}", line.trim_start_matches("- ")));
        out.push_str(&format!("- integer choice: {}\n", integer_choice(sol)));
    } else {
        out.push_str(&objective_line(spec, sol, g));
        out.push_str(&format!("- integer choice: {}\n", integer_choice(sol)));
        out.push_str(&binding_text(spec, sol));
    }
    match &g.performance {
        Ok(gp) => {
            if g.broken.is_empty() {
                out.push_str("- the given design keeps every limit\n");
            } else {
                out.push_str("- the given design breaks:\n");
            }
            for b in &g.broken {
                let m = b.name.info();
                let bound = match (b.lower, b.upper) {
                    (Some(lo), _) if b.value < lo => format!("below its min {}", num(lo)),
                    (_, Some(hi)) => format!("above its max {}", num(hi)),
                    _ => "outside its limits".into(),
                };
                out.push_str(&format!("  - `{}` = {}, {bound}\n", b.name, with_unit(b.value, m.unit)));
            }
            warnings_text(&mut out, "the given design", &warnings(spec, gp));
        }
        Err(e) => out.push_str(&format!("- the given design cannot be evaluated: {e}\n")),
    }
    let whose = if sol.status == Status::Infeasible { "the least-violation design" } else { "the optimum" };
    warnings_text(&mut out, whose, &warnings(spec, &sol.performance));
    out.push('\n');
    out
}

fn warnings_text(out: &mut String, whose: &str, w: &[Warning]) {
    if w.is_empty() {
        out.push_str(&format!("- no design warning for {whose}\n"));
    } else {
        out.push_str(&format!("- warnings for {whose}:\n"));
        for w in w {
            out.push_str(&format!("  - {}\n", w.message));
        }
    }
}

/// What an infeasible problem cannot meet: each limit the least-violation design breaks, by how
/// much, and the best value any design reaches under the other limits; then the other conflicts
/// (no lift-off, the chance constraint) with their violations.
fn cannot_be_met(sol: &Optimum, reachable: &[Reach]) -> String {
    let mut out = String::from("What cannot be met:\n\n");
    for r in reachable {
        let m = r.name.info();
        let (limit, short) = match (r.lower, r.upper) {
            (Some(lo), _) if r.value < lo => (format!("≥ {}", limit_with_unit(lo, m.unit)), lo - r.value),
            (_, Some(hi)) => (format!("≤ {}", limit_with_unit(hi, m.unit)), r.value - hi),
            _ => ("within its limits".to_string(), 0.0),
        };
        let best = match r.best {
            Some(b) if r.met_alone => format!(
                "the best any design reaches under the other limits is {}: it can be met alone, not together with them",
                with_unit(b, m.unit)
            ),
            Some(b) => format!("the best any design reaches under the other limits is {}", with_unit(b, m.unit)),
            None => "no design keeps the other limits either".to_string(),
        };
        out.push_str(&format!(
            "- `{}` {limit}: the least-violation design reaches {} (short by {}); {best}\n",
            r.name,
            with_unit(r.value, m.unit),
            with_unit(short, m.unit),
        ));
    }
    let named: Vec<&str> = reachable.iter().map(|r| r.name.name()).collect();
    for (n, v) in sol.conflicts.iter().filter(|(n, _)| !named.iter().any(|m| n.starts_with(&format!("{m} (")))) {
        out.push_str(&format!("- conflicting limit `{n}`: violated by {}\n", sig(*v, 4)));
    }
    out.push('\n');
    out
}

/// "4 road wheels, 12 sprocket teeth (12 of 48 branches searched)".
fn integer_choice(sol: &Optimum) -> String {
    let teeth = sol.design.sprocket_teeth.map_or(String::new(), |z| format!(", {z} sprocket teeth"));
    let s = &sol.stats;
    let reached = if sol.status == Status::Infeasible { "its least-violation point" } else { "the optimum" };
    format!(
        "{} road wheels{teeth} ({} of {} branches searched; {} of {} SQP starts in it reached {reached})",
        sol.design.road_wheels,
        s.branches_searched,
        sol.branches.len(),
        s.starts_at_optimum,
        s.starts,
    )
}

/// The binding limits and bounds, each with what relaxing it buys, in words.
fn binding_text(spec: &OptSpec, sol: &Optimum) -> String {
    let mut out = String::new();
    let priced: Vec<&ConstraintReport> = sol.constraints.iter().filter(|c| c.active).collect();
    let bounds: Vec<&VariableReport> = sol.variables.iter().filter(|v| v.at_bound.is_some()).collect();
    if priced.is_empty() && bounds.is_empty() {
        return "- no limit or bound binds\n".into();
    }
    out.push_str("- binding limits (what relaxing each buys, from the duals):\n");
    for c in priced {
        let m = c.name.info();
        let (step, label) = natural_step(m.unit);
        let upper_binds = upper_binds(c);
        let dir = if upper_binds { 1.0 } else { -1.0 };
        let bound = if upper_binds { c.upper } else { c.lower };
        let unit = if m.unit == "-" { String::new() } else { format!(" {}", m.unit) };
        let limit = format!("{} {}{unit}", if upper_binds { "≤" } else { "≥" }, limit(bound));
        out.push_str(&format!(
            "  - `{}` {limit}: {} it by {label} changes {} by {}\n",
            c.name,
            if upper_binds { "raising" } else { "lowering" },
            symbol(spec.objective.metric.name),
            objective_change(spec, dir * step * c.multiplier),
        ));
    }
    for v in bounds {
        let upper = v.at_bound == Some("upper");
        let unit = if v.name.ends_with("_m") { "m" } else { "-" };
        let (step, label) = natural_step(unit);
        let dir = if upper { 1.0 } else { -1.0 };
        let at = num(if upper { v.upper } else { v.lower });
        out.push_str(&format!(
            "  - `{}` at its {} bound {at}{}: {} it by {label} changes {} by {}\n",
            v.name,
            v.at_bound.unwrap_or(""),
            if unit == "m" { " m" } else { "" },
            if upper { "raising" } else { "lowering" },
            symbol(spec.objective.metric.name),
            objective_change(spec, dir * step * v.multiplier),
        ));
    }
    out
}

/// Whether the upper limit (not the lower) is the one that binds.
fn upper_binds(c: &ConstraintReport) -> bool {
    c.upper.is_some_and(|u| (c.value - u).abs() <= (c.value - c.lower.unwrap_or(f64::NEG_INFINITY)).abs())
}

/// The performance tables, optimum beside the given design.
fn performance_text(sol: &Optimum, g: &Given) -> String {
    let mut out = format!(
        "## Performance at the {}\n\n",
        if sol.status == Status::Infeasible { "least-violation design" } else { "optimum" }
    );
    match &g.performance {
        Ok(gp) => {
            let broken: Vec<&str> = g.broken.iter().map(|b| b.name.name()).collect();
            out.push_str(&performance_tables(&[(chosen(sol), &sol.performance), (GIVEN, gp)], &|name, col| {
                if col == 1 && broken.contains(&name) {
                    " ✗".into()
                } else {
                    String::new()
                }
            }));
        }
        Err(e) => {
            out.push_str(&performance_tables(&[(chosen(sol), &sol.performance)], &|_, _| String::new()));
            out.push_str(&format!("The given design cannot be evaluated: {e}\n\n"));
        }
    }
    out
}

/// The constraints table and what relaxing each binding limit buys.
fn constraints_text(spec: &OptSpec, sol: &Optimum) -> String {
    let mut out = String::from(
        "## Constraints\n\nShadow price: change of the optimal objective per unit increase of the binding limit, \
         from clarabel's duals, beside the same number from re-solving with the limit moved.\n\n",
    );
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
            let m = c.name.info();
            let (step, label) = natural_step(m.unit);
            // Relaxing means raising an upper limit or lowering a lower one.
            let upper_binds = upper_binds(c);
            let dir = if upper_binds { 1.0 } else { -1.0 };
            out.push_str(&format!(
                "- {} {label} of `{}` changes `{}` by {}{}\n",
                if upper_binds { "Raising the upper limit by" } else { "Lowering the lower limit by" },
                c.name,
                spec.objective.metric.name,
                sig(dir * step * c.multiplier, 4),
                c.resolve_multiplier.map_or(String::new(), |r| format!(" ({})", sig(dir * step * r, 4))),
            ));
        }
    }
    out
}

/// The continuous variables at the optimum.
fn variables_text(sol: &Optimum) -> String {
    let mut out = String::from("\n## Continuous variables\n\n");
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
    out
}

/// The searched integer branches as a table, and the pruned ones as one line per reason.
fn branches_text(sol: &Optimum) -> String {
    let mut out = String::from("\n## Integer branches\n\n");
    out.push_str(
        "Pruned: ruled out by a proof. Bounded: skipped because a relaxation with continuous teeth, solved by local \
         multistart, cannot beat the optimum (a heuristic; `solver.exhaustive: true` searches these). Starts: SQP \
         starts run in the branch, and how many reached its best point.\n\n",
    );
    let mut t =
        Table::new(&["road wheels", "sprocket teeth", "status", "objective", "starts at best", "evaluations", "note"]);
    // Skipped branches (pruned or bounded) grouped by their reason, in first-seen order.
    let mut pruned: Vec<(&str, Vec<&BranchReport>)> = Vec::new();
    for b in &sol.branches {
        if matches!(b.status, BranchStatus::Pruned | BranchStatus::Bounded) {
            match pruned.iter_mut().find(|(r, _)| *r == b.reason) {
                Some((_, v)) => v.push(b),
                None => pruned.push((&b.reason, vec![b])),
            }
            continue;
        }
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
    if !t.is_empty() {
        out.push_str(&t.render());
    }
    if !pruned.is_empty() {
        out.push_str("\nSkipped without a search, one line per reason:\n\n");
        for (reason, bs) in &pruned {
            let count = if bs.len() == 1 { "1 branch".to_string() } else { format!("{} branches", bs.len()) };
            out.push_str(&format!("- {} ({count}): {reason}\n", integer_set(bs)));
        }
    }
    out
}

/// The (road wheels n, sprocket teeth z) pairs of some branches, compactly: "n 4–9 × z 9" when
/// they form a box, else the pairs.
fn integer_set(bs: &[&BranchReport]) -> String {
    let mut ns: Vec<u32> = bs.iter().map(|b| b.road_wheels).collect();
    let mut zs: Vec<Option<u32>> = bs.iter().map(|b| b.sprocket_teeth).collect();
    ns.sort_unstable();
    ns.dedup();
    zs.sort_unstable();
    zs.dedup();
    let run = |v: &[u32]| -> Option<String> {
        let contiguous = v.windows(2).all(|w| w[1] == w[0] + 1);
        contiguous.then(|| if v.len() == 1 { v[0].to_string() } else { format!("{}–{}", v[0], v[v.len() - 1]) })
    };
    let zs_known: Option<Vec<u32>> = zs.iter().copied().collect();
    if ns.len() * zs.len() == bs.len() {
        if let (Some(n), Some(z)) = (run(&ns), zs_known.as_deref().map_or(Some("–".to_string()), run)) {
            return format!("n {n} × z {z}");
        }
    }
    let pairs: Vec<String> = bs
        .iter()
        .map(|b| format!("({}, {})", b.road_wheels, b.sprocket_teeth.map_or("–".into(), |z| z.to_string())))
        .collect();
    format!("(n, z) {}", pairs.join(" "))
}

/// The solver statistics.
fn solver_text(sol: &Optimum, continuous: bool, wall: Option<std::time::Duration>) -> String {
    let s = &sol.stats;
    let mut out = format!(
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
        match (&s.sqp_status, s.sqp_polished) {
            (None, false) if continuous => "no SQP end point was kept (the simplex point was better)".to_string(),
            (None, _) => "not run (no continuous variables)".to_string(),
            (Some(r), true) => r.word().to_string(),
            (Some(r), false) => format!("{}, but the simplex point was better (no KKT check there)", r.word()),
        },
        s.sqp_iterations,
        s.kkt_residual.map_or("–".into(), |k| format!("{k:.2e}")),
    );
    if let Some(w) = wall {
        out.push_str(&format!("- wall time {:.1} ms\n", 1e3 * w.as_secs_f64()));
    }
    out
}

/// The local-sensitivity section of the report.
fn local_text(spec: &OptSpec, sens: &[LocalRow]) -> String {
    let names = sensitivity_metrics(spec);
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
