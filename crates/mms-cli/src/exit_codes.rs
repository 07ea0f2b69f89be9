//! The process's exit codes, and which errors map to which.

use mms_scenario::ScenarioError;

/// How `mms-cli` ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExitCode {
    /// Done (a scenario's warnings do not change this).
    Success,
    /// An internal failure: I/O while writing output, a worker pool that cannot start.
    Failure,
    /// Bad input: flags, the scenario, an initial-state file, an output path that cannot be
    /// used. Nothing is written.
    BadInput,
    /// Interrupted (Ctrl-C) before the work was done; nothing written.
    Interrupted,
}

impl From<ExitCode> for std::process::ExitCode {
    fn from(code: ExitCode) -> Self {
        match code {
            ExitCode::Success => std::process::ExitCode::SUCCESS,
            ExitCode::Failure => std::process::ExitCode::from(1),
            ExitCode::BadInput => std::process::ExitCode::from(2),
            ExitCode::Interrupted => std::process::ExitCode::from(130),
        }
    }
}

/// Input that cannot be used (exit code 2), with the message to show.
#[derive(Debug)]
pub struct BadInput(pub String);

impl core::fmt::Display for BadInput {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

impl ExitCode {
    /// The code for an error: bad input anywhere in the chain → 2, otherwise 1.
    pub fn of(error: &anyhow::Error) -> ExitCode {
        let bad = error
            .chain()
            .any(|e| e.is::<BadInput>() || e.is::<ScenarioError>());
        if bad {
            ExitCode::BadInput
        } else {
            ExitCode::Failure
        }
    }
}
