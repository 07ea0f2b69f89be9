//! Sine-cosine, the most frequent transcendental function of an agent-step (every joint
//! angle of every model evaluation), vectorised for the lane vectors and the same bits for
//! every lane width.
//!
//! The scalar path calls the `libm` crate (a port of musl's fdlibm): [`sin_cos`](fn@sin_cos) is
//! `libm::sincos`, whatever the platform's C library, with or without `std`. The lane vectors
//! call [`sin_cos_lanes`]: a lane-wise port of the same algorithm, written anew over a number
//! type with bit access rather than copied — `sincos` (s_sin.c) with the medium range of
//! `__rem_pio2` and the kernels `__sin` and `__cos`. The facts carry over: the coefficients
//! and the three-part split of π/2, given here as the bit patterns of fdlibm's hex words, the
//! case thresholds, and the order of every operation. Every branch of the original is
//! evaluated in every lane and each lane's own case is chosen by a select; the integer steps
//! run on the lanes' bit patterns. No operation is fused and none is reordered, so each lane
//! is bit for bit what `libm::sincos` returns for it (tests/vmath.rs). Beyond the range the
//! port covers (|x| ≥ 2^20·π/2 ≈ 1.6e6, infinities, NaN), a lane falls back to the `libm`
//! call itself: a scalar call, made only when some lane needs it.
//!
//! The port is branch-free, so the loop over a vector's lanes vectorises: on x86-64 it is
//! compiled for AVX-512 and for AVX2 besides the baseline, and the best the CPU has
//! ([`Isa::detect`](crate::Isa::detect)) is called. The instruction set changes the speed,
//! never a bit.

mod pow;
mod pow_data;
#[cfg(target_arch = "x86_64")]
mod rows;
mod sin_cos;

use crate::isa::Isa;
use crate::lanes::truth;
use pow::{exp_index, exp_stage, log_index, log_stage, pow_in_range};
use sin_cos::{is_low, sin_cos_in_range};

// ----------------------------------------------------------------------------------------
// Entry points.

/// (sin x, cos x): `libm::sincos`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// (sin x, cos x) of every lane, bit for bit [`sin_cos`](fn@sin_cos) lane by lane, in the best
/// instruction set of this CPU.
#[inline]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut out = [([0.0; N], [0.0; N])];
    multiversion::sin_cos(Isa::detect(), core::array::from_ref(x), &mut out);
    let [out] = out;
    out
}

/// [`sin_cos_lanes`] of each of `K` vectors in instruction set `isa` (the portable one where
/// this CPU lacks it): every instruction set gives the same bits, which checks can see here.
#[inline]
pub fn sin_cos_lanes_in<const N: usize, const K: usize>(
    isa: Isa,
    x: &[[f64; N]; K],
) -> [([f64; N], [f64; N]); K] {
    let mut out = [([0.0; N], [0.0; N]); K];
    multiversion::sin_cos(isa, x, &mut out);
    out
}

/// x^y: the port of the C library's power (see `pow.rs`) — on an x86-64 CPU with FMA and
/// GNU libc ≥ 2.28 bit for bit `f64::powf`, and the same bits on every other machine. Inputs
/// the port does not cover (x ≤ 0, subnormal or not finite; |y| < 2^-65 or ≥ 2^63; results
/// within 2^-54 of 1 or beyond 2^±738) are the platform's `powf` (the `libm` crate's
/// without `std`).
#[inline(never)]
pub fn pow(x: f64, y: f64) -> f64 {
    multiversion::pow_one_in(Isa::detect(), x, y)
}

/// The ported power of one pair, the platform's outside the port: [`pow_loop`] of one lane,
/// its arguments and result in registers.
#[inline(always)]
fn pow_one(x: f64, y: f64) -> f64 {
    match pow_in_range(x, y) {
        (_, true) => platform_pow(x, y),
        (p, false) => p,
    }
}

/// [`pow`](fn@pow) of every lane, in the best instruction set of this CPU.
#[inline]
pub fn pow_lanes<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    pow_lanes_in(Isa::detect(), x, y)
}

/// [`pow_lanes`] in instruction set `isa` (the portable one where this CPU lacks it).
#[inline]
pub fn pow_lanes_in<const N: usize>(isa: Isa, x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    multiversion::pow(
        isa,
        core::array::from_ref(x),
        core::array::from_ref(y),
        core::array::from_mut(&mut out),
    );
    out
}

