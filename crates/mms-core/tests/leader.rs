//! Leaders (docs/model.md#leader): the analytic derivatives against central finite differences of the
//! next-lower derivative, and the jerk bound against sampling.

use mms_core::{Leader, LeaderState, MAX_POLY_COEFFS, StandardLeader};
use nalgebra::{SMatrix, Vector2};
use proptest::prelude::*;

type L2 = StandardLeader<f64, 2>;

/// Checks v0, a0, ȧ0 against central differences of x0, v0, a0 with step `eps`, to within
/// `tol` (set by the caller from the truncation and rounding errors of the difference).
fn check_derivatives(leader: &L2, t: f64, eps: f64, tol: f64) -> Result<(), TestCaseError> {
    let s: LeaderState<f64, 2> = leader.state(t);
    let (p, m) = (leader.state(t + eps), leader.state(t - eps));
    let fd_v = (p.position - m.position) / (2.0 * eps);
    let fd_a = (p.velocity - m.velocity) / (2.0 * eps);
    let fd_j = (p.acceleration - m.acceleration) / (2.0 * eps);
    for (name, analytic, fd) in [
        ("velocity", s.velocity, fd_v),
        ("acceleration", s.acceleration, fd_a),
        ("jerk", s.jerk, fd_j),
    ] {
        prop_assert!(
            (analytic - fd).norm() <= tol,
            "{name} at t = {t}: analytic {analytic}, finite difference {fd}"
        );
    }
    Ok(())
}

/// max ‖ȧ0‖ over `samples + 1` equally spaced instants of [0, horizon].
fn sampled_jerk_max(leader: &L2, horizon: f64, samples: usize) -> f64 {
    (0..=samples)
        .map(|s| {
            leader
                .state(horizon * s as f64 / samples as f64)
                .jerk
                .norm()
        })
        .fold(0.0, f64::max)
}

fn paper_circle() -> L2 {
    StandardLeader::Circle {
        center: Vector2::zeros(),
        radius: 30.0,
        omega: 0.05 * core::f64::consts::PI,
        joints: [0, 1],
    }
}

#[test]
fn paper_circle_values() {
    let l = paper_circle();
    let w = 0.05 * core::f64::consts::PI;
    let s = l.state(0.0);
    assert_eq!(s.position, Vector2::new(30.0, 0.0));
    assert!((s.velocity - Vector2::new(0.0, 30.0 * w)).norm() < 1e-14);
    assert!((s.acceleration - Vector2::new(-30.0 * w * w, 0.0)).norm() < 1e-14);
    assert!((s.jerk - Vector2::new(0.0, -30.0 * w * w * w)).norm() < 1e-14);
    // A quarter turn takes 10 s.
    let s = l.state(10.0);
    assert!((s.position - Vector2::new(0.0, 30.0)).norm() < 1e-12);
    // sup ‖ȧ0‖ = R ω³ ≈ 0.1163 (docs/model.md#leader), and the samples reach it.
    let bound = l.jerk_bound(50.0);
    assert!((bound - 30.0 * w.powi(3)).abs() < 1e-15);
    assert!((bound - 0.1163).abs() < 5e-5, "R ω³ = {bound}");
    let sampled = sampled_jerk_max(&l, 50.0, 5000);
    assert!(
        (sampled - bound).abs() <= 1e-12 * bound,
        "sampled {sampled}, bound {bound}"
    );
}

#[test]
fn constant_leader_is_still() {
    let l = L2::Constant {
        position: Vector2::new(3.0, -2.0),
    };
    for t in [0.0, 1.5, 100.0] {
        let s = l.state(t);
        assert_eq!(s.position, Vector2::new(3.0, -2.0));
        assert_eq!(s.velocity + s.acceleration + s.jerk, Vector2::zeros());
    }
    assert_eq!(l.jerk_bound(10.0), 0.0);
}

#[test]
fn polynomial_known_values() {
    // x(t) = 1 + 2t + 3t² + 4t³, y(t) = t⁷.
    let mut c = SMatrix::<f64, 2, MAX_POLY_COEFFS>::zeros();
    c[(0, 0)] = 1.0;
    c[(0, 1)] = 2.0;
    c[(0, 2)] = 3.0;
    c[(0, 3)] = 4.0;
    c[(1, 7)] = 1.0;
    let l = L2::Polynomial { coefficients: c };
    let s = l.state(2.0);
    assert_eq!(s.position, Vector2::new(1.0 + 4.0 + 12.0 + 32.0, 128.0));
    assert_eq!(s.velocity, Vector2::new(2.0 + 12.0 + 48.0, 7.0 * 64.0));
    assert_eq!(s.acceleration, Vector2::new(6.0 + 48.0, 42.0 * 32.0));
    assert_eq!(s.jerk, Vector2::new(24.0, 210.0 * 16.0));
    // ȧ0 = (24, 210 t⁴) grows on [0, 1]: sup = ‖(24, 210)‖.
    let b = l.jerk_bound(1.0);
    let exact = (24.0f64 * 24.0 + 210.0 * 210.0).sqrt();
    assert!(b >= exact && b < exact * 1.01, "bound {b}, exact {exact}");
}

