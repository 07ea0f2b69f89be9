//! Scalar helpers of docs/model.md#control-law: sgn with sgn(0) = 0 and sig(z)^κ = |z|^κ sign(z); the
//! trigonometry the arm models evaluate in every RK4 stage.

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

/// A scalar with a fast, accurate (< 1 ulp, fdlibm) sine-cosine pair: the models evaluate
/// it in every RK4 stage, where glibc's correctly-rounded-in-most-cases `sincos` costs about
/// twice as much.
pub trait FastTrig: RealField + Copy {
    /// (sin x, cos x).
    fn fast_sin_cos(self) -> (Self, Self);
}

impl FastTrig for f64 {
    #[inline(always)]
    fn fast_sin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
}

impl FastTrig for f32 {
    #[inline(always)]
    fn fast_sin_cos(self) -> (f32, f32) {
        libm::sincosf(self)
    }
}
