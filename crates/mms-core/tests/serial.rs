//! The serial arm (CRBA, RNEA and the solve) checked on random arms of 1, 2, 3, 6 and 7
//! joints against computations that do not reuse the recursive algorithms: the kinetic
//! energy from finite-differenced link poses, the Christoffel symbols of a finite-differenced
//! H, the gradient of the potential energy of the centres of mass, energy conservation of
//! integrated free motion, and the round trips between inverse and forward dynamics.

use mms_core::{
    ArmError, Integrator, Joint, Manipulator, Matrix, Pose, RigidInertia, SerialArm, Vector,
    integrate_held_torque,
};
use nalgebra::{DMatrix, Matrix3, SMatrix, Vector3};
use proptest::prelude::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// Uniform draws in [lo, hi) from a seeded stream.
struct Draw(ChaCha8Rng);

impl Draw {
    fn new(seed: u64) -> Self {
        Draw(ChaCha8Rng::seed_from_u64(seed))
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
    fn vec3(&mut self, range: f64) -> Vector3<f64> {
        Vector3::new(
            self.uniform(-range, range),
            self.uniform(-range, range),
            self.uniform(-range, range),
        )
    }
    fn angles(&mut self) -> [f64; 3] {
        let pi = core::f64::consts::PI;
        [
            self.uniform(-pi, pi),
            self.uniform(-pi, pi),
            self.uniform(-pi, pi),
        ]
    }
    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vec3(1.0);
            if v.norm() > 0.1 {
                return v.normalize();
            }
        }
    }
    fn vector<const M: usize>(&mut self, range: f64) -> Vector<f64, M> {
        Vector::<f64, M>::from_fn(|_, _| self.uniform(-range, range))
    }
}

/// A random physical inertia about the centre of mass: principal moments from second moments
/// (a, b, c) of the mass distribution, I = m (b + c, a + c, a + b) (so the triangle inequality
/// holds), turned by a random rotation.
fn random_inertia(draw: &mut Draw, mass: f64) -> Matrix3<f64> {
    let (a, b, c) = (
        draw.uniform(0.001, 0.1),
        draw.uniform(0.001, 0.1),
        draw.uniform(0.001, 0.1),
    );
    let principal = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * mass;
    let r = Pose::from_xyz_rpy([0.0; 3], draw.angles()).rotation;
    r * principal * r.transpose()
}

fn random_arm<const M: usize>(seed: u64, gravity: Vector3<f64>) -> SerialArm<f64, M> {
    let mut draw = Draw::new(seed);
    let joints = core::array::from_fn(|_| {
        let xyz = draw.vec3(0.5);
        let rpy = draw.angles();
        Joint::new(Pose::from_xyz_rpy([xyz.x, xyz.y, xyz.z], rpy), draw.unit())
    });
    let links = core::array::from_fn(|_| {
        let mass = draw.uniform(0.1, 10.0);
        let com = draw.vec3(0.3);
        let inertia = random_inertia(&mut draw, mass);
        RigidInertia::new(mass, com, inertia)
    });
    SerialArm::new(joints, links, gravity).expect("a valid random arm")
}

fn earth() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -9.81)
}

fn condition<const M: usize>(h: &Matrix<f64, M>) -> (f64, f64) {
    let eig = DMatrix::from_column_slice(M, M, h.as_slice()).symmetric_eigenvalues();
    (eig.min(), eig.max() / eig.min())
}

/// Kinetic energy from the link poses alone: per link ½ m |ċ|² + ½ ωᵀ I ω with ċ and ω
/// from central differences of the poses along q̇.
fn kinetic_energy_from_poses<const M: usize>(
    arm: &SerialArm<f64, M>,
    q: &Vector<f64, M>,
    qd: &Vector<f64, M>,
) -> f64 {
    let eps = 1e-6;
    let (plus, minus, now) = (
        arm.body_poses(&(q + qd * eps)),
        arm.body_poses(&(q - qd * eps)),
        arm.body_poses(q),
    );
    let mut energy = 0.0;
    for k in 0..M {
        let link = &arm.links()[k];
        let cdot = (plus[k].transform_point(&link.com) - minus[k].transform_point(&link.com))
            / (2.0 * eps);
        let rdot = (plus[k].rotation - minus[k].rotation) / (2.0 * eps);
        // ω× = Ṙ Rᵀ in the base frame; I in the base frame is R I_c Rᵀ.
        let wx = rdot * now[k].rotation.transpose();
        let w = Vector3::new(wx[(2, 1)], wx[(0, 2)], wx[(1, 0)]);
        let inertia = now[k].rotation * link.inertia * now[k].rotation.transpose();
        energy += 0.5 * link.mass * cdot.norm_squared() + 0.5 * w.dot(&(inertia * w));
    }
    energy
}

