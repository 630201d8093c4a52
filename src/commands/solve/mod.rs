//! `trackopt solve`: the constrained optimum, reported like the paper's Table 6.

use std::path::Path;

mod place;
mod reliability;
pub mod report;

use super::{to_json, Format};
use crate::api::Solution;
use crate::error::{Error, Result};
use crate::io::write_set;
use crate::model::Design;
use crate::problem::{DesignSpec, Problem};
use crate::progress::Progress;
use crate::report::{Doc, HtmlOptions, TextOptions};
use crate::table::Csv;

/// Options of `solve`.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// What overrides the problem's `solver` section (`--seed`).
    pub solve: crate::api::SolveOptions,
    pub format: Format,
    /// How the text report is written (`--full`, `--wide`).
    pub text: TextOptions,
    /// Folder for report.md, report.html, result.json, design.csv, problem.json and the figures.
    pub out: Option<std::path::PathBuf>,
}

/// What `solve` produced: the printed output, [`Error::Infeasible`] when no design keeps every
/// limit (the output then reports the least-violation design, or when no design in the box can
/// be evaluated at all, the heaviest weight one carries), and the solution (for figures; `None`
/// when no design could be evaluated).
pub struct SolveRun {
    pub output: String,
    pub infeasible: Option<Error>,
    pub solution: Option<Solution>,
}

/// Runs `solve`, reporting each integer branch searched to `progress`.
pub fn run(problem: &Problem, opts: &SolveOptions, progress: &dyn Progress) -> Result<SolveRun> {
    if opts.format == Format::Csv {
        return Err(Error::Argument("solve has no CSV output on stdout; use --out DIR for design.csv".into()));
    }
    let sol = match crate::api::solve(problem, &opts.solve, progress) {
        Err(Error::Infeasible(diagnosis)) => return no_design(problem, &opts.solve, opts.format, diagnosis),
        r => r?,
    };
    // The JSON document only when it is written or printed.
    let json = (opts.out.is_some() || opts.format == Format::Json).then(|| to_json(&sol));
    if let (Some(dir), Some(json)) = (&opts.out, &json) {
        write_outputs(dir, &sol, json)?;
    }
    let infeasible = sol.infeasibility();
    let output = match json {
        Some(json) if opts.format == Format::Json => json,
        _ => text(&sol, &opts.text),
    };
    Ok(SolveRun { output, infeasible, solution: Some(sol) })
}

/// The report of a problem in which no design in the variables' box can be evaluated (every
/// integer branch buried, lifted off or ruled out by a proof): the solver's diagnosis and the
/// heaviest weight a design in the box carries while keeping every limit
/// ([`crate::api::heaviest_carried`]), on standard output; the exit code is 3.
fn no_design(
    problem: &Problem,
    opts: &crate::api::SolveOptions,
    format: Format,
    diagnosis: String,
) -> Result<SolveRun> {
    let heaviest = crate::api::heaviest_carried(&opts.apply(problem.clone()))?;
    let weight = problem.design.weight_kn;
    let carried = match heaviest {
        Some(w) => format!(
            "the heaviest weight a design in the box carries while keeping every limit is {} kN (a solve at each \
             weight, bisected to {} %); at {} kN no design carries the load",
            crate::table::sig(w, 3),
            100.0 * crate::api::CARRY_TOLERANCE,
            crate::table::num(weight)
        ),
        None if problem.raw.variables.as_ref().is_some_and(|v| v.contains_key("weight_kn")) => {
            "`weight_kn` is a variable: no weight in its range has a design that keeps every limit".to_string()
        }
        None => format!(
            "not even the lightest weight ({} kN) has a design in the box that keeps every limit: the limits and \
             the box conflict at any weight",
            Design::field("weight_kn").map_or(0.01, |f| f.range.lo)
        ),
    };
    let output = match format {
        Format::Json => to_json(&serde_json::json!({
            "schema_version": crate::version::SCHEMA_VERSION,
            "name": problem.name,
            "status": "infeasible",
            "status_reason": diagnosis,
            "weight_kn": weight,
            "heaviest_weight_kn": heaviest,
        })),
        _ => {
            let mut d = Doc::new(format!("trackopt solve: {}", problem.name));
            d.paragraph(
                "**Status: INFEASIBLE** (no design in the variables' box can be evaluated or keeps the limits).",
            );
            d.paragraph("What cannot be met:");
            d.list(vec![crate::report::Item::new(format!(
                "`weight_kn` = {} kN: {carried}",
                crate::table::num(weight)
            ))]);
            d.paragraph("The solver's diagnosis:");
            d.code(&diagnosis);
            d.text(&TextOptions::every_section())
        }
    };
    Ok(SolveRun { output, infeasible: Some(Error::Infeasible(diagnosis)), solution: None })
}

