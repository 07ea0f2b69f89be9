//! Loading a scenario for a subcommand: the file, the `--set` overrides, its warnings.

use crate::cli::ScenarioArgs;
use anyhow::Result;
use mms_scenario::Scenario;

/// The scenario of `args`, validated with its overrides (a bad one is a
/// [`mms_scenario::ScenarioError`]: exit code 2).
pub fn scenario(args: &ScenarioArgs) -> Result<Scenario> {
    Ok(Scenario::from_path_with_overrides(
        &args.scenario,
        &args.overrides,
    )?)
}

/// Prints the scenario's warnings (broken assumptions) to stderr.
pub fn warn(scenario: &Scenario) {
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
}