/// U = −Σ m_k gᵀ c_k from the centres of mass.
fn potential_energy<const M: usize>(arm: &SerialArm<f64, M>, q: &Vector<f64, M>) -> f64 {
    let coms = arm.com_positions(q);
    (0..M)
        .map(|k| -arm.links()[k].mass * arm.gravity_vector().dot(&coms[k]))
        .sum()
}

/// C(q, q̇) from the Christoffel symbols of a central-differenced H:
/// C_kj = Σ_i ½ (∂H_kj/∂q_i + ∂H_ki/∂q_j − ∂H_ij/∂q_k) q̇_i.
fn christoffel_coriolis<const M: usize>(
    arm: &SerialArm<f64, M>,
    q: &Vector<f64, M>,
    qd: &Vector<f64, M>,
) -> Matrix<f64, M> {
    let eps = 1e-6;
    let dh: [Matrix<f64, M>; M] = core::array::from_fn(|i| {
        let mut e = Vector::<f64, M>::zeros();
        e[i] = eps;
        (arm.mass_matrix(&(q + e)) - arm.mass_matrix(&(q - e))) / (2.0 * eps)
    });
    SMatrix::from_fn(|k, j| {
        (0..M)
            .map(|i| 0.5 * (dh[i][(k, j)] + dh[j][(k, i)] - dh[k][(i, j)]) * qd[i])
            .sum()
    })
}

/// Largest change of the total energy over `steps` RK4 steps of `h` at τ = 0.
fn energy_drift<const M: usize>(
    arm: &SerialArm<f64, M>,
    mut q: Vector<f64, M>,
    mut qd: Vector<f64, M>,
    h: f64,
    steps: usize,
) -> (f64, f64) {
    let energy = |q: &Vector<f64, M>, qd: &Vector<f64, M>| {
        0.5 * qd.dot(&(arm.mass_matrix(q) * qd)) + potential_energy(arm, q)
    };
    let e0 = energy(&q, &qd);
    let mut drift: f64 = 0.0;
    for _ in 0..steps {
        integrate_held_torque(
            Integrator::Rk4,
            arm,
            &mut q,
            &mut qd,
            &Vector::zeros(),
            h,
            1,
        );
        drift = drift.max((energy(&q, &qd) - e0).abs());
    }
    (drift, e0)
}

