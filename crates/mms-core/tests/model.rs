//! The Euler-Lagrange model (docs/model.md#agents): properties of the paper's 2-link arm checked against
//! computations that do not reuse the crate's formulas (link kinematics, potential energy
//! from link heights, finite differences, the trait's generic defaults).

mod common;
use common::planar2_strategy;
use mms_core::{
    CoriolisMatrix, Integrator, Manipulator, Matrix, Planar2, Vector, integrate_held_torque,
};
use nalgebra::{Matrix2, Vector2};
use proptest::prelude::*;

/// Kinetic energy from the links' own motion: ½ m |v_c|² + ½ I ω² per link, with the
/// centre-of-mass velocities differentiated by hand from the link geometry (angles from the
/// horizontal, q2 relative to link 1).
fn kinetic_energy_from_links(arm: &Planar2<f64>, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
    let (q1, q12) = (q[0], q[0] + q[1]);
    let (w1, w12) = (qd[0], qd[0] + qd[1]);
    // c1 = lc1 (cos q1, sin q1); c2 = l1 (cos q1, sin q1) + lc2 (cos q12, sin q12).
    let vc1 = Vector2::new(-arm.lc1 * q1.sin() * w1, arm.lc1 * q1.cos() * w1);
    let vc2 = Vector2::new(
        -arm.l1 * q1.sin() * w1 - arm.lc2 * q12.sin() * w12,
        arm.l1 * q1.cos() * w1 + arm.lc2 * q12.cos() * w12,
    );
    0.5 * arm.m1 * vc1.norm_squared()
        + 0.5 * arm.i1 * w1 * w1
        + 0.5 * arm.m2 * vc2.norm_squared()
        + 0.5 * arm.i2 * w12 * w12
}

/// Potential energy from the heights of the links' centres of mass.
fn potential_energy_from_links(arm: &Planar2<f64>, q: &Vector2<f64>) -> f64 {
    let y1 = arm.lc1 * q[0].sin();
    let y2 = arm.l1 * q[0].sin() + arm.lc2 * (q[0] + q[1]).sin();
    arm.g * (arm.m1 * y1 + arm.m2 * y2)
}

/// Only the primitive terms, the bias formed from the closed-form C and g: inverse and
/// forward dynamics come from the trait's generic defaults (matrix products and a Cholesky
/// solve).
struct GenericOnly(Planar2<f64>);

impl Manipulator<f64, 2> for GenericOnly {
    fn mass_matrix(&self, q: &Vector<f64, 2>) -> Matrix<f64, 2> {
        self.0.mass_matrix(q)
    }
    fn bias(&self, q: &Vector<f64, 2>, qd: &Vector<f64, 2>) -> Vector<f64, 2> {
        self.0.coriolis(q, qd) * qd + self.0.gravity(q)
    }
}

/// The arm without gravity: τ = 0 is then free motion, along which ½ q̇ᵀ H q̇ is conserved.
struct Weightless(Planar2<f64>);

impl Manipulator<f64, 2> for Weightless {
    fn mass_matrix(&self, q: &Vector<f64, 2>) -> Matrix<f64, 2> {
        self.0.mass_matrix(q)
    }
    fn bias(&self, q: &Vector<f64, 2>, qd: &Vector<f64, 2>) -> Vector<f64, 2> {
        self.0.coriolis(q, qd) * qd
    }
}

