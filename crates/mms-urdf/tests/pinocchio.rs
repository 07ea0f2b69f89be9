//! The arms of `fixtures/pinocchio.json` (random 3-, 6- and 7-joint URDFs with arbitrary
//! origins and axes, a massless link between two fixed joints and a fixed tool link) against
//! Pinocchio's crba, nonLinearEffects, computeGeneralizedGravity, rnea and aba of the same
//! files, to 1e-9 relative. `fixtures/make_pinocchio_fixture.py` wrote the fixture.

use mms_core::{Manipulator, Matrix, SerialArm, Vector};
use mms_urdf::UrdfChain;
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    dof: usize,
    urdf: String,
    states: Vec<State>,
}

#[derive(Deserialize)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    bias: Vec<f64>,
    gravity: Vec<f64>,
    inverse_dynamics: Vec<f64>,
    forward_dynamics: Vec<f64>,
}

fn fixture() -> Fixture {
    let text = include_str!("fixtures/pinocchio.json");
    serde_json::from_str(text).expect("the fixture parses")
}

fn assert_close(what: &str, case: &str, got: &[f64], expected: &[f64]) {
    assert_eq!(got.len(), expected.len());
    let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= 1e-9 * scale,
            "{case}: {what}[{k}] = {g}, Pinocchio {e} (scale {scale})"
        );
    }
}

fn check<const M: usize>(case: &Case) {
    let chain = UrdfChain::parse(&case.urdf).expect("the fixture URDF converts");
    assert_eq!(chain.dof(), case.dof);
    // The spacer and the tool are merged away.
    assert!(
        chain.links.iter().any(|l| l.merged == ["tool"]),
        "{:?}",
        chain.links
    );
    let arm: SerialArm<f64, M> = chain.arm().unwrap();
    for state in &case.states {
        let v = |x: &[f64]| Vector::<f64, M>::from_column_slice(x);
        let (q, qd, qdd, tau) = (v(&state.q), v(&state.qd), v(&state.qdd), v(&state.tau));
        let h: Matrix<f64, M> = arm.mass_matrix(&q);
        let expected: Vec<f64> = state.mass_matrix.iter().flatten().copied().collect();
        let got: Vec<f64> = h.transpose().iter().copied().collect(); // row-major
        assert_close("H", &case.name, &got, &expected);
        assert_close(
            "bias",
            &case.name,
            arm.bias(&q, &qd).as_slice(),
            &state.bias,
        );
        assert_close(
            "gravity",
            &case.name,
            arm.gravity(&q).as_slice(),
            &state.gravity,
        );
        assert_close(
            "inverse dynamics",
            &case.name,
            arm.inverse_dynamics(&q, &qd, &qdd).as_slice(),
            &state.inverse_dynamics,
        );
        assert_close(
            "forward dynamics",
            &case.name,
            arm.forward_dynamics(&q, &qd, &tau).as_slice(),
            &state.forward_dynamics,
        );
    }
}

#[test]
fn dynamics_agree_with_pinocchio() {
    let fixture = fixture();
    assert_eq!(fixture.cases.len(), 3);
    for case in &fixture.cases {
        match case.dof {
            3 => check::<3>(case),
            6 => check::<6>(case),
            7 => check::<7>(case),
            other => panic!("no arm of {other} joints in this test"),
        }
    }
}
