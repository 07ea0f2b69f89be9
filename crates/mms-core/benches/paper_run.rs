//! One paper run (docs/scenario.md: 6 agents × 5000 periods of 10 ms, RK4 plant, seeded initial
//! state of run 0, seed 1) under each discretisation: ns per agent-step, the best of 20 timed
//! runs after a warm-up run, and the mean.
//!
//! Run: `cargo bench -p mms-core --bench paper_run`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use mms_core::Discretization;
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::Instant;

const AGENTS: u64 = 6;
const PERIODS: u64 = 5000;
const AGENT_STEPS: u64 = AGENTS * PERIODS;

type State = (Vec<Vector2<f64>>, Vec<Vector2<f64>>, Vec<Vector2<f64>>);

/// The paper simulation and its seeded initial state (seed 1, run 0).
fn setup(disc: Discretization) -> (PaperSim, State) {
    let mut sim = paper_sim(disc, 0.01);
    draw_initial(&mut sim, 1, 0);
    let state = (sim.q().to_vec(), sim.qd().to_vec(), sim.a().to_vec());
    (sim, state)
}

/// One whole run from the initial state; returns a value that depends on every step.
fn run(sim: &mut PaperSim, initial: &State) -> f64 {
    sim.set_state(0, &initial.0, &initial.1, &initial.2);
    let mut sink = 0.0;
    for _ in 0..PERIODS {
        sink += sim.step().expect("finite").formation;
    }
    sink
}

fn name(disc: Discretization) -> &'static str {
    match disc {
        Discretization::Explicit => "explicit",
        Discretization::ImplicitLocal => "implicit-local",
    }
}

/// ns per agent-step: the best of a few timed runs (after a warm-up run), per discretisation.
fn report_ns_per_agent_step() {
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let (mut sim, initial) = setup(disc);
        black_box(run(&mut sim, &initial));
        let mut best = f64::INFINITY;
        let mut total = 0.0;
        let runs = 20;
        for _ in 0..runs {
            let start = Instant::now();
            black_box(run(&mut sim, black_box(&initial)));
            let ns = start.elapsed().as_nanos() as f64 / AGENT_STEPS as f64;
            best = best.min(ns);
            total += ns;
        }
        println!(
            "paper_run/rk4/{}: {:.1} ns per agent-step (best of {runs}), {:.1} mean; {:.2} ms per run",
            name(disc),
            best,
            total / runs as f64,
            best * AGENT_STEPS as f64 * 1e-6
        );
    }
}

fn main() {
    report_ns_per_agent_step();
}
