//! Every example in `scenarios/` loads, round-trips through its canonical JSON, and builds.

use mms_scenario::{Assumption, Scenario};
use std::path::PathBuf;

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn examples() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .expect("scenarios/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_example_loads_round_trips_and_builds() {
    let files = examples();
    assert!(
        files.len() >= 10,
        "expected at least 10 examples, found {files:?}"
    );
    for path in files {
        let s = Scenario::from_path(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        assert_eq!(
            s.name,
            stem,
            "{}: name should match the file name",
            path.display()
        );
        let again = Scenario::from_value(s.to_value())
            .unwrap_or_else(|e| panic!("{}: round trip: {e}", path.display()));
        assert_eq!(again, s, "{}", path.display());
        let facts = serde_json::to_value(s.facts()).expect("facts serialise");
        assert_eq!(facts["n"], s.agents(), "{}", path.display());
    }
}

#[test]
fn only_the_corollary1_robustness_and_sampled_master_examples_warn() {
    for path in examples() {
        let s = Scenario::from_path(&path).expect("loads");
        let warnings = s.warnings();
        if s.name == "corollary1-unpinned" {
            assert_eq!(warnings.len(), 1, "{warnings:?}");
            assert_eq!(warnings[0].assumption, Assumption::A1);
            assert_eq!(
                warnings[0].to_string(),
                "A1: agents [1] cannot be reached from the leader in graph interval 0"
            );
            assert_eq!(s.facts().worst_estimator_bound, None);
        } else if s.name == "master-slave-sampled" {
            // Its servo is sampled: the estimate before the run says A2 may break (the sweep
            // measures that it does).
            assert_eq!(warnings.len(), 1, "{warnings:?}");
            assert_eq!(warnings[0].assumption, Assumption::A2);
            assert!(warnings[0].message.contains("sampled"), "{warnings:?}");
        } else if s.imperfections.is_some() {
            // The robustness studies break the ideal plant or network on purpose, and say so;
            // never A1 or A2.
            assert!(!warnings.is_empty(), "{}", path.display());
            assert!(
                warnings
                    .iter()
                    .all(|w| !matches!(w.assumption, Assumption::A1 | Assumption::A2)),
                "{}: {warnings:?}",
                path.display()
            );
        } else {
            assert!(warnings.is_empty(), "{}: {warnings:?}", path.display());
            assert!(
                s.facts().worst_estimator_bound.is_some(),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn the_switching_example_keeps_a1_in_every_interval() {
    let s = Scenario::from_path(&scenarios_dir().join("switching.json")).expect("loads");
    let facts = s.facts();
    assert_eq!(facts.graph_intervals.len(), 3);
    let spans: Vec<(f64, Option<f64>)> = facts
        .graph_intervals
        .iter()
        .map(|g| (g.start, g.end))
        .collect();
    assert_eq!(
        spans,
        vec![(0.0, Some(10.0)), (10.0, Some(25.0)), (25.0, None)]
    );
    for g in &facts.graph_intervals {
        assert!(g.unreachable.is_empty());
        assert!(g.lambda_min > 0.0);
    }
}

#[test]
fn the_paper_implicit_example_differs_from_the_paper_only_in_name_and_discretization() {
    let implicit =
        Scenario::from_path(&scenarios_dir().join("paper-implicit.json")).expect("loads");
    let mut paper = Scenario::paper();
    paper.name = implicit.name.clone();
    paper.description = implicit.description.clone();
    paper.simulation.discretization = mms_core::Discretization::ImplicitLocal;
    assert_eq!(paper, implicit);
}

#[test]
fn the_large_ring_examples_are_generated_as_described() {
    for (file, n, pinned) in [
        ("ring-1000.json", 1000, 200),
        ("ring-10000.json", 10_000, 100),
    ] {
        let s = Scenario::from_path(&scenarios_dir().join(file)).expect("loads");
        let g = &s.facts().graph_intervals[0];
        assert_eq!(
            (g.edges, g.degree_min, g.degree_max, g.pinned),
            (n, 2, 2, pinned),
            "{file}"
        );
        assert!(g.unreachable.is_empty() && g.lambda_min > 0.0, "{file}");
        assert_eq!(s.formations[0].offsets.len(), n);
    }
}
