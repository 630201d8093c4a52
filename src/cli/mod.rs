//! The `trackopt` command line: its argument types, shared flag groups, the progress bar and
//! the dispatch to [`crate::commands`] ([`app`]). The only place that uses clap and indicatif,
//! behind the default feature `cli`; private to the crate but for [`main`], which the binary
//! (`src/main.rs`) calls. Each argument type converts into the library's own.

mod app;

pub use app::main;

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use crate::commands::Format;
use crate::model::Reading;
use crate::plot::Kind;
use crate::problem::{read_design_file, DesignFile, Problem};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::StopReason;
use crate::progress::{Progress, Quiet};
use crate::Error;

/// Output format of a command that writes a report: text or JSON.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ReportFormatArg {
    /// A readable report (Markdown tables).
    Text,
    /// JSON.
    Json,
}

/// Output format of a command that writes one table: text, JSON or CSV.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum TableFormatArg {
    /// A readable report (Markdown tables).
    Text,
    /// JSON.
    Json,
    /// Comma-separated values.
    Csv,
}

impl From<ReportFormatArg> for Format {
    fn from(f: ReportFormatArg) -> Format {
        match f {
            ReportFormatArg::Text => Format::Text,
            ReportFormatArg::Json => Format::Json,
        }
    }
}

impl From<TableFormatArg> for Format {
    fn from(f: TableFormatArg) -> Format {
        match f {
            TableFormatArg::Text => Format::Text,
            TableFormatArg::Json => Format::Json,
            TableFormatArg::Csv => Format::Csv,
        }
    }
}

/// The figure kinds of `trackopt plot`. Their names are part of the interface.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum KindArg {
    /// η, drawbar pull, motion resistance and their coefficients against slip (Figs. 12–15).
    Slip,
    /// Ground pressure, sinkage and motion-resistance coefficient against track width and length (Figs. 4–6).
    Design,
    /// Entry angle and sinkage against idler diameter, η and torque against sprocket diameter,
    /// η against entry angle (Figs. 7, 9, 10).
    Idler,
    /// The model against field data (Kubota RC20P, Tables 2–3).
    Validation,
    /// One-at-a-time sensitivity of η, ±10 %.
    Tornado,
    /// Best η at each footprint 2BL.
    Tradeoff,
    /// The optimal objective against the reliability target 0.5–0.99 of a chance constraint.
    Reliability,
    /// The objective against the required go_area_share of a place's units, 0–1 (a problem with
    /// a `place` section; `--out FILE.json` writes the front as JSON instead).
    Coverage,
}

impl From<KindArg> for Kind {
    fn from(k: KindArg) -> Kind {
        match k {
            KindArg::Slip => Kind::Slip,
            KindArg::Design => Kind::Design,
            KindArg::Idler => Kind::Idler,
            KindArg::Validation => Kind::Validation,
            KindArg::Tornado => Kind::Tornado,
            KindArg::Tradeoff => Kind::Tradeoff,
            KindArg::Reliability => Kind::Reliability,
            KindArg::Coverage => Kind::Coverage,
        }
    }
}

/// The model variant.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ModelArg {
    /// docs/MODEL.md's reading of the paper (the default).
    Default,
    /// The paper's equations as printed.
    Literal,
}

impl From<ModelArg> for Reading {
    fn from(m: ModelArg) -> Reading {
        match m {
            ModelArg::Default => Reading::Default,
            ModelArg::Literal => Reading::Literal,
        }
    }
}

/// `--model`: the one way to override a problem's model variant.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct ModelFlag {
    /// Reading of the paper; overrides the reading of `model` (its opt-in switches stay).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
}

impl ModelFlag {
    /// Applies the override to a problem: the reading changes, the opt-in switches stay.
    pub fn apply(self, mut problem: Problem) -> Problem {
        if let Some(m) = self.model {
            problem.variant.reading = m.into();
        }
        problem
    }
}

/// `--format` of a command that writes a report (text or JSON).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct FormatFlag {
    /// Output format.
    #[arg(long, value_enum, default_value_t = ReportFormatArg::Text)]
    pub format: ReportFormatArg,
}

impl FormatFlag {
    pub fn get(self) -> Format {
        self.format.into()
    }
}

/// `--format` of a command that writes one table (text, JSON or CSV).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct TableFormatFlag {
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormatArg::Text)]
    pub format: TableFormatArg,
}