macro_rules! serial_properties {
    ($name:ident, $m:expr) => {
        mod $name {
            use super::*;
            const M: usize = $m;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn mass_matrix_is_symmetric_positive_definite(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let q = Draw::new(!seed).vector::<M>(5.0);
                    let h = arm.mass_matrix(&q);
                    prop_assert_eq!(h, h.transpose());
                    prop_assert!(h.cholesky().is_some(), "H = {h}");
                    prop_assert!(condition(&h).0 > 0.0);
                }

                #[test]
                fn mass_matrix_gives_the_kinetic_energy_of_the_links(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let mut draw = Draw::new(!seed);
                    let (q, qd) = (draw.vector::<M>(5.0), draw.vector::<M>(3.0));
                    let ke = 0.5 * qd.dot(&(arm.mass_matrix(&q) * qd));
                    let links = kinetic_energy_from_poses(&arm, &q, &qd);
                    prop_assert!((ke - links).abs() <= 1e-7 * (1.0 + ke), "{ke} vs {links}");
                }

                #[test]
                fn inverse_dynamics_is_mass_matrix_times_acceleration_plus_bias(
                    seed in any::<u64>()
                ) {
                    let arm = random_arm::<M>(seed, earth());
                    let mut draw = Draw::new(!seed);
                    let (q, qd, qdd) =
                        (draw.vector::<M>(5.0), draw.vector::<M>(3.0), draw.vector::<M>(10.0));
                    let tau = arm.inverse_dynamics(&q, &qd, &qdd);
                    let split = arm.mass_matrix(&q) * qdd + arm.bias(&q, &qd);
                    prop_assert!((tau - split).norm() <= 1e-12 * (1.0 + tau.norm()));
                    // The trait's generic forward dynamics (nalgebra's Cholesky) agrees too.
                    let chol = arm.mass_matrix(&q).cholesky().unwrap();
                    let generic = chol.solve(&(tau - arm.bias(&q, &qd)));
                    let mine = arm.forward_dynamics(&q, &qd, &tau);
                    let cond = condition(&arm.mass_matrix(&q)).1;
                    prop_assert!((mine - generic).norm() <= 1e-13 * cond * (1.0 + qdd.norm()));
                }

                #[test]
                fn forward_and_inverse_dynamics_invert_each_other(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let mut draw = Draw::new(!seed);
                    let (q, qd, qdd) =
                        (draw.vector::<M>(5.0), draw.vector::<M>(3.0), draw.vector::<M>(10.0));
                    let (lmin, cond) = condition(&arm.mass_matrix(&q));
                    let tau = arm.inverse_dynamics(&q, &qd, &qdd);
                    let back = arm.forward_dynamics(&q, &qd, &tau);
                    let scale = 1.0 + qdd.norm() + tau.norm() / lmin;
                    prop_assert!((back - qdd).norm() <= 1e-13 * cond * scale,
                        "q̈ = {qdd}, back {back}, cond {cond}");
                    let tau2 = draw.vector::<M>(50.0);
                    let acc = arm.forward_dynamics(&q, &qd, &tau2);
                    let again = arm.inverse_dynamics(&q, &qd, &acc);
                    prop_assert!((again - tau2).norm() <= 1e-12 * cond * (1.0 + tau2.norm()),
                        "τ = {tau2}, again {again}");
                }

                #[test]
                fn bias_at_rest_is_gravity(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let q = Draw::new(!seed).vector::<M>(5.0);
                    let g = arm.gravity(&q);
                    let b = arm.bias(&q, &Vector::zeros());
                    prop_assert!((g - b).norm() <= 1e-12 * (1.0 + g.norm()), "{g} vs {b}");
                }

                #[test]
                fn coriolis_from_christoffel_symbols_is_the_velocity_bias(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let mut draw = Draw::new(!seed);
                    let (q, qd) = (draw.vector::<M>(5.0), draw.vector::<M>(3.0));
                    let c = christoffel_coriolis(&arm, &q, &qd);
                    let velocity_bias = arm.bias(&q, &qd) - arm.gravity(&q);
                    let scale = 1.0 + velocity_bias.norm();
                    prop_assert!((c * qd - velocity_bias).norm() <= 1e-6 * scale,
                        "C q̇ = {}, bias − g = {velocity_bias}", c * qd);
                    // Ḣ − 2C skew-symmetric, Ḣ by central differences along q̇.
                    let eps = 1e-6;
                    let hdot = (arm.mass_matrix(&(q + qd * eps))
                        - arm.mass_matrix(&(q - qd * eps))) / (2.0 * eps);
                    let n = hdot - c * 2.0;
                    prop_assert!((n + n.transpose()).norm() <= 1e-6 * (1.0 + hdot.norm()),
                        "Ḣ − 2C = {n}");
                }

                #[test]
                fn gravity_is_the_gradient_of_the_potential_energy(seed in any::<u64>()) {
                    let arm = random_arm::<M>(seed, earth());
                    let q = Draw::new(!seed).vector::<M>(5.0);
                    let g = arm.gravity(&q);
                    let eps = 1e-6;
                    let scale = 1.0 + g.norm();
                    for k in 0..M {
                        let mut e = Vector::<f64, M>::zeros();
                        e[k] = eps;
                        let fd = (potential_energy(&arm, &(q + e))
                            - potential_energy(&arm, &(q - e))) / (2.0 * eps);
                        prop_assert!((g[k] - fd).abs() <= 1e-7 * scale, "g[{k}] = {}, ∂U = {fd}", g[k]);
                    }
                }
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(8))]

                /// Free motion conserves ½ q̇ᵀ H q̇ without gravity and ½ q̇ᵀ H q̇ + U with it.
                #[test]
                fn energy_is_conserved_in_free_motion(seed in any::<u64>()) {
                    let mut draw = Draw::new(!seed);
                    let (q, qd) = (draw.vector::<M>(3.0), draw.vector::<M>(1.0));
                    for gravity in [Vector3::zeros(), earth()] {
                        let arm = random_arm::<M>(seed, gravity);
                        let (drift, e0) = energy_drift(&arm, q, qd, 1e-4, 300);
                        prop_assert!(drift <= 1e-8 * (1.0 + e0.abs()), "drift {drift} of {e0}");
                    }
                }
            }
        }
    };
}

