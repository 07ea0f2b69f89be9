//! A fixed-base serial chain of `M` revolute or prismatic joints (the form a URDF arm takes
//! once its fixed and locked joints are merged), with the recursive algorithms of rigid-body dynamics in Featherstone's
//! spatial notation (*Rigid Body Dynamics Algorithms*, 2008):
//!
//! - the mass matrix H(q) by the composite-rigid-body algorithm (CRBA): composite inertias
//!   Iᶜ_λ(i) += ⁱX_λ(i)ᵀ Iᶜ_i ⁱX_λ(i) from the tip down, then H_ii = S_iᵀ Iᶜ_i S_i and
//!   H_ij = S_jᵀ (ʲX_iᵀ … F_i) along the path to the base;
//! - inverse dynamics τ = H q̈ + C q̇ + g by the recursive Newton-Euler algorithm (RNEA) in
//!   one pass: v_i = X_i v_λ + S_i q̇_i, a_i = X_i a_λ + S_i q̈_i + v_i × S_i q̇_i,
//!   f_i = I_i a_i + v_i ×* I_i v_i outwards, τ_i = S_iᵀ f_i and f_λ += X_iᵀ f_i inwards,
//!   with gravity entering as the base acceleration a_0 = (0, −g);
//! - the bias C q̇ + g as the RNEA at q̈ = 0, gravity g(q) as the RNEA at q̇ = q̈ = 0;
//! - forward dynamics q̈ = H⁻¹ (τ − C q̇ − g) by CRBA, RNEA and an LDLᵀ solve, sharing one
//!   forward-kinematics pass.
//!
//! The model is constant and the workspace lives on the stack of each call: nothing is
//! allocated and no branch depends on the data (loop counts and each joint's kind fixed by
//! the model, a Cholesky-type solve without pivoting), so the same code can step several runs in SIMD
//! lanes. The algorithms read the model at the capacity [`MAX_JOINTS`], the joint count
//! known at run time, so that one compiled kernel per number type serves every arm.
//!
//! Frames. Joint k (1-based, as the error messages count) has its `origin` pose in the frame
//! of link k − 1 (link 0 is the fixed base) and rotates link k about its unit `axis` (or, a
//! prismatic joint, slides it along the axis: S = (0; e_z), X_J = xlt(q e_z)), given in the
//! joint frame, which is link k's frame. At construction every joint frame is turned
//! so that its axis is z (the per-call joint rotation is then a rotation about z), and the
//! link inertias are re-expressed accordingly; [`SerialArm::body_poses`] reports the link
//! frames as they were given.

use crate::kernels::{self, InlineDynamics, Joints, padded, unpadded};
use crate::lanes::{Real, sin_cos_first, vector_from_fn, zero_matrix, zero_vector};
use crate::model::Manipulator;
use crate::spatial::{
    Pose, RigidInertia, SpatialInertia, cross_force, force_to_parent, motion_to_child,
    solve_spd_in_place,
};
use crate::{MAX_JOINTS, Matrix, Vector};
use core::fmt;
use nalgebra::{Matrix3, Vector3};

/// How a joint moves its child about or along its axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// A rotation by q (rad) about the axis: S = (â, 0).
    Revolute,
    /// A translation by q (m) along the axis: S = (0, â).
    Prismatic,
}

/// One joint: its pose in the parent link's frame at q = 0, its axis in its own frame, and
/// whether it turns or slides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint<T> {
    /// The joint frame (= the child link's frame at q = 0) in the parent link's frame.
    pub origin: Pose<T>,
    /// The axis in the joint frame (normalised at construction).
    pub axis: Vector3<T>,
    /// Revolute or prismatic.
    pub kind: JointKind,
}

impl JointKind {
    /// `"revolute"` or `"prismatic"`.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        }
    }

    /// The units of its position, rate and effort: rad, rad/s, N·m or m, m/s, N.
    pub fn units(self) -> (&'static str, &'static str, &'static str) {
        match self {
            JointKind::Revolute => ("rad", "rad/s", "N·m"),
            JointKind::Prismatic => ("m", "m/s", "N"),
        }
    }
}

