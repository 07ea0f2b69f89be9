//! Initial states of Monte-Carlo runs (docs/model.md#monte-carlo-runs): run k of a sweep with seed S draws from a
//! ChaCha20 generator seeded by (S, k) alone, one stream per variable, so results do not
//! depend on thread count, run order, or which other variables are given explicitly.

use crate::Vector;
use nalgebra::RealField;
use rand_chacha::ChaCha20Rng;
use rand_core::{RngCore, SeedableRng};

/// Which variable a generator stream draws (the initial state's three, and the random
/// imperfections').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialStream {
    /// Joint positions q_i.
    Positions = 0,
    /// Joint velocities q̇_i.
    Velocities = 1,
    /// Estimates a_i.
    Estimates = 2,
    /// Measurement noise of an imperfect run, per agent, joint and period.
    Noise = 3,
    /// Packet losses of an imperfect run, per directed link and period.
    Loss = 4,
    /// The true arms' parameter perturbations (model mismatch), per agent and parameter.
    Mismatch = 5,
}

/// The generator of run `run` of a sweep with seed `seed`, for one variable: the 32-byte
/// ChaCha key is (seed, run) little-endian followed by zeros, the stream id the variable.
pub fn initial_rng(seed: u64, run: u64, stream: InitialStream) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&run.to_le_bytes());
    let mut rng = ChaCha20Rng::from_seed(key);
    rng.set_stream(stream as u64);
    rng
}

/// Fills `out` agent by agent, joint by joint, with low + (high − low)·u, u uniform on
/// [0, 1) with 53 random bits.
pub fn uniform_fill<T: RealField + Copy, R: RngCore, const M: usize>(
    rng: &mut R,
    low: T,
    high: T,
    out: &mut [Vector<T, M>],
) {
    for v in out.iter_mut() {
        uniform_fill_values(rng, low, high, v.iter_mut());
    }
}

/// [`uniform_fill`] over values in the order given (for a flat row-major n × m array, the
/// same draws in the same order).
pub fn uniform_fill_values<'a, T: RealField + Copy, R: RngCore>(
    rng: &mut R,
    low: T,
    high: T,
    out: impl IntoIterator<Item = &'a mut T>,
) {
    uniform_fill_ranges(rng, &[(low, high)], out);
}

/// Uniform on 0..bound (bound ≥ 1), by Lemire's multiply-and-reject: exact, whatever the
/// bound.
pub fn uniform_below<R: RngCore>(rng: &mut R, bound: u64) -> u64 {
    let threshold = bound.wrapping_neg() % bound;
    loop {
        let wide = u128::from(rng.next_u64()) * u128::from(bound);
        if (wide as u64) >= threshold {
            return (wide >> 64) as u64;
        }
    }
}

/// [`uniform_fill_values`] with value k drawn on its own range, `ranges[k % ranges.len()]`
/// (for a flat row-major n × m array and m ranges, one range per joint); the same draws in
/// the same order, so one range is [`uniform_fill_values`] bit for bit. Nothing is drawn
/// for an empty `ranges`.
pub fn uniform_fill_ranges<'a, T: RealField + Copy, R: RngCore>(
    rng: &mut R,
    ranges: &[(T, T)],
    out: impl IntoIterator<Item = &'a mut T>,
) {
    for (x, &(low, high)) in out.into_iter().zip(ranges.iter().cycle()) {
        let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        *x = low + (high - low) * nalgebra::convert::<f64, T>(u);
    }
}
