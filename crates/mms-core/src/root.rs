//! The scalar root solve of the `implicit-local` velocity term (docs/model.md#discretisations):
//! x + k ψ(sig(x)^α2) = r, with k = h·d_i ≥ 0.
//!
//! Substituting y = sig(x)^α2 (so x = sig(y)^{1/α2}) turns it into
//! g(y) = sig(y)^{1/α2} + k ψ(y) − r = 0, which is smooth and strictly increasing in y. The
//! root has the sign of r and |x| ≤ |r|, so y lies in [0, |r|^α2] (for r > 0); where ψ can be
//! inverted, y ≤ ψ⁻¹(r/k) tightens that bracket. Safeguarded Newton (a bisection step
//! whenever Newton leaves the bracket) within a fixed budget of iterations.

use crate::lanes::{Mask, Real, map_each};
use crate::shaping::Shaping;

/// Iteration budget of the bracketed Newton solve; a lane stops earlier once its step is
/// below a few ulps, and the solve once every lane has stopped.
pub const ROOT_ITERATIONS: usize = 80;

/// A Newton step below this fraction of the iterate, √ε/2 = 2^-27, ends a lane's solve
/// (the next step would be below ε: convergence is quadratic there).
const QUADRATIC_STOP: f64 = 7.450_580_596_923_828e-9;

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
    let [y] = velocity_root_argument_each([r], k, alpha2, psi);
    y
}

/// [`velocity_root_argument`] of each of `r` (an agent's joints) with the same k, α2 and ψ,
/// exactly one solve each: the K solves iterate together (their powers computed together,
/// [`Real::powf_each`]) until every lane of every one has stopped; a stopped solve's values
/// are kept by the same selects as a stopped lane's.
#[inline(always)]
pub fn velocity_root_argument_each<T: Real, const K: usize>(
    r: [T; K],
    k: f64,
    alpha2: f64,
    psi: &Shaping<f64>,
) -> [T; K] {
    let zero = T::zero();
    let nonzero = map_each(r, T::Mask::splat(false), |r| !r.equal(zero));
    let w = map_each(r, zero, T::abs);
    let a2 = T::splat(alpha2);
    let mut out = r;
    if k == 0.0 {
        let powers = T::powf_each(w, [a2; K]);
        for j in 0..K {
            out[j] = T::select(nonzero[j], with_sign_of(r[j], powers[j]), zero);
        }
        return out;
    }
    let kk = T::splat(k);
    let p = T::splat(1.0 / alpha2);
    let mut lo = [zero; K];
    // The bracket's top into an array of its own: a select back into the array it reads
    // from becomes a masked store, which the next load of the array then waits for.
    let top = T::powf_each(w, [a2; K]);
    let mut hi = [zero; K];
    for j in 0..K {
        let (bound, exists) = psi.upper_inverse(w[j] / kk);
        hi[j] = T::select(exists & bound.lt(top[j]), bound, top[j]);
    }
    let quadratic_stop = T::splat(QUADRATIC_STOP);
    let two = T::splat(2.0);
    let two_eps = T::splat(2.0 * f64::EPSILON);
    let mut y = hi;
    let mut active = nonzero;
    for _ in 0..ROOT_ITERATIONS {
        if !active.iter().fold(false, |any, a| any | a.any()) {
            break;
        }
        let yp = T::powf_each(y, [p; K]);
        for j in 0..K {
            let g = yp[j] + kk * psi.apply(y[j]) - w[j];
            active[j] = active[j] & !g.equal(zero);
            let above = g.gt(zero);
            hi[j] = T::select(active[j] & above, y[j], hi[j]);
            lo[j] = T::select(active[j] & !above, y[j], lo[j]);
            let dg = T::select(y[j].gt(zero), p * yp[j] / y[j], zero) + kk * psi.derivative(y[j]);
            let newton = y[j] - g / dg;
            let inside = newton.gt(lo[j]) & newton.lt(hi[j]);
            let step = (newton - y[j]).abs();
            let next = T::select(inside, newton, (lo[j] + hi[j]) / two);
            y[j] = T::select(active[j], next, y[j]);
            active[j] = active[j] & !(inside & step.le(quadratic_stop * newton));
            active[j] = active[j] & !(hi[j] - lo[j]).le(two_eps * hi[j]);
        }
    }
    for j in 0..K {
        out[j] = T::select(nonzero[j], with_sign_of(r[j], y[j]), zero);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::QUADRATIC_STOP;

    #[test]
    fn quadratic_stop_is_half_the_root_of_epsilon() {
        assert_eq!(
            QUADRATIC_STOP.to_bits(),
            (libm::sqrt(f64::EPSILON) * 0.5).to_bits()
        );
    }
}
