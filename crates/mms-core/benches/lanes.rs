//! ns per agent-step of the paper team stepped in lane packs, per run: a `Batch` of 1
//! (scalar), 4 and 8 runs, each period by `Batch::step` over the lane types of every
//! instruction set this CPU has (`F64x8<Avx2>`, ...), for both discretisations, side by side
//! in one run. The kernels alone: no settle detection, no sweep around them.
//!
//! Run: `cargo bench -p mms-core --bench lanes` (prints a table; no criterion groups).
//! For a profiler, one cell for longer: `cargo bench -p mms-core --bench lanes -- explicit
//! avx512 8 20000` (discretisation, build, lanes, periods).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use mms_core::{Avx2, Avx512, Discretization, F64x4, F64x8, Isa, Portable, Real, Simd};
use std::hint::black_box;
use std::time::Instant;

const AGENTS: usize = 6;
const PERIODS: usize = 2000;

/// Best-of-5 ns per agent-step per run of `periods` periods of a pack of `L::LANES` runs.
fn ns_per_agent_step<L: Real>(disc: Discretization, periods: usize) -> f64 {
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
                black_box(batch.step());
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
    let periods: usize = args[3].parse().expect("periods: expected a count");
    let ns = match args[1].as_str() {
        "avx512" => in_isa::<Avx512>(disc, &args[2], periods),
        "avx2" => in_isa::<Avx2>(disc, &args[2], periods),
        "portable" => in_isa::<Portable>(disc, &args[2], periods),
        other => panic!("build: expected avx512, avx2 or portable, got {other}"),
    };
    println!(
        "{} {} {} lanes: {ns:.1} ns per agent-step per run",
        args[0], args[1], args[2]
    );
}

/// [`ns_per_agent_step`] of `lanes` lanes of instruction set `S`.
fn in_isa<S: Simd>(disc: Discretization, lanes: &str, periods: usize) -> f64 {
    match lanes {
        "1" => ns_per_agent_step::<f64>(disc, periods),
        "4" => ns_per_agent_step::<F64x4<S>>(disc, periods),
        "8" => ns_per_agent_step::<F64x8<S>>(disc, periods),
        other => panic!("lanes: expected 1, 4 or 8, got {other}"),
    }
}

/// One row of the table: 1, 4 and 8 lanes in instruction set `S`.
fn row<S: Simd>(name: &str, disc: Discretization) {
    println!(
        "  {name:<15} {:<10} {:>8.1} {:>8.1} {:>8.1}",
        S::ISA.name(),
        ns_per_agent_step::<f64>(disc, PERIODS),
        ns_per_agent_step::<F64x4<S>>(disc, PERIODS),
        ns_per_agent_step::<F64x8<S>>(disc, PERIODS),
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
        for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
            match isa {
                Isa::Avx512 => row::<Avx512>(name, disc),
                Isa::Avx2 => row::<Avx2>(name, disc),
                Isa::Portable => row::<Portable>(name, disc),
            }
        }
    }
}
