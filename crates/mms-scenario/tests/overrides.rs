//! `dotted.path=VALUE` overrides, applied before validation.

use mms_core::Discretization;
use mms_scenario::{Assumption, LeaderSpec, Scenario, ScenarioError};

fn load(overrides: &[&str]) -> Result<Scenario, ScenarioError> {
    let o: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &o)
}

fn override_error(overrides: &[&str]) -> (String, String) {
    match load(overrides) {
        Err(ScenarioError::Override { key, message }) => (key, message),
        other => panic!("{overrides:?}: expected an override error, got {other:?}"),
    }
}

#[test]
fn numbers_strings_and_json_values() {
    let s = load(&[
        "simulation.dt=0.001",
        "sweep.runs=10",
        "simulation.discretization=implicit-local",
    ])
    .expect("valid");
    assert_eq!(s.simulation.dt, 0.001);
    assert_eq!(s.periods(), 50_000);
    assert_eq!(s.sweep.runs, 10);
    assert_eq!(s.simulation.discretization, Discretization::ImplicitLocal);

    let s = load(&["leader={\"type\": \"constant\", \"position\": [1, 2]}"]).expect("valid");
    assert_eq!(
        s.leader,
        LeaderSpec::Constant {
            position: vec![1.0, 2.0]
        }
    );

    let s = load(&["initial.a.uniform=[-1, 1]", "name=other"]).expect("valid");
    assert_eq!(
        s.initial.a,
        mms_scenario::InitialValueSpec::Uniform {
            low: -1.0,
            high: 1.0
        }
    );
    assert_eq!(s.name, "other");
}

#[test]
fn array_indices_in_both_spellings() {
    let dotted = load(&["formations.0.until=10"]).expect("valid");
    let bracket = load(&["formations[0].until=10"]).expect("valid");
    assert_eq!(dotted, bracket);
    assert_eq!(dotted.formations[0].until, Some(10.0));
    assert_eq!(dotted.dwell_intervals()[0].end, 10.0);

    let s = load(&["graph.pinning.1=0"]).expect("valid");
    assert_eq!(s.graph[0].pinning[1], 0.0);
    assert_eq!(s.warnings()[0].assumption, Assumption::A1);

    let s = load(&[
        "formations[1].offsets[0][1]=1.5",
        "formations[1].offsets[5][1]=1.9641016151377544",
    ])
    .expect("valid");
    assert_eq!(s.formations[1].offsets[0][1], 1.5);

    let s = load(&["graph.edges.3=[1, 2, 0.5]"]).expect("append at the end");
    assert_eq!(s.graph[0].edges.len(), 4);
}

#[test]
fn optional_keys_of_the_format_can_be_added() {
    let s = load(&["controller.alpha2=0.5"]).expect("valid");
    assert_eq!(s.controller.alpha2, Some(0.5));
    assert_eq!(s.alpha2(), 0.5);
    assert_eq!(
        s.warnings()[0].to_string(),
        "alpha2: 0.5 differs from 2 alpha1/(alpha1 + 1) = 0.3333 (Theorem 1)"
    );
    let s = load(&["leader.center=[1, 1]"]).expect("valid");
    assert!(matches!(s.leader, LeaderSpec::Circle { ref center, .. } if center == &vec![1.0, 1.0]));
    // null removes an optional key.
    assert_eq!(
        load(&["controller.alpha2=0.5", "controller.alpha2=null"])
            .expect("valid")
            .controller
            .alpha2,
        None
    );
}

#[test]
fn paths_outside_the_format_are_errors_naming_them() {
    let (key, message) = override_error(&["controller.alhpa1=0.3"]);
    assert_eq!(key, "controller.alhpa1");
    assert_eq!(
        message,
        "unknown field \"alhpa1\" in controller, expected one of alpha1, alpha2, beta, phi, psi"
    );
    assert_eq!(
        load(&["controller.alhpa1=0.3"])
            .expect_err("error")
            .to_string(),
        "override controller.alhpa1: unknown field \"alhpa1\" in controller, expected one of alpha1, alpha2, beta, phi, psi"
    );

    let (_, message) = override_error(&["nonsense=1"]);
    assert!(
        message.starts_with("unknown field \"nonsense\" in the top level, expected one of name,"),
        "{message}"
    );

    let (_, message) = override_error(&["formations.5.until=3"]);
    assert_eq!(message, "index 5 out of range: formations has 3 entries");

    let (_, message) = override_error(&["simulation.dt.x=1"]);
    assert_eq!(message, "simulation.dt is a number, it has no entry \"x\"");

    let (_, message) = override_error(&["graph.0.until=3"]);
    assert_eq!(message, "graph is an object, it has no entry \"0\"");

    let (_, message) = override_error(&["leader.position=[0, 0]"]);
    assert_eq!(
        message,
        "unknown field \"position\" in leader, expected one of type, radius, omega, center, joints"
    );

    let (key, message) = override_error(&["simulation.dt"]);
    assert_eq!(
        (key.as_str(), message.as_str()),
        ("simulation.dt", "expected dotted.path=VALUE")
    );

    let (_, message) = override_error(&["formations[x].until=1"]);
    assert!(message.starts_with("not a path"), "{message}");
    let (_, message) = override_error(&["=1"]);
    assert!(message.starts_with("not a path"), "{message}");
}