impl<T: Real> Joint<T> {
    /// A joint at `origin` rotating about `axis`.
    pub fn new(origin: Pose<T>, axis: Vector3<T>) -> Self {
        Joint {
            origin,
            axis,
            kind: JointKind::Revolute,
        }
    }

    /// A joint at `origin` sliding along `axis`.
    pub fn prismatic(origin: Pose<T>, axis: Vector3<T>) -> Self {
        Joint {
            origin,
            axis,
            kind: JointKind::Prismatic,
        }
    }
}

/// Why an arm model was rejected. Joints and links are counted from 1 (link 0 is the base).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ArmError {
    /// A joint axis of (near) zero length.
    ZeroAxis {
        /// 1-based joint index.
        joint: usize,
    },
    /// A link mass that is not > 0.
    NonPositiveMass {
        /// 1-based link index.
        link: usize,
        /// The mass given.
        mass: f64,
    },
    /// A planar link's scalar inertia that is not > 0.
    InertiaNotPositiveDefinite {
        /// 1-based link index.
        link: usize,
    },
    /// A serial link's rotational inertia that is not symmetric positive semi-definite.
    InertiaNotPositiveSemidefinite {
        /// 1-based link index.
        link: usize,
    },
    /// A mass matrix H(0) that is not positive definite: joint `joint` moves no mass or
    /// inertia that the joints before it do not already move (its leading pivot is 0).
    SingularMassMatrix {
        /// 1-based joint index.
        joint: usize,
    },
    /// A planar link of negative length.
    NegativeLength {
        /// 1-based link index.
        link: usize,
        /// The length given.
        length: f64,
    },
    /// A joint's origin or axis with a NaN or infinite entry.
    NonFiniteJoint {
        /// 1-based joint index.
        joint: usize,
        /// Which field: "origin" or "axis".
        field: &'static str,
    },
    /// A link parameter with a NaN or infinite entry.
    NonFiniteLink {
        /// 1-based link index.
        link: usize,
        /// Which field: "mass", "com", "inertia", "length".
        field: &'static str,
    },
    /// A gravity vector with a NaN or infinite entry.
    NonFiniteGravity,
    /// A link index outside 1..=M.
    NoSuchLink {
        /// The 1-based index asked for.
        link: usize,
        /// The number of links M.
        links: usize,
    },
}

impl fmt::Display for ArmError {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArmError::ZeroAxis { joint } => write!(out, "joint {joint}: axis has zero length"),
            ArmError::NonPositiveMass { link, mass } => {
                write!(out, "link {link}: mass must be > 0, got {mass}")
            }
            ArmError::InertiaNotPositiveDefinite { link } => {
                write!(out, "link {link}: inertia is not positive definite")
            }
            ArmError::InertiaNotPositiveSemidefinite { link } => {
                write!(out, "link {link}: inertia is not positive semi-definite")
            }
            ArmError::SingularMassMatrix { joint } => write!(
                out,
                "joint {joint}: the mass matrix H(0) is singular (the joint moves no mass or \
                 inertia that the joints before it do not)"
            ),
            ArmError::NegativeLength { link, length } => {
                write!(out, "link {link}: length must be >= 0, got {length}")
            }
            ArmError::NonFiniteJoint { joint, field } => {
                write!(out, "joint {joint}: {field} is not finite")
            }
            ArmError::NonFiniteLink { link, field } => {
                write!(out, "link {link}: {field} is not finite")
            }
            ArmError::NonFiniteGravity => write!(out, "gravity is not finite"),
            ArmError::NoSuchLink { link, links } => {
                write!(out, "link {link}: the arm has links 1 to {links}")
            }
        }
    }
}

impl core::error::Error for ArmError {}

