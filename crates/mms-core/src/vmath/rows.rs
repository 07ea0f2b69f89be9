//! The power's table rows for 8 lanes in AVX-512 and for 4 in AVX2, fetched by one load
//! per lane and transposed in registers: the gathers the compiler writes for the lookups
//! fetch element by element, five per vector, and on some CPUs (AMD Zen 4) they cost a
//! third of the power. The same table entries either way, so the same bits.

#![allow(unsafe_code)]

use super::pow::{EXP_ROWS, LOG_ROWS};
use core::arch::x86_64::{
    __m256d, _mm_loadu_pd, _mm256_castpd128_pd256, _mm256_insertf128_pd, _mm256_loadu_pd,
    _mm256_permute2f128_pd, _mm256_storeu_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd,
    _mm512_castpd256_pd512, _mm512_insertf64x4, _mm512_permutex2var_pd, _mm512_setr_epi64,
    _mm512_storeu_pd, _mm512_unpackhi_pd, _mm512_unpacklo_pd,
};

/// The log table's row `i` (taken mod 128): [1/c, log c, tail, 0].
#[inline]
#[target_feature(enable = "avx")]
fn log_row(i: u64) -> __m256d {
    // SAFETY: every row is 4 f64s, the index masked to the table's 128 rows.
    unsafe { _mm256_loadu_pd(LOG_ROWS.0[(i & 0x7f) as usize].as_ptr()) }
}

/// The exp table's rows `i` and `j` (taken mod 128) in one register: [t_i s_i | t_j s_j].
#[inline]
#[target_feature(enable = "avx")]
fn exp_pair(i: u64, j: u64) -> __m256d {
    let rows = &EXP_ROWS.0;
    // SAFETY: every row is 2 f64s, the indices masked to the table's 128 rows.
    let (lo, hi) = unsafe {
        (
            _mm_loadu_pd(rows[(i & 0x7f) as usize].as_ptr()),
            _mm_loadu_pd(rows[(j & 0x7f) as usize].as_ptr()),
        )
    };
    _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(lo), hi)
}

/// (1/c, log c, its tail) of the log table's rows `idx` (each taken mod 128), as three
/// vectors of 8 lanes.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) fn log_rows8(idx: &[u64; 8]) -> [[f64; 8]; 3] {
    let row = |j: usize| log_row(idx[j]);
    // Rows j and j + 4 in one register: [a_j b_j c_j 0 | a_j+4 b_j+4 c_j+4 0].
    let z0 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(row(0)), row(4));
    let z1 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(row(1)), row(5));
    let z2 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(row(2)), row(6));
    let z3 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(row(3)), row(7));
    // [a0 a1 | c0 c1 | a4 a5 | c4 c5], [b0 b1 | 0 0 | b4 b5 | 0 0] and the same of 2, 3, 6, 7.
    let (ac01, b01) = (_mm512_unpacklo_pd(z0, z1), _mm512_unpackhi_pd(z0, z1));
    let (ac23, b23) = (_mm512_unpacklo_pd(z2, z3), _mm512_unpackhi_pd(z2, z3));
    let first = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    let second = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    let mut out = [[0.0; 8]; 3];
    // SAFETY: each store writes the 8 f64s of one output array.
    unsafe {
        _mm512_storeu_pd(
            out[0].as_mut_ptr(),
            _mm512_permutex2var_pd(ac01, first, ac23),
        );
        _mm512_storeu_pd(out[1].as_mut_ptr(), _mm512_permutex2var_pd(b01, first, b23));
        _mm512_storeu_pd(
            out[2].as_mut_ptr(),
            _mm512_permutex2var_pd(ac01, second, ac23),
        );
    }
    out
}

/// (tail, bits) of the exp table's rows `idx` (each taken mod 128), as two vectors of 8
/// lanes.
#[inline]
#[target_feature(enable = "avx512f")]
pub(super) fn exp_rows8(idx: &[u64; 8]) -> [[f64; 8]; 2] {
    let pair = |j: usize, k: usize| exp_pair(idx[j], idx[k]);
    // [t0 s0 t1 s1 t2 s2 t3 s3] and the same of rows 4..7.
    let z0 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(pair(0, 1)), pair(2, 3));
    let z1 = _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(pair(4, 5)), pair(6, 7));
    let even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14);
    let odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
    let mut out = [[0.0; 8]; 2];
    // SAFETY: each store writes the 8 f64s of one output array.
    unsafe {
        _mm512_storeu_pd(out[0].as_mut_ptr(), _mm512_permutex2var_pd(z0, even, z1));
        _mm512_storeu_pd(out[1].as_mut_ptr(), _mm512_permutex2var_pd(z0, odd, z1));
    }
    out
}

/// [`log_rows8`] for 4 lanes in AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn log_rows4(idx: &[u64; 4]) -> [[f64; 4]; 3] {
    let row = |j: usize| log_row(idx[j]);
    let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
    // [a0 a1 c0 c1], [b0 b1 0 0] and the same of rows 2, 3.
    let (ac01, b01) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
    let (ac23, b23) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
    let mut out = [[0.0; 4]; 3];
    // SAFETY: each store writes the 4 f64s of one output array.
    unsafe {
        _mm256_storeu_pd(
            out[0].as_mut_ptr(),
            _mm256_permute2f128_pd::<0x20>(ac01, ac23),
        );
        _mm256_storeu_pd(
            out[1].as_mut_ptr(),
            _mm256_permute2f128_pd::<0x20>(b01, b23),
        );
        _mm256_storeu_pd(
            out[2].as_mut_ptr(),
            _mm256_permute2f128_pd::<0x31>(ac01, ac23),
        );
    }
    out
}

/// [`exp_rows8`] for 4 lanes in AVX2.
#[inline]
#[target_feature(enable = "avx2")]
pub(super) fn exp_rows4(idx: &[u64; 4]) -> [[f64; 4]; 2] {
    let pair = |j: usize, k: usize| exp_pair(idx[j], idx[k]);
    // [t0 s0 | t2 s2] and [t1 s1 | t3 s3].
    let (even, odd) = (pair(0, 2), pair(1, 3));
    let mut out = [[0.0; 4]; 2];
    // SAFETY: each store writes the 4 f64s of one output array.
    unsafe {
        _mm256_storeu_pd(out[0].as_mut_ptr(), _mm256_unpacklo_pd(even, odd));
        _mm256_storeu_pd(out[1].as_mut_ptr(), _mm256_unpackhi_pd(even, odd));
    }
    out
}
