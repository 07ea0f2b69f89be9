//! Scalar helpers of docs/model.md#control-law: sgn with sgn(0) = 0 and sig(z)^κ = |z|^κ sign(z),
//! as selects, so that they run lane by lane.

use crate::lanes::Real;
pub use crate::lanes::real;

/// sgn(x): −1, 0 or 1, with sgn(0) = 0 (unlike `f64::signum`); NaN gives 0.
#[inline(always)]
pub fn sgn<T: Real>(x: T) -> T {
    let zero = T::zero();
    let one = T::one();
    T::select(x.gt(zero), one, T::select(x.lt(zero), -one, zero))
}

/// sig(z)^κ = |z|^κ sign(z) (componentwise in the paper).
#[inline(always)]
pub fn sig<T: Real>(z: T, kappa: T) -> T {
    let zero = T::zero();
    T::select(z.equal(zero), zero, sgn(z) * z.abs().powf(kappa))
}