serial_properties!(one_joint, 1);
serial_properties!(two_joints, 2);
serial_properties!(three_joints, 3);
serial_properties!(six_joints, 6);
serial_properties!(seven_joints, 7);

/// A pendulum about y with its centre of mass at (l, 0, 0): rotating by q about y sends x
/// to (cos q, 0, −sin q), so U = −m g l sin q and g(q) = −m g l cos q; H = I_yy + m l².
#[test]
fn a_pendulum_has_the_textbook_dynamics() {
    let (m, l, iyy) = (2.0, 0.7, 0.05);
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.1, iyy, 0.2));
    let arm = SerialArm::<f64, 1>::new(
        [Joint::new(
            Pose::from_xyz_rpy([0.1, 0.2, 0.3], [0.0; 3]),
            Vector3::y(),
        )],
        [RigidInertia::new(m, Vector3::new(l, 0.0, 0.0), inertia)],
        earth(),
    )
    .unwrap();
    for q in [-2.0, -0.3, 0.0, 0.4, 1.5] {
        let q = Vector::<f64, 1>::new(q);
        let h = arm.mass_matrix(&q)[(0, 0)];
        assert!((h - (iyy + m * l * l)).abs() < 1e-14);
        let g = arm.gravity(&q)[0];
        assert!((g - (-m * 9.81 * l * q[0].cos())).abs() < 1e-13, "{g}");
        // One joint: no Coriolis or centrifugal torque.
        assert!((arm.bias(&q, &Vector::<f64, 1>::new(3.0))[0] - g).abs() < 1e-13);
    }
}

/// A scaled axis is normalised; the link poses follow the given frames (not the internally
/// aligned ones).
#[test]
fn axes_are_normalised_and_poses_follow_the_given_frames() {
    let link = RigidInertia::new(1.0, Vector3::new(0.2, 0.1, 0.0), Matrix3::identity() * 0.01);
    let axis = Vector3::new(1.0, 2.0, -0.5);
    let joint = Joint::new(
        Pose::from_xyz_rpy([0.0, 0.0, 0.4], [0.3, -0.2, 1.0]),
        axis * 3.0,
    );
    let arm = SerialArm::<f64, 1>::new([joint], [link], earth()).unwrap();
    assert!((arm.joints()[0].axis - axis.normalize()).norm() < 1e-15);
    let q = Vector::<f64, 1>::new(0.8);
    let expected = joint
        .origin
        .compose(&Pose::from_axis_angle(&axis.normalize(), 0.8));
    let got = arm.body_poses(&q)[0];
    assert!((got.rotation - expected.rotation).norm() < 1e-14);
    assert!((got.translation - expected.translation).norm() < 1e-15);
}

