//! The documentation says what is there: every flag of a subcommand's `--help` is in its
//! section of the CLI's README, every crate the docs name is a crate of the workspace, and
//! every file under `crates/` that they cite exists.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The Markdown files of the repository (its README, docs/ and each crate's README).
fn markdown_files() -> Vec<PathBuf> {
    let root = root();
    let mut files = vec![root.join("README.md")];
    for dir in [root.join("docs"), root.join("crates")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            } else if path.join("README.md").is_file() {
                files.push(path.join("README.md"));
            }
        }
    }
    files
}

/// The words `mms-…` (letters, digits, `-`, `_`) in `text`, and the path after each
/// `crates/` in it up to the first character that cannot be part of a path.
fn words_after<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find(prefix) {
        let before = rest[..at].chars().next_back();
        let tail = &rest[at..];
        let end = tail
            .find(|c: char| !(c.is_ascii_alphanumeric() || "-_./".contains(c)))
            .unwrap_or(tail.len());
        if !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            found.push(tail[..end].trim_end_matches(['.', '/']));
        }
        rest = &tail[prefix.len()..];
    }
    found
}

/// Issue 23, item 16: the docs cited a crate `mms-sweep` (and files under
/// `crates/mms-sweep/`) that does not exist.
#[test]
fn the_docs_name_only_crates_and_files_that_exist() {
    let root = root();
    let crates: Vec<String> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut wrong = Vec::new();
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        let shown = file.strip_prefix(&root).unwrap().display().to_string();
        for word in words_after(&text, "mms-") {
            // Only crate names: `mms-cli`'s subcommands and flags come after a space.
            let name = word.split(['/', '.']).next().unwrap();
            // `mms-*.whl` and the like are file patterns, not names.
            if name == "mms-" {
                continue;
            }
            if !crates.iter().any(|c| c == name) {
                wrong.push(format!("{shown}: `{name}` is not a crate of the workspace"));
            }
        }
        for path in words_after(&text, "crates/") {
            if !root.join(path).exists() {
                wrong.push(format!("{shown}: {path} does not exist"));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The long flags (`--name`) that `mms-cli SUBCOMMAND --help` lists, but `--help`.
fn help_flags(subcommand: &str) -> Vec<String> {
    let out = Command::cargo_bin("mms-cli")
        .unwrap()
        .args([subcommand, "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    let mut flags: Vec<String> = help
        .lines()
        .filter_map(|line| {
            // clap's flag lines: `  -s, --long <V>` or `      --long <V>`; descriptions
            // are indented further.
            let long = line.strip_prefix("      --").or_else(|| {
                line.strip_prefix("  -")
                    .and_then(|l| l.split_once(", --").map(|(_, r)| r))
            })?;
            Some(long.split([' ', '=', '<']).next().unwrap().to_owned())
        })
        .filter(|f| f != "help" && f != "version")
        .map(|f| format!("--{f}"))
        .collect();
    flags.dedup();
    flags
}

/// Issue 23, item 16: the README's `sweep` section lacked `--lanes`. Each subcommand's
/// section (its heading to the next) names every flag its `--help` lists.
#[test]
fn the_cli_readme_names_every_flag_of_each_subcommand() {
    let readme = std::fs::read_to_string(root().join("crates/mms-cli/README.md")).unwrap();
    let mut missing = Vec::new();
    for subcommand in ["sweep", "simulate", "validate"] {
        let heading = format!("## `mms-cli {subcommand} ");
        let start = readme
            .find(&heading)
            .unwrap_or_else(|| panic!("no section {heading}"));
        let section = &readme[start..];
        let end = section[heading.len()..]
            .find("\n## ")
            .map_or(section.len(), |e| e + heading.len());
        let section = &section[..end];
        let flags = help_flags(subcommand);
        assert!(flags.len() >= 2, "{subcommand}: {flags:?}");
        for flag in flags {
            if !section.contains(&flag) {
                missing.push(format!("{subcommand} {flag}"));
            }
        }
    }
    assert!(missing.is_empty(), "not in the README: {missing:?}");
}
