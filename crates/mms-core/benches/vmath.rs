//! ns per value of sine-cosine, the most frequent transcendental function of an agent-step:
//! the scalar path (`libm::sincos`, and the C library's `sin_cos` for comparison) against the
//! vectorised port over 1, 4 and 8 lanes, alone and two vectors at a time (as the arms call
//! it), in the instruction set this CPU has, side by side in one run. Inputs are joint
//! angles in [−4, 4]. The power `powf`, the other one, is the C library's in every lane (see
//! docs/model.md, "Runs in lanes"); its scalar cost is printed for comparison.
//!
//! Run: `cargo bench -p mms-core --bench vmath` (prints a table; no criterion groups).

use mms_core::vmath::sin_cos_lanes_in;
use mms_core::{Isa, Real};
use std::hint::black_box;
use std::time::Instant;

const VALUES: usize = 1 << 12;
const REPEATS: usize = 400;

/// Best-of-5 ns per value of `f` over the whole input.
fn ns_per_value(mut f: impl FnMut() -> f64) -> f64 {
    (0..5)
        .map(|_| {
            let start = Instant::now();
            let mut sink = 0.0;
            for _ in 0..REPEATS {
                sink += f();
            }
            black_box(sink);
            start.elapsed().as_secs_f64() * 1e9 / (REPEATS * VALUES) as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// `VALUES` numbers spread over [lo, hi] by a fixed linear congruential sequence.
fn inputs(lo: f64, hi: f64, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..VALUES)
        .map(|_| {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

/// The port over `K` vectors of `N` lanes at a time, in `isa`.
fn port<const N: usize, const K: usize>(isa: Isa, xs: &[f64]) -> f64 {
    xs.chunks_exact(N * K)
        .map(|c| {
            let x: [[f64; N]; K] = core::array::from_fn(|k| {
                c[k * N..(k + 1) * N].try_into().expect("N values")
            });
            let out = sin_cos_lanes_in::<N, K>(isa, black_box(&x));
            out[0].0[0] + out[K - 1].1[N - 1]
        })
        .sum()
}

fn main() {
    let angles = inputs(-4.0, 4.0, 1);
    let bases = inputs(0.0, 3.0, 2);
    let best = Isa::detect();
    println!("sin_cos, ns per value (best instruction set here: {}):", best.name());
    let row = |name: &str, ns: f64| println!("  {name:<40} {ns:6.2}");
    row(
        "scalar libm::sincos (the scalar path)",
        ns_per_value(|| angles.iter().map(|&x| libm::sincos(black_box(x)).0).sum()),
    );
    row(
        "scalar std sin_cos (C library)",
        ns_per_value(|| angles.iter().map(|&x| black_box(x).sin_cos().0).sum()),
    );
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let name = isa.name();
        row(&format!("port, 1 lane, {name}"), ns_per_value(|| port::<1, 1>(isa, &angles)));
        row(&format!("port, 4 lanes, {name}"), ns_per_value(|| port::<4, 1>(isa, &angles)));
        row(&format!("port, 8 lanes, {name}"), ns_per_value(|| port::<8, 1>(isa, &angles)));
        row(&format!("port, 2 x 8 lanes, {name}"), ns_per_value(|| port::<8, 2>(isa, &angles)));
    }
    row(
        "(powf, scalar, C library)",
        ns_per_value(|| bases.iter().map(|&x| Real::powf(black_box(x), 0.75)).sum()),
    );
}