#[test]
fn invalid_arms_are_rejected_with_the_element_named() {
    let good = RigidInertia::new(1.0, Vector3::zeros(), Matrix3::identity() * 0.01);
    let joint = Joint::new(Pose::identity(), Vector3::z());
    let build = |joints: [Joint<f64>; 3], links: [RigidInertia<f64>; 3]| {
        SerialArm::<f64, 3>::new(joints, links, earth()).unwrap_err()
    };
    let mut joints = [joint; 3];
    joints[1].axis = Vector3::zeros();
    let err = build(joints, [good; 3]);
    assert_eq!(err, ArmError::ZeroAxis { joint: 2 });
    assert_eq!(err.to_string(), "joint 2: axis has zero length");

    let mut links = [good; 3];
    links[2].mass = -1.0;
    let err = build([joint; 3], links);
    assert_eq!(err.to_string(), "link 3: mass must be > 0, got -1");

    let mut links = [good; 3];
    links[0].inertia = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -0.1));
    let err = build([joint; 3], links);
    assert_eq!(err, ArmError::InertiaNotPositiveSemidefinite { link: 1 });
    assert_eq!(
        err.to_string(),
        "link 1: inertia is not positive semi-definite"
    );

    let mut links = [good; 3];
    links[1].inertia[(0, 1)] = 0.005; // not symmetric
    assert_eq!(
        build([joint; 3], links),
        ArmError::InertiaNotPositiveSemidefinite { link: 2 }
    );

    // A point mass (I_c = 0) off every axis is a body; three coaxial joints whose links
    // are point masses on the axis move nothing after the first: H(0) is singular there.
    let mut links = [good; 3];
    links[2] = RigidInertia::new(0.5, Vector3::new(0.1, 0.0, 0.0), Matrix3::zeros());
    let offset = Joint::new(
        Pose::from_translation(Vector3::new(0.3, 0.0, 0.0)),
        Vector3::z(),
    );
    assert!(SerialArm::<f64, 3>::new([joint, offset, offset], links, earth()).is_ok());
    let on_axis = RigidInertia::new(0.5, Vector3::zeros(), Matrix3::zeros());
    let err = build([joint; 3], [on_axis; 3]);
    assert_eq!(err, ArmError::SingularMassMatrix { joint: 1 });
    assert!(
        err.to_string()
            .starts_with("joint 1: the mass matrix H(0) is singular")
    );

    let mut links = [good; 3];
    links[1].com.x = f64::NAN;
    assert_eq!(
        build([joint; 3], links).to_string(),
        "link 2: com is not finite"
    );

    let arm = SerialArm::<f64, 3>::new([joint; 3], [good; 3], earth()).unwrap();
    assert_eq!(
        arm.with_link(4, good).unwrap_err().to_string(),
        "link 4: the arm has links 1 to 3"
    );
    assert_eq!(
        arm.with_gravity(Vector3::new(0.0, f64::INFINITY, 0.0))
            .unwrap_err(),
        ArmError::NonFiniteGravity
    );
}

/// Merging two bodies and expressing them in another frame keeps mass, centre of mass and
/// the inertia about any point.
#[test]
fn rigid_inertias_merge_and_move_consistently() {
    let mut draw = Draw::new(7);
    let a = RigidInertia::new(2.0, draw.vec3(0.5), random_inertia(&mut draw, 2.0));
    let b = RigidInertia::new(0.5, draw.vec3(0.5), random_inertia(&mut draw, 0.5));
    let sum = a + b;
    assert!((sum.mass - 2.5).abs() < 1e-15);
    // Inertia about the origin: Σ I_c − m [c]×².
    let about_origin = |body: &RigidInertia<f64>| {
        let cx = body.com.cross_matrix();
        body.inertia - cx * cx * body.mass
    };
    assert!((about_origin(&sum) - about_origin(&a) - about_origin(&b)).norm() < 1e-14);
    let pose = Pose::from_xyz_rpy([0.3, -0.1, 0.2], [0.5, 0.4, -1.2]);
    let moved = a.expressed_in_parent(&pose) + b.expressed_in_parent(&pose);
    let expected = sum.expressed_in_parent(&pose);
    assert!((moved.com - expected.com).norm() < 1e-14);
    assert!((moved.inertia - expected.inertia).norm() < 1e-14);
    assert!(sum.inertia_is_positive_definite());
    // Pose composition and inversion.
    let identity = pose.compose(&pose.inverse());
    assert!((identity.rotation - Matrix3::identity()).norm() < 1e-15);
    assert!(identity.translation.norm() < 1e-15);
}
