//! The `trackopt` command line: a thin shell over the library. Exit codes: 0 success, 1 runtime
//! failure, 2 bad input, 3 infeasible problem.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use trackopt::commands::{self, Format};
use trackopt::model::Variant;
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

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ModelArg {
    Default,
    Literal,
}

impl From<ModelArg> for Variant {
    fn from(m: ModelArg) -> Variant {
        match m {
            ModelArg::Default => Variant::Default,
            ModelArg::Literal => Variant::Literal,
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one design at one slip.
    Eval {
        problem: PathBuf,
        /// Slip, fraction in (0, 1); overrides `operating.slip`.
        #[arg(long)]
        slip: Option<f64>,
        /// Model variant; overrides `model`.
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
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
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The model against field measurements, with the statistics of the paper's Tables 4–5.
    Validate {
        problem: PathBuf,
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// The constrained optimum (argmin + clarabel), reported like the paper's Table 6.
    Solve {
        problem: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Write report.md, result.json and design.csv into this folder (atomically).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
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
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Write sensitivity.md, sensitivity.json and CSV summaries into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, short)]
        quiet: bool,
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
    },
    /// Fit terrain (and unknown vehicle) parameters to field measurements, with leave-one-out
    /// cross-validation.
    Calibrate {
        problem: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// Write report.md, result.json, calibrated.json and fit.svg into this folder.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The terrain presets with their values and standard deviations.
    Presets {
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

fn run(cli: Cli) -> Result<(String, i32), Error> {
    let ok = |s: String| (s, 0);
    Ok(match cli.command {
        Command::Eval { problem, slip, model, format } => ok(commands::eval::run(
            Problem::from_file(&problem)?,
            &commands::eval::EvalOptions { slip, variant: model.map(Into::into), format },
        )?),
        Command::Sweep { problem, from, to, step, model, format } => ok(commands::sweep::run(
            Problem::from_file(&problem)?,
            &commands::sweep::SweepOptions { from, to, step, variant: model.map(Into::into), format },
        )?),
        Command::Solve { problem, format, out, quiet } => {
            commands::solve::run(Problem::from_file(&problem)?, &commands::solve::SolveOptions { format, out, quiet })?
        }
        Command::Sensitivity { problem, design, samples, seed, format, out, quiet } => ok(commands::sensitivity::run(
            Problem::from_file(&problem)?,
            &commands::sensitivity::SensitivityOptions { design, samples, seed, format, out, quiet },
        )?),
        Command::Schema => ok(commands::schema::schema()),
        Command::Init { out } => ok(commands::schema::init(out.as_deref())?),
        Command::Validate { problem, model, format } => {
            let mut p = Problem::from_file(&problem)?;
            if let Some(m) = model {
                p.variant = m.into();
            }
            ok(commands::validate::run(p, format)?)
        }
        Command::Reproduce { root } => ok(commands::reproduce::run(&root)?),
        Command::Presets { format } => ok(commands::presets::run(format)?),
        Command::Calibrate { problem, format, out } => {
            ok(commands::calibrate::run(Problem::from_file(&problem)?, format, out.as_deref())?)
        }
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok((out, code)) => {
            print!("{out}");
            ExitCode::from(code as u8)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