impl TableFormatFlag {
    pub fn get(self) -> Format {
        self.format.into()
    }
}

/// Output format of `map`: a table format, or the units GeoJSON with P(GO) added.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MapFormatArg {
    /// A readable report (Markdown tables).
    Text,
    /// JSON.
    Json,
    /// Comma-separated values.
    Csv,
    /// The --units GeoJSON with P(GO) on every feature (as `--out FILE.geojson`).
    Geojson,
}

/// `--format` of `map`.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct MapFormatFlag {
    /// Output format.
    #[arg(long, value_enum, default_value_t = MapFormatArg::Text)]
    pub format: MapFormatArg,
}

impl MapFormatFlag {
    /// The table format. GeoJSON, which [`MapFormatFlag::is_geojson`] tells apart, counts as
    /// JSON: printed as it is, never fitted to the terminal's width.
    pub fn get(self) -> Format {
        match self.format {
            MapFormatArg::Text => Format::Text,
            MapFormatArg::Json | MapFormatArg::Geojson => Format::Json,
            MapFormatArg::Csv => Format::Csv,
        }
    }

    pub fn is_geojson(self) -> bool {
        matches!(self.format, MapFormatArg::Geojson)
    }
}

/// The problem argument: a problem file, or `-` for standard input.
#[derive(Clone, Debug, clap::Args)]
pub struct ProblemArg {
    /// Problem file (JSON; `trackopt schema` describes it), an HTML report of trackopt (it
    /// embeds its problem), or `-` to read it from standard input (relative paths inside then
    /// resolve against the current folder).
    #[arg(value_name = "PROBLEM")]
    pub problem: PathBuf,
}

impl ProblemArg {
    /// Reads and checks the problem.
    pub fn read(&self) -> Result<Problem, Error> {
        Problem::from_arg(&self.problem)
    }
}

/// `--design FILE`: evaluate another design than the problem file's own.
#[derive(Clone, Debug, clap::Args)]
pub struct DesignFlag {
    /// Use this design instead of the problem's `design`: a solve's result.json, a problem file,
    /// or a bare design object (a result.json also brings its objective's slip).
    #[arg(long, value_name = "FILE")]
    pub design: Option<PathBuf>,
}

impl DesignFlag {
    /// Reads the design file, if any.
    pub fn read(&self) -> Result<Option<DesignFile>, Error> {
        self.design.as_deref().map(read_design_file).transpose()
    }

    /// The problem with the design file's design in place of its own, and the slip the file
    /// brings (a result's objective slip), applied unless `--slip` overrides it.
    pub fn apply(&self, problem: Problem, slip: Option<f64>) -> Result<(Problem, Option<f64>), Error> {
        Ok(match self.read()? {
            None => (problem, slip),
            Some(d) => {
                let slip = slip.or(d.slip);
                (problem.with_design(&d), slip)
            }
        })
    }
}

/// `--quiet`: no progress bar (there is none either when standard error is not a terminal).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct QuietFlag {
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

impl QuietFlag {
    /// The progress report: a bar on a terminal, else nothing; either stops the run after a
    /// Ctrl-C ([`Interruptible`]).
    pub fn progress(self) -> Box<dyn Progress> {
        if !self.quiet && std::io::stderr().is_terminal() {
            Box::new(Interruptible(Box::new(Bar::default())))
        } else {
            Box::new(Interruptible(Box::new(Quiet)))
        }
    }
}

/// Set by the first Ctrl-C (SIGINT): the run stops at its next check.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler: the first SIGINT asks the run to stop ([`INTERRUPTED`]; it ends
/// with exit code 130 and writes nothing), a second one exits at once with 130.
pub fn install_ctrlc() {
    // Without a handler (one already installed) Ctrl-C keeps its default: the process ends.
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: stopping at the next check (Ctrl-C again to exit at once)");
    });
}

/// A progress report that also stops the run once Ctrl-C was pressed.
pub struct Interruptible(pub Box<dyn Progress>);

impl Progress for Interruptible {
    fn should_stop(&self) -> Option<StopReason> {
        INTERRUPTED.load(Ordering::Relaxed).then_some(StopReason::Interrupted)
    }
    fn begin(&self, label: &str, total: Option<u64>) {
        self.0.begin(label, total);
    }
    fn set(&self, done: u64) {
        self.0.set(done);
    }
    fn step(&self) {
        self.0.step();
    }
    fn finish(&self) {
        self.0.finish();
    }
}