/// The constant per-joint data the algorithms read, in the z-aligned joint frames.
#[derive(Clone, Copy, Debug, PartialEq)]
struct JointModel<T> {
    /// Featherstone's E of the tree transform X_T from the parent's (aligned) frame to this
    /// joint's aligned frame at q = 0.
    e_tree: Matrix3<T>,
    /// Featherstone's r of X_T: this joint's origin in the parent's aligned frame.
    r_tree: Vector3<T>,
    /// Q: the aligned frame's axes in the given joint frame (Q e_z = axis).
    align: Matrix3<T>,
    /// Whether the joint slides along e_z (S = (0, e_z)) rather than turning about it.
    prismatic: bool,
}

impl<T: Real> JointModel<T> {
    /// The entry of an unused joint past the chain's n.
    fn unused() -> Self {
        JointModel {
            e_tree: zero_matrix(),
            r_tree: zero_vector(),
            align: zero_matrix(),
            prismatic: false,
        }
    }
}

/// What the algorithms read of an arm (Pinocchio's `Model`): its n joints' constant data
/// and gravity, kept at the capacity [`MAX_JOINTS`] so that one compiled kernel per number
/// type serves every joint count. The workspace (transforms, forces, H) lives on the stack
/// of each call, at the same capacity; entries past n are never read.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Chain<T> {
    n: usize,
    gravity: Vector3<T>,
    model: [JointModel<T>; MAX_JOINTS],
    /// Spatial inertia of each link in its aligned joint frame.
    bodies: [SpatialInertia<T>; MAX_JOINTS],
}

/// A fixed-base serial arm of `M` revolute or prismatic joints; see the module docs for the algorithms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SerialArm<T, const M: usize> {
    joints: [Joint<T>; M],
    links: [RigidInertia<T>; M],
    chain: Chain<T>,
}

/// The coordinate transforms ⁱX_λ(i) = (E_i, r_i) of one configuration.
type Transforms<T> = [(Matrix3<T>, Vector3<T>); MAX_JOINTS];

/// Zero transforms, to be filled by [`Chain::transforms`].
#[inline(always)]
fn no_transforms<T: Real>() -> Transforms<T> {
    [(zero_matrix::<T, 3>(), zero_vector::<T, 3>()); MAX_JOINTS]
}

/// A rotation Q with Q e_z = `axis` (unit); the identity for the z axis itself.
fn aligning_rotation(axis: &Vector3<f64>) -> Matrix3<f64> {
    if *axis == Vector3::z() {
        return Matrix3::identity();
    }
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = (helper - axis * helper.dot(axis)).normalize();
    let w = axis.cross(&u);
    Matrix3::from_columns(&[u, w, *axis])
}

