//! An n-link planar arm in a vertical plane: `M` revolute joints about parallel axes, link k
//! of length l_k, mass m_k, centre of mass at distance c_k along the link from joint k and
//! inertia I_k about it; gravity g along −y. Angles are measured from the horizontal, joint
//! k's relative to link k − 1, so link k points along θ_k = q_1 + … + q_k. With two links
//! this is the paper's arm ([`Planar2`]).
//!
//! The algorithms are the planar forms of the recursive ones of [`SerialArm`]: with
//! u_k = (cos θ_k, sin θ_k), joint positions p_(k+1) = p_k + l_k u_k and d_k = l_k u_k,
//!
//! - H by composite bodies: over the links b ≥ j, the mass M_j, first moment
//!   h_j = Σ m_b (c_b − p_j) and inertia Ĵ_j = Σ I_b + m_b |c_b − p_j|² about joint j are
//!   accumulated from the tip, and H_ij = Ĵ_j + (p_j − p_i) · h_j for i ≤ j;
//! - gravity g_j = g · (h_j)_x (the moment of the weight of links ≥ j about joint j);
//! - inverse dynamics and the bias by Newton-Euler: absolute rates ω_k, α_k and joint
//!   accelerations outwards (starting from the fictitious (0, g) at joint 1), then per link
//!   F_k = m_k a_c,k + F_(k+1) and N_k = I_k α_k + c_k u_k × m_k a_c,k + d_k × F_(k+1) + N_(k+1)
//!   inwards, τ_k = N_k;
//! - forward dynamics by an LDLᵀ solve of H.
//!
//! No allocation, no branch on the data; as for [`SerialArm`], the algorithms run at the
//! capacity [`MAX_JOINTS`] with the link count known at run time.

use crate::kernels::{self, InlineDynamics, Joints, padded, unpadded};
use crate::lanes::{Real, sin_cos_first, vector_from_fn, zero_matrix, zero_vector};
use crate::model::Manipulator;
use crate::serial::{ArmError, Joint, SerialArm};
use crate::spatial::{Pose, RigidInertia, solve_spd_in_place};
use crate::{MAX_JOINTS, Matrix, Planar2, Vector};
use nalgebra::{Matrix3, Vector2, Vector3};

/// One link of a [`PlanarArm`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarLink<T> {
    /// l: joint k to joint k + 1 (m).
    pub length: T,
    /// m (kg).
    pub mass: T,
    /// c: joint k to the centre of mass, along the link (m).
    pub com: T,
    /// I: inertia about the centre of mass (kg·m²).
    pub inertia: T,
}

impl<T: Real> PlanarLink<T> {
    /// A link of the given length, mass, centre-of-mass distance and inertia.
    pub fn new(length: T, mass: T, com: T, inertia: T) -> Self {
        PlanarLink {
            length,
            mass,
            com,
            inertia,
        }
    }
}

/// An `M`-link planar arm in a vertical plane; see the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarArm<T, const M: usize> {
    links: [PlanarLink<T>; M],
    chain: PlanarChain<T>,
}

/// What the algorithms read of an arm: its n links and g, kept at the capacity
/// [`MAX_JOINTS`] so that one compiled kernel per number type serves every link count
/// (the links past n are zero and never read).
#[derive(Clone, Copy, Debug, PartialEq)]
struct PlanarChain<T> {
    n: usize,
    links: [PlanarLink<T>; MAX_JOINTS],
    g: T,
}

impl<T: Real> PlanarChain<T> {
    /// The chain of `links`.
    fn new<const M: usize>(links: &[PlanarLink<T>; M], g: T) -> Self {
        const { assert!(M <= MAX_JOINTS, "a planar arm has at most MAX_JOINTS links") };
        let zero = T::zero();
        let mut all = [PlanarLink::new(zero, zero, zero, zero); MAX_JOINTS];
        all[..M].copy_from_slice(links);
        PlanarChain {
            n: M,
            links: all,
            g,
        }
    }
}

/// Per-configuration kinematics: u_k and d_k = l_k u_k, e_k = c_k u_k.
struct Kinematics<T> {
    u: [Vector2<T>; MAX_JOINTS],
    d: [Vector2<T>; MAX_JOINTS],
}

/// a × b for plane vectors.
#[inline(always)]
fn cross2<T: Real>(a: &Vector2<T>, b: &Vector2<T>) -> T {
    a.x * b.y - a.y * b.x
}

