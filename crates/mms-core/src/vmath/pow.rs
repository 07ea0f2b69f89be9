//! The power port: x^y as the C library of the first release computed it on an x86-64 CPU
//! with FMA — GNU libc's `pow` (since 2.28; the algorithm of Szabolcs Nagy's
//! "optimized-routines") in its FMA build — written anew in Rust, operation for operation.
//! Every fused multiply-add of that build is a `mul_add` here and every other operation is
//! the same unfused one in the same order, so on the inputs it covers the port returns those
//! bits on every machine (an FMA instruction where the CPU has one, the exactly rounded
//! software `fma` where not).
//!
//! log x = k ln 2 + log c + log(z/c) with x = 2^k z, z in [OFF, 2·OFF) and c the centre of
//! z's 1/128 subinterval (table), r = z/c − 1 by one FMA, log(1 + r) by a degree-8
//! polynomial, the sum in double-double (hi + lo). Then y log x = ehi + elo, and
//! exp(ehi + elo) = 2^(j/128) · 2^m · exp(r') with the table of 2^(j/128) and a degree-5
//! polynomial.
//!
//! The port covers x positive, normal and finite, 2^-65 ≤ |y| < 2^63, and
//! 2^-54 ≤ |y log x| < 512; the other lanes are reported outside and left to the scalar
//! routine (zeros, subnormal x, exact results near 1, overflow and underflow).
//!
//! It is written as three stages with the two table look-ups between them — the log
//! table's row of x ([`log_index`]), y log x ([`log_stage`]), exp ([`exp_index`],
//! [`exp_stage`]) — so that the vector builds can fetch each lane's rows their own way
//! (`rows.rs`); [`pow_in_range`] is the stages with plain look-ups.

use super::pow_data::{
    EXP_C2, EXP_C3, EXP_C4, EXP_C5, EXP_SHIFT, EXP_TAB, INV_C, INV_LN2_N, LN2_HI, LN2_LO, LOG_C,
    LOG_C_TAIL, LOG_POLY, NEG_LN2_HI_N, NEG_LN2_LO_N,
};

/// The start of log's reduction interval, as bits (z ∈ [OFF, 2·OFF), OFF ≈ 0.705).
const OFF: u64 = 0x3fe6_9555_0000_0000;

/// a·b + c rounded once.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::fma(a, b, c)
    }
}

/// A coefficient of log(1 + r).
#[inline(always)]
fn a(i: usize) -> f64 {
    f64::from_bits(LOG_POLY[i])
}

/// x^y for a lane the port covers, and whether the lane is outside the port (its value is
/// then to be replaced by the scalar routine's): the three stages below with their table
/// lookups in between.
#[inline(always)]
pub(super) fn pow_in_range(x: f64, y: f64) -> (f64, bool) {
    let [invc, logc, logc_tail] = log_row(log_index(x));
    let (ehi, elo, special) = log_stage(x, y, invc, logc, logc_tail);
    let [tail, sbits] = exp_row(exp_index(ehi));
    (exp_stage(ehi, elo, tail, sbits), special)
}

/// The log table's row of subinterval i: (1/c_i, log c_i, its tail).
#[inline(always)]
pub(super) fn log_row(i: usize) -> [f64; 3] {
    let [invc, logc, logc_tail, _] = LOG_ROWS.0[i];
    [invc, logc, logc_tail]
}

/// The exp table's row j: (tail, bits − j·2^45) of 2^(j/128), the bits as a float.
#[inline(always)]
pub(super) fn exp_row(j: usize) -> [f64; 2] {
    EXP_ROWS.0[j]
}

/// Rows of 32 bytes (1/c, log c, tail, 0), aligned so that none straddles a cache line:
/// one load per row for the vector fetch.
#[repr(C, align(64))]
pub(super) struct LogRows(pub(super) [[f64; 4]; 128]);

/// The log table by rows.
pub(super) static LOG_ROWS: LogRows = LogRows(log_rows());

/// The exp table by rows of 16 bytes, aligned likewise.
#[repr(C, align(64))]
pub(super) struct ExpRows(pub(super) [[f64; 2]; 128]);

/// The exp table by rows.
pub(super) static EXP_ROWS: ExpRows = ExpRows(exp_rows());

const fn log_rows() -> [[f64; 4]; 128] {
    let mut rows = [[0.0; 4]; 128];
    let mut i = 0;
    while i < 128 {
        rows[i] = [
            f64::from_bits(INV_C[i]),
            f64::from_bits(LOG_C[i]),
            f64::from_bits(LOG_C_TAIL[i]),
            0.0,
        ];
        i += 1;
    }
    rows
}

