//! One paper run (docs/scenario.md: 6 agents × 5000 periods of 10 ms, RK4 plant, seeded initial
//! state of run 0, seed 1) under each discretisation. Criterion reports elements/s with one
//! element = one agent-step; after the groups the bench prints ns per agent-step from a few
//! timed runs.
//!
//! Run: `cargo bench -p mms-core --bench paper_run`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group};
use mms_core::Discretization;
use nalgebra::Vector2;
use std::hint::black_box;
use std::time::{Duration, Instant};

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

fn paper_run(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper_run");
    group.throughput(Throughput::Elements(AGENT_STEPS));
    group.sample_size(30);
    group.measurement_time(Duration::from_secs(10));
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let (mut sim, initial) = setup(disc);
        group.bench_function(BenchmarkId::new("rk4", name(disc)), |b| {
            b.iter(|| black_box(run(&mut sim, black_box(&initial))))
        });
    }
    group.finish();
}

/// ns per agent-step: the best of a few timed runs (after a warm-up run), per discretisation.
fn report_ns_per_agent_step() {
    println!();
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

criterion_group!(benches, paper_run);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    report_ns_per_agent_step();
}