impl<const M: usize> PlanarArm<f64, M> {
    /// An arm from its links (from the base out) and gravity g (m/s², along −y).
    ///
    /// Errors: a mass or inertia that is not > 0, a negative length, any non-finite number.
    pub fn new(links: [PlanarLink<f64>; M], g: f64) -> Result<Self, ArmError> {
        if !g.is_finite() {
            return Err(ArmError::NonFiniteGravity);
        }
        for (k, link) in links.iter().enumerate() {
            let link_number = k + 1;
            let fields = [
                ("length", link.length),
                ("mass", link.mass),
                ("com", link.com),
                ("inertia", link.inertia),
            ];
            for (field, value) in fields {
                if !value.is_finite() {
                    return Err(ArmError::NonFiniteLink {
                        link: link_number,
                        field,
                    });
                }
            }
            if link.mass <= 0.0 {
                return Err(ArmError::NonPositiveMass {
                    link: link_number,
                    mass: link.mass,
                });
            }
            if link.inertia <= 0.0 {
                return Err(ArmError::InertiaNotPositiveDefinite { link: link_number });
            }
            if link.length < 0.0 {
                return Err(ArmError::NegativeLength {
                    link: link_number,
                    length: link.length,
                });
            }
        }
        Ok(PlanarArm {
            links,
            chain: PlanarChain::new(&links, g),
        })
    }

    /// The links, from the base out.
    pub fn links(&self) -> &[PlanarLink<f64>; M] {
        &self.links
    }

    /// Gravity g (m/s², along −y).
    pub fn g(&self) -> f64 {
        self.chain.g
    }

    /// The equivalent [`SerialArm`]: joint axes along z, each link along its frame's x axis
    /// (joint k + 1 at (l_k, 0, 0) in link k's frame), centres of mass at (c_k, 0, 0), the
    /// rotational inertia I_k about every axis (only the z one matters in the plane), gravity
    /// (0, −g, 0).
    pub fn to_serial(&self) -> SerialArm<f64, M> {
        let joints = core::array::from_fn(|k| {
            let offset = if k == 0 {
                0.0
            } else {
                self.links[k - 1].length
            };
            Joint::new(
                Pose::from_translation(Vector3::new(offset, 0.0, 0.0)),
                Vector3::z(),
            )
        });
        let links = core::array::from_fn(|k| {
            let link = &self.links[k];
            RigidInertia::new(
                link.mass,
                Vector3::new(link.com, 0.0, 0.0),
                Matrix3::identity() * link.inertia,
            )
        });
        SerialArm::new(joints, links, Vector3::new(0.0, -self.chain.g, 0.0))
            .expect("a valid planar arm is a valid serial arm")
    }

    /// The same arm over another number type: each parameter in every lane of `L`.
    pub fn to_lanes<L: Real>(&self) -> PlanarArm<L, M> {
        let links = self.links.map(|l| PlanarLink {
            length: L::splat(l.length),
            mass: L::splat(l.mass),
            com: L::splat(l.com),
            inertia: L::splat(l.inertia),
        });
        PlanarArm {
            links,
            chain: PlanarChain::new(&links, L::splat(self.chain.g)),
        }
    }
}

impl<T: Real> PlanarChain<T> {
    #[inline(always)]
    fn kinematics(&self, q: &Joints<T>) -> Kinematics<T> {
        // Loops, not `array::from_fn`, which is not inlined into the vectorised period.
        let (mut u, mut d) = (
            [zero_vector::<T, 2>(); MAX_JOINTS],
            [zero_vector::<T, 2>(); MAX_JOINTS],
        );
        let (mut s, mut c) = (T::zero(), T::one());
        let angles = sin_cos_first(self.n, &q.data.0[0]);
        for (k, &(sk, ck)) in angles.iter().enumerate().take(self.n) {
            (s, c) = (s * ck + c * sk, c * ck - s * sk);
            u[k] = Vector2::new(c, s);
            d[k] = u[k] * self.links[k].length;
        }
        Kinematics { u, d }
    }

