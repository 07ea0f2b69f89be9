//! The n-link planar arm: with two links it is the paper's arm, and any planar arm equals
//! the serial arm built from it (two independent algorithms).

mod common;
use common::planar2_strategy;
use mms_core::{ArmError, Manipulator, Matrix, Planar2, PlanarArm, PlanarLink, SerialArm, Vector};
use nalgebra::Vector2;
use proptest::prelude::*;

fn vector<const M: usize>(range: f64) -> impl Strategy<Value = Vector<f64, M>> {
    proptest::array::uniform::<_, M>(-range..range).prop_map(Vector::<f64, M>::from)
}

fn planar_strategy<const M: usize>() -> impl Strategy<Value = PlanarArm<f64, M>> {
    (
        proptest::array::uniform::<_, M>((0.1f64..3.0, 0.1f64..10.0, -0.5f64..1.5, 0.001f64..2.0)),
        0.0f64..20.0,
    )
        .prop_map(|(links, g)| {
            let links = links.map(|(l, m, f, i)| PlanarLink::new(l, m, f * l, i));
            PlanarArm::new(links, g).unwrap()
        })
}

/// |a − b| ≤ tol · (1 + max |entry|), entrywise over vectors or matrices.
fn close<const R: usize, const C: usize>(
    a: &nalgebra::SMatrix<f64, R, C>,
    b: &nalgebra::SMatrix<f64, R, C>,
    tol: f64,
) -> bool {
    let scale = 1.0 + a.amax().max(b.amax());
    (a - b).amax() <= tol * scale
}

/// All five quantities of `a` and `b` agree to `tol` (forward dynamics relative to cond H).
fn same_dynamics<const M: usize>(
    a: &impl Manipulator<f64, M>,
    b: &impl Manipulator<f64, M>,
    q: &Vector<f64, M>,
    qd: &Vector<f64, M>,
    v: &Vector<f64, M>,
    tol: f64,
) -> Result<(), TestCaseError> {
    let (ha, hb): (Matrix<f64, M>, Matrix<f64, M>) = (a.mass_matrix(q), b.mass_matrix(q));
    prop_assert!(close(&ha, &hb, tol), "H: {ha} vs {hb}");
    let (x, y) = (a.bias(q, qd), b.bias(q, qd));
    prop_assert!(close(&x, &y, tol), "bias: {x} vs {y}");
    let (x, y) = (a.gravity(q), b.gravity(q));
    prop_assert!(close(&x, &y, tol), "gravity: {x} vs {y}");
    let (x, y) = (a.inverse_dynamics(q, qd, v), b.inverse_dynamics(q, qd, v));
    prop_assert!(close(&x, &y, tol), "inverse dynamics: {x} vs {y}");
    let (x, y) = (a.forward_dynamics(q, qd, v), b.forward_dynamics(q, qd, v));
    let eig = nalgebra::DMatrix::from_column_slice(M, M, ha.as_slice()).symmetric_eigenvalues();
    let cond = eig.max() / eig.min();
    prop_assert!(
        close(&x, &y, tol * cond),
        "forward dynamics: {x} vs {y}, cond {cond}"
    );
    Ok(())
}

#[test]
fn the_uniform_two_link_arm_is_planar2() {
    let paper = Planar2::<f64>::uniform();
    let planar = PlanarArm::from_planar2(&paper).unwrap();
    let serial = planar.to_serial();
    for (q, qd, v) in [
        ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),
        ([0.3, -1.1], [1.5, -2.0], [4.0, 7.0]),
        ([2.5, 0.9], [-3.0, 0.2], [-10.0, 1.0]),
    ] {
        let (q, qd, v) = (Vector2::from(q), Vector2::from(qd), Vector2::from(v));
        same_dynamics(&paper, &planar, &q, &qd, &v, 1e-12).unwrap();
        same_dynamics(&paper, &serial, &q, &qd, &v, 1e-12).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn two_link_planar_and_serial_arms_are_planar2(
        paper in planar2_strategy(), q in vector::<2>(10.0), qd in vector::<2>(10.0),
        v in vector::<2>(100.0)
    ) {
        let planar = PlanarArm::from_planar2(&paper).unwrap();
        same_dynamics(&paper, &planar, &q, &qd, &v, 1e-12)?;
        same_dynamics(&paper, &planar.to_serial(), &q, &qd, &v, 1e-12)?;
    }

    #[test]
    fn three_link_planar_arm_is_its_serial_arm(
        arm in planar_strategy::<3>(), q in vector::<3>(10.0), qd in vector::<3>(10.0),
        v in vector::<3>(100.0)
    ) {
        same_dynamics(&arm, &arm.to_serial(), &q, &qd, &v, 1e-12)?;
    }

    #[test]
    fn six_link_planar_arm_is_its_serial_arm(
        arm in planar_strategy::<6>(), q in vector::<6>(10.0), qd in vector::<6>(10.0),
        v in vector::<6>(100.0)
    ) {
        same_dynamics(&arm, &arm.to_serial(), &q, &qd, &v, 1e-12)?;
    }
}

#[test]
fn one_link_planar_arm_is_a_pendulum() {
    let arm = PlanarArm::new([PlanarLink::new(1.0, 2.0, 0.4, 0.1)], 9.81).unwrap();
    let q = Vector::<f64, 1>::new(0.7);
    assert!((arm.mass_matrix(&q)[(0, 0)] - (0.1 + 2.0 * 0.16)).abs() < 1e-15);
    assert!((arm.gravity(&q)[0] - 2.0 * 9.81 * 0.4 * 0.7f64.cos()).abs() < 1e-14);
    let serial: SerialArm<f64, 1> = arm.to_serial();
    assert!((serial.gravity(&q)[0] - arm.gravity(&q)[0]).abs() < 1e-14);
}

#[test]
fn invalid_planar_arms_are_rejected_with_the_link_named() {
    let good = PlanarLink::new(1.0, 1.0, 0.5, 0.1);
    let bad_mass = PlanarLink { mass: 0.0, ..good };
    let err = PlanarArm::new([good, bad_mass], 9.81).unwrap_err();
    assert_eq!(err, ArmError::NonPositiveMass { link: 2, mass: 0.0 });
    assert_eq!(err.to_string(), "link 2: mass must be > 0, got 0");
    let bad_inertia = PlanarLink {
        inertia: -0.1,
        ..good
    };
    assert_eq!(
        PlanarArm::new([bad_inertia, good], 9.81)
            .unwrap_err()
            .to_string(),
        "link 1: inertia is not positive definite"
    );
    let bad_length = PlanarLink {
        length: -1.0,
        ..good
    };
    assert_eq!(
        PlanarArm::new([good, good, bad_length], 9.81)
            .unwrap_err()
            .to_string(),
        "link 3: length must be >= 0, got -1"
    );
    let nan_com = PlanarLink {
        com: f64::NAN,
        ..good
    };
    assert_eq!(
        PlanarArm::new([nan_com], 9.81).unwrap_err().to_string(),
        "link 1: com is not finite"
    );
    assert_eq!(
        PlanarArm::new([good], f64::NAN).unwrap_err(),
        ArmError::NonFiniteGravity
    );
}
