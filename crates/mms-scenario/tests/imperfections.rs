//! The `imperfections` block: every key validated with its field path; each imperfection
//! is a warning naming the assumption of the paper it breaks; neutral values warn of nothing.

use mms_scenario::{Assumption, Scenario};

fn load(set: &str) -> Result<Scenario, mms_scenario::ScenarioError> {
    Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &[set.to_owned()])
}

fn error(set: &str) -> String {
    load(set).expect_err(set).to_string()
}

#[test]
fn bad_values_are_errors_with_field_paths() {
    for (set, want) in [
        (
            "imperfections.noise={\"q\": -0.1}",
            "imperfections.noise.q: must be >= 0, got -0.1",
        ),
        (
            "imperfections.packet_loss=1",
            "imperfections.packet_loss: must be in [0, 1)",
        ),
        (
            "imperfections.packet_loss=-0.5",
            "imperfections.packet_loss: must be >= 0",
        ),
        ("imperfections.delay=2.5", "imperfections.delay:"),
        ("imperfections.delay=-1", "imperfections.delay:"),
        (
            "imperfections.torque_limit=[10, 0]",
            "imperfections.torque_limit[1]: must be > 0, got 0",
        ),
        (
            "imperfections.torque_limit=[10, 5, 1]",
            "imperfections.torque_limit: expected 2 coordinates, got 3",
        ),
        (
            "imperfections.torque_limit=[[1, 1], [1, 1]]",
            "imperfections.torque_limit: expected 6 rows",
        ),
        (
            "imperfections.disturbance={\"type\": \"sinusoid\", \"amplitude\": [1], \"frequency\": 1}",
            "imperfections.disturbance.amplitude: expected 2 coordinates, got 1",
        ),
        (
            "imperfections.disturbance={\"type\": \"square\", \"amplitude\": [1, 1], \"frequency\": 1}",
            "imperfections.disturbance.type: unknown value \"square\", expected one of sinusoid",
        ),
        (
            "imperfections.plant={\"mismatch\": {\"relative\": 1.5}}",
            "imperfections.plant.mismatch.relative: must be < 1",
        ),
        ("imperfections.lag=3", "unknown field \"lag\""),
    ] {
        let e = error(set);
        assert!(e.contains(want), "{set}: {e}");
    }
}

#[test]
fn each_imperfection_names_the_assumption_it_breaks() {
    for (set, assumption) in [
        (
            "imperfections.plant={\"mismatch\": {\"relative\": 0.2}}",
            Assumption::ExactModel,
        ),
        (
            "imperfections.torque_limit=[50, 20]",
            Assumption::UnlimitedTorque,
        ),
        (
            "imperfections.disturbance={\"type\": \"sinusoid\", \"amplitude\": [1, 1], \"frequency\": 1}",
            Assumption::NoDisturbance,
        ),
        (
            "imperfections.noise={\"q\": 0.01, \"qd\": 0.01}",
            Assumption::ExactMeasurement,
        ),
        ("imperfections.delay=3", Assumption::IdealCommunication),
        (
            "imperfections.packet_loss=0.1",
            Assumption::IdealCommunication,
        ),
    ] {
        let s = load(set).unwrap();
        let w = s.warnings();
        assert_eq!(w.len(), 1, "{set}: {w:?}");
        assert_eq!(w[0].assumption, assumption, "{set}");
        assert_eq!(
            Scenario::from_value(s.to_value()).unwrap(),
            s,
            "{set}: round trip"
        );
    }
    let neutral = load(
        "imperfections={\"plant\": {\"mismatch\": {\"relative\": 0}}, \"noise\": {\"q\": 0, \"qd\": 0}, \"delay\": 0, \"packet_loss\": 0}",
    )
    .unwrap();
    assert!(neutral.warnings().is_empty());
    assert!(neutral.imperfections.unwrap().is_neutral());
}

/// `torque_limit: "urdf"` clips each agent's torques at its URDF file's effort limits, keeps
/// its short form in the canonical JSON, and is an error naming the agent or the joint where
/// an arm has no such limit.
#[test]
fn torque_limit_urdf_takes_the_files_effort_limits() {
    let ur5 =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/ur5-team.json");
    let set = ["imperfections={\"torque_limit\": \"urdf\"}".to_owned()];
    let s = Scenario::from_path_with_overrides(&ur5, &set).unwrap();
    let limit = s
        .imperfections
        .as_ref()
        .unwrap()
        .torque_limit
        .as_ref()
        .unwrap();
    for i in 0..6 {
        assert_eq!(
            limit.of(i).unwrap(),
            [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
        );
    }
    assert_eq!(s.to_value()["imperfections"]["torque_limit"], "urdf");
    assert_eq!(Scenario::from_value(s.to_value()).unwrap(), s);
    // The paper's planar arms have no file to take limits from.
    let e = error("imperfections={\"torque_limit\": \"urdf\"}");
    assert!(e.contains("imperfections.torque_limit"), "{e}");
    assert!(e.contains("agent 0's arm is not a urdf arm"), "{e}");
    let e = error("imperfections={\"torque_limit\": \"file\"}");
    assert!(e.contains("expected \"urdf\""), "{e}");
}
