//! The `trackopt` command line: the commands and their flags, dispatched to [`crate::commands`].
//! Exit codes: 0 success, 1 runtime failure, 2 bad input, 3 infeasible problem.

use std::path::PathBuf;
use std::process::ExitCode;

use super::{
    DesignFlag, FormatFlag, FullFlag, KindArg, MapFormatFlag, ModelFlag, ProblemArg, QuietFlag, TableFormatFlag,
    TimeLimitFlag, WideFlag,
};
use crate::commands;
use crate::problem::Problem;
use crate::Error;
use clap::{CommandFactory, Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "trackopt",
    version,
    about = "Terramechanics model and running-gear optimiser for tracked vehicles on peat"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one design at one slip.
    Eval {
        #[command(flatten)]
        problem: ProblemArg,
        /// Slip, fraction in (0, 1); overrides `operating.slip` (and the slip a --design
        /// result.json brings).
        #[arg(long)]
        slip: Option<f64>,
        #[command(flatten)]
        design: DesignFlag,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Slip curves of drawbar pull, efficiency, resistance and power.
    Sweep {
        #[command(flatten)]
        problem: ProblemArg,
        /// First slip of the sweep, fraction in (0, 1).
        #[arg(long, default_value_t = 0.01)]
        from: f64,
        /// Last slip of the sweep, fraction in (0, 1).
        #[arg(long, default_value_t = 0.50)]
        to: f64,
        /// Slip step, fraction.
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        #[command(flatten)]
        design: DesignFlag,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: TableFormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Also draw the slip figure as DIR/slip.svg.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
    },
    /// The model against field measurements, with the statistics of the paper's Tables 4–5.
    Validate {
        #[command(flatten)]
        problem: ProblemArg,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: TableFormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Also draw the validation figure as DIR/validation.svg.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
    },
    /// Draw a figure: slip, design, idler, validation, tornado, tradeoff, reliability, coverage
    /// (SVG, or PNG with a `.png` --out name; `coverage` writes its front as JSON to a `.json`).
    Plot {
        /// The figure to draw.
        #[arg(value_enum)]
        kind: KindArg,
        #[command(flatten)]
        problem: ProblemArg,
        /// Output file: `.svg` (or no extension) for SVG, `.png` for PNG, and for `coverage`
        /// `.json` for the front as data; any other extension is refused (default: KIND.svg in
        /// the current folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// `slip`: overlay these CG offsets, m, comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        cg_offsets: Option<Vec<f64>>,
        /// `slip`, `design`: overlay these weights, kN, comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        weights: Option<Vec<f64>>,
        #[command(flatten)]
        design: DesignFlag,
        #[command(flatten)]
        model: ModelFlag,
        /// `reliability`, `coverage`: the wall-time limit in seconds (the figure is not drawn
        /// when it is reached: exit 124).
        #[command(flatten)]
        time_limit: TimeLimitFlag,
    },
    /// Draw the committed figure set (results/figures) from the bundled problems.
    Figures {
        /// The repository folder holding `problems/` and `data/` (default: the current folder when
        /// it is a trackopt checkout, else the copies built into trackopt).
        #[arg(long)]
        root: Option<PathBuf>,
        /// Output folder (default: ROOT/results/figures with --root, else results/figures).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The constrained optimum (argmin + clarabel), reported like the paper's Table 6.
    ///
    /// Status (exit code 0 unless infeasible; `status_reason` in the JSON says why, as a word):
    ///   optimal           - feasible, the SQP met its KKT tolerance, at least two independent SQP
    ///                       starts in the winning integer branch reached the same optimum (1e-7
    ///                       relative), and every other branch was searched or pruned by a proof;
    ///   heuristic_optimal - as optimal, but some integer branches were skipped by the heuristic
    ///                       relaxation bound (not a proof; `solver.exhaustive: true` searches them);
    ///   feasible          - keeps every limit, but some of that evidence is missing (the report
    ///                       says which: the SQP stopped early, or only one start reached the optimum);
    ///   time_limit        - `--time-limit` / `solver.time_limit_s` was reached: the best design found
    ///                       so far, and the branches not searched (a warning on stderr, exit 0);
    ///   infeasible        - no design found keeps every limit (or, under a chance constraint, the
    ///                       verified probability's lower confidence bound is below the target); the
    ///                       least-violation design and the conflicting limits are reported (exit 3).
    ///
    /// Ctrl-C stops the solve at its next check and writes nothing (exit 130); a second Ctrl-C
    /// exits at once.
    ///
    /// Integer branches a proof rules out are pruned; with sprocket teeth enumerated, the rest are
    /// searched best-first and a branch is skipped when a continuous-teeth relaxation (a
    /// heuristic bound, labelled in the branch table) cannot beat the incumbent. Set
    /// `solver.exhaustive: true` to search every branch the proofs leave.
    #[command(verbatim_doc_comment)]
    Solve {
        #[command(flatten)]
        problem: ProblemArg,
        /// Seed of the search; overrides `solver.seed`.
        #[arg(long)]
        seed: Option<u64>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        #[command(flatten)]
        full: FullFlag,
        /// Write report.md, report.html (self-contained, with the figures and the exact problem:
        /// `trackopt solve DIR/report.html` re-runs it), result.json, design.csv, problem.json
        /// (the problem with the optimum as its design) and the report's figures (design.svg,
        /// slip.svg, tornado.svg) into this folder.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write the trade-off front and the tornado at the optimum (SVG) into this folder.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        #[command(flatten)]
        quiet: QuietFlag,
        #[command(flatten)]
        time_limit: TimeLimitFlag,
    },
    /// Sensitivity and terrain uncertainty around the chosen design: local, one-at-a-time, shadow
    /// prices, Sobol, Morris, reliability.
    Sensitivity {
        #[command(flatten)]
        problem: ProblemArg,
        #[command(flatten)]
        design: DesignFlag,
        /// Saltelli base samples N (a power of two); overrides `sensitivity.samples`.
        #[arg(long)]
        samples: Option<usize>,
        /// Seed of all sampling; overrides `sensitivity.seed`.
        #[arg(long)]
        seed: Option<u64>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write sensitivity.md, sensitivity.json and CSV summaries into this folder.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write the tornado chart (SVG) of the one-at-a-time table into this folder.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        #[command(flatten)]
        quiet: QuietFlag,
        #[command(flatten)]
        time_limit: TimeLimitFlag,
    },
    /// Every metric a problem can constrain or optimise: unit, equation and description.
    Metrics {
        /// Show only this metric (an unknown name gets the nearest one suggested).
        name: Option<String>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Where the design can go: a go/no-go map over two terrain axes and the probability of GO
    /// on each terrain unit of a plantation, or on each cell of terrain rasters (GeoTIFF).
    ///
    /// GO: every terrain-dependent limit of the problem holds (those of the `reliability`
    /// section; without one, `max_sinkage_m` <= 0.1 m), the drawbar pull at the design's slip is
    /// not negative (each within the solver's feasibility tolerance), and the model does not refuse the design (a buried idler or sprocket is NO-GO).
    Map {
        #[command(flatten)]
        problem: ProblemArg,
        /// A design to map instead of the problem's own: a solve's result.json, a problem file or a
        /// bare design object. Give it twice to compare two designs (e.g. the optimum and the
        /// paper's).
        #[arg(long, value_name = "FILE")]
        design: Vec<PathBuf>,
        /// The x axis: FIELD (a terrain field or weight_kn) or FIELD=MIN:MAX:N; default
        /// mat_stiffness_kn_m3 over the problem's terrain distribution mean ± 3 SD, 41 values.
        #[arg(long, value_name = "FIELD[=MIN:MAX:N]", allow_hyphen_values = true)]
        x: Option<String>,
        /// The y axis, as --x; default peat_stiffness_kn_m3.
        #[arg(long, value_name = "FIELD[=MIN:MAX:N]", allow_hyphen_values = true)]
        y: Option<String>,
        /// Terrain units: a GeoJSON FeatureCollection of Polygon/MultiPolygon features
        /// (`.geojson`/`.json`), or a CSV (a `unit` column; a `WKT` column is read as polygons,
        /// other columns such as `fid` are passed through). Fields: optional `area_ha` (else the
        /// polygon's area: geodesic for lon/lat, planar for a CRS in metres), any terrain field
        /// as the unit's mean and `FIELD_sd`.
        #[arg(long, value_name = "FILE")]
        units: Option<PathBuf>,
        /// The GeoJSON property that names a unit (default `unit`; without it, the feature's
        /// `id`, else its 1-based index).
        #[arg(long, value_name = "NAME")]
        unit_field: Option<String>,
        /// The CRS of a units CSV's `WKT` column, e.g. EPSG:32647 (a CSV names none; without
        /// it, areas come only from `area_ha`).
        #[arg(long, value_name = "EPSG:NNNN")]
        crs: Option<String>,
        /// Draws per unit (default 4096).
        #[arg(long)]
        samples: Option<usize>,
        /// Seed of the draws (default 1).
        #[arg(long)]
        seed: Option<u64>,
        /// The P(GO) a unit needs to count as GO in the summary (default 0.95).
        #[arg(long)]
        confidence: Option<f64>,
        #[command(flatten)]
        format: MapFormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write the figure (`.svg`, `.png`), the units GeoJSON with P(GO) added (`.geojson`:
        /// p_go, p_go_low, p_go_high, go_at_mean, most_broken, most_broken_share, area_ha,
        /// area_source on every feature; with two or more --design each design's fields get the
        /// suffix _1, _2, … in --design order), the map page (`.html`), or with --raster the P(GO)
        /// raster: a Float32 GeoTIFF (`.tif`) on the rasters' grid and CRS, nodata -9999 where any
        /// input is nodata.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
        /// Also draw the figure as DIR/map.svg.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        #[command(flatten)]
        time_limit: TimeLimitFlag,
        /// A terrain raster (GeoTIFF): FIELD=FILE.tif sets a terrain field's mean cell by cell,
        /// FIELD_sd=FILE.tif its SD; a field without one takes the problem's value and
        /// distribution. Repeat for several fields; all must share one grid (size, transform,
        /// CRS). Needs --out FILE.tif; P(GO) of each cell from --samples draws that depend on
        /// --seed and the cell's index alone.
        #[arg(long, value_name = "FIELD=FILE.tif")]
        raster: Vec<String>,
        /// The band of every --raster file, from 1 (default: its only band).
        #[arg(long, value_name = "N")]
        band: Option<u32>,
        #[command(flatten)]
        quiet: QuietFlag,
    },
    /// Print the JSON Schema of problem files, or of a command's JSON output.
    Schema {
        /// What to describe: `problem` (the default), `result` (solve), `eval`, `sweep`,
        /// `sensitivity`, `calibrate`, `validate`, `map`, `map-raster`, `coverage` or `metrics`.
        #[arg(value_name = "KIND", value_parser = clap::builder::PossibleValuesParser::new(commands::schema::KINDS.map(|(k, _)| k)))]
        kind: Option<String>,
    },
    /// Write a starting problem file (the bundled sepang-buildable problem: the paper's
    /// formulation plus a filled track and a peak-pressure limit, with notes on both).
    Init {
        /// Where to write it (default: standard output). An existing file is not overwritten.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Every paper number of docs/MODEL.md with trackopt's value and a verdict (results/reproduction.md).
    Reproduce {
        /// The repository folder holding `problems/` and `data/` (default: the current folder when
        /// it is a trackopt checkout, else the copies built into trackopt).
        #[arg(long)]
        root: Option<PathBuf>,
        /// Also write the report as a self-contained HTML page to FILE.
        #[arg(long, value_name = "FILE")]
        html: Option<PathBuf>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Fit terrain (and unknown vehicle) parameters to field measurements, with leave-one-out
    /// cross-validation.
    Calibrate {
        #[command(flatten)]
        problem: ProblemArg,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write report.md, report.html, result.json, calibrated.json (the fitted terrain) and
        /// fit.svg into this folder; without it nothing is written.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// With --out, also write the figure as fit.png (fit.svg rasterised, as `plot --out
        /// FILE.png` does).
        #[arg(long)]
        png: bool,
        #[command(flatten)]
        quiet: QuietFlag,
        #[command(flatten)]
        time_limit: TimeLimitFlag,
    },
    /// The terrain presets with their values and standard deviations.
    Presets {
        #[command(flatten)]
        format: TableFormatFlag,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Print a shell completion script: `trackopt completions bash > ~/.local/share/bash-completion/completions/trackopt`.
    Completions {
        /// The shell to complete in.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// What a command produced: its output, what it tells on stderr (figures written),
/// and an error that came after the output was made (a figure that could not be drawn, or an
/// infeasible solve): the
/// output is still printed, then the error, and the exit code is the error's.
struct Outcome {
    out: String,
    note: String,
    late: Option<Error>,
}

impl Outcome {
    fn with_figures(out: String, figures: Option<Result<String, Error>>) -> Outcome {
        match figures {
            None => Outcome { out, note: String::new(), late: None },
            Some(Ok(note)) => Outcome { out, note, late: None },
            Some(Err(e)) => Outcome { out, note: String::new(), late: Some(e) },
        }
    }
}

/// The problem with `--design` and `--slip` applied (the slip of a result's design, unless `--slip`).
fn with_design(
    problem: &ProblemArg,
    design: &DesignFlag,
    model: ModelFlag,
    slip: Option<f64>,
) -> Result<Problem, Error> {
    let (p, slip) = design.apply(model.apply(problem.read()?), slip)?;
    crate::api::with_slip(p, slip)
}

/// Every `--out`/`--plots` folder and `--out`/`--html` file checked before any work
/// ([`crate::io::check_target`]): a link, a device or the wrong kind in the way is refused
/// (exit 2) at once, not after a long solve.
fn check_targets(cli: &Cli) -> Result<(), Error> {
    use crate::io::{check_target, TargetKind::*};
    let (folders, files): (Vec<&Option<PathBuf>>, Vec<&Option<PathBuf>>) = match &cli.command {
        Command::Solve { out, plots, .. } | Command::Sensitivity { out, plots, .. } => (vec![out, plots], vec![]),
        Command::Sweep { plots, .. } | Command::Validate { plots, .. } => (vec![plots], vec![]),
        Command::Map { out, plots, .. } => (vec![plots], vec![out]),
        Command::Calibrate { out, .. } | Command::Figures { out, .. } => (vec![out], vec![]),
        Command::Reproduce { html, .. } => (vec![], vec![html]),
        Command::Plot { out, .. } => (vec![], vec![out]),
        _ => (vec![], vec![]),
    };
    for dir in folders.into_iter().flatten() {
        check_target(dir, Folder)?;
    }
    for file in files.into_iter().flatten() {
        check_target(file, File)?;
    }
    Ok(())
}

/// The options of `map --raster` from the map's own, the flags it cannot take refused.
fn map_raster_options(
    map: commands::map::MapOptions,
    rasters: Vec<String>,
    band: Option<u32>,
) -> Result<commands::map_raster::RasterOptions, Error> {
    let refuse = |flag: &str| Err(Error::Argument(format!("{flag} cannot be given with --raster")));
    if rasters.is_empty() {
        return Err(Error::Argument("--out FILE.tif and --band need --raster FIELD=FILE.tif".into()));
    }
    if map.x.is_some() || map.y.is_some() {
        return refuse("--x/--y");
    }
    if map.units.is_some() {
        return refuse("--units");
    }
    if map.unit_field.is_some() || map.crs.is_some() {
        return Err(Error::Argument("--unit-field and --crs describe a --units file, not --raster".into()));
    }
    if map.geojson_stdout {
        return Err(Error::Argument(
            "--format geojson writes a --units GeoJSON with P(GO); a --raster map is written with --out FILE.tif"
                .into(),
        ));
    }
    if map.plots.is_some() {
        return refuse("--plots");
    }
    if map.designs.len() > 1 {
        return Err(Error::Argument("--raster maps one design: give --design at most once".into()));
    }
    let Some(out) = map.out else {
        return Err(Error::Argument("--raster needs --out FILE.tif, the P(GO) GeoTIFF".into()));
    };
    Ok(commands::map_raster::RasterOptions {
        design: map.designs.into_iter().next(),
        rasters,
        band,
        out,
        samples: map.samples,
        seed: map.seed,
        confidence: map.confidence,
        format: map.format,
    })
}

/// `map`: over terrain axes and units, or cell by cell over `--raster` GeoTIFFs.
fn map_command(
    p: &Problem,
    opts: commands::map::MapOptions,
    (raster, band): (Vec<String>, Option<u32>),
    quiet: QuietFlag,
    (wide, format): (WideFlag, commands::Format),
) -> Result<Outcome, Error> {
    if !raster.is_empty() || band.is_some() || opts.out.as_deref().is_some_and(commands::map_raster::is_tiff) {
        let opts = map_raster_options(opts, raster, band)?;
        let text = commands::map_raster::run(p, &opts, quiet.progress().as_ref())?;
        return Ok(Outcome { out: wide.shape(text, format), note: String::new(), late: None });
    }
    let (text, data) = commands::map::run_controlled(p, &opts, QuietFlag { quiet: true }.progress().as_ref())?;
    Ok(Outcome::with_figures(wide.shape(text, format), commands::map::figures(&data, &opts)))
}

fn run(cli: Cli) -> Result<Outcome, Error> {
    check_targets(&cli)?;
    let ok = |out: String| Outcome { out, note: String::new(), late: None };
    Ok(match cli.command {
        Command::Eval { problem, slip, design, model, format, wide } => ok(wide.shape(
            commands::eval::run(
                &with_design(&problem, &design, model, slip)?,
                &commands::eval::EvalOptions {
                    eval: Default::default(),
                    format: format.get(),
                    text: wide.text(crate::report::TextOptions::every_section()),
                },
            )?,
            format.get(),
        )),
        Command::Sweep { problem, from, to, step, design, model, format, wide, plots } => {
            let p = with_design(&problem, &design, model, None)?;
            let opts = commands::sweep::SweepOptions {
                grid: crate::SweepOptions { from, to, step },
                format: format.get(),
                text: wide.text(crate::report::TextOptions::every_section()),
            };
            let out = commands::sweep::run(&p, &opts)?;
            Outcome::with_figures(out, plots.map(|dir| commands::plot::sweep_plots(p, &opts, &dir)))
        }
        Command::Solve { problem, seed, format, wide, full, out, plots, quiet, time_limit } => {
            let r = commands::solve::run(
                &time_limit.apply(problem.read()?)?,
                &commands::solve::SolveOptions {
                    solve: crate::SolveOptions { seed, ..Default::default() },
                    format: format.get(),
                    text: wide.text(full.text()),
                    out,
                },
                quiet.progress().as_ref(),
            )?;
            if let Some(s) = r.solution.as_ref().filter(|s| s.status() == crate::Status::TimeLimit) {
                let c = s.certificate();
                eprintln!(
                    "warning: time limit reached: status time_limit, the best design found so far ({}; {} of {} integer branches not searched)",
                    if c.feasible { "it keeps every limit" } else { "it breaks a limit" },
                    c.branches_not_searched,
                    c.branches
                );
            }
            let figures = plots.and_then(|dir| r.solution.as_ref().map(|s| commands::plot::solve_plots(s, &dir)));
            let mut o = Outcome::with_figures(wide.shape(r.output, format.get()), figures);
            // Infeasible: the report is printed, then the diagnosis, and the exit code is its (3).
            if let Some(e) = r.infeasible {
                o.late = Some(o.late.take().unwrap_or(e));
            }
            o
        }
        Command::Sensitivity { problem, design, samples, seed, format, wide, out, plots, quiet, time_limit } => {
            let p = time_limit.apply(problem.read()?)?;
            // Read before any work, so that a bad design file is refused first.
            let chosen = design.read()?.map(|d| crate::DesignChoice::from_file(&d));
            let opts = commands::sensitivity::SensitivityOptions {
                analysis: crate::SensitivityOptions { design: chosen, samples, seed },
                format: format.get(),
                text: wide.text(crate::report::TextOptions::every_section()),
                out,
            };
            let (text, s) = commands::sensitivity::run(&p, &opts, quiet.progress().as_ref())?;
            Outcome::with_figures(text, plots.map(|dir| commands::sensitivity::plots(&p, &s, &dir)))
        }
        Command::Metrics { name, format, wide } => {
            ok(wide.shape(commands::metrics::run(name.as_deref(), format.get())?, format.get()))
        }
        Command::Map {
            problem,
            design,
            x,
            y,
            units,
            unit_field,
            crs,
            samples,
            seed,
            confidence,
            format,
            wide,
            out,
            plots,
            time_limit,
            raster,
            band,
            quiet,
        } => {
            let opts = commands::map::MapOptions {
                designs: design,
                x,
                y,
                units,
                samples,
                seed,
                confidence,
                format: format.get(),
                out,
                plots,
                unit_field,
                crs,
                geojson_stdout: format.is_geojson(),
            };
            map_command(&time_limit.apply(problem.read()?)?, opts, (raster, band), quiet, (wide, format.get()))?
        }
        Command::Schema { kind } => ok(commands::schema::schema_of(kind.as_deref().unwrap_or("problem"))?),
        Command::Init { out } => ok(commands::schema::init(out.as_deref())?),
        Command::Validate { problem, model, format, wide, plots } => {
            let opts = commands::validate::ValidateOptions {
                format: format.get(),
                text: wide.text(crate::report::TextOptions::every_section()),
                plots,
            };
            let (out, figures) = commands::validate::run(&model.apply(problem.read()?), &opts)?;
            Outcome::with_figures(wide.shape(out, format.get()), figures)
        }
        Command::Plot { kind, problem, out, cg_offsets, weights, design, model, time_limit } => {
            ok(commands::plot::run_controlled(
                time_limit.apply(with_design(&problem, &design, model, None)?)?,
                kind.into(),
                &commands::plot::PlotOptions { out, cg_offsets, weights },
                QuietFlag { quiet: true }.progress().as_ref(),
            )?)
        }
        Command::Figures { root, out } => ok(commands::plot::figures_command(root.as_deref(), out.as_deref())?),
        Command::Reproduce { root, html, format, wide } => {
            let root = crate::api::bundled::Root::resolve(root.as_deref())?;
            let opts = commands::reproduce::ReproduceOptions {
                format: format.get(),
                text: wide.text(crate::report::TextOptions::every_section()),
                html,
            };
            ok(commands::reproduce::run(root.path(), &opts)?)
        }
        Command::Presets { format, wide } => ok(wide.shape(commands::presets::run(format.get())?, format.get())),
        Command::Calibrate { problem, format, wide, out, png, quiet, time_limit } => {
            let opts = commands::calibrate::CalibrateRunOptions { format: format.get(), out, png };
            let r = commands::calibrate::run(&time_limit.apply(problem.read()?)?, &opts, quiet.progress().as_ref())?;
            Outcome { out: wide.shape(r.output, format.get()), note: r.note, late: None }
        }
        Command::Completions { shell } => {
            let mut buf = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "trackopt", &mut buf);
            ok(String::from_utf8_lossy(&buf).into_owned())
        }
    })
}

/// The parameters of the library's calls that the commands set from a flag of the same name.
const FLAG_PARAMETERS: &[&str] =
    &["from", "to", "step", "slip", "samples", "confidence", "crs", "unit_field", "units", "x", "y", "root"];

/// The error with the library's parameter names as the flags that set them (`from` → `--from`,
/// `unit_field` → `--unit-field`); a word in backticks that is not one of them (a GeoJSON
/// member, a column) is left as it is.
fn in_flags(e: Error) -> Error {
    e.renamed(&|p| FLAG_PARAMETERS.contains(&p).then(|| format!("--{}", p.replace('_', "-"))))
}

/// Runs the command line of `std::env::args` and returns its exit code: the whole `trackopt`
/// binary. Not part of the library's API (hidden from its documentation).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    super::install_ctrlc();
    match run(cli).map_err(in_flags) {
        Ok(o) => {
            // A closed pipe (`| head`) ends the output quietly.
            let _ = std::io::Write::write_all(&mut std::io::stdout(), o.out.as_bytes());
            eprint!("{}", o.note);
            match o.late {
                None => ExitCode::SUCCESS,
                Some(e) => {
                    let e = in_flags(e);
                    eprintln!("error: {}", e.message());
                    ExitCode::from(&e)
                }
            }
        }
        Err(e) => {
            eprintln!("error: {}", e.message());
            ExitCode::from(&e)
        }
    }
}
