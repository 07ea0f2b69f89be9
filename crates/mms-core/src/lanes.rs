//! The numbers the kernels compute with: [`Real`], implemented by `f64` and by
//! the lane vectors [`F64x4`] and [`F64x8`], where lane r of every value is run r of a pack
//! of independent runs.
//!
//! Every kernel of mms (the arm models, the law, the estimator, the root solve, the
//! integrator, the metrics) is written once over `T: Real`. A lane vector does each
//! operation lane by lane with the `f64` operation of the same name, comparisons give a
//! per-lane [`Mask`] and value branches are [`Real::select`]s, so lane r of a pack computes
//! exactly what the scalar code computes for run r alone: the lane width never changes a
//! result. Sine-cosine and power are the vectorised ports of [`vmath`](crate::vmath), the
//! same bits as the scalar path. (No operation is fused unless the algorithm says so: Rust
//! never contracts a·b + c into an FMA, so neither does any instruction set.) The one
//! freedom left is which NaN an operation on two NaNs returns (sign and payload may differ
//! between lanes and scalar code); whether a value is NaN never does.

use crate::isa::{Kernel, Portable, Simd};
use core::fmt::Debug;
use core::marker::PhantomData;
use core::ops::{
    Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

/// Per-lane truth values of a comparison.
pub trait Mask:
    Copy + Debug + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self>
{
    /// All lanes `b`.
    fn splat(b: bool) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> bool;
    /// Some lane is true.
    fn any(self) -> bool;
    /// Every lane is true.
    fn all(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> bool {
        b
    }
    #[inline(always)]
    fn lane(self, _: usize) -> bool {
        self
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
}

/// A real number, or a vector of [`Real::LANES`] of them computed lane by lane.
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Send
    + Sync
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The truth values of a comparison.
    type Mask: Mask;
    /// How many runs a value carries.
    const LANES: usize;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `i` as an `f64`.
    fn lane(self, i: usize) -> f64;
    /// Lane `i` set to `x`.
    fn set_lane(&mut self, i: usize, x: f64);
    /// |x|.
    fn abs(self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// The larger, as `f64::max` (a NaN loses).
    fn max(self, other: Self) -> Self;
    /// The smaller, as `f64::min` (a NaN loses).
    fn min(self, other: Self) -> Self;
    /// self < other.
    fn lt(self, other: Self) -> Self::Mask;
    /// self ≤ other.
    fn le(self, other: Self) -> Self::Mask;
    /// self == other.
    fn equal(self, other: Self) -> Self::Mask;
    /// Neither infinite nor NaN.
    fn is_finite(self) -> Self::Mask;
    /// `yes` where `mask`, else `no`.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// (sin x, cos x), bit for bit `libm::sincos` in every lane.
    fn sin_cos(self) -> (Self, Self);
    /// (sin, cos) of each of `xs`, exactly a [`Real::sin_cos`] each (the lane vectors
    /// compute them together, with more independent work in flight).
    #[inline(always)]
    fn sin_cos_each<const K: usize>(xs: [Self; K]) -> [(Self, Self); K] {
        xs.map(Self::sin_cos)
    }
    /// x^y: [`vmath::pow`](crate::vmath::pow) in every lane.
    fn powf(self, y: Self) -> Self;
    /// x_k^y_k of each pair, exactly a [`Real::powf`] each (the lane vectors compute them
    /// together, with more independent work in flight).
    #[inline(always)]
    fn powf_each<const K: usize>(xs: [Self; K], ys: [Self; K]) -> [Self; K] {
        let mut out = xs;
        for k in 0..K {
            out[k] = xs[k].powf(ys[k]);
        }
        out
    }
    /// tanh x.
    fn tanh(self) -> Self;
    /// atanh x.
    fn atanh(self) -> Self;
    /// Runs `kernel` as one out-of-line function compiled for this type's instruction set
    /// ([`Simd::vectorize`]; `f64` is portable).
    #[inline(always)]
    fn vectorize<K: Kernel>(kernel: K) -> K::Output {
        Portable::vectorize(kernel)
    }

    /// self > other.
    #[inline(always)]
    fn gt(self, other: Self) -> Self::Mask {
        other.lt(self)
    }
    /// self ≥ other.
    #[inline(always)]
    fn ge(self, other: Self) -> Self::Mask {
        other.le(self)
    }
    /// The value clamped to [lo, hi] as `max(lo).min(hi)` (never panics).
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
}

/// `f64` functions of the scalar path, each lane of a lane vector calls the same one: `std`'s
/// where the crate has it (the platform's libm), the `libm` crate's without. (Sine-cosine and
/// power are [`vmath`](crate::vmath)'s, vectorised for the lane vectors.)
mod f64_fns {
    #[cfg(feature = "std")]
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        x.tanh()
    }
    #[cfg(not(feature = "std"))]
    #[inline(always)]
    pub fn tanh(x: f64) -> f64 {
        libm::tanh(x)
    }
    #[cfg(feature = "std")]
    #[inline(always)]
    pub fn atanh(x: f64) -> f64 {
        x.atanh()
    }
    #[cfg(not(feature = "std"))]
    #[inline(always)]
    pub fn atanh(x: f64) -> f64 {
        libm::atanh(x)
    }
    #[cfg(feature = "std")]
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
}

impl Real for f64 {
    type Mask = bool;
    const LANES: usize = 1;

    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64_fns::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: f64) -> f64 {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: f64) -> f64 {
        f64::min(self, other)
    }
    #[inline(always)]
    fn lt(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: f64) -> bool {
        self <= other
    }
    #[inline(always)]
    fn equal(self, other: f64) -> bool {
        self == other
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn select(mask: bool, yes: f64, no: f64) -> f64 {
        if mask { yes } else { no }
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        crate::vmath::sin_cos(self)
    }
    #[inline(always)]
    fn powf(self, y: f64) -> f64 {
        crate::vmath::pow(self, y)
    }
    #[inline(always)]
    fn tanh(self) -> f64 {
        f64_fns::tanh(self)
    }
    #[inline(always)]
    fn atanh(self) -> f64 {
        f64_fns::atanh(self)
    }
}

/// Defines a lane vector of `$n` `f64`s and its mask.
/// `[f(0), f(1), …]`: `core::array::from_fn` as a plain loop, which is always inlined (and
/// so compiled in the caller's instruction set).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn each<U: Copy + Default, const N: usize>(mut f: impl FnMut(usize) -> U) -> [U; N] {
    let mut out = [U::default(); N];
    for i in 0..N {
        out[i] = f(i);
    }
    out
}

/// A lane mask's lane for a truth value: all ones (−1) for true, zero for false.
#[inline(always)]
pub(crate) fn truth(b: bool) -> i64 {
    -(b as i64)
}

macro_rules! lane_vector {
    ($name:ident, $mask:ident, $n:literal, $align:literal) => {
        /// A vector of
        #[doc = stringify!($n)]
        /// `f64` lanes, one run each, computed lane by lane (see the module docs).
        /// Its instruction set `S` ([`Simd`]) is what the kernels over it are compiled for.
        #[derive(Clone, Copy, Debug, PartialEq)]
        #[repr(C, align($align))]
        pub struct $name<S = Portable>(pub [f64; $n], pub PhantomData<S>);

        /// The per-lane truth values of a comparison of
        #[doc = concat!("[`", stringify!($name), "`]s,")]
        /// each lane all ones where true and zero where false: the form of the instruction
        /// sets' own vector masks, so that a mask stays in a vector register between the
        /// comparison that makes it and the selects that use it.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $mask([i64; $n]);

        impl $mask {
            /// The mask whose lane i is `lanes[i]`.
            #[inline(always)]
            pub fn from_array(lanes: [bool; $n]) -> Self {
                $mask(each(|i| truth(lanes[i])))
            }
            /// Every lane's truth value.
            #[inline(always)]
            pub fn to_array(self) -> [bool; $n] {
                each(|i| self.0[i] < 0)
            }
        }

        impl<S: Simd> $name<S> {
            /// The vector of these lanes.
            #[inline(always)]
            pub const fn new(lanes: [f64; $n]) -> Self {
                $name(lanes, PhantomData)
            }
            /// Lane `i` = `f(i)`.
            #[inline(always)]
            pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
                $name::new(each(f))
            }
            #[inline(always)]
            fn map(self, f: impl Fn(f64) -> f64) -> Self {
                $name::new(each(|i| f(self.0[i])))
            }
            #[inline(always)]
            fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                $name::new(each(|i| f(self.0[i], o.0[i])))
            }
            #[inline(always)]
            fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> $mask {
                $mask(each(|i| truth(f(self.0[i], o.0[i]))))
            }
        }

        impl Mask for $mask {
            #[inline(always)]
            fn splat(b: bool) -> Self {
                $mask([truth(b); $n])
            }
            #[inline(always)]
            fn lane(self, i: usize) -> bool {
                self.0[i] < 0
            }
            #[inline(always)]
            fn any(self) -> bool {
                self.0.iter().fold(0, |a, &b| a | b) < 0
            }
            #[inline(always)]
            fn all(self) -> bool {
                self.0.iter().fold(-1, |a, &b| a & b) < 0
            }
        }

        impl BitAnd for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                $mask(each(|i| self.0[i] & o.0[i]))
            }
        }
        impl BitOr for $mask {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                $mask(each(|i| self.0[i] | o.0[i]))
            }
        }
        impl Not for $mask {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                $mask(each(|i| !self.0[i]))
            }
        }

        impl<S: Simd> num_traits::Zero for $name<S> {
            #[inline(always)]
            fn zero() -> Self {
                $name::new([0.0; $n])
            }
            #[inline(always)]
            fn is_zero(&self) -> bool {
                self.0.iter().all(|&x| x == 0.0)
            }
        }
        impl<S: Simd> num_traits::One for $name<S> {
            #[inline(always)]
            fn one() -> Self {
                $name::new([1.0; $n])
            }
        }
        impl<S: Simd> Add for $name<S> {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                self.zip(o, |a, b| a + b)
            }
        }
        impl<S: Simd> Sub for $name<S> {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                self.zip(o, |a, b| a - b)
            }
        }
        impl<S: Simd> Mul for $name<S> {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                self.zip(o, |a, b| a * b)
            }
        }
        impl<S: Simd> Div for $name<S> {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                self.zip(o, |a, b| a / b)
            }
        }
        impl<S: Simd> Neg for $name<S> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                self.map(|a| -a)
            }
        }
        impl<S: Simd> AddAssign for $name<S> {
            #[inline(always)]
            fn add_assign(&mut self, o: Self) {
                *self = *self + o;
            }
        }
        impl<S: Simd> SubAssign for $name<S> {
            #[inline(always)]
            fn sub_assign(&mut self, o: Self) {
                *self = *self - o;
            }
        }
        impl<S: Simd> MulAssign for $name<S> {
            #[inline(always)]
            fn mul_assign(&mut self, o: Self) {
                *self = *self * o;
            }
        }
        impl<S: Simd> DivAssign for $name<S> {
            #[inline(always)]
            fn div_assign(&mut self, o: Self) {
                *self = *self / o;
            }
        }

        impl<S: Simd> Real for $name<S> {
            type Mask = $mask;
            const LANES: usize = $n;

            #[inline(always)]
            fn splat(x: f64) -> Self {
                $name::new([x; $n])
            }
            #[inline(always)]
            fn lane(self, i: usize) -> f64 {
                self.0[i]
            }
            #[inline(always)]
            fn set_lane(&mut self, i: usize, x: f64) {
                self.0[i] = x;
            }
            #[inline(always)]
            fn abs(self) -> Self {
                self.map(f64::abs)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                self.map(f64_fns::sqrt)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                self.zip(o, f64::max)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                self.zip(o, f64::min)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> $mask {
                self.test(o, |a, b| a < b)
            }
            #[inline(always)]
            fn le(self, o: Self) -> $mask {
                self.test(o, |a, b| a <= b)
            }
            #[inline(always)]
            fn equal(self, o: Self) -> $mask {
                self.test(o, |a, b| a == b)
            }
            #[inline(always)]
            fn is_finite(self) -> $mask {
                $mask(each(|i| truth(self.0[i].is_finite())))
            }
            #[inline(always)]
            fn select(mask: $mask, yes: Self, no: Self) -> Self {
                $name::new(each(|i| if mask.0[i] < 0 { yes.0[i] } else { no.0[i] }))
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                let (sin, cos) =
                    crate::vmath::sin_cos_lanes_in(S::ISA, core::array::from_ref(&self.0))[0];
                ($name::new(sin), $name::new(cos))
            }
            #[inline(always)]
            fn sin_cos_each<const K: usize>(xs: [Self; K]) -> [(Self, Self); K] {
                let mut inputs = [[0.0; $n]; K];
                for k in 0..K {
                    inputs[k] = xs[k].0;
                }
                let out = crate::vmath::sin_cos_lanes_in(S::ISA, &inputs);
                let mut pairs = [($name::new([0.0; $n]), $name::new([0.0; $n])); K];
                for k in 0..K {
                    pairs[k] = ($name::new(out[k].0), $name::new(out[k].1));
                }
                pairs
            }
            #[inline(always)]
            fn powf(self, y: Self) -> Self {
                $name::new(crate::vmath::pow_lanes_in(S::ISA, &self.0, &y.0))
            }
            #[inline(always)]
            fn powf_each<const K: usize>(xs: [Self; K], ys: [Self; K]) -> [Self; K] {
                let (mut x, mut y) = ([[0.0; $n]; K], [[0.0; $n]; K]);
                for k in 0..K {
                    (x[k], y[k]) = (xs[k].0, ys[k].0);
                }
                let out = crate::vmath::pow_lanes_each_in(S::ISA, &x, &y);
                let mut powers = xs;
                for k in 0..K {
                    powers[k] = $name::new(out[k]);
                }
                powers
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                self.map(f64_fns::tanh)
            }
            #[inline(always)]
            fn vectorize<K: Kernel>(kernel: K) -> K::Output {
                S::vectorize(kernel)
            }
            #[inline(always)]
            fn atanh(self) -> Self {
                self.map(f64_fns::atanh)
            }
        }
    };
}