fn vec2(range: f64) -> impl Strategy<Value = Vector2<f64>> {
    (-range..range, -range..range).prop_map(|(a, b)| Vector2::new(a, b))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn uniform_arm_matches_the_documented_parameters() {
    let arm = Planar2::<f64>::uniform();
    assert_eq!((arm.m1, arm.m2, arm.l1, arm.l2), (1.0, 1.0, 1.0, 1.0));
    assert_eq!((arm.lc1, arm.lc2, arm.g), (0.5, 0.5, 9.81));
    assert!((arm.i1 - 1.0 / 12.0).abs() < 1e-16 && (arm.i2 - 1.0 / 12.0).abs() < 1e-16);
    // At q = 0: H11 = 0.25 + (1 + 0.25 + 1) + 1/6, H12 = 0.25 + 0.5 + 1/12, H22 = 1/3.
    let h = arm.mass_matrix(&Vector2::zeros());
    assert!((h[(0, 0)] - (2.5 + 1.0 / 6.0)).abs() < 1e-14);
    assert!((h[(0, 1)] - (0.75 + 1.0 / 12.0)).abs() < 1e-14);
    assert!((h[(1, 1)] - (0.25 + 1.0 / 12.0)).abs() < 1e-14);
    // Horizontal and stretched out: g1 = (0.5 + 1) g + 0.5 g, g2 = 0.5 g.
    let g = arm.gravity(&Vector2::zeros());
    assert!((g[0] - 2.0 * 9.81).abs() < 1e-12 && (g[1] - 0.5 * 9.81).abs() < 1e-12);
    // Pointing straight up: no gravity torque.
    let g = arm.gravity(&Vector2::new(core::f64::consts::FRAC_PI_2, 0.0));
    assert!(g.norm() < 1e-12);
}

proptest! {
    #[test]
    fn inertia_is_symmetric_positive_definite(arm in planar2_strategy(), q in vec2(10.0)) {
        let h = arm.mass_matrix(&q);
        prop_assert_eq!(h[(0, 1)], h[(1, 0)]);
        let eig = h.symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig:?} of H = {h}");
        // A direct certificate as well: leading minors positive.
        prop_assert!(h[(0, 0)] > 0.0 && h.determinant() > 0.0);
    }

    #[test]
    fn inertia_gives_the_kinetic_energy_of_the_links(
        arm in planar2_strategy(), q in vec2(10.0), qd in vec2(10.0)
    ) {
        let h = arm.mass_matrix(&q);
        let ke = 0.5 * qd.dot(&(h * qd));
        let links = kinetic_energy_from_links(&arm, &q, &qd);
        prop_assert!(close(ke, links, 1e-12), "½q̇ᵀHq̇ = {ke}, links: {links}");
    }

    #[test]
    fn hdot_minus_two_c_is_skew_symmetric(
        arm in planar2_strategy(), q in vec2(10.0), qd in vec2(10.0)
    ) {
        let eps = 1e-6;
        let hdot = (arm.mass_matrix(&(q + qd * eps)) - arm.mass_matrix(&(q - qd * eps))) / (2.0 * eps);
        let n: Matrix2<f64> = hdot - arm.coriolis(&q, &qd) * 2.0;
        let scale = 1.0 + hdot.norm() + arm.coriolis(&q, &qd).norm();
        let sym = n + n.transpose();
        prop_assert!(sym.norm() <= 1e-6 * scale, "Ḣ − 2C = {n}");
        // And the energy identity it encodes: q̇ᵀ(Ḣ − 2C)q̇ = 0.
        prop_assert!(qd.dot(&(n * qd)).abs() <= 1e-6 * scale * (1.0 + qd.norm_squared()));
    }

    #[test]
    fn coriolis_matches_christoffel_symbols_of_the_inertia(
        arm in planar2_strategy(), q in vec2(10.0), qd in vec2(10.0)
    ) {
        // C q̇ = Ḣ q̇ − ½ ∂/∂q (q̇ᵀ H q̇), both by central differences of H alone.
        let eps = 1e-6;
        let hdot = (arm.mass_matrix(&(q + qd * eps)) - arm.mass_matrix(&(q - qd * eps))) / (2.0 * eps);
        let mut grad = Vector2::zeros();
        for k in 0..2 {
            let mut e = Vector2::zeros();
            e[k] = eps;
            let ke = |q: Vector2<f64>| qd.dot(&(arm.mass_matrix(&q) * qd));
            grad[k] = (ke(q + e) - ke(q - e)) / (2.0 * eps);
        }
        let expected = hdot * qd - grad * 0.5;
        let got = arm.coriolis(&q, &qd) * qd;
        let scale = 1.0 + expected.norm();
        prop_assert!((got - expected).norm() <= 1e-6 * scale, "C q̇ = {got}, expected {expected}");
    }

    #[test]
    fn gravity_is_the_gradient_of_the_potential_energy(arm in planar2_strategy(), q in vec2(10.0)) {
        let eps = 1e-6;
        let g = arm.gravity(&q);
        for k in 0..2 {
            let mut e = Vector2::zeros();
            e[k] = eps;
            let fd = (potential_energy_from_links(&arm, &(q + e))
                - potential_energy_from_links(&arm, &(q - e)))
                / (2.0 * eps);
            let scale = 1.0 + arm.g * (arm.m1 + arm.m2) * (arm.l1 + arm.l2);
            prop_assert!((g[k] - fd).abs() <= 1e-7 * scale, "g[{k}] = {}, ∂U/∂q = {fd}", g[k]);
        }
    }

    #[test]
    fn forward_dynamics_inverts_inverse_dynamics(
        arm in planar2_strategy(), q in vec2(10.0), qd in vec2(10.0), qdd in vec2(100.0)
    ) {
        let tau = arm.inverse_dynamics(&q, &qd, &qdd);
        // τ = H q̈ + C q̇ + g, with the products formed here.
        let direct = arm.mass_matrix(&q) * qdd + arm.coriolis(&q, &qd) * qd + arm.gravity(&q);
        let scale = 1.0 + direct.norm();
        prop_assert!((tau - direct).norm() <= 1e-12 * scale);
        let back = arm.forward_dynamics(&q, &qd, &tau);
        // Conditioning: the error is amplified by cond(H) at most.
        let eig = arm.mass_matrix(&q).symmetric_eigenvalues();
        let cond = eig.max() / eig.min();
        prop_assert!(
            (back - qdd).norm() <= 1e-13 * cond * (1.0 + qdd.norm() + scale / eig.min()),
            "q̈ = {qdd}, recovered {back}, cond {cond}"
        );
    }

    #[test]
    fn closed_form_dynamics_agree_with_the_generic_defaults(
        arm in planar2_strategy(), q in vec2(10.0), qd in vec2(10.0), v in vec2(100.0)
    ) {
        let generic = GenericOnly(arm);
        let a = arm.inverse_dynamics(&q, &qd, &v);
        let b = generic.inverse_dynamics(&q, &qd, &v);
        prop_assert!((a - b).norm() <= 1e-12 * (1.0 + a.norm()), "{a} vs {b}");
        let eig = arm.mass_matrix(&q).symmetric_eigenvalues();
        let cond = eig.max() / eig.min();
        let a = arm.forward_dynamics(&q, &qd, &v);
        let b = generic.forward_dynamics(&q, &qd, &v);
        prop_assert!((a - b).norm() <= 1e-13 * cond * (1.0 + a.norm()), "{a} vs {b}");
    }
}