/// [`pow_lanes`] of each of `K` pairs of vectors (`x[k]`, `y[k]`) in instruction set `isa`, the
/// K computations interleaved (more independent work in flight than one at a time).
#[inline]
pub fn pow_lanes_each_in<const N: usize, const K: usize>(
    isa: Isa,
    x: &[[f64; N]; K],
    y: &[[f64; N]; K],
) -> [[f64; N]; K] {
    let mut out = [[0.0; N]; K];
    multiversion::pow(isa, x, y, &mut out);
    out
}

/// The platform's power, for the inputs the port leaves to it.
#[cold]
fn platform_pow(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
}

/// The ported power over the lanes of K pairs of vectors: a branch-free body (table lookups
/// become gathers) the compiler vectorises across the lanes, the K computations
/// interleaved, then the platform's power in the lanes outside the port. The AVX-512 and
/// AVX2 builds run [`pow_loop_staged`] instead for vectors of 4 and 8.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn pow_loop<const N: usize, const K: usize>(
    x: &[[f64; N]; K],
    y: &[[f64; N]; K],
    out: &mut [[f64; N]; K],
) {
    let mut outside = [[0; N]; K];
    for i in 0..N {
        for k in 0..K {
            let o;
            (out[k][i], o) = pow_in_range(x[k][i], y[k][i]);
            outside[k][i] = truth(o);
        }
    }
    if any_flag(&outside) {
        pow_outside(x, y, &outside, out);
    }
}

/// The platform's power in the lanes outside the port.
#[cold]
#[inline(never)]
fn pow_outside<const N: usize, const K: usize>(
    x: &[[f64; N]; K],
    y: &[[f64; N]; K],
    outside: &[[i64; N]; K],
    out: &mut [[f64; N]; K],
) {
    for k in 0..K {
        for i in 0..N {
            if outside[k][i] != 0 {
                out[k][i] = platform_pow(x[k][i], y[k][i]);
            }
        }
    }
}

/// The ported power over K pairs of vectors in three stages with the table rows fetched
/// in between by `log_rows` and `exp_rows` (from the rows' indices, lane by lane): the
/// same operations as [`pow_loop`], the lookups done by the caller's means.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
fn pow_loop_staged<const N: usize, const K: usize>(
    x: &[[f64; N]; K],
    y: &[[f64; N]; K],
    out: &mut [[f64; N]; K],
    log_rows: impl Fn(&[u64; N]) -> [[f64; N]; 3],
    exp_rows: impl Fn(&[u64; N]) -> [[f64; N]; 2],
) {
    let mut index = [[0u64; N]; K];
    for k in 0..K {
        for i in 0..N {
            index[k][i] = log_index(x[k][i]) as u64;
        }
    }
    let rows = index.map(|i| log_rows(&i));
    let (mut ehi, mut elo) = ([[0.0; N]; K], [[0.0; N]; K]);
    let mut outside = [[0; N]; K];
    for i in 0..N {
        for k in 0..K {
            let [invc, logc, logc_tail] = [rows[k][0][i], rows[k][1][i], rows[k][2][i]];
            let o;
            (ehi[k][i], elo[k][i], o) = log_stage(x[k][i], y[k][i], invc, logc, logc_tail);
            outside[k][i] = truth(o);
            index[k][i] = exp_index(ehi[k][i]) as u64;
        }
    }
    let rows = index.map(|i| exp_rows(&i));
    for i in 0..N {
        for k in 0..K {
            out[k][i] = exp_stage(ehi[k][i], elo[k][i], rows[k][0][i], rows[k][1][i]);
        }
    }
    if any_flag(&outside) {
        pow_outside(x, y, &outside, out);
    }
}

/// Whether some lane's flag is set (flags are [`truth`] values, all ones or zero: the form
/// of a vector comparison's result, stored as it is, where a `bool` per lane would be
/// packed into bytes).
#[inline(always)]
fn any_flag<const N: usize, const K: usize>(flags: &[[i64; N]; K]) -> bool {
    flags.iter().flatten().fold(0, |a, &b| a | b) != 0
}

/// (sin, cos) of K vectors of N lanes.
type SinCosOut<const N: usize, const K: usize> = [([f64; N], [f64; N]); K];

