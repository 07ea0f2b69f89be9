//! Scalar helpers of SPEC §5: sgn with sgn(0) = 0 and sig(z)^κ = |z|^κ sign(z).

use nalgebra::RealField;

/// Converts an `f64` constant into the scalar type.
#[inline(always)]
pub fn real<T: RealField>(x: f64) -> T {
    nalgebra::convert(x)
}

/// sgn(x): −1, 0 or 1, with sgn(0) = 0 (unlike `f64::signum`).
#[inline(always)]
pub fn sgn<T: RealField + Copy>(x: T) -> T {
    if x > T::zero() {
        T::one()
    } else if x < T::zero() {
        -T::one()
    } else {
        T::zero()
    }
}

/// sig(z)^κ = |z|^κ sign(z) (componentwise in the paper).
#[inline(always)]
pub fn sig<T: RealField + Copy>(z: T, kappa: T) -> T {
    if z == T::zero() {
        T::zero()
    } else {
        sgn(z) * z.abs().powf(kappa)
    }
}
