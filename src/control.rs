//! Stopping a long run: a time limit and cancellation (Ctrl-C in the binary, `KeyboardInterrupt`
//! in Python, any flag of a Rust caller), through one trait.
//!
//! The trait is [`Control`] (the same trait as [`crate::progress::Progress`]: the progress
//! report and [`Control::should_stop`]). A caller implements `should_stop`; the library asks it
//! every [`POLL`] from a watcher thread ([`watched`]) while a run is going, together with the
//! run's time limit, and passes what it says to the hot loops as a [`Stop`]: one atomic load per
//! check, made in every swarm and simplex evaluation, every SQP iteration, before every integer
//! branch, every Monte Carlo chunk and sensitivity sample block, every calibration start and
//! every map cell. What a stopped run returns is each command's own (see `Error::Interrupted`,
//! `Error::TimeLimit` and the `time_limit` status of a solve).
//!
//! ```
//! use std::sync::atomic::{AtomicBool, Ordering};
//! use trackopt::control::{Control, StopReason};
//!
//! /// Stops a run when another thread sets the flag.
//! struct Flag(AtomicBool);
//! impl Control for Flag {
//!     fn should_stop(&self) -> Option<StopReason> {
//!         self.0.load(Ordering::Relaxed).then_some(StopReason::Interrupted)
//!     }
//! }
//! let stop = Flag(AtomicBool::new(true));
//! let problem = trackopt::Problem::from_path("problems/sepang-max-te.json")?;
//! let err = trackopt::solve(&problem, &Default::default(), &stop).unwrap_err();
//! assert!(matches!(err, trackopt::Error::Interrupted(_)));
//! # Ok::<(), trackopt::Error>(())
//! ```

use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use crate::progress::{Progress as Control, StopReason};

/// How often the watcher asks [`Control::should_stop`] (and looks at the clock).
pub const POLL: Duration = Duration::from_millis(2);

/// The stop request the hot loops check: shared by every clone, never set again once set (the
/// first reason wins). [`Stop::default`] is a fresh request nobody sets.
#[derive(Clone, Debug, Default)]
pub struct Stop(Arc<AtomicU8>);

/// Two handles are equal when they are the same request.
impl PartialEq for Stop {
    fn eq(&self, other: &Stop) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Stop {
    /// A fresh request.
    pub fn new() -> Stop {
        Stop::default()
    }
    /// Asks every holder to stop, for `reason` (a later reason does not replace the first).
    pub fn request(&self, reason: StopReason) {
        let _ = self.0.compare_exchange(0, reason.code(), Ordering::Release, Ordering::Relaxed);
    }
    /// Whether a stop was requested (one relaxed atomic load: cheap enough for every evaluation).
    #[inline]
    pub fn stopped(&self) -> bool {
        self.0.load(Ordering::Relaxed) != 0
    }
    /// Why, if a stop was requested.
    pub fn reason(&self) -> Option<StopReason> {
        StopReason::of(self.0.load(Ordering::Acquire))
    }
    /// `Err` when a stop was requested: the time limit, or an interruption naming `what` was
    /// stopped.
    pub fn check(&self, what: &str) -> crate::error::Result<()> {
        match self.reason() {
            None => Ok(()),
            Some(r) => Err(stopped_error(r, what)),
        }
    }
}

/// The error of a run stopped while doing `what`.
pub fn stopped_error(reason: StopReason, what: &str) -> crate::error::Error {
    match reason {
        StopReason::TimeLimit => crate::error::Error::TimeLimit(what.to_string()),
        StopReason::Interrupted => crate::error::Error::Interrupted(what.to_string()),
    }
}

/// A time limit in seconds, checked: finite and > 0 (`field` names it in the error).
pub fn time_limit(seconds: f64, field: &str) -> std::result::Result<Duration, String> {
    if seconds.is_finite() && seconds > 0.0 && seconds <= 1e9 {
        Ok(Duration::from_secs_f64(seconds))
    } else {
        Err(format!("{field} = {seconds} is outside the allowed range (0, 1e9] seconds"))
    }
}

/// The time limit of a problem's runs (`solver.time_limit_s`), checked.
pub fn problem_time_limit(problem: &crate::problem::Problem) -> crate::error::Result<Option<Duration>> {
    match problem.raw.solver.as_ref().and_then(|s| s.time_limit_s) {
        None => Ok(None),
        Some(t) => time_limit(t, "solver.time_limit_s")
            .map(Some)
            .map_err(|m| crate::error::Error::input(&problem.file, "solver.time_limit_s", m)),
    }
}

/// Runs `work` with a [`Stop`] that a watcher thread sets when `control` asks to stop or when
/// `limit` has passed (polled every [`POLL`]). The watcher ends as soon as `work` returns.
pub fn watched<T>(control: &dyn Control, limit: Option<Duration>, work: impl FnOnce(&Stop) -> T) -> T {
    let stop = Stop::new();
    let deadline = limit.map(|l| Instant::now() + l);
    let done = AtomicBool::new(false);
    if control.should_stop().is_some_and(|r| {
        stop.request(r);
        true
    }) {
        return work(&stop);
    }
    std::thread::scope(|s| {
        let watcher = s.spawn(|| loop {
            if done.load(Ordering::Acquire) {
                break;
            }
            if let Some(r) = control.should_stop() {
                stop.request(r);
                break;
            }
            let now = Instant::now();
            let wait = match deadline {
                Some(d) if now >= d => {
                    stop.request(StopReason::TimeLimit);
                    break;
                }
                Some(d) => (d - now).min(POLL),
                None => POLL,
            };
            std::thread::park_timeout(wait);
        });
        let out = work(&stop);
        done.store(true, Ordering::Release);
        watcher.thread().unpark();
        out
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_reason_wins_and_every_clone_sees_it() {
        let s = Stop::new();
        let t = s.clone();
        assert!(!t.stopped() && t.reason().is_none() && t.check("x").is_ok());
        s.request(StopReason::TimeLimit);
        s.request(StopReason::Interrupted);
        assert_eq!(t.reason(), Some(StopReason::TimeLimit));
        assert!(matches!(t.check("x"), Err(crate::error::Error::TimeLimit(_))));
    }

    #[test]
    fn the_watcher_sets_the_time_limit_and_ends_with_the_work() {
        let started = Instant::now();
        let reason = watched(&crate::progress::Quiet, Some(Duration::from_millis(20)), |stop| {
            while !stop.stopped() {
                std::thread::sleep(Duration::from_millis(1));
            }
            stop.reason()
        });
        assert_eq!(reason, Some(StopReason::TimeLimit));
        assert!(started.elapsed() >= Duration::from_millis(20));
        // Without a limit and a quiet control, nothing stops the work.
        assert_eq!(watched(&crate::progress::Quiet, None, |stop| stop.reason()), None);
    }

    #[test]
    fn time_limits_are_checked() {
        assert!(time_limit(0.05, "t").is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(time_limit(bad, "solver.time_limit_s").unwrap_err().contains("solver.time_limit_s"));
        }
    }
}
