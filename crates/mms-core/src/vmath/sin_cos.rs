//! The sine-cosine port: fdlibm's `sincos` (s_sin.c) with the medium range of `__rem_pio2`
//! and the kernels `__sin` and `__cos`, over a number type with bit access, branch-free, bit
//! for bit `libm::sincos` on the lanes it covers (see the module docs of `vmath`).

use crate::lanes::{Mask, Real};
use core::fmt::Debug;
use core::ops::{BitAnd, BitOr, Not};

/// Integer lanes holding the bit patterns of a number's lanes, for the bit-level steps of
/// the ports (high words, exponent fields, the quadrant).
/// Two's-complement, every operation wrapping (never panicking), comparisons signed.
pub(super) trait LaneInt:
    Copy + Debug + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self>
{
    /// The truth values of a comparison.
    type Mask: Mask;
    /// `x` in every lane.
    fn splat(x: i64) -> Self;
    /// self − other, wrapping.
    fn wrapping_sub(self, other: Self) -> Self;
    /// self >> n, logical (zero-filling), for a constant n below the lane width.
    fn shift_right_logical(self, n: u32) -> Self;
    /// self << n, for a constant n below the lane width.
    fn shift_left(self, n: u32) -> Self;
    /// self ^ other.
    fn xor(self, other: Self) -> Self;
    /// self == other.
    fn equal(self, other: Self) -> Self::Mask;
    /// self < other, signed.
    fn lt(self, other: Self) -> Self::Mask;
    /// `yes` where `mask`, else `no`.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
}

impl LaneInt for i64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: i64) -> i64 {
        x
    }
    #[inline(always)]
    fn wrapping_sub(self, other: i64) -> i64 {
        i64::wrapping_sub(self, other)
    }
    #[inline(always)]
    fn shift_right_logical(self, n: u32) -> i64 {
        u64::wrapping_shr(self as u64, n) as i64
    }
    #[inline(always)]
    fn shift_left(self, n: u32) -> i64 {
        i64::wrapping_shl(self, n)
    }
    #[inline(always)]
    fn xor(self, other: i64) -> i64 {
        self ^ other
    }
    #[inline(always)]
    fn equal(self, other: i64) -> bool {
        self == other
    }
    #[inline(always)]
    fn lt(self, other: i64) -> bool {
        self < other
    }
    #[inline(always)]
    fn select(mask: bool, yes: i64, no: i64) -> i64 {
        if mask { yes } else { no }
    }
}

/// A [`Real`] whose lanes' bit patterns the ports read and write.
pub(super) trait Bitwise: Real {
    /// The bit patterns of the lanes.
    type Bits: LaneInt<Mask = Self::Mask>;
    /// The IEEE 754 bit pattern of every lane, as `f64::to_bits` (reinterpreted as signed).
    fn to_bits(self) -> Self::Bits;
    /// The number of every lane's bit pattern, as `f64::from_bits`.
    fn from_bits(bits: Self::Bits) -> Self;
}

impl Bitwise for f64 {
    type Bits = i64;
    #[inline(always)]
    fn to_bits(self) -> i64 {
        f64::to_bits(self) as i64
    }
    #[inline(always)]
    fn from_bits(bits: i64) -> f64 {
        f64::from_bits(bits as u64)
    }
}

/// The lane integers of `T`.
type Bits<T> = <T as Bitwise>::Bits;

/// `x` as a lane integer in every lane.
#[inline(always)]
fn int<T: Bitwise>(x: i64) -> Bits<T> {
    <Bits<T> as LaneInt>::splat(x)
}

/// The high 32-bit word of each lane's bit pattern, zero-extended (sign bit included).
#[inline(always)]
fn high_word<T: Bitwise>(x: T) -> Bits<T> {
    x.to_bits().shift_right_logical(32)
}

/// 1.5·2^52: adding it to a number below 2^51 in magnitude rounds it to an integer held in
/// the low bits of the sum's bit pattern.
const TO_INT: f64 = 1.5 / f64::EPSILON;

/// Mask of lanes where `a <= b` for integers.
#[inline(always)]
fn int_le<T: Bitwise>(a: Bits<T>, b: i64) -> T::Mask {
    a.lt(int::<T>(b + 1))
}

// ----------------------------------------------------------------------------------------
// sin_cos: port of sincos (s_sin.c), __rem_pio2 (medium range), __sin, __cos.

