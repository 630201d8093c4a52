//! The tool's errors and what each means for the exit code.
//!
//! Exit codes: 0 success, 1 runtime failure (I/O while writing, a solver breakdown), 2 bad input
//! (a problem file, a data file or an argument that the tool refuses), 3 an infeasible problem,
//! 124 a time limit reached by a command with no partial result, 130 interrupted (Ctrl-C).

use std::path::PathBuf;

use crate::model::ModelError;

/// Everything that can go wrong between reading a problem file and writing a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A bad feature of a GeoJSON layer: the file, the feature (1-based index and its unit name
    /// when known) and the field (a property, `geometry`).
    #[error("{}: feature {index}{}, field {field}: {message}", file.display(), match name {
        Some(n) => format!(" (`{n}`)"),
        None => String::new(),
    })]
    Feature { file: PathBuf, index: usize, name: Option<String>, field: String, message: String },
    /// A bad command-line value.
    #[error("{0}")]
    Argument(String),
    /// A bad value of a call's parameter: the parameter as the call that was given it names it, its
    /// value and what is allowed. The library names its own parameters (an options struct's field,
    /// a function's argument); each face renames them to its terms with [`Error::renamed`] (the
    /// command line to its flags, Python to its keywords). Another parameter named in `allowed`
    /// is written in backticks, and renamed with it. Shown as `name = value: allowed`, or as a
    /// command line writes it, `--flag value: allowed`, when the name is a flag.
    #[error("{parameter}{} {value}: {allowed}", if parameter.starts_with("--") { "" } else { " =" })]
    Parameter { parameter: String, value: String, allowed: String },
    /// The problem has no feasible design.
    #[error("infeasible: {0}")]
    Infeasible(String),
    /// A failure that is not the input's fault.
    #[error("{0}")]
    Runtime(String),
    /// The run was stopped by its caller (Ctrl-C) while doing what the message names; nothing was
    /// written. Exit code 130 (128 + SIGINT).
    #[error("interrupted: stopped {0}; nothing was written")]
    Interrupted(String),
    /// The time limit was reached by a run that has no partial result to give (every command but
    /// `solve`, which returns its best design with status `time_limit`); nothing was written.
    /// Exit code 124 (as `timeout(1)`).
    #[error("time limit reached: stopped {0}; nothing was written")]
    TimeLimit(String),
}

impl Error {
    /// The process exit code for this error: 1 runtime failure, 2 bad input, 3 infeasible.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Write { .. } | Error::Runtime(_) => 1,
            Error::Infeasible(_) => 3,
            Error::Interrupted(_) => 130,
            Error::TimeLimit(_) => 124,
            _ => 2,
        }
    }

    /// Wraps a model error found while checking a problem file.
    pub fn model(file: impl Into<PathBuf>, e: ModelError) -> Error {
        Error::Input { file: file.into(), field: e.field().unwrap_or_default(), message: e.to_string() }
    }

    /// A refused value in a problem file.
    #[cfg_attr(not(feature = "internal"), visibility::make(pub(crate)))]
    pub fn input(file: impl Into<PathBuf>, field: impl Into<String>, message: impl Into<String>) -> Error {
        let field = field.into();
        // A user's key inside the path is echoed at most as an excerpt.
        Error::Input { file: file.into(), message: format!("{}: {}", excerpt(&field), message.into()), field }
    }
}

impl Error {
    /// A bad `value` of the parameter `parameter`, with what is `allowed` (see
    /// [`Error::Parameter`]).
    pub fn parameter(parameter: impl Into<String>, value: impl std::fmt::Display, allowed: impl Into<String>) -> Error {
        Error::Parameter { parameter: parameter.into(), value: value.to_string(), allowed: allowed.into() }
    }

    /// The error with its parameters named in the caller's terms: `rename` maps a parameter's
    /// name to the caller's (`None`: keep it). It renames the parameter of an
    /// [`Error::Parameter`] and each other parameter its text names in backticks; every other
    /// error is returned as it is.
    ///
    /// ```
    /// let e = trackopt::Error::parameter("to", 0.3, "must not be below `from` = 0.5");
    /// let flag = |p: &str| Some(format!("--{}", p.replace('_', "-")));
    /// assert_eq!(e.to_string(), "to = 0.3: must not be below `from` = 0.5");
    /// assert_eq!(e.renamed(&flag).to_string(), "--to 0.3: must not be below `--from` = 0.5");
    /// ```
    pub fn renamed(self, rename: &dyn Fn(&str) -> Option<String>) -> Error {
        match self {
            Error::Parameter { parameter, value, allowed } => {
                let mut out = String::with_capacity(allowed.len());
                let mut parts = allowed.split('`');
                out.push_str(parts.next().unwrap_or_default());
                for (k, part) in parts.enumerate() {
                    // Odd pieces sit between backticks.
                    let inside = k % 2 == 0;
                    let is_name = inside && !part.is_empty() && part.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
                    out.push('`');
                    match rename(part).filter(|_| is_name) {
                        Some(n) => out.push_str(&n),
                        None => out.push_str(part),
                    }
                }
                let parameter = rename(&parameter).unwrap_or(parameter);
                Error::Parameter { parameter, value, allowed: out }
            }
            e => e,
        }
    }

