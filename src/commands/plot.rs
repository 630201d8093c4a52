//! `trackopt plot KIND PROBLEM.json`, `trackopt figures`, and the `--plots DIR` of `sweep` and
//! `validate`: figures as SVG files (see [`crate::plot`]).

use std::path::{Path, PathBuf};

use super::sweep::SweepOptions;
use crate::error::{Error, Result};
use crate::model::Metric;
use crate::opt::front::{footprint_front, footprint_limits};
use crate::opt::given::given;
use crate::opt::solve::Optimum;
use crate::opt::spec::OptSpec;
use crate::plot::png::ImageFormat;
use crate::plot::{self, Drawing, Kind, PlotSummary};
use crate::problem::Problem;
use crate::sensitivity::{tornado_at_optimum, tornado_of_problem, Tornado};
use crate::sweep::curves::{slip_curves, Overlay};
use crate::sweep::diameters::wheel_scans;
use crate::sweep::size::size_scan;
use crate::sweep::slip_grid;

/// Options of `plot`.
#[derive(Clone, Debug, Default)]
pub struct PlotOptions {
    /// Output file; default `KIND.svg` in the current folder.
    pub out: Option<PathBuf>,
    /// `slip`: overlay these CG offsets, m.
    pub cg_offsets: Option<Vec<f64>>,
    /// `slip` and `design`: overlay these weights, kN.
    pub weights: Option<Vec<f64>>,
}

/// Default slip grid of the `slip` kind: 0.01 to 0.50 in steps of 0.01.
pub const SLIP_GRID: (f64, f64, f64) = (0.01, 0.50, 0.01);

/// Draws one figure of `problem`.
pub fn plot(problem: &Problem, kind: Kind, opts: &PlotOptions) -> Result<Drawing> {
    plot_controlled(problem, kind, opts, &crate::progress::Quiet)
}

/// [`plot()`], the `reliability` kind (a solve per target) stopped when `control` asks or at
/// `solver.time_limit_s` ([`crate::control`]).
pub fn plot_controlled(
    problem: &Problem,
    kind: Kind,
    opts: &PlotOptions,
    control: &dyn crate::control::Control,
) -> Result<Drawing> {
    if opts.cg_offsets.is_some() && kind != Kind::Slip {
        return Err(Error::Argument(format!("--cg-offsets applies to `slip` only, not `{}`", kind.name())));
    }
    if opts.weights.is_some() && !matches!(kind, Kind::Slip | Kind::Design) {
        return Err(Error::Argument(format!("--weights applies to `slip` and `design` only, not `{}`", kind.name())));
    }
    match kind {
        Kind::Slip => {
            let overlay = match (&opts.cg_offsets, &opts.weights) {
                (Some(_), Some(_)) => {
                    return Err(Error::Argument("give --cg-offsets or --weights, not both".into()));
                }
                (Some(e), None) => Overlay::CgOffsets(e.clone()),
                (None, Some(w)) => Overlay::Weights(w.clone()),
                (None, None) => Overlay::Problem,
            };
            let (a, b, s) = SLIP_GRID;
            let slips = slip_grid(a, b, s)?;
            slip_figure(problem, &overlay, &slips)
        }
        Kind::Design => plot::design::plot(problem, &size_scan(problem, opts.weights.as_deref().unwrap_or(&[]))?),
        Kind::Idler => plot::idler::plot(problem, &wheel_scans(problem)),
        Kind::Validation => validation_figure(problem, &crate::validate::validation(problem)?),
        // An optimisation problem is drawn at its optimum (solved here, then plotted), from the
        // sensitivity analysis's table and the solver's front; a plain problem at its own design.
        // A place's optimum is the place solve's; its front is `coverage`.
        Kind::Tornado | Kind::Tradeoff if problem.raw.place.is_some() => {
            if kind == Kind::Tradeoff {
                return Err(Error::input(
                    &problem.file,
                    "place",
                    "the trade-off front is drawn on one terrain; a place's front is `trackopt plot coverage`",
                ));
            }
            let sol = crate::api::solve(problem, &Default::default(), control)?;
            tornado_of(&sol)
        }
        Kind::Tornado | Kind::Tradeoff if problem.raw.objective.is_some() => {
            let spec = OptSpec::from_problem(problem.clone())?;
            let sol = crate::opt::optimise(&spec, &|| {})?;
            if kind == Kind::Tornado {
                let t = tornado_at_optimum(&spec, &sol).ok_or_else(|| no_tornado(&spec))?;
                draw_tornado(&spec, &sol, &t)
            } else {
                tradeoff_of_solution(&spec, &sol)
            }
        }
        Kind::Tornado => plot::tornado::plot(problem, &tornado_of_problem(problem)?),
        Kind::Tradeoff => {
            let front = crate::opt::front::grid_front(problem)?;
            let perf = crate::model::evaluate(&problem.design, &problem.terrain, &problem.operating, problem.variant)
                .map_err(|e| Error::model(&problem.file, e))?;
            plot::tradeoff::plot(problem, &front, &perf)
        }
        // The price of reliability: chance-constrained solves at each target, then drawn.
        Kind::Reliability => {
            let curve = crate::opt::reliability::curve_with_progress(problem, control)?;
            let spec = crate::opt::reliability::at_target(problem, curve.problem_target.unwrap_or(0.95))?;
            plot::reliability::draw(&spec, &curve)
        }
        // The payload-coverage front: a verified place solve per prefix of the difficulty order.
        Kind::Coverage => plot::coverage::draw(&coverage_front(problem, control)?),
    }
}

