//! The owned simulation and the network step (docs/model.md#sampled-data-stepping, #errors-and-settle-times): the two-phase step, torques
//! overridden by the caller, errors recorded at t_{k+1} against what is in force then.

mod common;
use common::*;
use mms_core::*;
use nalgebra::Vector2;

fn arm() -> Planar2<f64> {
    Planar2::uniform()
}

/// (q, q̇) of one arm after one 10 ms RK4 period with τ held, by the integrator alone.
fn integrate(q: Vector2<f64>, qd: Vector2<f64>, tau: Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
    let (mut q, mut qd) = (q, qd);
    integrate_held_torque(Integrator::Rk4, &arm(), &mut q, &mut qd, &tau, 0.01, 1);
    (q, qd)
}

fn close(a: Vector2<f64>, b: Vector2<f64>) -> bool {
    (a - b).norm() <= 1e-12 * (1.0 + a.norm())
}

#[test]
fn step_is_control_then_advance() {
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let mut one = paper_sim(disc, 0.01);
        draw_initial(&mut one, 4, 2);
        let mut two = one.clone();
        for _ in 0..300 {
            let e1 = one.step().unwrap();
            two.control();
            let e2 = two.advance().unwrap();
            assert_eq!(e1, e2);
        }
        assert_eq!((one.q(), one.qd(), one.a()), (two.q(), two.qd(), two.a()));
    }
}

#[test]
fn the_plant_follows_the_held_torque() {
    let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
    draw_initial(&mut sim, 1, 0);
    for _ in 0..50 {
        let (q0, qd0) = (sim.q().to_vec(), sim.qd().to_vec());
        sim.control();
        let tau = sim.tau().to_vec();
        sim.advance().unwrap();
        for i in 0..6 {
            let (q, qd) = integrate(q0[i], qd0[i], tau[i]);
            assert!(close(sim.q()[i], q) && close(sim.qd()[i], qd), "agent {i}");
        }
    }
}

#[test]
fn an_overridden_torque_is_the_one_applied() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 1, 0);
    let mut reference = sim.clone();
    let (q0, qd0) = (sim.q()[3], sim.qd()[3]);
    sim.control();
    let own = Vector2::new(5.0, -1.0);
    sim.tau_mut()[3] = own;
    sim.advance().unwrap();
    let (q, qd) = integrate(q0, qd0, own);
    assert!(close(sim.q()[3], q) && close(sim.qd()[3], qd));
    // The other agents and every estimator are as under the law.
    reference.step().unwrap();
    for i in (0..6).filter(|&i| i != 3) {
        assert_eq!(sim.q()[i], reference.q()[i]);
    }
    assert_eq!(sim.a(), reference.a());
}

/// `advance` integrates whatever is in `tau`, also when `control` has not run: on a fresh
/// simulation `tau` is zero and the arms fall under gravity.
#[test]
fn advance_without_control_integrates_the_given_torque() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 1, 0);
    let (q0, qd0) = (sim.q().to_vec(), sim.qd().to_vec());
    assert!(sim.tau().iter().all(|t| *t == Vector2::zeros()));
    sim.advance().unwrap();
    for i in 0..6 {
        let (q, qd) = integrate(q0[i], qd0[i], Vector2::zeros());
        assert!(
            close(sim.q()[i], q) && close(sim.qd()[i], qd),
            "agent {i}: {} vs {}",
            sim.qd()[i],
            qd
        );
    }
}

/// A new state set between `control` and `advance` is integrated with the held torques, not
/// with the stale commands' accelerations.
#[test]
fn set_state_after_control_is_integrated_with_the_held_torque() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 1, 0);
    sim.control();
    let tau = sim.tau().to_vec();
    let (q0, qd0, a0): (Vec<_>, Vec<_>, Vec<_>) = (
        sim.q().iter().map(|q| q * 0.5).collect(),
        sim.qd().iter().map(|v| -v).collect(),
        sim.a().to_vec(),
    );
    sim.set_state(0, &q0, &qd0, &a0);
    sim.advance().unwrap();
    for i in 0..6 {
        let (q, qd) = integrate(q0[i], qd0[i], tau[i]);
        assert!(close(sim.q()[i], q) && close(sim.qd()[i], qd), "agent {i}");
    }
}

/// Holding one period's torques over a second period (control once, advance twice): the
/// second period starts from the new state, so its first RK4 stage must be evaluated there.
#[test]
fn torque_held_over_two_periods() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 1, 0);
    sim.control();
    let tau = sim.tau().to_vec();
    sim.advance().unwrap();
    let (q1, qd1) = (sim.q().to_vec(), sim.qd().to_vec());
    sim.advance().unwrap();
    for i in 0..6 {
        let (q, qd) = integrate(q1[i], qd1[i], tau[i]);
        assert!(close(sim.q()[i], q) && close(sim.qd()[i], qd), "agent {i}");
    }
}

#[test]
fn errors_are_recorded_at_the_next_instant_against_what_is_in_force_then() {
    let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
    draw_initial(&mut sim, 1, 5);
    let formations = paper_formations();
    let leader = paper_leader();
    for _ in 0..1501 {
        let e = sim.step().unwrap();
        let k = sim.period();
        let t = k as f64 * 0.01;
        let s = if k < 1500 { 0 } else { 1 };
        let eta = &formations[s].1;
        let x0 = leader.state(t);
        // docs/model.md#errors-and-settle-times, computed here.
        let (q, qd, a) = (sim.q(), sim.qd(), sim.a());
        let mean: Vector2<f64> = (0..6).map(|i| q[i] - eta[i]).sum::<Vector2<f64>>() / 6.0;
        let centroid: Vector2<f64> = q.iter().sum::<Vector2<f64>>() / 6.0;
        let max = |f: &dyn Fn(usize) -> f64| (0..6).map(f).fold(0.0, f64::max);
        let expected = [
            max(&|i| (q[i] - eta[i] - mean).norm()),
            (centroid - x0.position).norm(),
            max(&|i| (qd[i] - x0.velocity).norm()),
            max(&|i| (a[i] - x0.acceleration).norm()),
            max(&|i| (q[i] - eta[i] - x0.position).norm()),
        ];
        for (m, (got, want)) in e.values().iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want),
                "k = {k}, metric {m}: {got} vs {want}"
            );
        }
        assert_eq!(sim.errors(), e);
    }
}

#[test]
fn periods_and_time_by_multiplication() {
    let sim = paper_sim(Discretization::Explicit, 0.01);
    assert_eq!(sim.stepping().periods(), 5000);
    assert_eq!(sim.stepping().time(1500), 15.0);
    assert_eq!(stepping(0.001, 50.0).periods(), 50000);
    assert_eq!(stepping(0.03, 1.0).periods(), 33);
}

#[test]
fn a_non_finite_state_is_reported_with_the_agent() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 1, 0);
    sim.control();
    sim.tau_mut()[4] = Vector2::new(f64::NAN, 0.0);
    let err = sim.advance().unwrap_err();
    assert_eq!(err.agent, 4);
    assert_eq!(err.time, 0.01);
}