    /// The message as the binary prints it: [`tidy`] over the error's text, so that no number
    /// prints as hundreds of digits and no echoed name runs on.
    pub fn message(&self) -> String {
        tidy(&self.to_string())
    }
}

/// The longest echoed name (a key, a cell) kept whole, in characters.
pub const EXCERPT_CHARS: usize = 60;

/// `s` itself when it has at most `EXCERPT_CHARS` characters, else its first
/// `EXCERPT_CHARS` characters and "…": for names and cells a user wrote, echoed in messages.
///
/// Control characters in it are written as escapes (`printable`): an echoed name never carries
/// an ESC sequence to the terminal.
pub fn excerpt(s: &str) -> String {
    match s.char_indices().nth(EXCERPT_CHARS) {
        None => printable(s).into_owned(),
        Some((i, _)) => format!("{}…", printable(&s[..i])),
    }
}

pub use crate::model::error::{metres_hint, METRES_HINT};

/// The first control character in `s` (C0 such as NUL, BEL, ESC, and DEL and C1), if any.
pub fn control_char(s: &str) -> Option<char> {
    s.chars().find(|c| c.is_control())
}

/// `s` with every control character written as its escape (`\u{1b}` for ESC), so that no text
/// from an input (a file name, a label) carries one into a terminal, an SVG or a report.
pub fn printable(s: &str) -> std::borrow::Cow<'_, str> {
    if control_char(s).is_none() {
        return std::borrow::Cow::Borrowed(s);
    }
    std::borrow::Cow::Owned(
        s.chars().map(|c| if c.is_control() { c.escape_unicode().to_string() } else { c.to_string() }).collect(),
    )
}

/// A message with every plain decimal longer than 16 characters (Rust prints `1e308` as 309
/// digits) rewritten in the shortest exponent form that reads back to the same f64 (`1e308`,
/// `1e-300`), every `backquoted` span shortened by [`excerpt`], and every control character but a
/// line break and a tab written as its escape (`printable`).
pub fn tidy(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(4096));
    let mut rest = msg;
    while let Some(c) = rest.chars().next() {
        if c == '`' {
            if let Some(end) = rest[1..].find('`') {
                out.push('`');
                out.push_str(&excerpt(&rest[1..1 + end]));
                out.push('`');
                rest = &rest[end + 2..];
                continue;
            }
        }
        if c.is_ascii_digit() {
            let len = rest.find(|ch: char| !(ch.is_ascii_digit() || ch == '.')).unwrap_or(rest.len());
            let token = &rest[..len];
            match token.parse::<f64>() {
                Ok(v) if len > 16 && v.is_finite() => out.push_str(&format!("{v:e}")),
                _ => out.push_str(token),
            }
            rest = &rest[len..];
            continue;
        }
        if c.is_control() && c != '\n' && c != '\t' {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
        rest = &rest[c.len_utf8()..];
    }
    out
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
    fn messages_are_compact() {
        let huge = format!("design.weight_kn = {} is outside the allowed range (0, 1000]", 1e308);
        assert!(huge.len() > 300);
        assert_eq!(tidy(&huge), "design.weight_kn = 1e308 is outside the allowed range (0, 1000]");
        assert_eq!(tidy(&format!("x = {}", 1e-300)), "x = 1e-300");
        assert_eq!(tidy(&format!("x = {}", 1.5e-7)), "x = 0.00000015");
        assert_eq!(tidy("slip 0.1 and 19.62 kN at line 12"), "slip 0.1 and 19.62 kN at line 12");
        let key = "k".repeat(1_000_000);
        let t = tidy(&format!("unknown metric `{key}`; valid names: `a`, `b`"));
        assert_eq!(t, format!("unknown metric `{}…`; valid names: `a`, `b`", "k".repeat(EXCERPT_CHARS)));
        assert_eq!(excerpt("short"), "short");
        assert_eq!(excerpt("a\u{1b}[31mb\u{7}"), "a\\u{1b}[31mb\\u{7}");
        assert_eq!(tidy("x\u{1b}y\nz\u{0}"), "x\\u{1b}y\nz\\u{0}");
        assert_eq!(printable("plain"), "plain");
        assert_eq!(control_char("a\u{9b}b"), Some('\u{9b}'));
        assert_eq!(excerpt(&"é".repeat(61)).chars().count(), EXCERPT_CHARS + 1);
    }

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