/// The slip figure: the curves of `overlay` over `slips` ([`slip_curves`]), then drawn.
fn slip_figure(problem: &Problem, overlay: &Overlay, slips: &[f64]) -> Result<Drawing> {
    plot::slip::plot(problem, overlay, &slip_curves(problem, overlay, slips)?, slips)
}

/// The validation figure of `v`: the model's curve over its measured slips, then drawn.
fn validation_figure(problem: &Problem, v: &crate::validate::Validation) -> Result<Drawing> {
    plot::validation::plot_validation(problem, v, &crate::validate::model_curve(problem, v)?)
}

/// The trade-off figure of a solved optimisation problem: the footprint front is solved here
/// ([`crate::opt::front`]), then drawn.
pub fn tradeoff_of_solution(spec: &OptSpec, sol: &Optimum) -> Result<Drawing> {
    plot::tradeoff::check_front_objective(spec)?;
    let limits = footprint_limits(spec, plot::tradeoff::MAX_GROUND_PRESSURE_KPA);
    let front = footprint_front(spec, &limits);
    plot::tradeoff::plot_front(spec, sol, &given(spec), &limits, &front)
}

/// A design-field objective (the payload) has no tornado: no terrain moves it.
fn no_tornado(spec: &OptSpec) -> Error {
    Error::input(
        &spec.problem.file,
        "objective",
        format!(
            "the tornado shows the objective's sensitivity to the terrain and design; `{}` is a design variable \
             itself, which no terrain moves",
            spec.objective.quantity.name()
        ),
    )
}

/// Draws the tornado `t` at the optimum `sol` of `spec` (or at its least-violation design).
fn draw_tornado(spec: &OptSpec, sol: &Optimum, t: &Tornado) -> Result<Drawing> {
    let at = if sol.status == crate::opt::solve::Status::Infeasible {
        "at the least-violation design"
    } else {
        "at the optimum"
    };
    plot::tornado::draw(t, &spec.problem.name, at)
}

/// The tornado of a solution, as its JSON holds it (`sensitivity.tornado`,
/// [`crate::sensitivity::tornado_at_optimum`]): the objective at the optimum with each free
/// variable (integers held) and each terrain field moved ±10 % alone.
pub fn tornado_of(solution: &crate::api::Solution) -> Result<Drawing> {
    let t = solution.tornado().ok_or_else(|| no_tornado(solution.spec()))?;
    draw_tornado(solution.spec(), solution.optimum(), t)
}

/// The figures of a solve's report: (file name, drawing, caption). The track-size figure of the
/// design at the optimum (Figs. 4–6, its own CG offset drawn too), the slip curves of the optimum
/// against the given design (Figs. 12–15), and the tornado at the optimum.
pub fn report_figures(solution: &crate::api::Solution) -> Result<Vec<(&'static str, Drawing, String)>> {
    let (spec, sol) = (solution.spec(), solution.optimum());
    let at = solution.spec().problem.clone().with_design_of(&sol.design);
    let mut out = Vec::new();
    out.push((
        "design.svg",
        plot::design::plot(&at, &size_scan(&at, &[])?)?,
        "Ground pressure, sinkage and motion resistance against track width and contact length around the optimum \
         (Eq. 1–4, 21–28)."
            .to_string(),
    ));
    let (a, b, step) = SLIP_GRID;
    let slips = slip_grid(a, b, step)?;
    let mut designs = vec![(format!("{} (optimum)", spec.problem.name), sol.design)];
    if spec.problem.design.check().is_ok() {
        designs.push(("given design".to_string(), spec.problem.design));
    }
    out.push((
        "slip.svg",
        slip_figure(&at, &Overlay::Designs(designs), &slips)?,
        "Tractive efficiency, drawbar pull and motion resistance against slip (Eq. 29–33).".to_string(),
    ));
    // A design-field objective (the payload) moves with no terrain: no tornado of it.
    if spec.objective.quantity.metric().is_some() {
        out.push((
            "tornado.svg",
            tornado_of(solution)?,
            "Each input moved ±10 % alone, integers held (docs/MODEL.md §5).".to_string(),
        ));
    }
    if reliability_curve_is_cheap(spec) {
        let curve = crate::opt::reliability::curve(&spec.problem)?;
        out.push((
            "reliability.svg",
            plot::reliability::draw(spec, &curve)?,
            "The price of reliability: each point a chance-constrained optimum at one target, verified by a fresh \
             Monte Carlo (docs/MODEL.md §5)."
                .to_string(),
        ));
    }
    Ok(out)
}

