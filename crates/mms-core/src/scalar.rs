//! Scalar helpers of docs/model.md#control-law: sgn with sgn(0) = 0 and sig(z)^κ = |z|^κ sign(z),
//! as selects, so that they run lane by lane.

use crate::lanes::Real;
use crate::lanes::map_each;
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
    let [s] = sig_each([z], kappa);
    s
}

/// [`sig`] of each of `z` with the same κ, exactly a [`sig`] each (the powers computed
/// together: [`Real::powf_each`]).
#[inline(always)]
pub fn sig_each<T: Real, const K: usize>(z: [T; K], kappa: T) -> [T; K] {
    let zero = T::zero();
    let powers = T::powf_each(map_each(z, zero, T::abs), [kappa; K]);
    let mut out = z;
    for k in 0..K {
        out[k] = T::select(z[k].equal(zero), zero, sgn(z[k]) * powers[k]);
    }
    out
}
