//! `mms-cli validate` on generated teams: it prints what the generators made (edges,
//! degrees, pinned agents, λmin and the bound on λmax from the sparse set-up), and a bad
//! generator field exits 2 naming it.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn mms() -> Command {
    Command::cargo_bin("mms-cli").unwrap()
}

#[test]
fn validate_prints_what_the_generators_made() {
    for (file, needles) in [
        (
            "ring-1000.json",
            &[
                "n = 1000",
                "1000 edges, degree 2..2, 200 pinned",
                "A1 holds",
            ][..],
        ),
        (
            "ring-10000.json",
            &["n = 10000", "10000 edges, degree 2..2, 100 pinned"][..],
        ),
    ] {
        let out = mms().arg("validate").arg(scenario(file)).assert().success();
        let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
        for needle in needles.iter().chain(&[
            "λmin",
            "(shift-invert Lanczos with certified shifts, ",
            "Cholesky factors; λmin ∈ (",
            "λmax ≤ 5.0000 (Gershgorin bound)",
        ]) {
            assert!(
                text.contains(needle),
                "{file}: validate lacks {needle}:\n{text}"
            );
        }
    }
    let out = mms()
        .arg("validate")
        .arg(scenario("paper.json"))
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(text.contains("3 edges, degree 0..2, 3 pinned"), "{text}");
}

#[test]
fn validate_says_when_a_large_team_breaks_a1() {
    let out = mms()
        .arg("validate")
        .arg(scenario("ring-1000.json"))
        .args(["--set", "graph.pinning={\"first\": 0}"])
        .assert()
        .success();
    let text = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    for needle in [
        "unreachable from the leader: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, …] (1000 in all) (A1 FAILS)",
        "1000 edges, degree 2..2, 0 pinned",
        "λmin 0.000000 (A1 fails: exactly 0)",
    ] {
        assert!(text.contains(needle), "validate lacks {needle}:\n{text}");
    }
}

#[test]
fn a_bad_generator_field_exits_2_naming_it() {
    let out = mms()
        .arg("validate")
        .arg(scenario("ring-1000.json"))
        .args(["--set", "graph.pinning.every=0"])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("graph.pinning.every: expected a positive integer, got 0"),
        "{err}"
    );
    let out = mms()
        .arg("validate")
        .arg(scenario("ring-1000.json"))
        .args([
            "--set",
            "graph.ring=null",
            "--set",
            "graph.grid={\"rows\": 10, \"cols\": 10}",
        ])
        .assert()
        .code(2);
    let err = String::from_utf8(out.get_output().stderr.clone()).unwrap();
    assert!(
        err.contains("graph.grid: rows × cols = 10 × 10 = 100 agents, but agents.count = 1000"),
        "{err}"
    );
}
