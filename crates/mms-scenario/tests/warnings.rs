//! The paper's assumptions broken: warnings that name the assumption and the numbers.

use mms_scenario::{Assumption, Scenario};

fn load(overrides: &[&str]) -> Scenario {
    let o: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &o).expect("valid")
}

fn messages(s: &Scenario) -> Vec<String> {
    s.warnings().iter().map(ToString::to_string).collect()
}

#[test]
fn a1_unreachable_agents() {
    let s = load(&["graph.pinning.1=0"]);
    assert_eq!(
        messages(&s),
        vec!["A1: agents [1] cannot be reached from the leader in graph interval 0"]
    );
    let s = load(&["graph.pinning=[0, 0, 0, 0, 1, 0]"]);
    assert_eq!(
        messages(&s),
        vec!["A1: agents [0, 1, 2, 3] cannot be reached from the leader in graph interval 0"]
    );
    let f = s.facts();
    assert_eq!(f.graph_intervals[0].unreachable, vec![0, 1, 2, 3]);
    assert!(f.graph_intervals[0].lambda_min.abs() < 1e-12);
    assert_eq!(f.worst_estimator_bound, None);
    assert_eq!(s.estimator_bound(&s.initial_state(1, 0).a), None);
    // A zero-weight edge does not connect.
    let s = load(&["graph.pinning.1=0", "graph.edges.3=[0, 1, 0]"]);
    assert_eq!(s.warnings()[0].assumption, Assumption::A1);
    let s = load(&["graph.pinning.1=0", "graph.edges.3=[0, 1, 0.5]"]);
    assert!(s.warnings().is_empty());
}

#[test]
fn a2_beta_not_above_the_jerk() {
    let s = load(&["controller.beta=0.1"]);
    assert_eq!(
        messages(&s),
        vec!["A2: beta = 0.1 is not above sup|jerk| = 0.1163"]
    );
    assert_eq!(s.warnings()[0].assumption, Assumption::A2);
    assert_eq!(
        s.warnings()[0].message,
        "beta = 0.1 is not above sup|jerk| = 0.1163"
    );
    assert_eq!(s.facts().worst_estimator_bound, None);
    assert!(load(&["controller.beta=0.12"]).warnings().is_empty());
}

#[test]
fn alpha1_outside_the_unit_interval() {
    let s = load(&["controller.alpha1=1.5"]);
    assert_eq!(
        messages(&s),
        vec!["alpha1: 1.5 is not in (0, 1) (Theorem 1)"]
    );
    let s = load(&["controller.alpha1=1"]);
    assert_eq!(s.warnings()[0].assumption, Assumption::Alpha1);
    assert_eq!(s.alpha2(), 1.0);
}

#[test]
fn alpha2_not_the_theorems() {
    let s = load(&["controller.alpha2=0.5"]);
    assert_eq!(
        messages(&s),
        vec!["alpha2: 0.5 differs from 2 alpha1/(alpha1 + 1) = 0.3333 (Theorem 1)"]
    );
    // Given equal to the theorem's value up to rounding: no warning.
    assert!(
        load(&["controller.alpha2=0.3333333333333333"])
            .warnings()
            .is_empty()
    );
}

#[test]
fn several_at_once_in_order() {
    let s = load(&[
        "graph.pinning.1=0",
        "controller.beta=0.1",
        "controller.alpha1=2",
        "controller.alpha2=0.5",
    ]);
    let kinds: Vec<Assumption> = s.warnings().iter().map(|w| w.assumption).collect();
    assert_eq!(
        kinds,
        vec![
            Assumption::A1,
            Assumption::A2,
            Assumption::Alpha1,
            Assumption::Alpha2
        ]
    );
    assert_eq!(s.facts().warnings.len(), 4);
}