/// `--time-limit SECONDS`: the wall-time limit of the run (overrides `solver.time_limit_s`).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct TimeLimitFlag {
    /// Wall-time limit in seconds (overrides `solver.time_limit_s`). `solve` returns the best
    /// design found so far with status `time_limit` (exit 0, a warning on stderr); the other
    /// commands stop with no output (exit 124).
    #[arg(long, value_name = "SECONDS")]
    pub time_limit: Option<f64>,
}

impl TimeLimitFlag {
    /// The problem with the limit written into its `solver` section.
    pub fn apply(self, mut problem: Problem) -> Result<Problem, Error> {
        if let Some(t) = self.time_limit {
            crate::control::time_limit(t, "--time-limit").map_err(Error::Argument)?;
            problem.raw.solver.get_or_insert_with(Default::default).time_limit_s = Some(t);
        }
        Ok(problem)
    }
}

/// An indicatif bar (a counter of model runs when the total is unknown), drawn on standard error.
/// A `begin` after another clears the earlier bar and starts a new one (a chance-constrained solve
/// reports each of its pipeline runs against its own total).
#[derive(Default)]
pub struct Bar(Mutex<Option<indicatif::ProgressBar>>);

impl Bar {
    fn with(&self, f: impl FnOnce(&indicatif::ProgressBar)) {
        if let Some(b) = self.0.lock().ok().as_deref().and_then(Option::as_ref) {
            f(b);
        }
    }
}

impl Progress for Bar {
    fn begin(&self, label: &str, total: Option<u64>) {
        let (bar, template) = match total {
            Some(n) => (indicatif::ProgressBar::new(n), "{spinner} {msg} {pos}/{len} {bar:30} {elapsed}"),
            None => (indicatif::ProgressBar::new_spinner(), "{spinner} {msg}: {pos} model runs {elapsed}"),
        };
        bar.set_style(indicatif::ProgressStyle::with_template(template).expect("static template"));
        bar.set_message(label.to_string());
        if let Ok(mut slot) = self.0.lock() {
            if let Some(old) = slot.replace(bar) {
                old.finish_and_clear();
            }
        }
    }
    fn set(&self, done: u64) {
        self.with(|b| b.set_position(done));
    }
    fn step(&self) {
        self.with(|b| b.inc(1));
    }
    fn finish(&self) {
        self.with(|b| b.finish_and_clear());
    }
}

/// `--wide`: the text report at its natural width, every table column kept and lines unwrapped.
/// By default text output fits 100 columns (`crate::table::TEXT_COLUMNS`): a table too wide
/// leaves out the columns `--full` and the HTML keep, or is written one record per row; it is
/// never split into parts. `--out` files and JSON are always in full.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct WideFlag {
    /// Print text reports at their natural width (default: fitted to 100 columns; a wide table
    /// drops optional columns or is written one record per row, never split).
    #[arg(long)]
    pub wide: bool,
}

/// `--full`: every section of the report in the text output (the default text holds what an
/// engineer reads first; the rest is in `--out` files and the HTML report).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct FullFlag {
    /// Print every section: every intermediate quantity, the branch table, the local
    /// sensitivity and the solver's statistics (default: the headline, the Table 6 layout, the
    /// constraints and the integer choice).
    #[arg(long)]
    pub full: bool,
}

impl FullFlag {
    /// The text options of a report with a short form: every section and column with `--full`.
    pub fn text(self) -> crate::report::TextOptions {
        if self.full {
            crate::report::TextOptions::full()
        } else {
            crate::report::TextOptions::default()
        }
    }
}

impl WideFlag {
    /// How a report document is written: `base`, at natural width with `--wide`.
    pub fn text(self, base: crate::report::TextOptions) -> crate::report::TextOptions {
        if self.wide {
            crate::report::TextOptions { width: None, ..base }
        } else {
            base
        }
    }

    /// The output as printed: in full with `--wide` or for a format other than text, else
    /// fitted to 100 columns.
    pub fn shape(self, out: String, format: Format) -> String {
        if self.wide || format != Format::Text {
            out
        } else {
            crate::table::fit_width(&out, crate::table::TEXT_COLUMNS)
        }
    }
}