/// The ported sine-cosine over the lanes of K vectors: a branch-free body the compiler
/// vectorises, then `libm` in the lanes beyond the port.
///
/// The body runs over the values as one flat run of N·K (or, where the vectors are of
/// different kinds, over each vector's N), with the sines and the cosines written to
/// arrays of their own and only whether some lane lies beyond the port kept: a loop whose
/// loads and stores are all contiguous, which the compiler cuts into whole vectors of the
/// instruction set. (Written as N lanes inside K vectors, the AVX2 build gathered each
/// vector's values from memory one by one and scattered the results back.)
#[inline(always)]
fn sin_cos_loop<const N: usize, const K: usize>(x: &[[f64; N]; K], out: &mut SinCosOut<N, K>) {
    // Per vector, whether some lane lies below 9π/4, where fdlibm has its cases by range
    // (else they are not evaluated: the same bits, less work).
    let mut low = [false; K];
    for (low, x) in low.iter_mut().zip(x) {
        *low = x.iter().fold(false, |a, &v| a | is_low(v));
    }
    let all_low = low.iter().fold(true, |a, &l| a & l);
    let none_low = !low.iter().fold(false, |a, &l| a | l);
    let (mut sin, mut cos) = ([[0.0; N]; K], [[0.0; N]; K]);
    let beyond = if all_low || none_low {
        let (x, sin, cos) = (
            x.as_flattened(),
            sin.as_flattened_mut(),
            cos.as_flattened_mut(),
        );
        if all_low {
            sin_cos_run::<true>(x, sin, cos)
        } else {
            sin_cos_run::<false>(x, sin, cos)
        }
    } else {
        let mut beyond = false;
        for (((x, sin), cos), &low) in x.iter().zip(&mut sin).zip(&mut cos).zip(&low) {
            beyond |= if low {
                sin_cos_run::<true>(x, sin, cos)
            } else {
                sin_cos_run::<false>(x, sin, cos)
            };
        }
        beyond
    };
    for ((out, sin), cos) in out.iter_mut().zip(sin).zip(cos) {
        *out = (sin, cos);
    }
    if beyond {
        sin_cos_beyond(x, out);
    }
}

/// The port over `x` into `sin` and `cos` (of x's length): whether some value lies beyond it.
#[inline(always)]
fn sin_cos_run<const LOW: bool>(x: &[f64], sin: &mut [f64], cos: &mut [f64]) -> bool {
    let mut beyond = false;
    for ((&x, sin), cos) in x.iter().zip(sin).zip(cos) {
        let b;
        (*sin, *cos, b) = sin_cos_in_range::<f64, LOW>(x);
        beyond |= b;
    }
    beyond
}

/// `libm::sincos` in the lanes beyond the port (each lane asked again whether it is: the
/// answer does not depend on whether the cases below 9π/4 were evaluated).
#[cold]
#[inline(never)]
fn sin_cos_beyond<const N: usize, const K: usize>(x: &[[f64; N]; K], out: &mut SinCosOut<N, K>) {
    for (x, (sin, cos)) in x.iter().zip(out) {
        for ((&x, sin), cos) in x.iter().zip(sin).zip(cos) {
            if sin_cos_in_range::<f64, true>(x).2 {
                (*sin, *cos) = sin_cos(x);
            }
        }
    }
}

/// The lane loops compiled once per instruction set (the loop inlined into each), and the
/// call of the one asked for.
#[allow(unsafe_code)]
mod multiversion {
    use super::{Isa, SinCosOut, pow_loop, pow_one, sin_cos_loop};

    /// [`pow_one`] in `isa` if this CPU has it, else portable.
    #[inline]
    pub(super) fn pow_one_in(isa: Isa, x: f64, y: f64) -> f64 {
        match isa {
            // SAFETY: this CPU has every feature `x86::pow_one_avx512` is compiled with.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 if isa.is_supported() => unsafe { x86::pow_one_avx512(x, y) },
            // SAFETY: as above, for `x86::pow_one_avx2`.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 if isa.is_supported() => unsafe { x86::pow_one_avx2(x, y) },
            _ => pow_one(x, y),
        }
    }

    /// [`sin_cos_loop`] in `isa` if this CPU has it, else portable.
    #[inline]
    pub(super) fn sin_cos<const N: usize, const K: usize>(
        isa: Isa,
        x: &[[f64; N]; K],
        out: &mut SinCosOut<N, K>,
    ) {
        match isa {
            // SAFETY: this CPU has every feature `x86::sin_cos_avx512` is compiled with.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 if isa.is_supported() => unsafe { x86::sin_cos_avx512(x, out) },
            // SAFETY: as above, for `x86::sin_cos_avx2`.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 if isa.is_supported() => unsafe { x86::sin_cos_avx2(x, out) },
            _ => sin_cos_portable(x, out),
        }
    }

    /// [`sin_cos_loop`] in the portable build, out of line: the dispatch above stays small
    /// enough to be inlined into its callers.
    #[inline(never)]
    fn sin_cos_portable<const N: usize, const K: usize>(
        x: &[[f64; N]; K],
        out: &mut SinCosOut<N, K>,
    ) {
        sin_cos_loop(x, out)
    }

