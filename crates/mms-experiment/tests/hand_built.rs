//! A scenario built or edited in code (its fields are public) never makes the experiment
//! panic: `Experiment::new` gives the loader's error for a value the file format would
//! refuse, and what it accepts runs.

use mms_experiment::{Experiment, SweepOptions};
use mms_scenario::{EdgeSpec, InitialValueSpec, LeaderSpec, Scenario};
use proptest::prelude::*;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

/// The paper for 0.05 s.
fn paper() -> Scenario {
    Scenario::from_json_with_overrides(
        mms_scenario::PAPER_JSON,
        &["simulation.duration=0.05".to_owned()],
    )
    .unwrap()
}

/// Numbers a hand-built field may hold, the file format's refusals among them.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(1e300),
        -10.0..10.0f64,
    ]
}

/// One edit of a field, by hand.
#[derive(Clone, Debug)]
enum Edit {
    Count(usize),
    Edge(usize, usize, f64),
    Pinning(usize),
    Offsets(usize, usize),
    Beta(f64),
    Alpha1(f64),
    Dt(f64),
    Duration(f64),
    Substeps(u32),
    Initial(f64, f64),
    PerJoint(usize),
    Circle(f64, usize),
    Tolerance(f64),
    Runs(u64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0usize..9).prop_map(Edit::Count),
        (0usize..9, 0usize..9, number()).prop_map(|(i, j, w)| Edit::Edge(i, j, w)),
        (0usize..9).prop_map(Edit::Pinning),
        (0usize..9, 0usize..4).prop_map(|(n, m)| Edit::Offsets(n, m)),
        number().prop_map(Edit::Beta),
        number().prop_map(Edit::Alpha1),
        number().prop_map(Edit::Dt),
        number().prop_map(Edit::Duration),
        (0u32..5).prop_map(Edit::Substeps),
        (number(), number()).prop_map(|(a, b)| Edit::Initial(a, b)),
        (0usize..4).prop_map(Edit::PerJoint),
        (number(), 0usize..4).prop_map(|(r, j)| Edit::Circle(r, j)),
        number().prop_map(Edit::Tolerance),
        (0u64..4).prop_map(Edit::Runs),
    ]
}

fn apply(s: &mut Scenario, e: &Edit) {
    match *e {
        Edit::Count(n) => s.agents.count = n,
        Edit::Edge(i, j, weight) => s.graph[0].edges.push(EdgeSpec { i, j, weight }),
        Edit::Pinning(n) => s.graph[0].pinning = vec![1.0; n],
        Edit::Offsets(n, m) => s.formations[0].offsets = vec![vec![0.0; m]; n],
        Edit::Beta(b) => s.controller.beta = b,
        Edit::Alpha1(a) => s.controller.alpha1 = a,
        Edit::Dt(dt) => s.simulation.dt = dt,
        Edit::Duration(d) => s.simulation.duration = d,
        Edit::Substeps(k) => s.simulation.substeps = k,
        Edit::Initial(low, high) => s.initial.q = InitialValueSpec::Uniform { low, high },
        Edit::PerJoint(m) => s.initial.qd = InitialValueSpec::PerJoint(vec![(0.0, 1.0); m]),
        Edit::Circle(radius, j) => {
            s.leader = LeaderSpec::Circle {
                radius,
                omega: 0.1,
                center: vec![0.0; 2],
                joints: [0, j],
            }
        }
        Edit::Tolerance(t) => s.settle.formation = t,
        Edit::Runs(r) => s.sweep.runs = r,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn a_hand_built_scenario_is_an_error_or_runs(edits in proptest::collection::vec(edit(), 1..4)) {
        let mut s = paper();
        for e in &edits {
            apply(&mut s, e);
        }
        // Run only where the edits left a short horizon (NaN periods are not short).
        let short = (s.simulation.duration / s.simulation.dt)
            .partial_cmp(&50.0)
            .is_some_and(|o| o.is_le());
        match Experiment::new(s.clone()) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(experiment) => {
                // What the loader would accept: it loads back to itself.
                prop_assert_eq!(Scenario::from_value(s.to_value()).ok(), Some(s.clone()));
                if short && s.simulation.substeps <= 4 {
                    let options = SweepOptions {
                        runs: Some(2),
                        seed: Some(1),
                        threads: NonZeroUsize::new(1),
                        lanes: None,
                    };
                    let _ = experiment.sweep(options, &|| {}, &AtomicBool::new(false));
                }
            }
        }
    }
}

#[test]
fn the_error_names_the_field_the_loader_would_name() {
    let mut s = paper();
    s.formations[0].offsets.pop();
    let e = Experiment::new(s).unwrap_err();
    assert_eq!(
        e.to_string(),
        "formations[0].offsets: expected 6 offsets (agents.count), got 5"
    );
    let mut s = paper();
    s.graph[0].edges.push(EdgeSpec {
        i: 0,
        j: 17,
        weight: 1.0,
    });
    assert!(
        Experiment::new(s)
            .unwrap_err()
            .to_string()
            .starts_with("graph.edges[3]"),
    );
    let mut s = paper();
    s.controller.beta = f64::NAN;
    assert!(Experiment::new(s).is_err());
}
