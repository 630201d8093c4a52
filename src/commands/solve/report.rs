//! The `solve` report as a [`Doc`]: the headline, the Table 6 layout (optimum beside the given
//! design), the constraints and the integer choice first; every intermediate quantity, the
//! reliability details, the branch table, the local sensitivity and the solver's statistics in
//! detail sections (`--full`, `report.md`, the HTML report).

use crate::api::{sensitivity_metrics, Reach, Solution};
use crate::model::{Bound, Metric};
use crate::opt::build::{mm_text, Build, BuildReliability, BUILD_TARGET};
use crate::opt::given::Given;
use crate::opt::round::{GridPoint, Rounded};
use crate::opt::solve::{BranchReport, BranchStatus, ConstraintReport, Optimum, Status, VariableReport};
use crate::opt::spec::{OptSpec, Quantity};
use crate::opt::warnings::{integers_at_bound, warnings, Warning};
use crate::report::{design_tables, performance_tables, Cell, Column, Doc, Figure, Item, Table};
use crate::sensitivity::LocalRow;
use crate::table::{limits_text, num, pct, sig};

/// The column header of the given design.
const GIVEN: &str = "given";

/// The report of a solve; `figures` get their own section after the integer choice (the HTML
/// report draws them, the Markdown links them).
pub fn doc(solution: &Solution, wall: Option<std::time::Duration>, figures: Vec<Figure>) -> Doc {
    let (spec, sol, g) = (solution.spec(), solution.optimum(), solution.given());
    let mut d = Doc::new(format!("trackopt solve: {}", spec.problem.name));
    if let Some(b) = solution.build() {
        d.paragraph(build_line(spec, b));
    }
    if let Some(p) = solution.place() {
        super::place::summary(&mut d, p);
    }
    headline(&mut d, solution);
    if let Some(p) = solution.place() {
        d.section("Place");
        super::place::doc(&mut d, spec, p);
    }
    d.section("Design (laid out like the paper's Table 6)");
    d.paragraph(
        "`given` is the problem file's own `design` (for the bundled problems, the paper's Table 6), evaluated with \
         the same model, terrain and slip.",
    );
    match solution.rounded() {
        Some(r) => design_tables(&mut d, &[(chosen(sol), &sol.design), ("rounded", &r.design), (GIVEN, &g.design)]),
        None => design_tables(&mut d, &[(chosen(sol), &sol.design), (GIVEN, &g.design)]),
    }
    constraints(&mut d, sol, g);
    d.section("Integer choice");
    d.paragraph(integer_paragraph(sol));
    if !figures.is_empty() {
        d.section("Figures");
        for f in figures {
            d.figure(f);
        }
        if spec.chance.is_some() && !crate::commands::plot::reliability_curve_is_cheap(spec) {
            d.paragraph(
                "The price-of-reliability curve is not drawn here: this chance constraint evaluates the full model on \
                 every draw, so ten verified solves take long; `trackopt plot reliability` draws it.",
            );
        }
    }
    d.details(format!("Performance at the {}", whose(sol)), |d| performance(d, sol, g));
    if let Some(r) = &sol.reliability {
        d.details("Reliability", |d| super::reliability::doc(d, spec, r));
    }
    d.details("Shadow prices in words", |d| relaxing(d, spec, sol));
    d.details("Continuous variables", |d| variables(d, sol));
    d.details("Integer branches", |d| branches(d, sol));
    d.details("Local sensitivity at the optimum", |d| local(d, spec, solution.local_sensitivity()));
    d.details("Solver", |d| solver(d, sol, !spec.variables.is_empty(), wall));
    d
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

fn whose(sol: &Optimum) -> &'static str {
    if sol.status == Status::Infeasible {
        "least-violation design"
    } else {
        "optimum"
    }
}