/// The text report of a solution (its wall time included).
pub fn text(sol: &Solution, o: &TextOptions) -> String {
    report::doc(sol, Some(sol.wall_time()), Vec::new()).text(o)
}

/// The report document with its figures, each linked to the file it is written to beside the
/// report: the figures of [`super::plot::report_figures`].
pub fn doc_with_figures(sol: &Solution) -> Result<(Doc, Vec<(&'static str, crate::plot::Drawing)>)> {
    let mut figs = Vec::new();
    let mut files = Vec::new();
    for (file, drawing, caption) in super::plot::report_figures(sol)? {
        let mut f = drawing.figure(caption);
        f.file = Some(file.to_string());
        figs.push(f);
        files.push((file, drawing));
    }
    if let Some(svg) = sol.place().and_then(place::plantation) {
        figs.insert(
            0,
            crate::report::Figure {
                title: "The plantation: the place optimum's P(GO) per unit".into(),
                caption: "Each unit coloured by its verified P(GO), in map.html's classes: red below 0.5, orange \
                          from 0.5, yellow from 0.8, light blue from 0.9, blue from 0.95; map.html shows the \
                          deterministic optimum and the given design beside it."
                    .into(),
                svg,
                file: Some("plantation.svg".into()),
            },
        );
    }
    Ok((report::doc(sol, Some(sol.wall_time()), figs), files))
}

/// The files `solve --out DIR` writes, by name: report.md, report.html, result.json,
/// design.csv, problem.json and the report's figures. `json` is the solution's JSON.
pub fn outputs(dir: &Path, sol: &Solution, json: &str) -> Result<Vec<(&'static str, String)>> {
    // problem.json's relative paths are worked out from where the folder will be.
    let problem = problem_json(&sol.spec().problem, sol.design(), dir);
    let (doc, figures) = doc_with_figures(sol)?;
    let html = doc.html(&HtmlOptions {
        problem: Some(to_json(&rebased(&sol.spec().problem, dir))),
        result: Some(json.to_string()),
        rerun: Some("trackopt solve report.html".into()),
        provenance: [provenance(&sol.spec().problem), vec![format!("solver seed {}", sol.optimum().stats.seed)]]
            .concat(),
    });
    let mut files = vec![
        ("report.md", doc.markdown()),
        ("report.html", html),
        ("result.json", json.to_string()),
        // What to build: the rounded design when the problem sets a parts grid.
        ("design.csv", design_csv(sol.build().and_then(|b| b.design.as_ref()).unwrap_or(sol.design()))),
        ("problem.json", problem),
    ];
    files.extend(figures.into_iter().map(|(file, d)| (file, d.svg)));
    if let Some(p) = sol.place() {
        files.push(("map.html", place::map_page(&sol.spec().problem.name, p)));
        if let Some(svg) = place::plantation(p) {
            files.push(("plantation.svg", svg));
        }
    }
    Ok(files)
}

/// Writes [`outputs`] into `dir` as one set ([`write_set`]).
pub fn write_outputs(dir: &Path, sol: &Solution, json: &str) -> Result<()> {
    write_set(dir, &outputs(dir, sol, json)?)
}

/// `problem.json` of `solve --out DIR`: the problem as its file gives it, with the optimum as its
/// `design`, and its relative paths (terrain file, data files) rewritten to resolve from `dir`.
pub fn problem_json(problem: &Problem, optimum: &Design, dir: &Path) -> String {
    let mut raw = rebased(problem, dir);
    raw.design = DesignSpec::from(optimum);
    to_json(&raw)
}

/// The provenance a report's footer prints (after "trackopt VERSION"): the problem file's name (not
/// its folder, which differs between checkouts) and its problem's `name`, so that the page says
/// what made it the same way on every run.
pub fn provenance(problem: &Problem) -> Vec<String> {
    let file = problem
        .file
        .file_name()
        .map_or_else(|| problem.file.display().to_string(), |f| f.to_string_lossy().into_owned());
    vec![format!("problem file `{file}` (`{}`)", problem.name)]
}

/// The problem as its file gives it (after the command line's overrides), with its relative paths
/// (terrain file, data files, a place's units) rewritten to resolve from `dir`: what `problem.json` and a report's
/// embedded problem hold.
pub fn rebased(problem: &Problem, dir: &Path) -> crate::problem::ProblemFile {
    let mut raw = problem.raw.clone();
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
    if let Some(p) = &mut raw.place {
        rebase(&mut p.units);
    }
    raw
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
