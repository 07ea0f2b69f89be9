//! A master arm as the leader (docs/model.md#master-arm): on its reference it follows it to
//! the integrator's accuracy, with RK4's fourth order in the sub-steps; a torque given for a
//! period is held over it and the rest of the path is integrated again; the path beyond
//! the horizon is integrated when it is reached.

use mms_core::{
    Drive, Integrator, Leader, Manipulator, MasterLeader, Planar2, Servo, StandardLeader, Stepping,
    TeamLeader, Vector,
};
use nalgebra::Vector2;
use std::sync::Arc;

fn circle() -> StandardLeader<f64, 2> {
    StandardLeader::Circle {
        center: Vector2::zeros(),
        radius: 30.0,
        omega: 0.05 * std::f64::consts::PI,
        joints: [0, 1],
    }
}

fn stepping(substeps: u32, duration: f64) -> Stepping<f64> {
    Stepping {
        dt: 0.01,
        substeps,
        integrator: Integrator::Rk4,
        duration,
    }
}

fn tracking(servo: Servo, substeps: u32, duration: f64) -> MasterLeader<2> {
    let r = circle().state(0.0);
    MasterLeader::new(
        Arc::new(Planar2::<f64>::uniform()),
        Drive::Track {
            reference: circle(),
            kp: 100.0,
            kd: 20.0,
        },
        servo,
        stepping(substeps, duration),
        r.position,
        r.velocity,
    )
}

/// max_k ‖q0(t_k) − q_r(t_k)‖ over the path.
fn tracking_error(m: &MasterLeader<2>) -> f64 {
    m.path()
        .iter()
        .enumerate()
        .map(|(k, s)| (s.q - circle().state(k as f64 * 0.01).position).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_master_on_its_reference_follows_it_to_fourth_order_in_the_substeps() {
    let errors: Vec<f64> = [1, 2, 4]
        .iter()
        .map(|&s| tracking_error(&tracking(Servo::Continuous, s, 5.0)))
        .collect();
    // Integration error only: the servo's exact computed torque makes the error dynamics
    // ë + kd ė + kp e = 0 from e = 0.
    eprintln!("max ‖q0 − q_r‖ for 1, 2, 4 sub-steps: {errors:?}");
    assert!(errors[0] < 1e-7, "{errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (12.0..20.0).contains(&ratio),
            "halving δ should divide the error by ≈ 16: {errors:?}"
        );
    }
}

#[test]
fn a0_is_the_forward_dynamics_at_the_instant_with_its_torque() {
    // On the reference the computed torque's forward dynamics is the reference's
    // acceleration, up to the solve's rounding: at t_0 exactly on it, later within the
    // master's integration error (≈ kp · 1e-8).
    let m = tracking(Servo::Continuous, 1, 1.0);
    assert!((m.at(0).a - circle().state(0.0).acceleration).norm() < 1e-12);
    for k in (0..=100).step_by(17) {
        let want = circle().state(k as f64 * 0.01).acceleration;
        assert!((m.at(k).a - want).norm() < 1e-5, "t_{k}");
    }
}

#[test]
fn a_sampled_servo_makes_a0_jump_and_a_continuous_one_does_not() {
    let jerk = |servo| tracking(servo, 1, 2.0).measured_jerk(200, 4.0);
    let (continuous, sampled) = (jerk(Servo::Continuous), jerk(Servo::Sampled));
    // The reference's jerk is 30 (0.05π)^3 = 0.1163.
    assert!((continuous.max - 0.1163).abs() < 1e-3, "{continuous:?}");
    assert_eq!(continuous.last_at_least_beta, None);
    assert!(sampled.max > 4.0, "{sampled:?}");
    assert!(sampled.last_at_least_beta.is_some_and(|t| t > 1.0));
}

#[test]
fn a_held_torque_is_integrated_once_and_the_rest_again() {
    let mut m = tracking(Servo::Continuous, 1, 1.0);
    let before = m.at(50);
    let tau = Vector2::new(3.0, -2.0);
    m.hold_torque(50, tau);
    assert_eq!(m.path().len(), 51, "the path after t_50 is dropped");
    let at = m.at(50);
    assert_eq!((at.q, at.qd, at.tau), (before.q, before.qd, tau));
    assert!(at.given);
    let mut leader = TeamLeader::Master(Arc::new(m.clone()));
    leader.reach(51);
    let next = leader.master().unwrap().at(51);
    // By hand: the torque held over the period from t_50's state.
    let (mut q, mut qd) = (at.q, at.qd);
    mms_core::integrate_held_torque(
        Integrator::Rk4,
        &Planar2::<f64>::uniform(),
        &mut q,
        &mut qd,
        &tau,
        0.01,
        1,
    );
    assert_eq!((next.q, next.qd), (q, qd));
    assert!(!next.given, "the drive takes over again at t_51");
}

#[test]
fn the_path_beyond_the_horizon_is_integrated_when_reached() {
    let short = tracking(Servo::Continuous, 1, 0.5);
    let long = tracking(Servo::Continuous, 1, 1.0);
    let mut leader = TeamLeader::Master(Arc::new(short));
    leader.reach(100);
    let (a, b) = (leader.master().unwrap(), &long);
    assert_eq!(a.path(), b.path());
    // A shared path is not copied where it is already long enough.
    let shared = Arc::new(long);
    let mut copy = TeamLeader::Master(Arc::clone(&shared));
    copy.reach(80);
    assert!(matches!(&copy, TeamLeader::Master(m) if Arc::ptr_eq(m, &shared)));
}

#[test]
fn an_open_loop_torque_of_gravity_holds_the_arm_still() {
    let arm = Planar2::<f64>::uniform();
    let q = Vector2::new(0.3, -0.4);
    let m = MasterLeader::new(
        Arc::new(arm),
        Drive::Torque {
            offset: arm.gravity(&q),
            amplitude: Vector::<f64, 2>::zeros(),
            frequency: 1.0,
            phase: Vector::<f64, 2>::zeros(),
        },
        Servo::Continuous,
        stepping(1, 1.0),
        q,
        Vector2::zeros(),
    );
    for s in m.path() {
        assert!((s.q - q).norm() < 1e-12 && s.qd.norm() < 1e-12, "{s:?}");
    }
}

#[test]
fn a_long_horizon_keeps_a_window_of_the_path_and_the_same_samples() {
    // Past MASTER_PATH_SAMPLES periods the path is not stored whole: each copy integrates
    // its own, keeping a window, and gives the samples of the whole path.
    let k = mms_core::MASTER_PATH_SAMPLES + 10_000;
    let duration = k as f64 * 0.01;
    let mut long = TeamLeader::Master(Arc::new(tracking(Servo::Continuous, 1, duration)));
    assert_eq!(
        long.master().unwrap().path().len(),
        1,
        "nothing integrated ahead"
    );
    let mut whole = tracking(Servo::Continuous, 1, 1.0);
    whole.extend_to(k);
    long.reach(k);
    let m = long.master().unwrap();
    assert!(m.path().len() < 2 * mms_core::MASTER_WINDOW);
    for j in [k, k - 1, 5, 0] {
        assert_eq!(m.at(j), whole.at(j), "sample {j}");
    }
    assert_eq!(m.measured_jerk(k, 4.0), whole.measured_jerk(k, 4.0));
}
