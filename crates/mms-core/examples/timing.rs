//! Quick timing of paper runs (ns per agent-step); the bench is benches/paper_run.rs.
#[path = "../tests/common/mod.rs"]
mod common;
use common::*;
use mms_core::Discretization;
use std::time::Instant;

fn main() {
    for disc in std::env::args().nth(1).map_or(
        vec![Discretization::Explicit, Discretization::ImplicitLocal],
        |a| {
            vec![if a == "explicit" {
                Discretization::Explicit
            } else {
                Discretization::ImplicitLocal
            }]
        },
    ) {
        let runs = 20;
        let start = Instant::now();
        let mut sink = 0.0;
        for r in 0..runs {
            let mut sim = paper_sim(disc, 0.01);
            draw_initial(&mut sim, 1, r);
            for _ in 0..5000 {
                sink += sim.step().unwrap().formation;
            }
        }
        let ns = start.elapsed().as_nanos() as f64 / (runs as f64 * 5000.0 * 6.0);
        println!("{disc:?}: {ns:.1} ns per agent-step ({sink:.3})");
    }
}