/// The first joint whose LDLᵀ pivot of the symmetric `h` is not above 10⁻¹² of its
/// largest diagonal entry (`h` is then not positive definite), if any.
fn singular_pivot<const M: usize>(h: &Matrix<f64, M>) -> Option<usize> {
    let scale = (0..M).fold(0.0_f64, |acc, k| acc.max(h[(k, k)].abs()));
    let mut l = *h;
    for j in 0..M {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)] * l[(k, k)];
        }
        if d.is_nan() || d <= 1e-12 * scale {
            return Some(j);
        }
        l[(j, j)] = d;
        for i in j + 1..M {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)] * l[(k, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    None
}

impl<const M: usize> SerialArm<f64, M> {
    /// An arm from its joints (joint k's origin in link k − 1's frame) and its links' inertias
    /// (link k's in its own frame), with `gravity` the gravitational acceleration in the base
    /// frame (URDF arms: (0, 0, −9.81) m/s²).
    ///
    /// Errors: an axis of zero length, a mass that is not > 0, a rotational inertia that is
    /// not symmetric positive semi-definite (a point mass or a thin rod is fine), any
    /// non-finite number, and a mass matrix H(0) that is not positive definite (a joint
    /// that moves nothing: [`ArmError::SingularMassMatrix`]).
    pub fn new(
        joints: [Joint<f64>; M],
        links: [RigidInertia<f64>; M],
        gravity: Vector3<f64>,
    ) -> Result<Self, ArmError> {
        let finite3 = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        if !finite3(&gravity) {
            return Err(ArmError::NonFiniteGravity);
        }
        let mut joints = joints;
        for (k, joint) in joints.iter_mut().enumerate() {
            let number = k + 1;
            if !(joint.origin.rotation.iter().all(|x| x.is_finite())
                && finite3(&joint.origin.translation))
            {
                return Err(ArmError::NonFiniteJoint {
                    joint: number,
                    field: "origin",
                });
            }
            if !finite3(&joint.axis) {
                return Err(ArmError::NonFiniteJoint {
                    joint: number,
                    field: "axis",
                });
            }
            let norm = joint.axis.norm();
            if norm <= 1e-12 {
                return Err(ArmError::ZeroAxis { joint: number });
            }
            joint.axis /= norm;
        }
        for (k, link) in links.iter().enumerate() {
            let number = k + 1;
            if !link.mass.is_finite() {
                return Err(ArmError::NonFiniteLink {
                    link: number,
                    field: "mass",
                });
            }
            if link.mass <= 0.0 {
                return Err(ArmError::NonPositiveMass {
                    link: number,
                    mass: link.mass,
                });
            }
            if !finite3(&link.com) {
                return Err(ArmError::NonFiniteLink {
                    link: number,
                    field: "com",
                });
            }
            if !link.inertia.iter().all(|x| x.is_finite()) {
                return Err(ArmError::NonFiniteLink {
                    link: number,
                    field: "inertia",
                });
            }
            if !link.inertia_is_positive_semidefinite() {
                return Err(ArmError::InertiaNotPositiveSemidefinite { link: number });
            }
        }
        const {
            assert!(
                M <= MAX_JOINTS,
                "a serial arm has at most MAX_JOINTS joints"
            )
        };
        let align: [Matrix3<f64>; M] = core::array::from_fn(|k| aligning_rotation(&joints[k].axis));
        let mut model = [JointModel::unused(); MAX_JOINTS];
        let unused_body = SpatialInertia {
            m: 0.0,
            h: Vector3::zeros(),
            i: Matrix3::zeros(),
        };
        let mut bodies = [unused_body; MAX_JOINTS];
        for k in 0..M {
            let parent = if k == 0 {
                Matrix3::identity()
            } else {
                align[k - 1]
            };
            let origin = &joints[k].origin;
            // The aligned frame k' in the aligned parent frame: (Qᵀ_λ R Q_k, Qᵀ_λ p).
            let rotation = parent.transpose() * origin.rotation * align[k];
            model[k] = JointModel {
                e_tree: rotation.transpose(),
                r_tree: parent.transpose() * origin.translation,
                align: align[k],
                prismatic: joints[k].kind == JointKind::Prismatic,
            };
            let q = align[k];
            let aligned = RigidInertia::new(
                links[k].mass,
                q.transpose() * links[k].com,
                q.transpose() * links[k].inertia * q,
            );
            bodies[k] = aligned.spatial();
        }
        let arm = SerialArm {
            joints,
            links,
            chain: Chain {
                n: M,
                gravity,
                model,
                bodies,
            },
        };
        match singular_pivot(&arm.mass_matrix(&Vector::zeros())) {
            Some(k) => Err(ArmError::SingularMassMatrix { joint: k + 1 }),
            None => Ok(arm),
        }
    }

    /// The joints as given (axes normalised).
    pub fn joints(&self) -> &[Joint<f64>; M] {
        &self.joints
    }

    /// The links' inertias as given, each in its own link frame.
    pub fn links(&self) -> &[RigidInertia<f64>; M] {
        &self.links
    }

    /// The gravitational acceleration in the base frame.
    pub fn gravity_vector(&self) -> Vector3<f64> {
        self.chain.gravity
    }

    /// The same arm under another gravity vector.
    pub fn with_gravity(&self, gravity: Vector3<f64>) -> Result<Self, ArmError> {
        Self::new(self.joints, self.links, gravity)
    }

    /// The same arm with link `link` (1-based) replaced, e.g. to carry a payload or to
    /// perturb its parameters.
    pub fn with_link(&self, link: usize, inertia: RigidInertia<f64>) -> Result<Self, ArmError> {
        if link == 0 || link > M {
            return Err(ArmError::NoSuchLink { link, links: M });
        }
        let mut links = self.links;
        links[link - 1] = inertia;
        Self::new(self.joints, links, self.chain.gravity)
    }

    /// The same arm over another number type: each parameter in every lane of `L`.
    pub fn to_lanes<L: Real>(&self) -> SerialArm<L, M> {
        let v = |x: &Vector3<f64>| x.map(L::splat);
        let m = |x: &Matrix3<f64>| x.map(L::splat);
        SerialArm {
            joints: self.joints.map(|j| Joint {
                origin: Pose::new(m(&j.origin.rotation), v(&j.origin.translation)),
                axis: v(&j.axis),
                kind: j.kind,
            }),
            links: self
                .links
                .map(|l| RigidInertia::new(L::splat(l.mass), v(&l.com), m(&l.inertia))),
            chain: Chain {
                n: self.chain.n,
                gravity: v(&self.chain.gravity),
                model: self.chain.model.map(|j| JointModel {
                    e_tree: m(&j.e_tree),
                    r_tree: v(&j.r_tree),
                    align: m(&j.align),
                    prismatic: j.prismatic,
                }),
                bodies: self.chain.bodies.map(|b| SpatialInertia {
                    m: L::splat(b.m),
                    h: v(&b.h),
                    i: m(&b.i),
                }),
            },
        }
    }
}

impl<T: Real> Chain<T> {
    /// The transforms ⁱX_λ(i) = X_J(q_i) X_T,i: E_i = Rz(q_i)ᵀ E_T,i, r_i = r_T,i, into `x`
    /// (the caller's array: returned from the loop that fills it, an array of lane vectors
    /// was built apart and copied).
    #[inline(always)]
    fn transforms(&self, q: &Joints<T>, x: &mut Transforms<T>) {
        let angles = sin_cos_first(self.n, &q.data.0[0]);
        // A loop, not `array::from_fn`, which is not inlined into the vectorised period.
        for (i, (xi, model)) in x.iter_mut().zip(&self.model).enumerate().take(self.n) {
            if model.prismatic {
                // X_J = xlt(q e_z): E = E_T, r = r_T + q E_Tᵀ e_z.
                let e = &model.e_tree;
                let slide = Vector3::new(e[(2, 0)], e[(2, 1)], e[(2, 2)]) * q.data.0[0][i];
                *xi = (*e, model.r_tree + slide);
                continue;
            }
            let (s, c) = angles[i];
            let e = &model.e_tree;
            let mut rotated = *e;
            for col in 0..3 {
                let (r0, r1) = (e[(0, col)], e[(1, col)]);
                rotated[(0, col)] = r0 * c + r1 * s;
                rotated[(1, col)] = r1 * c - r0 * s;
            }
            *xi = (rotated, model.r_tree);
        }
    }

    /// CRBA over given transforms, into `h` (every entry written).
    #[inline(always)]
    fn crba(&self, x: &Transforms<T>, h: &mut Matrix<T, MAX_JOINTS>) {
        // Iᶜ_i, from the tip down: body i − 1's own inertia plus Iᶜ_i in its frame is
        // Iᶜ_(i−1) (a chain: link i's only child is i + 1).
        let Some(&tip) = self.bodies[..self.n].last() else {
            return;
        };
        let mut composite = tip;
        for i in (0..self.n).rev() {
            let ic = composite;
            if i > 0 {
                composite = self.bodies[i - 1].add(&ic.in_parent(&x[i].0, &x[i].1));
            }
            // F = Iᶜ_i S_i: with S_i = (e_z, 0), (Ī e_z, −h × e_z); with S_i = (0, e_z)
            // (prismatic), (h × e_z, m e_z). H_ji = S_jᵀ F in joint j's frame.
            let (mut n, mut f) = if self.model[i].prismatic {
                (
                    Vector3::new(ic.h.y, -ic.h.x, T::zero()),
                    Vector3::new(T::zero(), T::zero(), ic.m),
                )
            } else {
                (
                    Vector3::new(ic.i[(0, 2)], ic.i[(1, 2)], ic.i[(2, 2)]),
                    Vector3::new(-ic.h.y, ic.h.x, T::zero()),
                )
            };
            let along = |j: usize, n: &Vector3<T>, f: &Vector3<T>| {
                if self.model[j].prismatic { f.z } else { n.z }
            };
            h[(i, i)] = along(i, &n, &f);
            let mut j = i;
            while j > 0 {
                (n, f) = force_to_parent(&x[j].0, &x[j].1, &n, &f);
                j -= 1;
                h[(i, j)] = along(j, &n, &f);
                h[(j, i)] = h[(i, j)];
            }
        }
    }

    /// RNEA over given transforms: τ for (q̇, q̈) with gravity.
    #[inline(always)]
    fn rnea(&self, x: &Transforms<T>, qd: &Joints<T>, qdd: &Joints<T>) -> Joints<T> {
        let zero = zero_vector::<T, 3>();
        let mut forces = [(zero, zero); MAX_JOINTS];
        let (mut w, mut v) = (zero, zero);
        let (mut dw, mut dv) = (zero, -self.gravity);
        for i in 0..self.n {
            let (e, r) = (&x[i].0, &x[i].1);
            (w, v) = motion_to_child(e, r, &w, &v);
            (dw, dv) = motion_to_child(e, r, &dw, &dv);
            if self.model[i].prismatic {
                // S_i = (0, e_z): v_i × S_i q̇_i = (0, ω × e_z) q̇_i.
                v.z += qd[i];
                dv += Vector3::new(w.y, -w.x, T::zero()) * qd[i];
                dv.z += qdd[i];
            } else {
                w.z += qd[i];
                // v_i × S_i q̇_i with S_i = (e_z, 0): (ω × e_z, v × e_z) q̇_i.
                dw += Vector3::new(w.y, -w.x, T::zero()) * qd[i];
                dv += Vector3::new(v.y, -v.x, T::zero()) * qd[i];
                dw.z += qdd[i];
            }
            let body = &self.bodies[i];
            let (n_a, f_a) = body.mul_motion(&dw, &dv);
            let (n_v, f_v) = body.mul_motion(&w, &v);
            let (n_c, f_c) = cross_force(&w, &v, &n_v, &f_v);
            forces[i] = (n_a + n_c, f_a + f_c);
        }
        self.backward(x, &mut forces)
    }

    /// The inward pass of the RNEA: τ_i = S_iᵀ f_i, f_λ(i) += X_iᵀ f_i (the forces summed in
    /// place).
    #[inline(always)]
    fn backward(
        &self,
        x: &Transforms<T>,
        forces: &mut [(Vector3<T>, Vector3<T>); MAX_JOINTS],
    ) -> Joints<T> {
        let mut tau = zero_vector::<T, MAX_JOINTS>();
        for i in (0..self.n).rev() {
            let (n, f) = forces[i];
            tau[i] = if self.model[i].prismatic { f.z } else { n.z };
            if i > 0 {
                let (np, fp) = force_to_parent(&x[i].0, &x[i].1, &n, &f);
                forces[i - 1].0 += np;
                forces[i - 1].1 += fp;
            }
        }
        tau
    }

    /// g(q) by the RNEA at q̇ = q̈ = 0 (the velocity terms dropped).
    fn gravity_torques(&self, q: &Joints<T>) -> Joints<T> {
        let mut x = no_transforms();
        self.transforms(q, &mut x);
        let zero = zero_vector::<T, 3>();
        let mut forces = [(zero, zero); MAX_JOINTS];
        let (mut dw, mut dv) = (zero, -self.gravity);
        for i in 0..self.n {
            (dw, dv) = motion_to_child(&x[i].0, &x[i].1, &dw, &dv);
            forces[i] = self.bodies[i].mul_motion(&dw, &dv);
        }
        self.backward(&x, &mut forces)
    }
}

impl<T: Real, const M: usize> SerialArm<T, M> {
    /// The pose of every link frame (as given, not the aligned frames) in the base frame.
    pub fn body_poses(&self, q: &Vector<T, M>) -> [Pose<T>; M] {
        let mut poses = [Pose::identity(); M];
        let mut aligned = Pose::identity();
        for i in 0..M {
            let model = &self.chain.model[i];
            let joint = Pose::new(model.e_tree.transpose(), model.r_tree);
            let motion = if model.prismatic {
                Pose::from_translation(Vector3::new(T::zero(), T::zero(), q[i]))
            } else {
                let (s, c) = q[i].sin_cos();
                #[rustfmt::skip]
                let rz = Matrix3::new(
                    c, -s, T::zero(),
                    s, c, T::zero(),
                    T::zero(), T::zero(), T::one(),
                );
                Pose::new(rz, Vector3::zeros())
            };
            aligned = aligned.compose(&joint).compose(&motion);
            poses[i] = Pose::new(
                aligned.rotation * model.align.transpose(),
                aligned.translation,
            );
        }
        poses
    }

    /// The centre of mass of every link in the base frame.
    pub fn com_positions(&self, q: &Vector<T, M>) -> [Vector3<T>; M] {
        let poses = self.body_poses(q);
        core::array::from_fn(|i| poses[i].transform_point(&self.links[i].com))
    }
}

impl<T: Real, const M: usize> Manipulator<T, M> for SerialArm<T, M> {
    /// H(q) by the CRBA.
    #[inline(always)]
    fn mass_matrix(&self, q: &Vector<T, M>) -> Matrix<T, M> {
        let mut x = no_transforms();
        self.chain.transforms(&padded(q), &mut x);
        let mut h = zero_matrix::<T, MAX_JOINTS>();
        self.chain.crba(&x, &mut h);
        Matrix::from_fn(|i, j| h[(i, j)])
    }

    /// C(q, q̇) q̇ + g(q) by the RNEA at q̈ = 0.
    #[inline(always)]
    fn bias(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M> {
        let mut x = no_transforms();
        self.chain.transforms(&padded(q), &mut x);
        unpadded(&self.chain.rnea(&x, &padded(qd), &zero_vector()))
    }

    /// g(q) by the RNEA at q̇ = q̈ = 0 (the velocity terms dropped).
    fn gravity(&self, q: &Vector<T, M>) -> Vector<T, M> {
        unpadded(&self.chain.gravity_torques(&padded(q)))
    }

    /// One kernel per number type, whatever M: the chain's inverse dynamics, compiled for
    /// `T`'s instruction set.
    #[inline(always)]
    fn inverse_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        qdd: &Vector<T, M>,
    ) -> Vector<T, M> {
        kernels::inverse_dynamics(&self.chain, q, qd, qdd)
    }

    /// One kernel per number type, whatever M: the chain's forward dynamics, compiled for
    /// `T`'s instruction set.
    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        tau: &Vector<T, M>,
    ) -> Vector<T, M> {
        kernels::forward_dynamics(&self.chain, q, qd, tau)
    }
}

impl<T: Real> InlineDynamics<T> for Chain<T> {
    /// τ by one RNEA pass.
    #[inline(always)]
    fn inverse_inline(&self, q: &Joints<T>, qd: &Joints<T>, qdd: &Joints<T>) -> Joints<T> {
        let mut x = no_transforms();
        self.transforms(q, &mut x);
        self.rnea(&x, qd, qdd)
    }

    /// q̈ by CRBA, RNEA at q̈ = 0 and an LDLᵀ solve of the first n rows, sharing the
    /// transforms.
    #[inline(always)]
    fn forward_inline(&self, q: &Joints<T>, qd: &Joints<T>, tau: &Joints<T>) -> Joints<T> {
        let mut x = no_transforms();
        self.transforms(q, &mut x);
        let mut h = zero_matrix();
        self.crba(&x, &mut h);
        let bias = self.rnea(&x, qd, &zero_vector());
        let mut qdd = vector_from_fn(|k| tau[k] - bias[k]);
        solve_spd_in_place(self.n, &mut h, &mut qdd);
        qdd
    }
}
