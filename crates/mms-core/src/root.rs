//! The scalar root solve of the `implicit-local` velocity term (docs/model.md#discretisations):
//! x + k ψ(sig(x)^α2) = r, with k = h·d_i ≥ 0.
//!
//! Substituting y = sig(x)^α2 (so x = sig(y)^{1/α2}) turns it into
//! g(y) = sig(y)^{1/α2} + k ψ(y) − r = 0, which is smooth and strictly increasing in y. The
//! root has the sign of r and |x| ≤ |r|, so y lies in [0, |r|^α2] (for r > 0); where ψ can be
//! inverted, y ≤ ψ⁻¹(r/k) tightens that bracket. Safeguarded Newton (a bisection step
//! whenever Newton leaves the bracket) within a fixed budget of iterations.

use crate::lanes::{Mask, Real};
use crate::shaping::Shaping;

/// Iteration budget of the bracketed Newton solve; a lane stops earlier once its step is
/// below a few ulps, and the solve once every lane has stopped.
pub const ROOT_ITERATIONS: usize = 80;

/// sign(r)·m for m ≥ 0 (or NaN), by selects: −m for r < 0, m for r > 0, r itself for r = ±0
/// or NaN. The same numbers as `signum(r) * m` wherever r is not NaN, but a NaN r comes back
/// with its own bits: a product of two NaNs keeps whichever the compiler put first, and
/// that differs between the scalar and the vectorised code.
#[inline(always)]
fn with_sign_of<T: Real>(r: T, m: T) -> T {
    T::select(r.lt(T::zero()), -m, T::select(r.gt(T::zero()), m, r))
}

/// Solves x + k ψ(sig(x)^α2) = r for x (lane by lane). Returns `(x, y)` with
/// y = sig(x)^α2, so that the caller can use ψ(y) without re-raising x to a power. k = 0
/// gives x = r.
#[inline(always)]
pub fn solve_velocity_root<T: Real>(r: T, k: f64, alpha2: f64, psi: &Shaping<f64>) -> (T, T) {
    let y = velocity_root_argument(r, k, alpha2, psi);
    let x = if k == 0.0 {
        r
    } else {
        T::select(
            r.equal(T::zero()),
            T::zero(),
            with_sign_of(r, y.abs().powf(T::splat(1.0 / alpha2))),
        )
    };
    (x, y)
}

/// The y = sig(x)^α2 of [`solve_velocity_root`] alone: what the law feeds to ψ. Every lane
/// runs the scalar algorithm: a lane's bracket, iterate and stopping test are its own, and
/// a lane that has stopped keeps its value while the others iterate.
#[inline(always)]
pub fn velocity_root_argument<T: Real>(r: T, k: f64, alpha2: f64, psi: &Shaping<f64>) -> T {
    let zero = T::zero();
    let nonzero = !r.equal(zero);
    let w = r.abs();
    let a2 = T::splat(alpha2);
    if k == 0.0 {
        return T::select(nonzero, with_sign_of(r, w.powf(a2)), zero);
    }
    let kk = T::splat(k);
    let p = T::splat(1.0 / alpha2);
    let mut lo = zero;
    let mut hi = w.powf(a2);
    let (bound, exists) = psi.upper_inverse(w / kk);
    hi = T::select(exists & bound.lt(hi), bound, hi);
    let eps = f64::EPSILON;
    let quadratic_stop = T::splat(libm::sqrt(eps) * 0.5);
    let two = T::splat(2.0);
    let two_eps = T::splat(2.0 * eps);
    // Newton from the upper end: for convex g (linear ψ with α2 < 1) it descends
    // monotonically onto the root.
    let mut y = hi;
    let mut active = nonzero;
    for _ in 0..ROOT_ITERATIONS {
        if !active.any() {
            break;
        }
        let yp = y.powf(p);
        let g = yp + kk * psi.apply(y) - w;
        active = active & !g.equal(zero);
        let above = g.gt(zero);
        hi = T::select(active & above, y, hi);
        lo = T::select(active & !above, y, lo);
        let dg = T::select(y.gt(zero), p * yp / y, zero) + kk * psi.derivative(y);
        let newton = y - g / dg;
        let inside = newton.gt(lo) & newton.lt(hi);
        let step = (newton - y).abs();
        let next = T::select(inside, newton, (lo + hi) / two);
        y = T::select(active, next, y);
        // Quadratic convergence: after a Newton step of relative size δ the error is of
        // order δ², below an ulp once δ ≤ 1e-8.
        active = active & !(inside & step.le(quadratic_stop * newton));
        active = active & !(hi - lo).le(two_eps * hi);
    }
    T::select(nonzero, with_sign_of(r, y), zero)
}
