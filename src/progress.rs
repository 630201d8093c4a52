//! Progress of long runs, reported through a small trait that the caller implements (the binary
//! draws a bar on a terminal; the library draws nothing).

/// Receives the progress of a long run. Every method has an empty default.
pub trait Progress: Sync {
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
