//! Progress of long runs, reported through a small trait that the caller implements (the binary
//! draws a bar on a terminal; the library draws nothing), and the caller's way to stop a run
//! ([`Progress::should_stop`]; the trait is also [`crate::control::Control`]).

/// Receives the progress of a long run, and says whether to stop it. Every method has an empty
/// default.
pub trait Progress: Sync {
    /// Whether the run should stop, and why. Asked every `crate::control::POLL` from another
    /// thread while a run is going (`crate::control::watched`); `None` (the default): go on.
    fn should_stop(&self) -> Option<StopReason> {
        None
    }
    /// A run of `total` steps (`None`: unknown) called `label` begins.
    fn begin(&self, _label: &str, _total: Option<u64>) {}
    /// `done` steps are done.
    fn set(&self, _done: u64) {}
    /// One more step is done.
    fn step(&self) {}
    /// The run is over.
    fn finish(&self) {}
}

/// No progress report.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl Progress for Quiet {}

/// Why a run stopped before its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The run's time limit (`solver.time_limit_s`, `--time-limit`) was reached.
    TimeLimit,
    /// The caller asked it to stop (Ctrl-C, `KeyboardInterrupt`, a Rust caller's flag).
    Interrupted,
}

impl StopReason {
    pub(crate) fn code(self) -> u8 {
        match self {
            StopReason::TimeLimit => 1,
            StopReason::Interrupted => 2,
        }
    }
    pub(crate) fn of(code: u8) -> Option<StopReason> {
        match code {
            1 => Some(StopReason::TimeLimit),
            2 => Some(StopReason::Interrupted),
            _ => None,
        }
    }
}
