//! The paper's scenario (`scenarios/paper.json`) built by hand for the core's tests, without the
//! scenario loader.
#![allow(dead_code)]

use mms_core::*;
use nalgebra::Vector2;
use proptest::prelude::*;

pub type PaperSim = Simulation<f64, Planar2<f64>, StandardLeader<f64, 2>, 2>;

pub const SQRT3: f64 = 1.7320508075688772;

/// Table 1 of the paper, agents 0..6.
pub fn paper_formations() -> Vec<(Option<f64>, Vec<Vector2<f64>>)> {
    let v = |pts: [(f64, f64); 6]| {
        pts.iter()
            .map(|&(x, y)| Vector2::new(x, y))
            .collect::<Vec<_>>()
    };
    vec![
        (
            Some(15.0),
            v([
                (1.0, SQRT3),
                (2.0, 0.0),
                (1.0, -SQRT3),
                (-1.0, -SQRT3),
                (-2.0, 0.0),
                (-1.0, SQRT3),
            ]),
        ),
        (
            Some(35.0),
            v([
                (2.0, SQRT3),
                (2.0, 0.0),
                (2.0, -SQRT3),
                (-2.0, -SQRT3),
                (-2.0, 0.0),
                (-2.0, SQRT3),
            ]),
        ),
        (
            None,
            v([
                (0.6666666666666666, 0.8660254037844386),
                (2.6666666666666665, 0.0),
                (0.6666666666666666, -0.8660254037844386),
                (-1.3333333333333333, -SQRT3),
                (-1.3333333333333333, 0.0),
                (-1.3333333333333333, SQRT3),
            ]),
        ),
    ]
}

pub fn paper_graph(pinning: [f64; 6]) -> TopologyPiece<f64> {
    TopologyPiece {
        until: None,
        edges: vec![(0, 2, 1.0), (0, 3, 1.0), (4, 5, 1.0)],
        pinning: pinning.to_vec(),
    }
}

pub const PAPER_PINNING: [f64; 6] = [1.0, 1.0, 0.0, 0.0, 1.0, 0.0];

pub fn paper_leader() -> StandardLeader<f64, 2> {
    StandardLeader::Circle {
        center: Vector2::zeros(),
        radius: 30.0,
        omega: 0.05 * core::f64::consts::PI,
        joints: [0, 1],
    }
}

pub fn paper_law(discretization: Discretization) -> ControlLaw<f64> {
    ControlLaw {
        alpha1: 0.2,
        alpha2: 2.0 * 0.2 / 1.2,
        beta: 4.0,
        phi: Shaping::linear(100.0),
        psi: Shaping::linear(100.0),
        discretization,
    }
}

pub fn stepping(dt: f64, duration: f64) -> Stepping<f64> {
    Stepping {
        dt,
        substeps: 1,
        integrator: Integrator::Rk4,
        duration,
    }
}

/// The paper's simulation with the given discretisation, period and pinning.
pub fn paper_sim_with(discretization: Discretization, dt: f64, pinning: [f64; 6]) -> PaperSim {
    Simulation::new(
        vec![Planar2::uniform(); 6],
        paper_leader(),
        TopologyBuf::new(6, &[paper_graph(pinning)]),
        FormationBuf::new(&paper_formations()),
        paper_law(discretization),
        stepping(dt, 50.0),
    )
}

pub fn paper_sim(discretization: Discretization, dt: f64) -> PaperSim {
    paper_sim_with(discretization, dt, PAPER_PINNING)
}

/// Run `run` of seed `seed`: each element of q, q̇, a uniform on [−6, 6] (docs/model.md#monte-carlo-runs).
pub fn draw_initial(sim: &mut PaperSim, seed: u64, run: u64) {
    let (q, qd, a) = sim.state_mut();
    uniform_fill(
        &mut initial_rng(seed, run, InitialStream::Positions),
        -6.0,
        6.0,
        q,
    );
    uniform_fill(
        &mut initial_rng(seed, run, InitialStream::Velocities),
        -6.0,
        6.0,
        qd,
    );
    uniform_fill(
        &mut initial_rng(seed, run, InitialStream::Estimates),
        -6.0,
        6.0,
        a,
    );
}

/// Runs to the end of the horizon; returns the settle times per dwell interval and the max of
/// each metric over the last second of each dwell interval.
pub fn run_with_settle(
    sim: &mut PaperSim,
    tol: [f64; 5],
) -> (Vec<[Option<f64>; 5]>, Vec<[f64; 5]>) {
    let ends = [15.0, 35.0, 50.0];
    let starts = [0.0, 15.0, 35.0];
    let mut settle = vec![[None; 5]; 3];
    let mut tail = vec![[0.0f64; 5]; 3];
    let mut det = SettleDetector::new(tol);
    let periods = sim.stepping().periods();
    for _ in 0..periods {
        let e = sim.step().expect("finite");
        let k = sim.period();
        let net = sim.network();
        let s = net.dwell_interval(k);
        let t = sim.time();
        det.observe(s, starts[s], t, &e.values(), &mut settle);
        if t >= ends[s] - 1.0 - 1e-9 {
            for (m, v) in e.values().iter().enumerate() {
                tail[s][m] = tail[s][m].max(*v);
            }
        }
    }
    det.finish(&mut settle);
    (settle, tail)
}

/// Random 2-link planar arms: masses 0.1–10 kg, lengths 0.1–3 m, centres of mass along the
/// links, inertias 0.001–2 kg·m², gravity 0–20 m/s².
pub fn planar2_strategy() -> impl Strategy<Value = Planar2<f64>> {
    (
        (0.1f64..10.0, 0.1f64..10.0),
        (0.1f64..3.0, 0.1f64..3.0),
        (0.05f64..1.0, 0.05f64..1.0),
        (0.001f64..2.0, 0.001f64..2.0),
        0.0f64..20.0,
    )
        .prop_map(|((m1, m2), (l1, l2), (f1, f2), (i1, i2), g)| Planar2 {
            m1,
            m2,
            l1,
            l2,
            lc1: f1 * l1,
            lc2: f2 * l2,
            i1,
            i2,
            g,
        })
}

/// The paper's team over lane vectors `L`.
pub type PaperBatch<L> = Batch<L, Planar2<L>, StandardLeader<f64, 2>, 2>;

/// The paper's team (as [`paper_sim`] builds it, at 10 ms) stepped in the lanes of `L`, lane
/// r started at the state of `runs[r]` (one run per lane).
pub fn paper_batch<L: Real>(discretization: Discretization, runs: &[PaperSim]) -> PaperBatch<L> {
    assert_eq!(runs.len(), L::LANES, "one run per lane");
    let mut batch = Batch::new(
        vec![Planar2::uniform(); 6],
        paper_leader(),
        TopologyBuf::new(6, &[paper_graph(PAPER_PINNING)]),
        FormationBuf::new(&paper_formations()),
        paper_law(discretization),
        stepping(0.01, 50.0),
    );
    for (r, run) in runs.iter().enumerate() {
        batch.set_lane(r, run.q(), run.qd(), run.a());
    }
    batch
}