/// 2/π (0x3FE45F30, 0x6DC9C883).
const INV_PIO2: f64 = f64::from_bits(0x3fe45f30_6dc9c883); // 6.36619772367581382433e-1
/// First 33 bits of π/2 (0x3FF921FB, 0x54400000).
const PIO2_1: f64 = f64::from_bits(0x3ff921fb_54400000); // 1.57079632673412561417e0
/// π/2 − PIO2_1 (0x3DD0B461, 0x1A626331).
const PIO2_1T: f64 = f64::from_bits(0x3dd0b461_1a626331); // 6.07710050650619224932e-11

/// __sin coefficients S1..S6.
const S1: f64 = f64::from_bits(0xbfc55555_55555549); // -1.66666666666666324348e-1
const S2: f64 = f64::from_bits(0x3f811111_1110f8a6); // 8.33333333332248946124e-3
const S3: f64 = f64::from_bits(0xbf2a01a0_19c161d5); // -1.98412698298579493134e-4
const S4: f64 = f64::from_bits(0x3ec71de3_57b1fe7d); // 2.75573137070700676789e-6
const S5: f64 = f64::from_bits(0xbe5ae5e6_8a2b9ceb); // -2.50507602534068634195e-8
const S6: f64 = f64::from_bits(0x3de5d93a_5acfd57c); // 1.58969099521155010221e-10
/// __cos coefficients C1..C6.
const C1: f64 = f64::from_bits(0x3fa55555_5555554c); // 4.16666666666666019037e-2
const C2: f64 = f64::from_bits(0xbf56c16c_16c15177); // -1.38888888888741095749e-3
const C3: f64 = f64::from_bits(0x3efa01a0_19cb1590); // 2.48015872894767294178e-5
const C4: f64 = f64::from_bits(0xbe927e4f_809c52ad); // -2.75573143513906633035e-7
const C5: f64 = f64::from_bits(0x3e21ee9e_bdb4b1c4); // 2.08757232129817482790e-9
const C6: f64 = f64::from_bits(0xbda8fae9_be8838d4); // -1.13596475577881948265e-11

/// High word of 9π/4: up to it `__rem_pio2` has its cases by range, and below π/4 there is
/// no reduction.
pub(super) const LOW_LIMIT: i64 = 0x401c_463b;

/// High word of 2^20·π/2: from it on rem_pio2 needs the large (Payne-Hanek) reduction,
/// which this port leaves to `libm`.
const MEDIUM_LIMIT: i64 = 0x4139_21fb;

/// (sin x, cos x) per lane, bit for bit `libm::sincos`, and the lanes the port does not
/// cover, whose values are to be replaced: |x| ≥ 2^20·π/2 ≈ 1.6e6, infinite or NaN, and x so
/// close to a multiple of π/2 that `__rem_pio2` needs more than one round (x·2/π within
/// about 2^-16 of an integer, relatively).
///
/// Whether x lies below 9π/4 for the port (|x|'s high word ≤ [`LOW_LIMIT`]): where some
/// lane does, [`sin_cos_in_range`] is to be called with `LOW`.
#[inline(always)]
pub(super) fn is_low(x: f64) -> bool {
    (high_word(x) & 0x7fff_ffff) <= LOW_LIMIT
}

