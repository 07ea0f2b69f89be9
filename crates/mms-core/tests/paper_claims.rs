//! The paper's claims (docs/model.md#claims-of-the-paper-reproduced) as mms reproduces them on the paper's scenario at its 10 ms
//! sampling period.

mod common;
use common::*;
use mms_core::*;
use nalgebra::Vector2;

const TOL: [f64; 5] = [0.05; 5];

/// q̄_i = q_i − η_i − x0 and q̄̇_i = q̇_i − v0 for every agent at the simulation's t_k, with the
/// formation and leader in force at t_k.
fn tracking_errors(sim: &PaperSim) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    let net = sim.network();
    let t = sim.time();
    let eta = net.formations.at(t, net.stepping.dt);
    let x0 = sim.leader().state(t);
    (0..6)
        .map(|i| (sim.q()[i] - eta[i] - x0.position, sim.qd()[i] - x0.velocity))
        .collect()
}

#[test]
fn implicit_local_settles_every_metric_in_every_dwell_interval() {
    for run in 0..20 {
        let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
        draw_initial(&mut sim, 1, run);
        let (settle, tail) = run_with_settle(&mut sim, TOL);
        for (s, times) in settle.iter().enumerate() {
            for (m, time) in times.iter().enumerate() {
                let metric = Metric::ALL[m].name();
                assert!(
                    time.is_some(),
                    "run {run}: {metric} not settled in dwell interval {s}; tail max {:?}",
                    tail[s]
                );
            }
        }
        // Settled well within the interval, not at its last instants; intervals 1 and 2
        // are 20 s and 15 s long.
        for (s, times) in settle.iter().enumerate() {
            let length = [15.0, 20.0, 15.0][s];
            for time in times.iter().flatten() {
                assert!(
                    *time < length - 1.0,
                    "run {run}, interval {s}: settle times {times:?}"
                );
            }
        }
    }
}

/// The plain sampled-data law at 10 ms chatters: docs/model.md#discretisations measured e_V of 1.5–2.4 rad/s at the
/// end of the dwell intervals on an independent model. This is the explicit scheme's
/// honest behaviour at the paper's period, not a defect of mms.
#[test]
fn explicit_at_10_ms_chatters_in_velocity() {
    for run in 0..3 {
        let mut sim = paper_sim(Discretization::Explicit, 0.01);
        draw_initial(&mut sim, 1, run);
        let (_, tail) = run_with_settle(&mut sim, TOL);
        for (s, row) in tail.iter().enumerate() {
            let ev = row[Metric::Velocity as usize];
            assert!(
                (0.3..10.0).contains(&ev),
                "run {run}, interval {s}: e_V residual {ev}"
            );
            // Formation is still held to a few mm (docs/model.md#sampled-data-stepping: 5–7e-3).
            assert!(
                row[Metric::Formation as usize] < 0.05,
                "run {run}, interval {s}: {row:?}"
            );
        }
    }
    // Same runs with implicit-local: the velocity residual is two orders smaller.
    let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
    draw_initial(&mut sim, 1, 0);
    let (_, tail) = run_with_settle(&mut sim, TOL);
    for row in &tail {
        assert!(row[Metric::Velocity as usize] < 0.05, "{row:?}");
    }
}

/// Remark 5: F0 and F1 share their second components b_si, so at the switch t = 15 the second
/// components of q̄_i (and all of q̄̇_i, which η does not enter) move only as much as in any
/// period; the first components jump by −Δη_i = ∓1 for agents 0, 2, 3, 5 (and not for 1, 4).
#[test]
fn remark_5_no_jump_in_the_second_components_at_the_switch() {
    let formations = paper_formations();
    let (f0, f1) = (&formations[0].1, &formations[1].1);
    for run in 0..5 {
        let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
        draw_initial(&mut sim, 1, run);
        let mut history = Vec::new();
        while sim.period() < 1500 {
            sim.step().expect("finite");
            if sim.period() >= 1498 {
                history.push(tracking_errors(&sim));
            }
        }
        let (before, at_14_99, at_15) = (&history[0], &history[1], &history[2]);
        for i in 0..6 {
            let (prev, last, next) = (before[i], at_14_99[i], at_15[i]);
            let jump = next.0 - last.0;
            let ordinary = last.0 - prev.0;
            // Component 2: the same size as the change over an ordinary period.
            assert!(
                jump[1].abs() < 1e-2 && jump[1].abs() <= 10.0 * ordinary[1].abs() + 1e-3,
                "run {run}, agent {i}: q̄ jumps by {jump} at t = 15, by {ordinary} the period before"
            );
            // Velocity: no jump in either component.
            let vjump = next.1 - last.1;
            assert!(
                vjump.norm() < 2e-2,
                "run {run}, agent {i}: q̄̇ jumps by {vjump}"
            );
            // Component 1 jumps by −Δη.
            let d_eta = f1[i] - f0[i];
            assert_eq!(d_eta[1], 0.0);
            assert!(
                (jump[0] + d_eta[0]).abs() < 1e-2,
                "run {run}, agent {i}: q̄₁ jumps by {}, expected {}",
                jump[0],
                -d_eta[0]
            );
            let expected_jump = if [0, 2, 3, 5].contains(&i) { 1.0 } else { 0.0 };
            assert!((jump[0].abs() - expected_jump).abs() < 1e-2);
        }
    }
}

