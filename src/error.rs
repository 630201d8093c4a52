//! The tool's errors and what each means for the exit code.
//!
//! Exit codes: 0 success, 1 runtime failure (I/O while writing, a solver breakdown), 2 bad input
//! (a problem file, a data file or an argument that the tool refuses), 3 an infeasible problem.

use std::path::PathBuf;

use crate::model::ModelError;

/// Everything that can go wrong between reading a problem file and writing a report.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    /// Malformed JSON, a wrong type, an unknown or missing field.
    #[error("{}:{line}:{column}: {}{message}", file.display(), if path.is_empty() || path == "." { String::new() } else { format!("{path}: ") })]
    Json { file: PathBuf, line: usize, column: usize, path: String, message: String },
    /// A value the model or the tool refuses, named by its path in the problem file.
    #[error("{}: {message}", file.display())]
    Input { file: PathBuf, field: String, message: String },
    /// A bad data (CSV) file.
    #[error("{}:{}: {message}", file.display(), match (row, column) {
        (Some(r), Some(c)) => format!("row {r}, column {c}"),
        (Some(r), None) => format!("row {r}"),
        (None, Some(c)) => format!("column {c}"),
        (None, None) => String::from("-"),
    })]
    Data { file: PathBuf, row: Option<usize>, column: Option<String>, message: String },
    /// A bad command-line value.
    #[error("{0}")]
    Argument(String),
    /// The problem has no feasible design.
    #[error("infeasible: {0}")]
    Infeasible(String),
    /// A failure that is not the input's fault.
    #[error("{0}")]
    Runtime(String),
}

impl Error {
    /// The process exit code for this error: 1 runtime failure, 2 bad input, 3 infeasible.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Write { .. } | Error::Runtime(_) => 1,
            Error::Infeasible(_) => 3,
            _ => 2,
        }
    }

    /// Wraps a model error found while checking a problem file.
    pub fn model(file: impl Into<PathBuf>, e: ModelError) -> Error {
        Error::Input { file: file.into(), field: e.field().unwrap_or_default(), message: e.to_string() }
    }

    /// A refused value in a problem file.
    pub fn input(file: impl Into<PathBuf>, field: impl Into<String>, message: impl Into<String>) -> Error {
        let field = field.into();
        Error::Input { file: file.into(), message: format!("{field}: {}", message.into()), field }
    }
}

impl From<&Error> for std::process::ExitCode {
    fn from(e: &Error) -> std::process::ExitCode {
        std::process::ExitCode::from(e.exit_code())
    }
}

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exit_codes_follow_the_error() {
        assert_eq!(Error::Infeasible("x".into()).exit_code(), 3);
        assert_eq!(Error::Runtime("x".into()).exit_code(), 1);
        assert_eq!(Error::Argument("x".into()).exit_code(), 2);
        assert_eq!(Error::input("p.json", "design.weight_kn", "bad").exit_code(), 2);
        let code = std::process::ExitCode::from(&Error::Infeasible("x".into()));
        assert_eq!(code, std::process::ExitCode::from(3));
    }
}
