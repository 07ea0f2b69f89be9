//! ns per agent-step of the paper team stepped in lane packs, per run: a `Batch` of 1
//! (scalar), 4 and 8 runs, each period by `Batch::step` (the portable build) and by
//! `Batch::step_in` in every instruction set this CPU has, for both discretisations, side by
//! side in one run. The kernels alone: no settle detection, no sweep around them.
//!
//! Run: `cargo bench -p mms-core --bench lanes` (prints a table; no criterion groups).
//! For a profiler, one cell for longer: `cargo bench -p mms-core --bench lanes -- explicit
//! avx512 8 20000` (discretisation, build, lanes, periods).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use mms_core::{Discretization, F64x4, F64x8, Isa, Real};
use std::hint::black_box;
use std::time::Instant;

const AGENTS: usize = 6;
const PERIODS: usize = 2000;

/// Best-of-5 ns per agent-step per run of `periods` periods of a pack of `L::LANES` runs.
fn ns_per_agent_step<L: Real>(disc: Discretization, isa: Option<Isa>, periods: usize) -> f64 {
    let runs: Vec<PaperSim> = (0..L::LANES as u64)
        .map(|r| {
            let mut sim = paper_sim(disc, 0.01);
            draw_initial(&mut sim, 1, r);
            sim
        })
        .collect();
    let template = paper_batch::<L>(disc, &runs);
    (0..5)
        .map(|_| {
            let mut batch = template.clone();
            let start = Instant::now();
            for _ in 0..periods {
                black_box(match isa {
                    Some(isa) => batch.step_in(isa),
                    None => batch.step(),
                });
            }
            start.elapsed().as_nanos() as f64 / (periods * AGENTS * L::LANES) as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// One cell, `periods` periods, for a profiler: (discretisation, build, lanes, periods).
fn one_cell(args: &[String]) {
    let disc = match args[0].as_str() {
        "explicit" => Discretization::Explicit,
        "implicit-local" => Discretization::ImplicitLocal,
        other => panic!("discretisation: expected explicit or implicit-local, got {other}"),
    };
    let isa = Isa::ALL.into_iter().find(|i| i.name() == args[1]);
    let periods: usize = args[3].parse().expect("periods: expected a count");
    let ns = match args[2].as_str() {
        "1" => ns_per_agent_step::<f64>(disc, isa, periods),
        "4" => ns_per_agent_step::<F64x4>(disc, isa, periods),
        "8" => ns_per_agent_step::<F64x8>(disc, isa, periods),
        other => panic!("lanes: expected 1, 4 or 8, got {other}"),
    };
    println!(
        "{} {} {} lanes: {ns:.1} ns per agent-step per run",
        args[0], args[1], args[2]
    );
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if args.len() == 4 {
        return one_cell(&args);
    }
    println!("paper team in lane packs, ns per agent-step per run (best of 5, {PERIODS} periods):");
    println!(
        "  {:<15} {:<10} {:>8} {:>8} {:>8}",
        "discretisation", "build", "1 lane", "4 lanes", "8 lanes"
    );
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let name = match disc {
            Discretization::Explicit => "explicit",
            Discretization::ImplicitLocal => "implicit-local",
        };
        let isas = Isa::ALL.into_iter().filter(|i| i.is_supported());
        for isa in [None].into_iter().chain(isas.map(Some)) {
            let build = isa.map_or("step()", Isa::name);
            println!(
                "  {name:<15} {build:<10} {:>8.1} {:>8.1} {:>8.1}",
                ns_per_agent_step::<f64>(disc, isa, PERIODS),
                ns_per_agent_step::<F64x4>(disc, isa, PERIODS),
                ns_per_agent_step::<F64x8>(disc, isa, PERIODS),
            );
        }
    }
}