/// Whether a report draws the price-of-reliability curve of a `reliability` problem: when every
/// terrain-dependent limit is a sinkage, so that the draws take the sinkage steps of the model
/// alone (ten chance-constrained solves: 1.78 s for `sepang-robust` on an idle machine, measured
/// with `trackopt plot reliability problems/sepang-robust.json`, results/bench.md). A chance constraint on a metric that
/// needs the full model on every draw is left to `trackopt plot reliability`.
pub fn reliability_curve_is_cheap(spec: &crate::opt::spec::OptSpec) -> bool {
    spec.chance.as_ref().is_some_and(|c| matches!(c.model.path, crate::opt::chance::DrawModel::Sinkage))
}

/// `solve --plots DIR`: the trade-off front and the tornado at the optimum.
pub fn solve_plots(solution: &crate::api::Solution, dir: &Path) -> Result<String> {
    let (spec, sol) = (solution.spec(), solution.optimum());
    create_dir(dir)?;
    let mut out = String::new();
    let o = &spec.objective;
    // The trade-off front is of one terrain (a place's front is `plot coverage`); a design-field
    // objective has no tornado.
    if o.quantity.is(Metric::TractiveEfficiency)
        && o.sense == crate::opt::spec::Sense::Maximize
        && solution.place().is_none()
    {
        out.push_str(&tradeoff_of_solution(spec, sol)?.write(&dir.join("tradeoff.svg"))?.describe());
    }
    if o.quantity.metric().is_some() {
        out.push_str(&tornado_of(solution)?.write(&dir.join("tornado.svg"))?.describe());
    }
    Ok(out)
}

/// Runs `plot`: draws the figure and says where it went. An `--out` name ending in `.png` gets
/// a PNG (the SVG rasterised, [`crate::plot::png`]); `.svg` or no extension an SVG.
pub fn run(problem: Problem, kind: Kind, opts: &PlotOptions) -> Result<String> {
    run_controlled(problem, kind, opts, &crate::progress::Quiet)
}

/// [`run`] under `control` ([`plot_controlled`]).
pub fn run_controlled(
    problem: Problem,
    kind: Kind,
    opts: &PlotOptions,
    control: &dyn crate::control::Control,
) -> Result<String> {
    let path = opts.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.svg", kind.name())));
    // The coverage front as data: `--out FILE.json`.
    let json = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if kind == Kind::Coverage && json {
        crate::io::check_target(&path, crate::io::TargetKind::File)?;
        let front = coverage_front(&problem, control)?;
        crate::io::write_atomic(&path, &super::to_json(&front))?;
        return Ok(format!("wrote {} (the coverage front: {} verified solves)\n", path.display(), front.points.len()));
    }
    // A name that asks for neither SVG nor PNG is refused before any work.
    ImageFormat::of(&path)?;
    Ok(plot_controlled(&problem, kind, opts, control)?.write(&path)?.describe())
}

fn create_dir(dir: &Path) -> Result<()> {
    crate::io::create_folder(dir)
}

/// `sweep --plots DIR`: the slip figure over the sweep's grid, as `DIR/slip.svg`.
pub fn sweep_plots(problem: Problem, opts: &SweepOptions, dir: &Path) -> Result<String> {
    let slips = slip_grid(opts.grid.from, opts.grid.to, opts.grid.step)?;
    create_dir(dir)?;
    Ok(slip_figure(&problem, &Overlay::Problem, &slips)?.write(&dir.join("slip.svg"))?.describe())
}

/// `validate --plots DIR`: the validation figure, as `DIR/validation.svg`.
pub fn validate_plots(problem: &Problem, v: &crate::validate::Validation, dir: &Path) -> Result<String> {
    create_dir(dir)?;
    Ok(validation_figure(problem, v)?.write(&dir.join("validation.svg"))?.describe())
}

/// One figure of the committed set `results/figures/`.
#[derive(Clone, Copy, Debug)]
pub struct FigureSpec {
    pub file: &'static str,
    pub kind: Kind,
    /// Problem file, relative to the repository root.
    pub problem: &'static str,
    pub cg_offsets: Option<&'static [f64]>,
    pub weights: Option<&'static [f64]>,
}