#[test]
fn overridden_values_are_validated_like_the_file() {
    let e = load(&["simulation.dt=-0.01"]).expect_err("invalid");
    assert_eq!(e.to_string(), "simulation.dt: must be > 0, got -0.01");
    let e = load(&["simulation.dt=fast"]).expect_err("invalid");
    assert_eq!(
        e.to_string(),
        "simulation.dt: expected a number, got a string"
    );
    let e = load(&["simulation.dt=-1e-7"]).expect_err("invalid");
    assert_eq!(e.to_string(), "simulation.dt: must be > 0, got -1e-7");
    let e = load(&["simulation.duration=2.5e-320"]).expect_err("invalid");
    assert_eq!(
        e.to_string(),
        "simulation.duration: must be >= simulation.dt = 0.01, got 2.5e-320"
    );
    // An integral float is an integer.
    assert_eq!(load(&["sweep.runs=10.0"]).expect("valid").sweep.runs, 10);
    let e = load(&["agents.count=7"]).expect_err("invalid");
    assert_eq!(e.path(), Some("graph.pinning"));
}

#[test]
fn overrides_of_a_file() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/switching.json");
    let s = Scenario::from_path_with_overrides(&path, &["graph[1].pinning[0]=0".to_owned()])
        .expect("valid");
    let w = s.warnings();
    assert_eq!(w.len(), 1);
    assert_eq!(
        w[0].to_string(),
        "A1: agents [0, 1, 2, 3, 4, 5] cannot be reached from the leader in graph interval 1"
    );
    // Graph 0 still satisfies A1: the estimator bound at t0 = 0 exists.
    assert!(s.facts().worst_estimator_bound.is_some());
}

/// Issue 23, item 10: a VALUE that begins as JSON does but is not valid JSON, or a number
/// out of range, is said to be so; it used to be taken as a string, and the field then said
/// "got a string".
#[test]
fn values_that_are_not_valid_json_are_named_as_such() {
    let (key, message) = override_error(&["simulation.dt=1e400"]);
    assert_eq!(key, "simulation.dt");
    assert!(
        message.starts_with("the value 1e400 is a number out of range (beyond ±1.8e308)"),
        "{message}"
    );
    let (key, message) = override_error(&["leader={\"type\":"]);
    assert_eq!(key, "leader");
    assert!(
        message.starts_with("the value {\"type\": is not valid JSON (EOF while parsing"),
        "{message}"
    );
    for bad in ["[1, 2", "-", "0.01.2", "\"open"] {
        let (_, message) = override_error(&[&format!("simulation.dt={bad}")]);
        assert!(message.contains("not valid JSON"), "{bad}: {message}");
    }
    // Bare words are strings, as before; a quoted string is a string too.
    assert!(load(&["simulation.discretization=implicit-local"]).is_ok());
    assert!(load(&["simulation.discretization=\"implicit-local\""]).is_ok());
    assert_eq!(
        mms_scenario::override_value("a word").unwrap(),
        serde_json::json!("a word")
    );
}

/// Issue 23, item 3: both spellings of an index have one canonical form, so that a grid can
/// tell that `formations.0.until` and `formations[0].until` are one field.
#[test]
fn paths_have_one_canonical_spelling() {
    use mms_scenario::canonical_path;
    for (path, want) in [
        ("formations.0.until", "formations[0].until"),
        ("formations[0].until", "formations[0].until"),
        (" graph[1].pinning.5 ", "graph[1].pinning[5]"),
        ("controller.beta", "controller.beta"),
        ("agents.arms.2[1]", "agents.arms[2][1]"),
    ] {
        assert_eq!(canonical_path(path).as_deref(), Some(want), "{path}");
    }
    for bad in ["", "a..b", "a[x]", "a[0"] {
        assert_eq!(canonical_path(bad), None, "{bad:?}");
    }
}