/// Integrates τ = 0 with RK4 at 1 ms for `steps` steps and returns the largest change of
/// `energy` from its initial value.
fn free_motion_drift<A: Manipulator<f64, 2>>(
    arm: &A,
    q: &mut Vector2<f64>,
    qd: &mut Vector2<f64>,
    steps: usize,
    energy: impl Fn(&Vector2<f64>, &Vector2<f64>) -> f64,
) -> f64 {
    let e0 = energy(q, qd);
    let mut drift: f64 = 0.0;
    for _ in 0..steps {
        integrate_held_torque(Integrator::Rk4, arm, q, qd, &Vector2::zeros(), 1e-3, 1);
        drift = drift.max((energy(q, qd) - e0).abs());
    }
    drift
}

/// Total energy of the unforced arm, from link geometry, over 2 s of RK4 at 1 ms.
#[test]
fn total_energy_is_conserved_without_torque() {
    let arm = Planar2::<f64>::uniform();
    let energy = |q: &Vector2<f64>, qd: &Vector2<f64>| {
        kinetic_energy_from_links(&arm, q, qd) + potential_energy_from_links(&arm, q)
    };
    let (mut q, mut qd) = (Vector2::new(0.3, -1.1), Vector2::new(1.5, -2.0));
    let e0 = energy(&q, &qd);
    let drift = free_motion_drift(&arm, &mut q, &mut qd, 2000, energy);
    assert!(q.norm() > 0.5 && qd.norm() > 0.5, "the arm moved");
    assert!(
        drift < 1e-7 * (1.0 + e0.abs()),
        "energy drift {drift} of {e0}"
    );
}

/// With gravity removed, free motion keeps ½ q̇ᵀ H q̇ constant (d/dt = ½ q̇ᵀ(Ḣ − 2C)q̇ = 0).
#[test]
fn kinetic_energy_is_conserved_in_free_motion() {
    let arm = Weightless(Planar2::<f64>::uniform());
    let ke = |q: &Vector2<f64>, qd: &Vector2<f64>| 0.5 * qd.dot(&(arm.mass_matrix(q) * qd));
    let (mut q, mut qd) = (Vector2::new(-0.7, 2.0), Vector2::new(3.0, -4.0));
    let e0 = ke(&q, &qd);
    let drift = free_motion_drift(&arm, &mut q, &mut qd, 1000, ke);
    // The joint velocities change (the Coriolis terms act), the energy does not.
    assert!((qd - Vector2::new(3.0, -4.0)).norm() > 0.1);
    assert!(drift < 1e-8 * e0, "kinetic energy drift {drift} of {e0}");
}
