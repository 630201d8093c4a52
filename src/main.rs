//! The `trackopt` command line: a thin shell over the library. Exit codes: 0 success, 1 runtime
//! failure, 2 bad input, 3 infeasible problem.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod cli;

use clap::{Parser, Subcommand};
use cli::{FormatFlag, KindArg, ModelFlag, QuietFlag, WideFlag};
use trackopt::commands;
use trackopt::commands::Format;
use trackopt::problem::Problem;
use trackopt::Error;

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
        problem: PathBuf,
        /// Slip, fraction in (0, 1); overrides `operating.slip`.
        #[arg(long)]
        slip: Option<f64>,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Slip curves of drawbar pull, efficiency, resistance and power.
    Sweep {
        problem: PathBuf,
        #[arg(long, default_value_t = 0.01)]
        from: f64,
        #[arg(long, default_value_t = 0.50)]
        to: f64,
        #[arg(long, default_value_t = 0.01)]
        step: f64,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Also draw the slip figure as DIR/slip.svg.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
    },
    /// The model against field measurements, with the statistics of the paper's Tables 4–5.
    Validate {
        problem: PathBuf,
        #[command(flatten)]
        model: ModelFlag,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Also draw the validation figure as DIR/validation.svg.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
    },
    /// Draw a figure as SVG: slip, design, idler, validation, tornado, tradeoff.
    Plot {
        #[arg(value_enum)]
        kind: KindArg,
        problem: PathBuf,
        /// Output file (default: KIND.svg in the current folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// `slip`: overlay these CG offsets, m, comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        cg_offsets: Option<Vec<f64>>,
        /// `slip`, `design`: overlay these weights, kN, comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        weights: Option<Vec<f64>>,
        #[command(flatten)]
        model: ModelFlag,
    },
    /// Draw the committed figure set (results/figures) from the bundled problems.
    Figures {
        /// The repository folder holding `problems/` (default: the current folder).
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Output folder (default: ROOT/results/figures).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The constrained optimum (argmin + clarabel), reported like the paper's Table 6.
    ///
    /// Status (exit code 0 unless infeasible):
    ///   optimal    - feasible, the SQP met its KKT tolerance, and at least two independent SQP
    ///                starts in the winning integer branch reached the same optimum (1e-7 relative);
    ///   feasible   - keeps every limit, but some of that evidence is missing (the report says
    ///                which: the SQP stopped early, or only one start reached the optimum);
    ///   infeasible - no design found keeps every limit; the least-violation design and the
    ///                conflicting limits are reported (exit code 3).
    ///
    /// Integer branches a proof rules out are pruned; with sprocket teeth enumerated, the rest are
    /// searched best-first and a branch is skipped when a continuous-teeth relaxation (a
    /// heuristic bound, labelled in the branch table) cannot beat the incumbent. Set
    /// `solver.exhaustive: true` to search every branch the proofs leave.
    #[command(verbatim_doc_comment)]
    Solve {
        problem: PathBuf,
        /// Seed of the search; overrides `solver.seed`.
        #[arg(long)]
        seed: Option<u64>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write report.md, result.json and design.csv into this folder (atomically).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the trade-off front and the tornado at the optimum (SVG) into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        #[command(flatten)]
        quiet: QuietFlag,
    },
    /// Sensitivity and terrain uncertainty around the chosen design: local, one-at-a-time, shadow
    /// prices, Sobol, Morris, reliability.
    Sensitivity {
        problem: PathBuf,
        /// A solve result (result.json) whose design to analyse; default: solve the problem.
        #[arg(long)]
        design: Option<PathBuf>,
        /// Saltelli base samples N (a power of two).
        #[arg(long)]
        samples: Option<usize>,
        #[arg(long)]
        seed: Option<u64>,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write sensitivity.md, sensitivity.json and CSV summaries into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the tornado chart (SVG) of the one-at-a-time table into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        #[command(flatten)]
        quiet: QuietFlag,
    },
    /// Print the JSON Schema of problem files.
    Schema,
    /// Write a starting problem file (the bundled sepang-max-te problem, with notes on each bound).
    Init {
        /// Where to write it (default: standard output). An existing file is not overwritten.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Every paper number of MODEL.md with trackopt's value and a verdict (results/reproduction.md).
    Reproduce {
        /// The repository folder holding `problems/` (default: the current folder).
        #[arg(long, default_value = ".")]
        root: PathBuf,
        #[command(flatten)]
        wide: WideFlag,
    },
    /// Fit terrain (and unknown vehicle) parameters to field measurements, with leave-one-out
    /// cross-validation.
    Calibrate {
        problem: PathBuf,
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
        /// Write report.md, result.json, calibrated.json and fit.svg into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The terrain presets with their values and standard deviations.
    Presets {
        #[command(flatten)]
        format: FormatFlag,
        #[command(flatten)]
        wide: WideFlag,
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

fn run(cli: Cli) -> Result<Outcome, Error> {
    let ok = |out: String| Outcome { out, note: String::new(), late: None };
    Ok(match cli.command {
        Command::Eval { problem, slip, model, format, wide } => ok(wide.shape(
            commands::eval::run(
                model.apply(Problem::from_file(&problem)?),
                &commands::eval::EvalOptions { slip, format: format.get() },
            )?,
            format.get(),
        )),
        Command::Sweep { problem, from, to, step, model, format, wide, plots } => {
            let p = model.apply(Problem::from_file(&problem)?);
            let opts = commands::sweep::SweepOptions { from, to, step, format: format.get() };
            let out = wide.shape(commands::sweep::run(p.clone(), &opts)?, format.get());
            Outcome::with_figures(out, plots.map(|dir| commands::plot::sweep_plots(p, &opts, &dir)))
        }
        Command::Solve { problem, seed, format, wide, out, plots, quiet } => {
            let mut p = Problem::from_file(&problem)?;
            if let Some(seed) = seed {
                p.raw.solver.get_or_insert_with(Default::default).seed = Some(seed);
            }
            let r = commands::solve::run(
                p,
                &commands::solve::SolveOptions { format: format.get(), out },
                quiet.progress().as_ref(),
            )?;
            let figures = plots.map(|dir| commands::plot::solve_plots(&r.spec, &r.solution, &dir));
            let mut o = Outcome::with_figures(wide.shape(r.output, format.get()), figures);
            // Infeasible: the report is printed, then the diagnosis, and the exit code is its (3).
            if let Some(e) = r.infeasible {
                o.late = Some(o.late.take().unwrap_or(e));
            }
            o
        }
        Command::Sensitivity { problem, design, samples, seed, format, wide, out, plots, quiet } => {
            let p = Problem::from_file(&problem)?;
            let opts = commands::sensitivity::SensitivityOptions { design, samples, seed, format: format.get(), out };
            let (text, s) = commands::sensitivity::run(&p, &opts, quiet.progress().as_ref())?;
            Outcome::with_figures(
                wide.shape(text, format.get()),
                plots.map(|dir| commands::sensitivity::plots(&p, &s, &dir)),
            )
        }
        Command::Schema => ok(commands::schema::schema()),
        Command::Init { out } => ok(commands::schema::init(out.as_deref())?),
        Command::Validate { problem, model, format, wide, plots } => {
            let p = model.apply(Problem::from_file(&problem)?);
            // Computed once, for the printed report and the figure.
            let v = trackopt::validate::validation(&p)?;
            let out = wide.shape(commands::validate::render(&v, format.get())?, format.get());
            Outcome::with_figures(out, plots.map(|dir| commands::plot::validate_plots(&p, &v, &dir)))
        }
        Command::Plot { kind, problem, out, cg_offsets, weights, model } => ok(commands::plot::run(
            model.apply(Problem::from_file(&problem)?),
            kind.into(),
            &commands::plot::PlotOptions { out, cg_offsets, weights },
        )?),
        Command::Figures { root, out } => {
            let out = out.unwrap_or_else(|| {
                if root == Path::new(".") {
                    PathBuf::from("results/figures")
                } else {
                    root.join("results/figures")
                }
            });
            ok(commands::plot::figures(&root, &out).map(|(text, _)| text)?)
        }
        Command::Reproduce { root, wide } => ok(wide.shape(commands::reproduce::run(&root)?, Format::Text)),
        Command::Presets { format, wide } => ok(wide.shape(commands::presets::run(format.get())?, format.get())),
        Command::Calibrate { problem, format, wide, out } => ok(wide.shape(
            commands::calibrate::run(Problem::from_file(&problem)?, format.get(), out.as_deref())?,
            format.get(),
        )),
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(o) => {
            print!("{}", o.out);
            eprint!("{}", o.note);
            match o.late {
                None => ExitCode::SUCCESS,
                Some(e) => {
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
