//! Order of accuracy of the plant integrators (docs/model.md#sampled-data-stepping) on a smooth case: one arm, constant
//! torque, no controller, 1 s, against RK4 with a step 1/2¹⁶ s as the reference.

use mms_core::{Integrator, Planar2, integrate_held_torque};
use nalgebra::Vector2;

fn run(integrator: Integrator, substeps: u32) -> (Vector2<f64>, Vector2<f64>) {
    let arm = Planar2::<f64>::uniform();
    let (mut q, mut qd) = (Vector2::new(0.4, -0.8), Vector2::new(0.5, 1.0));
    let tau = Vector2::new(12.0, 3.0);
    integrate_held_torque(integrator, &arm, &mut q, &mut qd, &tau, 1.0, substeps);
    (q, qd)
}

fn error(integrator: Integrator, substeps: u32, reference: &(Vector2<f64>, Vector2<f64>)) -> f64 {
    let (q, qd) = run(integrator, substeps);
    ((q - reference.0).norm_squared() + (qd - reference.1).norm_squared()).sqrt()
}

/// Errors at n, 2n, 4n sub-steps and the two ratios.
fn ratios(integrator: Integrator, n: u32) -> ([f64; 3], [f64; 2]) {
    let reference = run(Integrator::Rk4, 1 << 16);
    let e = [
        error(integrator, n, &reference),
        error(integrator, 2 * n, &reference),
        error(integrator, 4 * n, &reference),
    ];
    (e, [e[0] / e[1], e[1] / e[2]])
}

#[test]
fn the_case_is_not_trivial() {
    let (q, qd) = run(Integrator::Rk4, 1 << 16);
    assert!((q - Vector2::new(0.4, -0.8)).norm() > 0.5, "q moved: {q}");
    assert!(
        (qd - Vector2::new(0.5, 1.0)).norm() > 0.5,
        "q̇ changed: {qd}"
    );
}

#[test]
fn rk4_is_fourth_order() {
    let (e, r) = ratios(Integrator::Rk4, 64);
    for ratio in r {
        assert!(
            (12.0..20.0).contains(&ratio),
            "errors {e:?}, ratios {r:?} (expected ≈ 16)"
        );
    }
    assert!(
        e[2] > 1e-12,
        "errors {e:?} must stay above the reference's own error"
    );
}

#[test]
fn semi_implicit_euler_is_first_order() {
    let (e, r) = ratios(Integrator::SemiImplicitEuler, 2048);
    for ratio in r {
        assert!(
            (1.8..2.2).contains(&ratio),
            "errors {e:?}, ratios {r:?} (expected ≈ 2)"
        );
    }
}

#[test]
fn explicit_euler_is_first_order() {
    let (e, r) = ratios(Integrator::Euler, 2048);
    for ratio in r {
        assert!(
            (1.8..2.2).contains(&ratio),
            "errors {e:?}, ratios {r:?} (expected ≈ 2)"
        );
    }
}

#[test]
fn substeps_are_equal_steps() {
    // One period of 4 sub-steps is 4 periods of one, bit for bit.
    let arm = Planar2::<f64>::uniform();
    let tau = Vector2::new(1.0, -2.0);
    for integrator in [
        Integrator::Rk4,
        Integrator::SemiImplicitEuler,
        Integrator::Euler,
    ] {
        let (mut q1, mut v1) = (Vector2::new(0.1, 0.2), Vector2::new(-0.3, 0.4));
        let (mut q2, mut v2) = (q1, v1);
        integrate_held_torque(integrator, &arm, &mut q1, &mut v1, &tau, 0.04, 4);
        for _ in 0..4 {
            integrate_held_torque(integrator, &arm, &mut q2, &mut v2, &tau, 0.01, 1);
        }
        assert_eq!((q1, v1), (q2, v2), "{integrator:?}");
    }
}

#[test]
fn semi_implicit_and_explicit_euler_by_hand() {
    let arm = Planar2::<f64>::uniform();
    let tau = Vector2::new(1.0, -2.0);
    let (q0, v0) = (Vector2::new(0.1, 0.2), Vector2::new(-0.3, 0.4));
    let acc = mms_core::Manipulator::forward_dynamics(&arm, &q0, &v0, &tau);
    let d = 0.01;
    let (mut q, mut v) = (q0, v0);
    integrate_held_torque(Integrator::Euler, &arm, &mut q, &mut v, &tau, d, 1);
    assert_eq!((q, v), (q0 + v0 * d, v0 + acc * d));
    let (mut q, mut v) = (q0, v0);
    integrate_held_torque(
        Integrator::SemiImplicitEuler,
        &arm,
        &mut q,
        &mut v,
        &tau,
        d,
        1,
    );
    let v1 = v0 + acc * d;
    assert_eq!((q, v), (q0 + v1 * d, v1));
}