/// The metric's short symbol for the headline (its name when it has none).
fn symbol(q: Quantity) -> &'static str {
    let Quantity::Metric(m) = q else { return q.name() };
    match m.id {
        Metric::TractiveEfficiency => "η",
        Metric::DrawbarPullKn => "DP",
        Metric::DrawbarPullCoeff => "DP/W",
        Metric::EnginePowerKw => "P_e",
        Metric::FootprintM2 => "2BL",
        _ => m.name,
    }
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

/// A change of the objective in words and its unit: efficiency in points (hundredths), other
/// metrics in their unit.
fn objective_change(spec: &OptSpec, delta: f64) -> String {
    let m = spec.objective.quantity;
    if m.is(Metric::TractiveEfficiency) {
        format!("{} points", signed(100.0 * delta, 3))
    } else if m.unit() == "-" {
        signed(delta, 3)
    } else {
        format!("{} {}", signed(delta, 3), m.unit())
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

fn limit(x: Option<f64>) -> String {
    x.map_or("–".into(), num)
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

/// "**η 0.7944** (given design 0.7511, +4.33 points): maximise `tractive_efficiency` at slip 0.1".
fn objective_line(spec: &OptSpec, sol: &Optimum, g: &Given, strong: bool) -> String {
    let m = spec.objective.quantity;
    let here = format!("{} {}", symbol(m), with_unit(sol.objective, m.unit()));
    let here = if strong { format!("**{here}**") } else { here };
    let against = match &g.performance {
        Ok(gp) => {
            let gv = m.value(&g.design, gp);
            let rel = if gv != 0.0 && !m.is(Metric::TractiveEfficiency) {
                format!(", {} %", signed(100.0 * (sol.objective - gv) / gv.abs(), 3))
            } else {
                String::new()
            };
            format!(" (given design {}, {}{rel})", with_unit(gv, m.unit()), objective_change(spec, sol.objective - gv))
        }
        Err(_) => " (the given design cannot be evaluated)".into(),
    };
    format!("{here}{against}: {} `{}` at slip {}", spec.objective.sense.word(), m.name(), num(sol.slip))
}

/// The status in one line: the status, its reason word, and what it rests on or lacks.
pub fn status_line(sol: &Optimum) -> String {
    let reason = serde_json::to_value(sol.reason).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default();
    let c = &sol.certificate;
    let chance = c.chance.map_or(String::new(), |ch| {
        format!(
            "; chance constraint: {} % lower confidence bound {:.4} {} target {}",
            100.0 * ch.confidence,
            ch.lower_bound,
            if ch.meets_target { "≥" } else { "<" },
            ch.target
        )
    });
    match sol.status {
        Status::Optimal if sol.reason == crate::opt::solve::StatusReason::Enumeration => {
            format!("**Status: optimal** (`{reason}`: every integer branch evaluated){chance}.")
        }
        Status::Optimal => format!(
            "**Status: optimal** (`{reason}`: KKT met, {} of {} starts agree; all {} integer branches searched ({}) or pruned by a proof ({})){chance}.",
            c.starts_agreeing, c.starts, c.branches, c.branches_solved, c.branches_pruned_by_proof
        ),
        Status::HeuristicOptimal if sol.reason == crate::opt::solve::StatusReason::PlaceCoverOrder => {
            format!("**Status: heuristic optimal** (`{reason}`: {}).", sol.status_reason)
        }
        Status::HeuristicOptimal => format!(
            "**Status: heuristic optimal** (`{reason}`: KKT met, {} of {} starts agree, but {} of {} integer branches were skipped by a heuristic relaxation bound, not a proof; `solver.exhaustive: true` searches them){chance}.",
            c.starts_agreeing, c.starts, c.branches_bounded_heuristically, c.branches
        ),
        Status::Feasible => format!("**Status: feasible** (`{reason}`: {}){chance}.", sol.status_reason),
        Status::TimeLimit => format!("**Status: TIME LIMIT** (`{reason}`: {}).", sol.status_reason),
        _ => format!("**Status: INFEASIBLE** (`{reason}`: {}){chance}.", sol.status_reason),
    }
}

/// The "build this" line: the design to build in millimetres and whole parts, and its verified
/// reliability on the terrain distribution, with a pointer to a chance-constrained problem when
/// it is below [`BUILD_TARGET`].
pub fn build_line(spec: &OptSpec, b: &Build) -> String {
    let mm = |field: &str| b.lengths_mm.iter().find(|l| l.field == field).map_or(String::new(), |l| mm_text(l.mm));
    let teeth = b
        .sprocket_teeth
        .map_or(String::new(), |z| format!(", {z}-tooth sprocket (pitch Ø {} mm)", mm("sprocket_pitch_diameter_m")));
    let sprocket = if b.sprocket_teeth.is_some() {
        teeth
    } else {
        format!(", sprocket pitch Ø {} mm", mm("sprocket_pitch_diameter_m"))
    };
    let rollers = match b.support_rollers {
        0 => String::new(),
        n => format!(", {n} support rollers Ø {} mm", mm("support_roller_diameter_m")),
    };
    let source = if b.rounded {
        "rounded to the parts grid"
    } else {
        "the continuous optimum: no `step` or `solver.round` rounds it"
    };
    let mut line = format!(
        "**Build this** ({source}): track {} mm wide, {} mm contact length, {} mm grousers at {} mm pitch, idler Ø {} mm{sprocket}, \
         {} road wheels Ø {} mm (gap {} mm){rollers}; CG offset {} mm, height {} mm.",
        mm("track_width_m"),
        mm("contact_length_m"),
        mm("grouser_height_m"),
        mm("track_pitch_m"),
        mm("idler_diameter_m"),
        b.road_wheels,
        mm("road_wheel_diameter_m"),
        mm("road_wheel_gap_m"),
        mm("cg_offset_m"),
        mm("cg_height_m"),
    );
    if let Some(r) = &b.reliability {
        line.push_str(&format!(
            " It keeps every limit on **{} of the peat** (95 % interval {} – {}, {} fresh terrain draws of the problem's \
             distribution)",
            pct(r.share, 1),
            pct(r.low, 1),
            pct(r.high, 1),
            thousands(r.samples)
        ));
        if r.share < BUILD_TARGET {
            line.push_str(&format!(": {}; {}.", weak_limits(r), pointer(spec)));
        } else {
            line.push('.');
        }
    }
    line
}

/// The limits kept on less than [`BUILD_TARGET`] of the draws: "`max_sinkage_m` ≤ 0.1 m on only
/// 90.8 %".
fn weak_limits(r: &BuildReliability) -> String {
    let weak: Vec<String> = r
        .limits
        .iter()
        .filter(|l| l.share < BUILD_TARGET)
        .map(|l| format!("`{}` {} on only {}", l.metric, limit_with_unit_text(l), pct(l.share, 1)))
        .collect();
    if weak.is_empty() {
        "no single limit is kept on less than 95 %, but not all of them at once".to_string()
    } else {
        weak.join(", ")
    }
}

/// Where a design that keeps the limits on the peat comes from.
fn pointer(spec: &OptSpec) -> String {
    if spec.chance.is_some() {
        "raise the `reliability` section's target".to_string()
    } else if spec.problem.name == "sepang-buildable" {
        "`problems/sepang-robust.json` is this problem with a `reliability` section: a design that keeps every \
         limit on 95 % of the peat"
            .to_string()
    } else {
        "add a `reliability` section (as `problems/sepang-robust.json` does) for a design that keeps every limit \
         on a target share"
            .to_string()
    }
}

/// The headline item on the continuous optimum's reliability, when the design to build is the
/// rounded one and the optimum keeps the limits on less than [`BUILD_TARGET`] of the peat.
fn optimum_reliability_item(spec: &OptSpec, b: &Build) -> Option<Item> {
    let r = b.optimum_reliability.as_ref().filter(|r| r.share < BUILD_TARGET)?;
    Some(Item::new(format!(
        "the continuous optimum keeps every limit on only {} of the peat (measured on {} fresh draws): {}; {}",
        pct(r.share, 1),
        thousands(r.samples),
        weak_limits(r),
        pointer(spec)
    )))
}

/// A count with a comma between groups of three digits: 10,000.
fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn limit_with_unit_text(l: &crate::opt::build::LimitShare) -> String {
    crate::table::limits_text(l.lower, l.upper, l.unit)
}

/// The status line, what cannot be met (infeasible), and the headline list.
fn headline(d: &mut Doc, solution: &Solution) {
    let (spec, sol, g) = (solution.spec(), solution.optimum(), solution.given());
    d.paragraph(status_line(sol));
    let mut items = Vec::new();
    if sol.status == Status::Infeasible {
        d.paragraph("What cannot be met:");
        d.list(cannot_be_met(sol, solution.reachable()));
        // The duals at a point that breaks limits price nothing: no binding-limit list.
        items.push(Item::new(format!("at the least-violation design, {}", objective_line(spec, sol, g, false))));
    } else {
        items.push(Item::new(objective_line(spec, sol, g, true)));
    }
    if let Some(r) = &sol.reliability {
        items.push(Item::new(format!(
            "**verified reliability {:.2} %** of the peat ({} % Wilson interval [{:.2} %, {:.2} %]; target {:.1} %, fresh Monte Carlo of {} draws): {}",
            100.0 * r.achieved,
            100.0 * r.confidence,
            100.0 * r.achieved_interval.low,
            100.0 * r.achieved_interval.high,
            100.0 * r.target,
            r.verify_samples,
            if r.meets_target { "the lower bound meets the target" } else { "**the lower bound does not meet the target**" }
        )));
    }
    let v = spec.problem.variant;
    if !v.is_reading_only() {
        items.push(Item::new(format!("model variant `{}`: {}", v.name(), v.describe())));
    }
    if let Some(r) = solution.rounded() {
        items.push(Item::new(rounded_line(spec, r)));
    }
    if let Some(item) = solution.build().and_then(|b| optimum_reliability_item(spec, b)) {
        items.push(item);
    }
    if sol.status != Status::Infeasible {
        items.push(binding(spec, sol));
    }
    match &g.performance {
        Ok(gp) => {
            items.push(given_breaks(g));
            items.push(warnings_item("the given design", &warnings(spec, gp)));
        }
        Err(e) => items.push(Item::new(format!("the given design cannot be evaluated: {e}"))),
    }
    items.push(warnings_item(&format!("the {}", whose(sol)), &warnings(spec, &sol.performance)));
    d.list(items);
}

fn given_breaks(g: &Given) -> Item {
    if g.broken.is_empty() {
        return Item::new("the given design keeps every limit");
    }
    Item::new("the given design breaks:").with(g.broken.iter().map(|b| {
        let m = b.name.info();
        let bound = match (b.lower, b.upper) {
            (Some(lo), _) if b.value < lo => format!("below its min {}", num(lo)),
            (_, Some(hi)) => format!("above its max {}", num(hi)),
            _ => "outside its limits".into(),
        };
        Item::new(format!("`{}` = {}, {bound}", b.name, with_unit(b.value, m.unit)))
    }))
}

fn warnings_item(whose: &str, w: &[Warning]) -> Item {
    if w.is_empty() {
        Item::new(format!("no design warning for {whose}"))
    } else {
        Item::new(format!("warnings for {whose}:")).with(w.iter().map(|w| Item::new(w.message.clone())))
    }
}

/// The rounded design in one line: its objective, what rounding cost, and which grid point it is.
fn rounded_line(spec: &OptSpec, r: &Rounded) -> String {
    let m = spec.objective.quantity;
    let steps: Vec<String> =
        spec.variables.iter().filter_map(|v| v.step.map(|s| format!("`{}` {}", v.field.name, num(s)))).collect();
    let which = match r.grid_point {
        GridPoint::Nearest => "the nearest grid point keeps every limit".to_string(),
        GridPoint::BestNeighbour => {
            format!(
                "the nearest grid point breaks a limit; this is the best of {} neighbouring points",
                r.evaluated - 1
            )
        }
        _ => {
            let names: Vec<String> = r.broken.iter().map(|b| format!("`{}`", b.name)).collect();
            format!("no neighbouring grid point keeps every limit: the nearest breaks {}", names.join(", "))
        }
    };
    let verified = r.reliability.map_or(String::new(), |v| {
        format!(
            "; its own fresh Monte Carlo: reliability {:.2} % ({} % Wilson interval [{:.2} %, {:.2} %]), {}",
            100.0 * v.achieved,
            100.0 * v.confidence,
            100.0 * v.achieved_interval.low,
            100.0 * v.achieved_interval.high,
            if v.meets_target {
                "the lower bound meets the target"
            } else {
                "**the lower bound does not meet the target**"
            }
        )
    });
    format!(
        "rounded to the parts grid (steps, m: {}): {} {} ({} against the continuous optimum); {which}{verified}",
        steps.join(", "),
        symbol(m),
        with_unit(r.objective, m.unit()),
        // cost = sign × (rounded − continuous) with sign = ±1, so the change is sign × cost.
        objective_change(spec, spec.objective.sense.to_minimise() * r.cost),
    )
}

/// What an infeasible problem cannot meet: each limit the least-violation design breaks, by how
/// much, and the best value any design reaches under the other limits; then the other conflicts
/// (no lift-off, the chance constraint) with their violations.
fn cannot_be_met(sol: &Optimum, reachable: &[Reach]) -> Vec<Item> {
    let mut out = Vec::new();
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
        out.push(Item::new(format!(
            "`{}` {limit}: the least-violation design reaches {} (short by {}); {best}",
            r.name,
            with_unit(r.value, m.unit),
            with_unit(short, m.unit),
        )));
    }
    let named: Vec<&str> = reachable.iter().map(|r| r.name.name()).collect();
    for (n, v) in sol.conflicts.iter().filter(|(n, _)| !named.iter().any(|m| n.starts_with(&format!("{m} (")))) {
        out.push(Item::new(format!("conflicting limit `{n}`: violated by {}", sig(*v, 4))));
    }
    out
}

/// The integer choice in one paragraph: the branch, how the others were ruled out, and the
/// multistart evidence.
fn integer_paragraph(sol: &Optimum) -> String {
    let teeth = sol.design.sprocket_teeth.map_or(String::new(), |z| format!(" and {z} sprocket teeth"));
    let s = &sol.stats;
    let reached = if sol.status == Status::Infeasible { "its least-violation point" } else { "the optimum" };
    let bounded = if s.branches_bounded > 0 {
        format!(
            ", {} skipped because a relaxation with continuous teeth cannot beat the incumbent (a heuristic bound; \
             `solver.exhaustive: true` searches them)",
            s.branches_bounded
        )
    } else {
        String::new()
    };
    format!(
        "{} road wheels{teeth}. Of {} integer branches, {} were searched, {} ruled out by a proof{bounded}. In the \
         chosen branch {} of {} SQP starts reached {reached}.",
        sol.design.road_wheels,
        sol.branches.len(),
        s.branches_searched,
        s.branches_pruned,
        s.starts_at_optimum,
        s.starts,
    )
}

/// The binding limits and bounds, each with what relaxing it buys, in words.
fn binding(spec: &OptSpec, sol: &Optimum) -> Item {
    let priced: Vec<&ConstraintReport> = sol.constraints.iter().filter(|c| c.active).collect();
    let bounds: Vec<&VariableReport> = sol.variables.iter().filter(|v| v.at_bound.is_some()).collect();
    let integers = integers_at_bound(spec, &sol.design);
    if priced.is_empty() && bounds.is_empty() && integers.is_empty() {
        return Item::new("no limit or bound binds");
    }
    let mut children = Vec::new();
    let sym = symbol(spec.objective.quantity);
    for c in priced {
        let m = c.name.info();
        let (step, label) = natural_step(m.unit);
        let upper = upper_binds(c);
        let dir = if upper { 1.0 } else { -1.0 };
        let bound = if upper { c.upper } else { c.lower };
        let unit = if m.unit == "-" { String::new() } else { format!(" {}", m.unit) };
        children.push(Item::new(format!(
            "`{}` {} {}{unit}: {} it by {label} changes {sym} by {}",
            c.name,
            if upper { "≤" } else { "≥" },
            limit(bound),
            if upper { "raising" } else { "lowering" },
            objective_change(spec, dir * step * c.multiplier),
        )));
    }
    for v in bounds {
        let upper = v.at_bound == Some(Bound::Upper);
        let unit = if v.name.ends_with("_m") { "m" } else { "-" };
        let (step, label) = natural_step(unit);
        let dir = if upper { 1.0 } else { -1.0 };
        children.push(Item::new(format!(
            "`{}` at its {} bound {}{}: {} it by {label} changes {sym} by {}",
            v.name,
            v.at_bound.map_or("", Bound::name),
            num(if upper { v.upper } else { v.lower }),
            if unit == "m" { " m" } else { "" },
            if upper { "raising" } else { "lowering" },
            objective_change(spec, dir * step * v.multiplier),
        )));
    }
    for i in integers {
        children.push(Item::new(format!(
            "`{}` at its {} bound {} (an integer: no dual; the integer branches show its neighbours)",
            i.name, i.bound, i.value
        )));
    }
    Item::new("binding limits (what relaxing each buys, from the duals):").with(children)
}

/// Whether the upper limit (not the lower) is the one that binds.
fn upper_binds(c: &ConstraintReport) -> bool {
    c.upper.is_some_and(|u| (c.value - u).abs() <= (c.value - c.lower.unwrap_or(f64::NEG_INFINITY)).abs())
}

/// The performance tables, optimum beside the given design, broken limits of the given marked.
fn performance(d: &mut Doc, sol: &Optimum, g: &Given) {
    match &g.performance {
        Ok(gp) => {
            let broken: Vec<Metric> = g.broken.iter().map(|b| b.name).collect();
            performance_tables(d, &[(chosen(sol), &sol.performance), (GIVEN, gp)], &|m, col| {
                col == 1 && broken.contains(&m)
            });
        }
        Err(e) => {
            performance_tables(d, &[(chosen(sol), &sol.performance)], &|_, _| false);
            d.paragraph(format!("The given design cannot be evaluated: {e}"));
        }
    }
}

/// The constraints: value at the optimum and of the given design, limits, margin and shadow price.
fn constraints(d: &mut Doc, sol: &Optimum, g: &Given) {
    d.section("Constraints");
    d.paragraph(
        "Margin: distance to the nearer limit at the optimum. Shadow price: change of the optimal objective per unit \
         increase of a binding limit, from clarabel's duals; the re-solve check moves the limit and solves again.",
    );
    let given = g.performance.as_ref().ok();
    let mut t = Table::new(vec![
        Column::text("metric"),
        Column::number(chosen(sol)),
        Column::number(GIVEN),
        Column::number("limit"),
        Column::number("margin"),
        Column::number("shadow price"),
        Column::text("re-solve check").wide(),
    ]);
    for c in &sol.constraints {
        let m = c.name.info();
        let broken_given = g.broken.iter().any(|b| b.name == c.name);
        let broken_here = c.lower.is_some_and(|l| c.value < l - 1e-9 * l.abs().max(1.0))
            || c.upper.is_some_and(|u| c.value > u + 1e-9 * u.abs().max(1.0));
        let here = sig(c.value, 6);
        t.row([
            Cell::from(format!("`{}`", c.name)),
            if broken_here { Cell::broken(here) } else { here.into() },
            match given.map(|p| (m.get)(p)) {
                Some(v) if broken_given => Cell::broken(sig(v, 4)),
                Some(v) => sig(v, 4).into(),
                None => "–".into(),
            },
            limits_text(c.lower, c.upper, m.unit).into(),
            sig(c.margin, 3).into(),
            (if c.active { sig(c.multiplier, 6) } else { "0".into() }).into(),
            c.resolve_multiplier
                .map_or("–".into(), |v| format!("{} (±{})", sig(v, 6), sig(c.resolve_step.unwrap_or(0.0), 2)))
                .into(),
        ]);
    }
    d.table(t);
}

/// What relaxing each binding limit buys, from the duals and from the re-solves.
fn relaxing(d: &mut Doc, spec: &OptSpec, sol: &Optimum) {
    let priced: Vec<&ConstraintReport> = sol.constraints.iter().filter(|c| c.active).collect();
    if priced.is_empty() {
        d.paragraph("No limit binds: relaxing any of them buys nothing.");
        return;
    }
    d.paragraph("What relaxing a binding limit buys (shadow price × a natural step; re-solve in brackets):");
    d.list(priced.into_iter().map(|c| {
        let m = c.name.info();
        let (step, label) = natural_step(m.unit);
        // Relaxing means raising an upper limit or lowering a lower one.
        let upper = upper_binds(c);
        let dir = if upper { 1.0 } else { -1.0 };
        Item::new(format!(
            "{} {label} of `{}` changes `{}` by {}{}",
            if upper { "Raising the upper limit by" } else { "Lowering the lower limit by" },
            c.name,
            spec.objective.quantity.name(),
            sig(dir * step * c.multiplier, 4),
            c.resolve_multiplier.map_or(String::new(), |r| format!(" ({})", sig(dir * step * r, 4))),
        ))
    }));
}

/// The continuous variables at the optimum.
fn variables(d: &mut Doc, sol: &Optimum) {
    let mut t = Table::plain(&["variable", "optimum", "min", "max", "at bound", "bound shadow price"]);
    for v in &sol.variables {
        t.row([
            format!("`{}`", v.name),
            sig(v.value, 6),
            num(v.lower),
            num(v.upper),
            v.at_bound.map_or("–", Bound::name).to_string(),
            if v.at_bound.is_some() { sig(v.multiplier, 4) } else { "0".into() },
        ]);
    }
    if t.is_empty() {
        d.paragraph("No continuous variables.");
    } else {
        d.table(t);
    }
}

/// The searched integer branches as a table, and the skipped ones as one line per reason.
fn branches(d: &mut Doc, sol: &Optimum) {
    d.paragraph(
        "Pruned: ruled out by a proof. Bounded: skipped because a relaxation with continuous teeth, solved by local \
         multistart, cannot beat the optimum (a heuristic; `solver.exhaustive: true` searches these). Starts: SQP \
         starts run in the branch, and how many reached its best point.",
    );
    let mut t = Table::plain(&[
        "road wheels",
        "sprocket teeth",
        "status",
        "objective",
        "starts at best",
        "evaluations",
        "note",
    ]);
    // Skipped branches (pruned or bounded) grouped by their reason, in first-seen order.
    let mut skipped: Vec<(&str, Vec<&BranchReport>)> = Vec::new();
    for b in &sol.branches {
        if matches!(b.status, BranchStatus::Pruned | BranchStatus::Bounded) {
            match skipped.iter_mut().find(|(r, _)| *r == b.reason) {
                Some((_, v)) => v.push(b),
                None => skipped.push((&b.reason, vec![b])),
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
        d.table(t);
    }
    if !skipped.is_empty() {
        d.paragraph("Skipped without a search, one line per reason:");
        d.list(skipped.iter().map(|(reason, bs)| {
            let count = if bs.len() == 1 { "1 branch".to_string() } else { format!("{} branches", bs.len()) };
            Item::new(format!("{} ({count}): {reason}", integer_set(bs)))
        }));
    }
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
fn solver(d: &mut Doc, sol: &Optimum, continuous: bool, wall: Option<std::time::Duration>) {
    let s = &sol.stats;
    let mut items = vec![
        Item::new(format!(
            "seed {}; {} of {} integer branches searched (particle swarm, Nelder–Mead, multistart SQP), {} pruned by \
             proof, {} skipped by the heuristic relaxation bound ({} relaxations solved{})",
            s.seed,
            s.branches_searched,
            sol.branches.len(),
            s.branches_pruned,
            s.branches_bounded,
            s.relaxations,
            if s.exhaustive { "; solver.exhaustive" } else { "" },
        )),
        Item::new(format!(
            "SQP starts in the winning branch: {} of {} reached the optimum (within 1e-7 relative)",
            s.starts_at_optimum, s.starts
        )),
        Item::new(format!("model evaluations {}, QP solves (clarabel) {}", s.evaluations, s.qp_solves)),
        Item::new(format!(
            "SQP at the optimum: {}, {} iterations, KKT residual {}",
            match (&s.sqp_status, s.sqp_polished) {
                (None, false) if continuous => "no SQP end point was kept (the simplex point was better)".to_string(),
                (None, _) => "not run (no continuous variables)".to_string(),
                (Some(r), true) => r.word().to_string(),
                (Some(r), false) => format!("{}, but the simplex point was better (no KKT check there)", r.word()),
            },
            s.sqp_iterations,
            s.kkt_residual.map_or("–".into(), |k| format!("{k:.2e}")),
        )),
    ];
    if let Some(w) = wall {
        items.push(Item::new(format!("wall time {:.1} ms", 1e3 * w.as_secs_f64())));
    }
    d.list(items);
}

/// The local sensitivity at the optimum.
fn local(d: &mut Doc, spec: &OptSpec, sens: &[LocalRow]) {
    let names = sensitivity_metrics(spec);
    let Some(first) = names.first() else {
        d.paragraph(format!(
            "None: the objective `{}` is a design variable itself, and no metric is constrained.",
            spec.objective.quantity.name()
        ));
        return;
    };
    let what = match spec.objective.quantity {
        crate::opt::spec::Quantity::Metric(_) => format!(
            "Derivative of the objective `{first}`, and the elasticity (x/f)·∂f/∂x of the objective and of each \
             constrained metric."
        ),
        crate::opt::spec::Quantity::Field(f) => format!(
            "The objective `{}` is a design variable itself (its derivative is 1 along itself, 0 along the others): \
             derivative of the first constrained metric `{first}`, and the elasticity (x/f)·∂f/∂x of each \
             constrained metric.",
            f.name
        ),
    };
    d.paragraph(format!(
        "Central differences (one-sided at a bound, marked) with a step of 1e-5 × the variable's box width (terrain: \
         × its value), checked against a 10× step; integers held. {what}"
    ));
    let mut header = vec!["parameter".to_string(), "value".into(), "difference".into(), format!("∂{first}/∂x")];
    header.extend(names.iter().map(|n| format!("elasticity of `{n}`")));
    let mut t = Table::plain(&header);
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
    d.table(t);
    let worst = sens.iter().map(|r| r.step_disagreement).filter(|d| d.is_finite()).fold(0.0, f64::max);
    d.paragraph(format!("Worst relative disagreement between the two step sizes: {}.", sig(worst, 2)));
}
