//! Seeded initial states (docs/model.md#monte-carlo-runs) and bit-for-bit reproducible runs.

mod common;
use common::*;
use mms_core::*;
use nalgebra::Vector2;

fn initial(seed: u64, run: u64) -> Vec<Vector2<f64>> {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, seed, run);
    [sim.q(), sim.qd(), sim.a()].concat()
}

fn bits(v: &[Vector2<f64>]) -> Vec<u64> {
    v.iter()
        .flat_map(|x| [x[0].to_bits(), x[1].to_bits()])
        .collect()
}

#[test]
fn same_seed_and_run_same_initial_state() {
    for (seed, run) in [(1, 0), (1, 999), (42, 7), (u64::MAX, u64::MAX)] {
        assert_eq!(bits(&initial(seed, run)), bits(&initial(seed, run)));
    }
}

#[test]
fn different_runs_seeds_and_streams_differ() {
    let base = initial(1, 0);
    for other in [initial(1, 1), initial(2, 0), initial(0, 1)] {
        assert!(base.iter().zip(&other).all(|(a, b)| a != b));
    }
    // (seed, run) is not interchangeable: (1, 2) ≠ (2, 1).
    assert!(initial(1, 2) != initial(2, 1));
    // The three variables use different streams of the same key.
    let (q, qd, a) = (&base[0..6], &base[6..12], &base[12..18]);
    assert!(q != qd && qd != a && q != a);
}

#[test]
fn initial_state_is_uniform_on_the_interval() {
    let mut values = Vec::new();
    for run in 0..200 {
        values.extend(initial(3, run).iter().flat_map(|v| [v[0], v[1]]));
    }
    assert!(values.iter().all(|&x| (-6.0..6.0).contains(&x)));
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    // Uniform on [−6, 6]: mean 0 (σ/√n ≈ 0.05 here), variance 12 (± a few %).
    assert!(mean.abs() < 0.25, "mean {mean}");
    assert!((var - 12.0).abs() < 0.8, "variance {var}");
    // Both halves of the range in every coordinate position.
    for pos in 0..36 {
        let col: Vec<f64> = values.iter().skip(pos).step_by(36).copied().collect();
        assert!(col.iter().any(|&x| x < -3.0) && col.iter().any(|&x| x > 3.0));
    }
}

#[test]
fn uniform_fill_maps_53_bit_draws() {
    // u = (next_u64 >> 11) / 2⁵³, low + (high − low) u: check against the raw generator.
    use rand_core::RngCore;
    let mut raw = initial_rng(5, 6, InitialStream::Velocities);
    let mut out = [Vector2::<f64>::zeros(); 3];
    uniform_fill(
        &mut initial_rng(5, 6, InitialStream::Velocities),
        -2.0,
        4.0,
        &mut out,
    );
    for v in out {
        for x in v.iter() {
            let u = (raw.next_u64() >> 11) as f64 / 9007199254740992.0;
            assert_eq!(*x, -2.0 + 6.0 * u);
        }
    }
}

/// The whole run's errors at every instant and its final state, as bits.
fn paper_run_bits(disc: Discretization, seed: u64, run: u64) -> Vec<u64> {
    let mut sim = paper_sim(disc, 0.01);
    draw_initial(&mut sim, seed, run);
    let mut out = Vec::new();
    for _ in 0..sim.stepping().periods() {
        let e = sim.step().expect("finite");
        out.extend(e.values().iter().map(|v| v.to_bits()));
    }
    out.extend(bits(sim.q()));
    out.extend(bits(sim.qd()));
    out.extend(bits(sim.a()));
    out
}

#[test]
fn whole_paper_run_is_bit_identical() {
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let a = paper_run_bits(disc, 1, 0);
        assert_eq!(a.len(), 5000 * 5 + 3 * 12);
        assert!(a == paper_run_bits(disc, 1, 0), "{disc:?} not reproducible");
        assert!(a != paper_run_bits(disc, 1, 1));
    }
}

#[test]
fn a_clone_replays_the_same_run() {
    let mut sim = paper_sim(Discretization::Explicit, 0.01);
    draw_initial(&mut sim, 9, 4);
    for _ in 0..700 {
        sim.step().unwrap();
    }
    let mut twin = sim.clone();
    for _ in 0..700 {
        assert_eq!(sim.step().unwrap(), twin.step().unwrap());
    }
    assert_eq!(sim.period(), 1400);
    assert_eq!(sim.time(), 14.0);
}
