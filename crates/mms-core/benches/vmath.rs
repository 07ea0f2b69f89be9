//! ns per value of the two transcendental functions of an agent-step, side by side in one
//! run: sine-cosine — `libm::sincos` (the scalar path) and the C library's `sin_cos` against
//! the vectorised port over 1, 4 and 8 lanes and two vectors of 8 at a time (as the arms call
//! it) — and the power — the C library's `powf` against the port over 1, 4 and 8 lanes — in
//! every instruction set this CPU has. Inputs are those of a run: joint angles in [−4, 4],
//! bases |z| in [0, 3] with the laws' exponents.
//!
//! Run: `cargo bench -p mms-core --bench vmath` (prints a table; no criterion groups).

use mms_core::vmath::{pow_lanes_in, sin_cos_lanes_in};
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
            let x: [[f64; N]; K] =
                core::array::from_fn(|k| c[k * N..(k + 1) * N].try_into().expect("N values"));
            let out = sin_cos_lanes_in::<N, K>(isa, black_box(&x));
            out[0].0[0] + out[K - 1].1[N - 1]
        })
        .sum()
}

/// The power port over `N` lanes at a time, in `isa`.
fn power<const N: usize>(isa: Isa, xs: &[f64], ys: &[f64]) -> f64 {
    xs.chunks_exact(N)
        .zip(ys.chunks_exact(N))
        .map(|(x, y)| {
            let x: &[f64; N] = x.try_into().expect("N values");
            let y: &[f64; N] = y.try_into().expect("N values");
            let p = pow_lanes_in::<N>(isa, black_box(x), y);
            p[0] + p[N - 1]
        })
        .sum()
}

fn main() {
    let angles = inputs(-4.0, 4.0, 1);
    let bases = inputs(0.0, 3.0, 2);
    let best = Isa::detect();
    println!(
        "sin_cos, ns per value (best instruction set here: {}):",
        best.name()
    );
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
        row(
            &format!("port, 1 lane, {name}"),
            ns_per_value(|| port::<1, 1>(isa, &angles)),
        );
        row(
            &format!("port, 4 lanes, {name}"),
            ns_per_value(|| port::<4, 1>(isa, &angles)),
        );
        row(
            &format!("port, 8 lanes, {name}"),
            ns_per_value(|| port::<8, 1>(isa, &angles)),
        );
        row(
            &format!("port, 2 x 8 lanes, {name}"),
            ns_per_value(|| port::<8, 2>(isa, &angles)),
        );
    }
    let exponents: Vec<f64> = (0..VALUES).map(|i| [0.6, 0.75, 1.0 / 0.6][i % 3]).collect();
    println!("pow, ns per value:");
    row(
        "scalar C library powf",
        ns_per_value(|| {
            bases
                .iter()
                .zip(&exponents)
                .map(|(&x, &y)| black_box(x).powf(y))
                .sum()
        }),
    );
    row(
        "scalar vmath::pow (the scalar path)",
        ns_per_value(|| {
            bases
                .iter()
                .zip(&exponents)
                .map(|(&x, &y)| Real::powf(black_box(x), y))
                .sum()
        }),
    );
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let name = isa.name();
        row(
            &format!("port, 1 lane, {name}"),
            ns_per_value(|| power::<1>(isa, &bases, &exponents)),
        );
        row(
            &format!("port, 4 lanes, {name}"),
            ns_per_value(|| power::<4>(isa, &bases, &exponents)),
        );
        row(
            &format!("port, 8 lanes, {name}"),
            ns_per_value(|| power::<8>(isa, &bases, &exponents)),
        );
    }
}