/// Corollary 1: without A1 (agent 1, which has no neighbours, unpinned) agent 1 never tracks;
/// its law reduces to q̈_r = a_1 with a_1 frozen at its initial value. The others still do.
///
/// Left to itself agent 1 spins up (q̇ beyond 100 rad/s by t ≈ 40 s); with the torque held
/// over 10 ms its plant integration then leaves the finite numbers in some runs (t ≈ 42–47 s),
/// which the step reports as `Diverged { agent: 1 }`. The other agents, which do not hear
/// agent 1, are not affected and are stepped on.
#[test]
fn corollary_1_unreachable_agent_does_not_track() {
    for run in 0..5 {
        let mut sim = paper_sim_with(
            Discretization::ImplicitLocal,
            0.01,
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        );
        draw_initial(&mut sim, 1, run);
        let a1 = sim.a()[1];
        let mut closest_after_15s = f64::INFINITY;
        let mut diverged = false;
        for _ in 0..5000 {
            match sim.step() {
                Ok(_) => {}
                Err(d) => {
                    assert_eq!(d.agent, 1, "run {run}: {d:?}");
                    diverged = true;
                }
            }
            let e = tracking_errors(&sim)[1].0.norm();
            if sim.time() >= 15.0 && e.is_finite() {
                closest_after_15s = closest_after_15s.min(e);
            }
        }
        // The estimate of the isolated agent never moves (unless its state went non-finite,
        // which does not touch a).
        assert_eq!(sim.a()[1], a1);
        assert!(
            closest_after_15s > 1.0,
            "run {run}: ‖q̄_1‖ came down to {closest_after_15s}"
        );
        let errs = tracking_errors(&sim);
        let end = errs[1].0.norm();
        assert!(end.is_nan() || end > 1.0, "run {run}: ‖q̄_1(50)‖ = {end}");
        assert_eq!(diverged, !end.is_finite());
        for (i, (qbar, qbar_dot)) in errs.iter().enumerate() {
            if i != 1 {
                assert!(
                    qbar.norm() < 0.05 && qbar_dot.norm() < 0.05,
                    "run {run}: agent {i} at t = 50: q̄ {qbar}, q̄̇ {qbar_dot}"
                );
            }
        }
    }
}

/// The estimator reaches its band by T_f (proof of Theorem 1, docs/model.md#estimator-bound) in every run.
#[test]
fn estimator_reaches_its_band_before_the_theorem_1_bound() {
    let leader = paper_leader();
    let jerk_sup = leader.jerk_bound(50.0);
    for run in 0..20 {
        let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
        draw_initial(&mut sim, 1, run);
        let net = sim.network();
        let graph = net.topology.piece(0);
        let (lambda_min, lambda_max) = laplacian_extremes(&graph);
        let v0 = estimator_lyapunov(&graph, sim.a(), &leader.state(0.0).acceleration);
        let t_f =
            estimator_bound(0.0, lambda_min, lambda_max, v0, 4.0, jerk_sup).expect("A1, A2 hold");
        assert!(t_f > 1.0 && t_f < 50.0, "T_f = {t_f}");
        // The last instant at which e_A is out of its band; the band is reached right after.
        let mut last_out = 0.0;
        for _ in 0..5000 {
            let e = sim.step().expect("finite");
            if e.estimator > TOL[Metric::Estimator as usize] {
                last_out = sim.time();
            }
        }
        assert!(
            last_out + 0.01 <= t_f,
            "run {run}: e_A in band from {last_out}, T_f = {t_f}"
        );
        assert!(
            last_out > 0.0,
            "run {run}: the estimator starts out of its band"
        );
    }
}

#[test]
fn estimator_bound_inputs_on_the_paper_graph() {
    // β = 4 against sup‖ȧ0‖ = R ω³ ≈ 0.1163: A2 holds with a wide margin.
    let jerk = paper_leader().jerk_bound(50.0);
    assert!(estimator_bound(0.0, 0.268, 3.732, 1.0, 4.0, jerk).is_some());
    assert!(estimator_bound(0.0, 0.268, 3.732, 1.0, 0.1, jerk).is_none());
    assert!(estimator_bound(0.0, 0.0, 3.732, 1.0, 4.0, jerk).is_none());
    // By hand: sqrt(2·4·2) / (1·(4 − 2)) = 2, from t0 = 3.
    assert_eq!(estimator_bound(3.0, 1.0, 4.0, 2.0, 4.0, 2.0), Some(5.0));
}