    /// [`pow_loop`] in `isa` if this CPU has it, else portable.
    #[inline]
    pub(super) fn pow<const N: usize, const K: usize>(
        isa: Isa,
        x: &[[f64; N]; K],
        y: &[[f64; N]; K],
        out: &mut [[f64; N]; K],
    ) {
        match isa {
            // SAFETY: this CPU has every feature `x86::pow_avx512` is compiled with.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 if isa.is_supported() => unsafe { x86::pow_avx512(x, y, out) },
            // SAFETY: as above, for `x86::pow_avx2`.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 if isa.is_supported() => unsafe { x86::pow_avx2(x, y, out) },
            _ => pow_portable(x, y, out),
        }
    }

    /// [`pow_loop`] in the portable build, out of line (as [`sin_cos_portable`]).
    #[inline(never)]
    fn pow_portable<const N: usize, const K: usize>(
        x: &[[f64; N]; K],
        y: &[[f64; N]; K],
        out: &mut [[f64; N]; K],
    ) {
        pow_loop(x, y, out)
    }

    #[cfg(target_arch = "x86_64")]
    mod x86 {
        use super::super::rows::{exp_rows4, exp_rows8, log_rows4, log_rows8};
        use super::super::{SinCosOut, pow_loop, pow_loop_staged, pow_one, sin_cos_loop};

        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        pub(super) fn pow_one_avx512(x: f64, y: f64) -> f64 {
            pow_one(x, y)
        }
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn pow_one_avx2(x: f64, y: f64) -> f64 {
            pow_one(x, y)
        }

        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        #[inline]
        pub(super) fn pow_avx512<const N: usize, const K: usize>(
            x: &[[f64; N]; K],
            y: &[[f64; N]; K],
            out: &mut [[f64; N]; K],
        ) {
            match N {
                8 => pow_loop_staged(
                    x,
                    y,
                    out,
                    |i| log_rows8(&lanes(*i)).map(lanes),
                    |i| exp_rows8(&lanes(*i)).map(lanes),
                ),
                4 => pow_by_rows4(x, y, out),
                _ => pow_loop(x, y, out),
            }
        }
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        pub(super) fn pow_avx2<const N: usize, const K: usize>(
            x: &[[f64; N]; K],
            y: &[[f64; N]; K],
            out: &mut [[f64; N]; K],
        ) {
            match N {
                4 | 8 => pow_by_rows4(x, y, out),
                _ => pow_loop(x, y, out),
            }
        }

        /// The staged power with the table rows fetched 4 lanes at a time (N = 4 or 8).
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        fn pow_by_rows4<const N: usize, const K: usize>(
            x: &[[f64; N]; K],
            y: &[[f64; N]; K],
            out: &mut [[f64; N]; K],
        ) {
            pow_loop_staged(
                x,
                y,
                out,
                |i| halves(i, log_rows4),
                |i| halves(i, exp_rows4),
            )
        }

        /// An array of N as one of L, for N = L (the first L elements; zeros beyond N).
        #[inline(always)]
        fn lanes<U: Copy + Default, const N: usize, const L: usize>(v: [U; N]) -> [U; L] {
            core::array::from_fn(|l| if l < N { v[l] } else { U::default() })
        }

        /// The rows of N = 4 or 8 lanes by the 4-lane fetch `rows4`, per half.
        #[target_feature(enable = "avx2")]
        #[inline]
        fn halves<const N: usize, const F: usize>(
            i: &[u64; N],
            rows4: unsafe fn(&[u64; 4]) -> [[f64; 4]; F],
        ) -> [[f64; N]; F] {
            let mut out = [[0.0; N]; F];
            for half in 0..N / 4 {
                let idx: [u64; 4] = core::array::from_fn(|l| i[4 * half + l]);
                // SAFETY: this function is compiled with AVX2 itself, and `rows4` needs
                // no more.
                let rows = unsafe { rows4(&idx) };
                for f in 0..F {
                    out[f][4 * half..4 * half + 4].copy_from_slice(&rows[f]);
                }
            }
            out
        }

        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        #[inline]
        pub(super) fn sin_cos_avx512<const N: usize, const K: usize>(
            x: &[[f64; N]; K],
            out: &mut SinCosOut<N, K>,
        ) {
            sin_cos_loop(x, out)
        }
        #[target_feature(enable = "avx2,fma")]
        #[inline]
        pub(super) fn sin_cos_avx2<const N: usize, const K: usize>(
            x: &[[f64; N]; K],
            out: &mut SinCosOut<N, K>,
        ) {
            sin_cos_loop(x, out)
        }
    }
}