/// `LOW`: whether some lane may lie below 9π/4 (|x| ≤ [`LOW_LIMIT`]'s high word). Without
/// one, the cases of small arguments are not evaluated (no lane would take them).
#[inline(always)]
pub(super) fn sin_cos_in_range<T: Bitwise, const LOW: bool>(x: T) -> (T, T, T::Mask) {
    let c = T::splat;
    let bits = x.to_bits();
    let ix = high_word(x) & int::<T>(0x7fff_ffff);
    let negative = bits.lt(int::<T>(0));

    // |x| ~<= π/4: no reduction; below 2^-27·√2, (x, 1).
    let none = T::Mask::splat(false);
    let small = if LOW {
        int_le::<T>(ix, 0x3fe9_21fb)
    } else {
        none
    };
    let tiny = if LOW {
        ix.lt(int::<T>(0x3e46_a09e))
    } else {
        none
    };
    let beyond_medium = !ix.lt(int::<T>(MEDIUM_LIMIT));

    // __rem_pio2 below 9π/4: n = ±k for k = 1..4 by the range of |x|, except near π/2, π,
    // 3π/2 and 2π (cancellation), which take the medium case.
    let up_to_5pio4 = int_le::<T>(ix, 0x400f_6a7a);
    let up_to_3pio4 = int_le::<T>(ix, 0x4002_d97c);
    let up_to_9pio4 = if LOW {
        int_le::<T>(ix, LOW_LIMIT)
    } else {
        none
    };
    let up_to_7pio4 = int_le::<T>(ix, 0x4015_fdbc);
    let near_multiple = (up_to_5pio4 & (ix & int::<T>(0xfffff)).equal(int::<T>(0x921fb)))
        | (!up_to_5pio4 & up_to_7pio4 & ix.equal(int::<T>(0x4012_d97c)))
        | (!up_to_7pio4 & up_to_9pio4 & ix.equal(int::<T>(0x4019_21fb)));
    let by_multiple = up_to_9pio4 & !near_multiple;
    let k = T::select(
        up_to_5pio4,
        T::select(up_to_3pio4, c(1.0), c(2.0)),
        T::select(up_to_7pio4, c(3.0), c(4.0)),
    );

    // The medium case: n = rint(x·2/π).
    let tmp = x * c(INV_PIO2) + c(TO_INT);
    let f_medium = tmp - c(TO_INT);
    let f_n = T::select(by_multiple, T::select(negative, -k, k), f_medium);
    // Either case's one round is x − n·PIO2_1 − n·PIO2_1T with its n: below 9π/4 fdlibm
    // writes it as x ∓ k·PIO2_1 ∓ k·PIO2_1T, the same operations on the same numbers (k·PIO2_1
    // is exact), so one reduction serves both. (f_n + 1.5·2^52 is exact and its pattern is
    // that of 1.5·2^52 + n, so its low bits are n's, two's complement.)
    // Without a lane below 9π/4, f_n + 1.5·2^52 is `tmp` itself (an integer-valued number
    // of [2^52, 2^53), where subtracting and adding back 1.5·2^52 are exact).
    let n_reduced = if LOW {
        (f_n + c(TO_INT)).to_bits()
    } else {
        tmp.to_bits()
    };
    let r = x - f_n * c(PIO2_1);
    let w = f_n * c(PIO2_1T); // 1st round, good to 85 bits
    let y0_reduced = r - w;
    let y1_reduced = (r - y0_reduced) - w;
    // A medium lane whose first round cancels too much (|x| close to a multiple of π/2)
    // needs rem_pio2's 2nd and 3rd rounds: it is left to `libm` (rare, and the same bits).
    let ex = ix.shift_right_logical(20);
    let exponent = |y: T| y.to_bits().shift_right_logical(52) & int::<T>(0x7ff);
    let second = int::<T>(16).lt(ex.wrapping_sub(exponent(y0_reduced)));

    let y0 = T::select(small, x, y0_reduced);
    let y1 = T::select(small, T::zero(), y1_reduced);
    let n = LaneInt::select(small, int::<T>(0), n_reduced);

    // __sin(y0, y1, iy) and __cos(y0, y1); iy = 0 (y1 ignored) for the unreduced lanes.
    let z = y0 * y0;
    let w = z * z;
    let r = c(S2) + z * (c(S3) + z * c(S4)) + z * w * (c(S5) + z * c(S6));
    let v = z * y0;
    let sin_unreduced = y0 + v * (c(S1) + z * r);
    let sin_reduced = y0 - ((z * (c(0.5) * y1 - v * r) - y1) - v * c(S1));
    let s = T::select(small, sin_unreduced, sin_reduced);
    let r = z * (c(C1) + z * (c(C2) + z * c(C3))) + w * w * (c(C4) + z * (c(C5) + z * c(C6)));
    let hz = c(0.5) * z;
    let w = c(1.0) - hz;
    let co = w + (((c(1.0) - w) - hz) + (z * r - y0 * y1));

    // Quadrant n mod 4: (s, c), (c, −s), (−s, −c), (−c, s). The sine is negated where bit 1
    // of n is set, the cosine where bits 0 and 1 differ; a negation flips the sign bit, so
    // the bits themselves are moved there and flipped in.
    let odd = (n & int::<T>(1)).equal(int::<T>(1));
    let sin = T::select(odd, co, s);
    let cos = T::select(odd, s, co);
    let sign = int::<T>(i64::MIN);
    let bit1 = n.shift_left(62);
    let sin = T::from_bits(sin.to_bits().xor(bit1 & sign));
    let cos = T::from_bits(cos.to_bits().xor(bit1.xor(n.shift_left(63)) & sign));
    let sin = T::select(tiny, x, sin);
    let cos = T::select(tiny, c(1.0), cos);

    let beyond = beyond_medium | (second & !small & !by_multiple);
    (sin, cos, beyond)
}
