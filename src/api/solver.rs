//! [`Solver`]: [`crate::solve`] as a builder, with the seed, the time limit and the progress
//! report (and the stop request) set by name.

use std::time::Duration;

use super::{solve, Solution, SolveOptions};
use crate::error::{Error, Result};
use crate::problem::Problem;
use crate::progress::{Progress, Quiet};

/// A solve of one problem, configured step by step; [`Solver::solve`] runs it.
///
/// ```
/// use std::time::Duration;
/// use trackopt::{Problem, Quiet, Solver, Status};
///
/// let problem = Problem::from_path("problems/sepang-max-te.json")?;
/// let solution = Solver::new(&problem).seed(3).time_limit(Duration::from_secs(60)).progress(&Quiet).solve()?;
/// assert!(matches!(solution.status(), Status::Optimal | Status::HeuristicOptimal));
/// // The same seed gives the same optimum, bit for bit.
/// let again = Solver::new(&problem).seed(3).solve()?;
/// assert_eq!(again.design(), solution.design());
/// # Ok::<(), trackopt::Error>(())
/// ```
///
/// A run stops when its [`Progress`] asks ([`Progress::should_stop`]): with
/// [`Error::Interrupted`] when the caller interrupts it, and at the time limit with the best
/// design found so far and [`Status::TimeLimit`](crate::Status::TimeLimit).
#[derive(Clone, Copy)]
pub struct Solver<'a> {
    problem: &'a Problem,
    seed: Option<u64>,
    time_limit: Option<Duration>,
    progress: &'a dyn Progress,
}

impl<'a> Solver<'a> {
    /// A solve of `problem` with its own `solver` section: its seed and time limit (if any), and
    /// no progress report.
    pub fn new(problem: &'a Problem) -> Solver<'a> {
        Solver { problem, seed: None, time_limit: None, progress: &Quiet }
    }

    /// The seed of the search, over `solver.seed`: the same seed gives the same result.
    pub fn seed(self, seed: u64) -> Solver<'a> {
        Solver { seed: Some(seed), ..self }
    }

    /// The wall-time limit, over `solver.time_limit_s`: when it is reached, the solve returns the
    /// best design found so far with status `time_limit`. A zero limit is refused by
    /// [`Solver::solve`].
    pub fn time_limit(self, limit: Duration) -> Solver<'a> {
        Solver { time_limit: Some(limit), ..self }
    }

    /// Where the progress goes, and who may ask the run to stop (a Ctrl-C flag, a GUI button).
    pub fn progress(self, progress: &'a dyn Progress) -> Solver<'a> {
        Solver { progress, ..self }
    }

    /// The options these settings give [`crate::solve`].
    pub fn options(&self) -> SolveOptions {
        SolveOptions { seed: self.seed, time_limit_s: self.time_limit.map(|d| d.as_secs_f64()) }
    }

    /// Runs the solve ([`crate::solve`]).
    pub fn solve(self) -> Result<Solution> {
        if self.time_limit == Some(Duration::ZERO) {
            return Err(Error::parameter("time_limit", "0 s", "must be a positive duration"));
        }
        solve(self.problem, &self.options(), self.progress)
    }
}

impl std::fmt::Debug for Solver<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field("problem", &self.problem.name)
            .field("seed", &self.seed)
            .field("time_limit", &self.time_limit)
            .finish_non_exhaustive()
    }
}