fn circle() -> impl Strategy<Value = L2> {
    (0.1f64..100.0, -2.0f64..2.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(r, w, cx, cy)| {
        StandardLeader::Circle {
            center: Vector2::new(cx, cy),
            radius: r,
            omega: w,
            joints: [0, 1],
        }
    })
}

fn sinusoid() -> impl Strategy<Value = L2> {
    let v = |lo: f64, hi: f64| (lo..hi, lo..hi).prop_map(|(a, b)| Vector2::new(a, b));
    (v(-20.0, 20.0), v(-3.0, 3.0), v(-3.2, 3.2), v(-10.0, 10.0)).prop_map(
        |(amplitude, omega, phase, offset)| StandardLeader::Sinusoid {
            amplitude,
            omega,
            phase,
            offset,
        },
    )
}

fn polynomial() -> impl Strategy<Value = L2> {
    proptest::collection::vec(-1.0f64..1.0, 2 * MAX_POLY_COEFFS).prop_map(|c| {
        StandardLeader::Polynomial {
            coefficients: SMatrix::<f64, 2, MAX_POLY_COEFFS>::from_row_slice(&c),
        }
    })
}

proptest! {
    #[test]
    fn circle_derivatives_match_finite_differences(l in circle(), t in 0.0f64..100.0) {
        let L2::Circle { radius, omega, .. } = l else { unreachable!() };
        // Truncation ε² R ω⁴ / 6, rounding 1e-16 (R + |center|) / ε.
        let eps = 1e-4;
        let tol = 1e-8 * radius * (1.0 + omega.abs()).powi(4) + 1e-9 * (1.0 + radius);
        check_derivatives(&l, t, eps, tol)?;
    }

    #[test]
    fn sinusoid_derivatives_match_finite_differences(l in sinusoid(), t in 0.0f64..100.0) {
        let L2::Sinusoid { amplitude, omega, .. } = l else { unreachable!() };
        let w = 1.0 + omega.abs().max();
        check_derivatives(&l, t, 1e-4, 1e-8 * amplitude.abs().max() * w.powi(4) + 1e-9)?;
    }

    #[test]
    fn polynomial_derivatives_match_finite_differences(l in polynomial(), t in 0.0f64..3.0) {
        // Derivatives up to order 4 are below Σ 7!/3! · 3⁷ ≈ 2e6 times the coefficient size;
        // ε = 1e-5 keeps truncation and rounding near 1e-3 relative to that, far below any
        // wrong term (which would be off by O(1) of the true value).
        let s = l.state(t);
        let scale = 1.0 + s.position.norm() + s.velocity.norm() + s.acceleration.norm()
            + s.jerk.norm();
        check_derivatives(&l, t, 1e-5, 1e-6 * scale.max(1e3))?;
    }

    #[test]
    fn circle_jerk_bound_is_r_omega_cubed(l in circle(), horizon in 0.0f64..100.0) {
        let L2::Circle { radius, omega, .. } = l else { unreachable!() };
        let b = l.jerk_bound(horizon);
        prop_assert!((b - radius * omega.abs().powi(3)).abs() <= 1e-12 * (1.0 + b));
        // ‖ȧ0‖ is constant on a circle.
        let j = l.state(horizon).jerk.norm();
        prop_assert!((j - b).abs() <= 1e-10 * (1.0 + b));
    }

    #[test]
    fn sinusoid_jerk_bound_covers_samples(l in sinusoid(), horizon in 0.1f64..50.0) {
        let b = l.jerk_bound(horizon);
        prop_assert!(b >= sampled_jerk_max(&l, horizon, 4000) * (1.0 - 1e-12));
    }

    #[test]
    fn polynomial_jerk_bound_covers_samples(l in polynomial(), horizon in 0.01f64..3.0) {
        let b = l.jerk_bound(horizon);
        let sampled = sampled_jerk_max(&l, horizon, 10_007);
        prop_assert!(b >= sampled * (1.0 - 1e-12), "bound {b} below sampled max {sampled}");
    }
}