const TABLE6: &str = "problems/sepang-table6.json";
const KUBOTA: &str = "problems/kubota-rc20p.json";
const MAX_TE: &str = "problems/sepang-max-te.json";
const ROBUST: &str = "problems/sepang-robust.json";
const PAYLOAD: &str = "problems/sepang-plantation-payload.json";

/// The committed figure set: every kind for the bundled problems.
pub const FIGURE_SET: [FigureSpec; 11] = [
    FigureSpec {
        file: "slip.svg",
        kind: Kind::Slip,
        problem: TABLE6,
        cg_offsets: Some(&[0.0, 0.20, 0.30]),
        weights: None,
    },
    FigureSpec {
        file: "slip-weights.svg",
        kind: Kind::Slip,
        problem: TABLE6,
        cg_offsets: None,
        weights: Some(&[11.77, 17.65, 19.62, 21.52]),
    },
    FigureSpec { file: "design.svg", kind: Kind::Design, problem: TABLE6, cg_offsets: None, weights: None },
    FigureSpec { file: "idler.svg", kind: Kind::Idler, problem: TABLE6, cg_offsets: None, weights: None },
    FigureSpec { file: "validation.svg", kind: Kind::Validation, problem: KUBOTA, cg_offsets: None, weights: None },
    FigureSpec { file: "tornado.svg", kind: Kind::Tornado, problem: TABLE6, cg_offsets: None, weights: None },
    FigureSpec { file: "tornado-optimum.svg", kind: Kind::Tornado, problem: MAX_TE, cg_offsets: None, weights: None },
    FigureSpec { file: "tradeoff.svg", kind: Kind::Tradeoff, problem: MAX_TE, cg_offsets: None, weights: None },
    FigureSpec { file: "tradeoff-grid.svg", kind: Kind::Tradeoff, problem: TABLE6, cg_offsets: None, weights: None },
    FigureSpec { file: "reliability.svg", kind: Kind::Reliability, problem: ROBUST, cg_offsets: None, weights: None },
    FigureSpec { file: "coverage.svg", kind: Kind::Coverage, problem: PAYLOAD, cg_offsets: None, weights: None },
];

/// `trackopt figures`: draws [`FIGURE_SET`] from the problems under `root` into `out`.
/// `trackopt figures [--root DIR] [--out DIR]`: [`figures`] from the bundled files (`--root`, the
/// current folder or the embedded copies: `Root::resolve`) into `out`, by
/// default `results/figures` under `--root` (or under the current folder without it).
pub fn figures_command(root: Option<&Path>, out: Option<&Path>) -> Result<String> {
    let out = out.map_or_else(|| root.unwrap_or(Path::new("")).join("results/figures"), Path::to_path_buf);
    let root = crate::api::bundled::Root::resolve(root)?;
    Ok(figures(root.path(), &out)?.0)
}

pub fn figures(root: &Path, out: &Path) -> Result<(String, Vec<PlotSummary>)> {
    // Every input is read and checked before anything is created.
    let problems =
        FIGURE_SET.iter().map(|spec| Problem::from_file(&root.join(spec.problem))).collect::<Result<Vec<_>>>()?;
    // The set is drawn into a temporary folder and swapped in whole (crate::io::write_set_with).
    let mut text = String::new();
    let mut summaries = Vec::new();
    let names: Vec<&str> = FIGURE_SET.iter().map(|spec| spec.file).collect();
    crate::io::write_set_with(out, &names, |stage| {
        for (spec, problem) in FIGURE_SET.into_iter().zip(&problems) {
            let opts = PlotOptions {
                out: None,
                cg_offsets: spec.cg_offsets.map(<[f64]>::to_vec),
                weights: spec.weights.map(<[f64]>::to_vec),
            };
            let mut s = plot(problem, spec.kind, &opts)?.write(&stage.join(spec.file))?.summary;
            s.path = out.join(spec.file);
            text.push_str(&s.describe());
            summaries.push(s);
        }
        Ok(())
    })?;
    Ok((text, summaries))
}

/// The payload-coverage front of a problem with a `place` section ([`crate::place`]), reporting
/// each integer branch decided to `control` and stopping when it asks.
pub fn coverage_front(problem: &Problem, control: &dyn crate::control::Control) -> Result<crate::place::CoverageFront> {
    let Some(mut place) = crate::place::PlaceProblem::of(problem)? else {
        return Err(Error::input(
            &problem.file,
            "place",
            "missing: `plot coverage` draws the objective against the share of a place's units, and needs a `place` \
             section (as problems/sepang-plantation-payload.json has)",
        ));
    };
    let limit = place.spec.settings.time_limit_s.map(std::time::Duration::from_secs_f64);
    crate::control::watched(control, limit, |stop| {
        place.set_stop(stop);
        control.begin("coverage: integer branches of the cover-set solves", None);
        let front = place.coverage(&|| control.step());
        stop.check("the coverage front")?;
        front
    })
}
