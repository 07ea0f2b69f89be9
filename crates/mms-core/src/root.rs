//! The scalar root solve of the `implicit-local` velocity term (docs/model.md#discretisations):
//! x + k ψ(sig(x)^α2) = r, with k = h·d_i ≥ 0.
//!
//! Substituting y = sig(x)^α2 (so x = sig(y)^{1/α2}) turns it into
//! g(y) = sig(y)^{1/α2} + k ψ(y) − r = 0, which is smooth and strictly increasing in y. The
//! root has the sign of r and |x| ≤ |r|, so y lies in [0, |r|^α2] (for r > 0); where ψ can be
//! inverted, y ≤ ψ⁻¹(r/k) tightens that bracket. Safeguarded Newton (a bisection step
//! whenever Newton leaves the bracket) within a fixed budget of iterations.

use crate::shaping::Shaping;
use nalgebra::RealField;

/// Iteration budget of the bracketed Newton solve; it stops earlier once the step is below
/// a few ulps.
pub const ROOT_ITERATIONS: usize = 80;

/// Solves x + k ψ(sig(x)^α2) = r for x. Returns `(x, y)` with y = sig(x)^α2, so that the
/// caller can use ψ(y) without re-raising x to a power. k = 0 gives x = r.
pub fn solve_velocity_root<T: RealField + Copy>(r: T, k: T, alpha2: T, psi: &Shaping<T>) -> (T, T) {
    let y = velocity_root_argument(r, k, alpha2, psi);
    let x = if k == T::zero() {
        r
    } else {
        r.signum() * y.abs().powf(T::one() / alpha2)
    };
    (x, y)
}

/// The y = sig(x)^α2 of [`solve_velocity_root`] alone: what the law feeds to ψ.
#[inline]
pub fn velocity_root_argument<T: RealField + Copy>(r: T, k: T, alpha2: T, psi: &Shaping<T>) -> T {
    let zero = T::zero();
    if r == zero {
        return zero;
    }
    let w = r.abs();
    if k == zero {
        return r.signum() * w.powf(alpha2);
    }
    let p = T::one() / alpha2;
    let mut lo = zero;
    let mut hi = w.powf(alpha2);
    if let Some(bound) = psi.upper_inverse(w / k)
        && bound < hi
    {
        hi = bound;
    }
    let eps = T::default_epsilon();
    let quadratic_stop = eps.sqrt() * nalgebra::convert::<f64, T>(0.5);
    let two = T::one() + T::one();
    // Newton from the upper end: for convex g (linear ψ with α2 < 1) it descends
    // monotonically onto the root.
    let mut y = hi;
    for _ in 0..ROOT_ITERATIONS {
        let yp = y.powf(p);
        let g = yp + k * psi.apply(y) - w;
        if g == zero {
            break;
        }
        if g > zero {
            hi = y;
        } else {
            lo = y;
        }
        let dg = if y > zero { p * yp / y } else { zero } + k * psi.derivative(y);
        let newton = y - g / dg;
        if newton > lo && newton < hi {
            let step = (newton - y).abs();
            y = newton;
            // Quadratic convergence: after a Newton step of relative size δ the error is
            // of order δ², below an ulp once δ ≤ 1e-8.
            if step <= quadratic_stop * y {
                break;
            }
        } else {
            y = (lo + hi) / two;
        }
        if hi - lo <= two * eps * hi {
            break;
        }
    }
    r.signum() * y
}