lane_vector!(F64x4, Mask4, 4, 32);
lane_vector!(F64x8, Mask8, 8, 64);

/// Converts an `f64` constant into the kernel's number type (every lane).
#[inline(always)]
pub fn real<T: Real>(x: f64) -> T {
    T::splat(x)
}

/// The vector whose component k is `f(k)`, built as an array. (nalgebra's `zeros` and
/// `map` fill through an iterator, which the compiler does not keep in registers for lane
/// vectors: each component goes through memory, with a stall per store.)
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn vector_from_fn<T: Real, const M: usize>(
    mut f: impl FnMut(usize) -> T,
) -> crate::Vector<T, M> {
    let mut out = [T::zero(); M];
    for k in 0..M {
        out[k] = f(k);
    }
    crate::Vector::from_array_storage(nalgebra::ArrayStorage([out]))
}

/// The zero vector ([`vector_from_fn`]).
#[inline(always)]
pub(crate) fn zero_vector<T: Real, const M: usize>() -> crate::Vector<T, M> {
    vector_from_fn(|_| T::zero())
}

/// The sine and cosine of `xs[k]` for k < `n`, (0, 1) past it: [`Real::sin_cos_each`] two
/// at a time, for a count known at run time (an arm's joints at the capacity
/// [`MAX_JOINTS`](crate::MAX_JOINTS)). Every lane's result is the same as alone.
#[inline(always)]
pub(crate) fn sin_cos_first<T: Real, const C: usize>(n: usize, xs: &[T; C]) -> [(T, T); C] {
    let mut out = [(T::zero(), T::one()); C];
    let mut k = 0;
    while k + 1 < n {
        let [a, b] = T::sin_cos_each([xs[k], xs[k + 1]]);
        (out[k], out[k + 1]) = (a, b);
        k += 2;
    }
    if k < n {
        out[k] = xs[k].sin_cos();
    }
    out
}

/// The M × M zero matrix, built as an array (as [`vector_from_fn`]).
#[inline(always)]
pub(crate) fn zero_matrix<T: Real, const M: usize>() -> crate::Matrix<T, M> {
    crate::Matrix::from_array_storage(nalgebra::ArrayStorage([[T::zero(); M]; M]))
}

/// Every lane of an `f64` vector ([`vector_from_fn`]).
#[inline(always)]
pub(crate) fn splat_vector<T: Real, const M: usize>(
    v: &crate::Vector<f64, M>,
) -> crate::Vector<T, M> {
    vector_from_fn(|k| T::splat(v[k]))
}

/// `[f(x) for x in xs]` as a plain loop, always inlined (`array::map` of lane vectors is
/// left out of line); `seed` fills the array before.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn map_each<T: Copy, U: Copy, const K: usize>(
    xs: [T; K],
    seed: U,
    f: impl Fn(T) -> U,
) -> [U; K] {
    let mut out = [seed; K];
    for k in 0..K {
        out[k] = f(xs[k]);
    }
    out
}
