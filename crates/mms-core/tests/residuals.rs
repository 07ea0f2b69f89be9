//! Prints the residual table of docs/model.md#discretisations as mms measures it (run with --nocapture).
mod common;
use common::*;
use mms_core::Discretization;

#[test]
#[ignore = "measurement, run with: cargo test --release -p mms-core --test residuals -- --ignored --nocapture"]
fn residual_table() {
    for dt in [0.01, 0.001] {
        for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
            let mut sim = paper_sim(disc, dt);
            draw_initial(&mut sim, 1, 0);
            let (_, tail) = run_with_settle(&mut sim, [0.05; 5]);
            let f = |m: usize| {
                tail.iter()
                    .map(|r| format!("{:.2e}", r[m]))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            println!(
                "h={dt} {disc:?}: e_F [{}]  e_V [{}]  e_A [{}]",
                f(0),
                f(2),
                f(3)
            );
        }
    }
}
