//! The one error type of the loader: a variant per kind of problem, each naming the field
//! path (`formations[1].offsets[3]`, `graph.edges[2]`, `simulation.dt`) where it applies.
//! `Display` is `<field path>: <what was expected>`.

use std::path::PathBuf;

/// A scenario that could not be read, parsed or validated.
///
/// Field paths are written as in the file: object keys joined by `.`, array indices in
/// brackets, agents 0-based (`graph[1].edges[0]`). Errors at the top level of the file use
/// the empty path, shown as `(root)`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read the file", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The text is not JSON.
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line of the offending character.
        line: usize,
        /// 1-based column of the offending character.
        column: usize,
        /// What the JSON parser expected.
        message: String,
    },
    /// An object holds the same key twice (JSON allows it; the format does not, since the
    /// second would silently win).
    #[error(
        "{}: duplicate key \"{key}\" (line {line}, column {column})",
        show(path)
    )]
    DuplicateKey {
        /// The object.
        path: String,
        /// The repeated key.
        key: String,
        /// 1-based line of the second occurrence.
        line: usize,
        /// 1-based column just after the second occurrence of the key.
        column: usize,
    },
    /// A key that the format does not have (a typo never passes silently).
    #[error("{}: unknown field \"{field}\", expected one of {}", show(path), expected.join(", "))]
    UnknownField {
        /// The object holding the key.
        path: String,
        /// The unknown key.
        field: String,
        /// The keys allowed there.
        expected: Vec<String>,
    },
    /// A required key is absent.
    #[error("{}: missing field \"{field}\"", show(path))]
    MissingField {
        /// The object that should hold the key.
        path: String,
        /// The absent key.
        field: String,
    },
    /// A value of the wrong JSON type.
    #[error("{}: expected {expected}, got {found}", show(path))]
    Type {
        /// The value.
        path: String,
        /// What the format wants there ("a number", "an integer", "an array", ...).
        expected: String,
        /// What the file has ("a string", "1.5", ...).
        found: String,
    },
    /// A string that is not one of the allowed names (`type`, `integrator`, ...).
    #[error("{}: unknown value \"{value}\", expected one of {}", show(path), expected.join(", "))]
    UnknownVariant {
        /// The value.
        path: String,
        /// The string in the file.
        value: String,
        /// The allowed names.
        expected: Vec<String>,
    },
    /// An array of the wrong length.
    #[error("{}: expected {expected}, got {found}", show(path))]
    Shape {
        /// The array.
        path: String,
        /// The expected length, with its unit and where it comes from
        /// ("2 coordinates", "6 entries (agents.count)").
        expected: String,
        /// The length in the file.
        found: usize,
    },
    /// A number outside its allowed range (`must be > 0, got -0.01`, `agent 7 out of range
    /// 0..6`).
    #[error("{}: {message}", show(path))]
    Range {
        /// The value.
        path: String,
        /// The requirement and the value.
        message: String,
    },
    /// Values that are fine alone but not together: a self-loop, a duplicate edge,
    /// `until`s not increasing, `low > high`, a formation that is not closed.
    #[error("{}: {message}", show(path))]
    Inconsistent {
        /// The value (or the innermost object holding the values).
        path: String,
        /// What is wrong, with the numbers.
        message: String,
    },
    /// A `--set key=VALUE` override that does not fit the format.
    #[error("override {key}: {message}")]
    Override {
        /// The dotted path of the override.
        key: String,
        /// What is wrong with it.
        message: String,
    },
}

/// The empty (top-level) path is shown as `(root)`.
fn show(path: &str) -> &str {
    if path.is_empty() { "(root)" } else { path }
}

impl ScenarioError {
    /// The field path the error is about (`Some("")` at the top level), the override's key
    /// for [`ScenarioError::Override`], `None` for I/O and JSON syntax errors.
    pub fn path(&self) -> Option<&str> {
        match self {
            ScenarioError::Io { .. } | ScenarioError::Syntax { .. } => None,
            ScenarioError::DuplicateKey { path, .. }
            | ScenarioError::UnknownField { path, .. }
            | ScenarioError::MissingField { path, .. }
            | ScenarioError::Type { path, .. }
            | ScenarioError::UnknownVariant { path, .. }
            | ScenarioError::Shape { path, .. }
            | ScenarioError::Range { path, .. }
            | ScenarioError::Inconsistent { path, .. } => Some(path),
            ScenarioError::Override { key, .. } => Some(key),
        }
    }
}