const fn exp_rows() -> [[f64; 2]; 128] {
    let mut rows = [[0.0; 2]; 128];
    let mut j = 0;
    while j < 128 {
        rows[j] = [
            f64::from_bits(EXP_TAB[2 * j]),
            f64::from_bits(EXP_TAB[2 * j + 1]),
        ];
        j += 1;
    }
    rows
}

/// Stage 1: the log table's row for x, the subinterval of z (x = 2^k z).
#[inline(always)]
pub(super) fn log_index(x: f64) -> usize {
    ((x.to_bits().wrapping_sub(OFF) >> 45) & 0x7f) as usize
}

/// Stage 2: y log x = ehi + elo from the row of x, and whether the lane is outside the port.
#[inline(always)]
pub(super) fn log_stage(x: f64, y: f64, invc: f64, logc: f64, logc_tail: f64) -> (f64, f64, bool) {
    let ix = x.to_bits();
    let iy = y.to_bits();
    // x ≤ 0 (sign set), subnormal, infinite or NaN; |y| < 2^-65 or ≥ 2^63, or NaN.
    let special_x = (ix >> 52).wrapping_sub(1) >= 0x7fe;
    let special_y = ((iy >> 52) & 0x7ff).wrapping_sub(0x3be) >= 0x80;

    // log x = hi + tail.
    let tmp = ix.wrapping_sub(OFF);
    let k = (tmp as i64) >> 52;
    let z = f64::from_bits(ix.wrapping_sub(tmp & (0xfff << 52)));
    let kd = k as f64;
    let t1 = fma(kd, LN2_HI, logc);
    let lo1 = fma(kd, LN2_LO, logc_tail);
    let r = fma(z, invc, -1.0);
    let ar = r * a(0);
    let a12 = fma(r, a(2), a(1));
    let a34 = fma(r, a(4), a(3));
    let t2 = r + t1;
    let ar2 = r * ar;
    let lo2 = (t1 - t2) + r;
    let ar3 = r * ar2;
    let lo3 = fma(ar, r, -ar2);
    let a56 = fma(r, a(6), a(5));
    let hi = t2 + ar2;
    let lo4 = (t2 - hi) + ar2;
    let q = fma(a56, ar2, a34);
    let q = fma(ar2, q, a12);
    let lo = fma(ar3, q, ((lo1 + lo2) + lo3) + lo4);
    let log_hi = hi + lo;
    let log_tail = (hi - log_hi) + lo;

    // y log x = ehi + elo.
    let ehi = y * log_hi;
    let elo = fma(y, log_tail, fma(log_hi, y, -ehi));
    // |ehi| < 2^-54 or ≥ 512 (or NaN).
    let special_exp = ((ehi.to_bits() >> 52) & 0x7ff).wrapping_sub(0x3c9) >= 0x3f;
    (ehi, elo, special_x | special_y | special_exp)
}

/// exp's reduction of ehi: kd = round(ehi·128/ln 2) + 1.5·2^52, its integer in the low bits.
#[inline(always)]
fn exp_shifted(ehi: f64) -> f64 {
    fma(ehi, INV_LN2_N, EXP_SHIFT)
}

/// The exp table's row for ehi: j = round(ehi·128/ln 2) mod 128.
#[inline(always)]
pub(super) fn exp_index(ehi: f64) -> usize {
    (exp_shifted(ehi).to_bits() & 0x7f) as usize
}

/// Stage 3: exp(ehi + elo) = 2^(ki/128) exp(r) from the row of ehi.
#[inline(always)]
pub(super) fn exp_stage(ehi: f64, elo: f64, tail: f64, sbits: f64) -> f64 {
    let kd = exp_shifted(ehi);
    let ki = kd.to_bits();
    let kd = kd - EXP_SHIFT;
    let r = fma(kd, NEG_LN2_LO_N, fma(kd, NEG_LN2_HI_N, ehi));
    let r = elo + r;
    let scale = f64::from_bits(sbits.to_bits().wrapping_add(ki << 45));
    let c23 = fma(r, EXP_C3, EXP_C2);
    let tail_r = r + tail;
    let r2 = r * r;
    let c45 = fma(r, EXP_C5, EXP_C4);
    let p = fma(c23, r2, tail_r);
    let p = fma(c45, r2 * r2, p);
    fma(p, scale, scale)
}
