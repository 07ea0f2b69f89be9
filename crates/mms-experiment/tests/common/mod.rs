//! What the integration tests share: the repository's scenarios, loaded by file name.

use mms_scenario::Scenario;
use std::path::Path;

/// `scenarios/<file>` of the repository with the `--set` overrides `overrides`.
pub fn scenario(file: &str, overrides: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let overrides: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    Scenario::from_path_with_overrides(&path, &overrides).unwrap()
}