    /// H by composite bodies.
    #[inline(always)]
    fn composite(&self, kin: &Kinematics<T>) -> Matrix<T, MAX_JOINTS> {
        let mut h = zero_matrix::<T, MAX_JOINTS>();
        let (mut mass, mut moment, mut inertia) = (T::zero(), Vector2::zeros(), T::zero());
        for j in (0..self.n).rev() {
            let link = &self.links[j];
            let (l, dj) = (link.length, kin.d[j]);
            // Move the composite of the links > j from joint j + 1 to joint j, add link j.
            inertia = inertia
                + (dj.dot(&moment) + dj.dot(&moment))
                + mass * l * l
                + link.inertia
                + link.mass * link.com * link.com;
            moment = moment + dj * mass + kin.u[j] * (link.mass * link.com);
            mass += link.mass;
            h[(j, j)] = inertia;
            let mut offset = Vector2::zeros();
            for i in (0..j).rev() {
                offset += kin.d[i];
                let hij = inertia + offset.dot(&moment);
                h[(i, j)] = hij;
                h[(j, i)] = hij;
            }
        }
        h
    }

    /// Newton-Euler: τ for (q̇, q̈) with gravity.
    #[inline(always)]
    fn newton_euler(&self, kin: &Kinematics<T>, qd: &Joints<T>, qdd: &Joints<T>) -> Joints<T> {
        let mut com_acceleration = [zero_vector::<T, 2>(); MAX_JOINTS];
        let mut alpha = [T::zero(); MAX_JOINTS];
        let (mut w, mut dw) = (T::zero(), T::zero());
        let mut joint = Vector2::new(T::zero(), self.g);
        for k in 0..self.n {
            w += qd[k];
            dw += qdd[k];
            let u = kin.u[k];
            // Acceleration of the point at unit distance along the link, relative to joint k.
            let unit = Vector2::new(-u.y, u.x) * dw - u * (w * w);
            com_acceleration[k] = joint + unit * self.links[k].com;
            joint += unit * self.links[k].length;
            alpha[k] = dw;
        }
        let mut tau = zero_vector::<T, MAX_JOINTS>();
        let (mut force, mut moment) = (Vector2::zeros(), T::zero());
        for k in (0..self.n).rev() {
            let link = &self.links[k];
            let ma = com_acceleration[k] * link.mass;
            moment = moment
                + link.inertia * alpha[k]
                + cross2(&(kin.u[k] * link.com), &ma)
                + cross2(&kin.d[k], &force);
            force += ma;
            tau[k] = moment;
        }
        tau
    }

    /// g_j = g · (h_j)_x.
    fn gravity_torques(&self, q: &Joints<T>) -> Joints<T> {
        let kin = self.kinematics(q);
        let mut tau = zero_vector::<T, MAX_JOINTS>();
        let (mut mass, mut moment) = (T::zero(), Vector2::zeros());
        for j in (0..self.n).rev() {
            let link = &self.links[j];
            moment = moment + kin.d[j] * mass + kin.u[j] * (link.mass * link.com);
            mass += link.mass;
            tau[j] = self.g * moment.x;
        }
        tau
    }
}

impl PlanarArm<f64, 2> {
    /// The paper's arm as a [`PlanarArm`].
    pub fn from_planar2(arm: &Planar2<f64>) -> Result<Self, ArmError> {
        PlanarArm::new(
            [
                PlanarLink::new(arm.l1, arm.m1, arm.lc1, arm.i1),
                PlanarLink::new(arm.l2, arm.m2, arm.lc2, arm.i2),
            ],
            arm.g,
        )
    }
}

impl<T: Real, const M: usize> Manipulator<T, M> for PlanarArm<T, M> {
    fn mass_matrix(&self, q: &Vector<T, M>) -> Matrix<T, M> {
        let h = self.chain.composite(&self.chain.kinematics(&padded(q)));
        Matrix::from_fn(|i, j| h[(i, j)])
    }

    fn bias(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M> {
        let kin = self.chain.kinematics(&padded(q));
        unpadded(&self.chain.newton_euler(&kin, &padded(qd), &zero_vector()))
    }

    /// g_j = g · (h_j)_x.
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

impl<T: Real> InlineDynamics<T> for PlanarChain<T> {
    #[inline(always)]
    fn inverse_inline(&self, q: &Joints<T>, qd: &Joints<T>, qdd: &Joints<T>) -> Joints<T> {
        self.newton_euler(&self.kinematics(q), qd, qdd)
    }

    /// q̈ by an LDLᵀ solve of the first n rows.
    #[inline(always)]
    fn forward_inline(&self, q: &Joints<T>, qd: &Joints<T>, tau: &Joints<T>) -> Joints<T> {
        let kin = self.kinematics(q);
        let mut h = self.composite(&kin);
        let bias = self.newton_euler(&kin, qd, &zero_vector());
        let mut qdd = vector_from_fn(|k| tau[k] - bias[k]);
        solve_spd_in_place(self.n, &mut h, &mut qdd);
        qdd
    }
}
