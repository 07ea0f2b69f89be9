//! The arms of the scenario format — `planar2` (the paper's), `planar` (n links in a
//! vertical plane), `urdf` (a serial chain of revolute joints read from a file), each with
//! an optional payload on its last link — and the arm of any joint count they build:
//! [`TeamArm`] for a known M, [`AnyArm`] for an M known at run time (Python's `mms.Arm`).

use mms_core::{
    Manipulator, Matrix, Planar2, PlanarArm, PlanarLink, Real, RigidInertia, SerialArm, Vector,
};
use mms_urdf::{ChainChoice, JointLimits, UrdfChain};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use crate::spec::Planar2Spec;

/// One link of a `planar` arm, SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlanarLinkSpec {
    /// Length (m, > 0).
    pub length: f64,
    /// Mass (kg, > 0).
    pub mass: f64,
    /// The centre of mass's distance from the joint along the link (m).
    pub com: f64,
    /// Inertia about the centre of mass (kg·m², > 0).
    pub inertia: f64,
}

/// A point mass carried by the last link: `mass` at `com` (for a `planar` arm, the distance
/// along the last link; for a `urdf` arm, [x, y, z] in the last link's frame).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PayloadSpec {
    /// Mass (kg, ≥ 0).
    pub mass: f64,
    /// Where it sits.
    pub com: Vec<f64>,
}

/// A URDF file as read at load time.
#[derive(Clone, Debug)]
pub struct LoadedUrdf(pub Arc<UrdfChain>);

impl PartialEq for LoadedUrdf {
    /// The same chain: one shared reading, or two readings with equal joints and links (a
    /// file edited between two loads gives two different arms).
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0 == other.0
    }
}

/// `agents.arm`, tagged by `type`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum ArmSpec {
    /// `planar2`: the paper's 2-link planar arm (docs/model.md#agents).
    Planar2(Planar2Spec),
    /// `planar`: n links in a vertical plane (docs/model.md#other-arms).
    Planar {
        /// The links, from the base.
        links: Vec<PlanarLinkSpec>,
        /// Gravitational acceleration along −y (m/s², default 9.81).
        g: f64,
        /// A payload on the last link.
        #[serde(skip_serializing_if = "Option::is_none")]
        payload: Option<PayloadSpec>,
    },
    /// `urdf`: a serial chain of revolute joints read from a URDF file.
    Urdf {
        /// The file, resolved against the scenario file's folder and made absolute (written so
        /// in the canonical form).
        path: PathBuf,
        /// The arm's last link, where the file's moving joints do not form one chain.
        #[serde(skip_serializing_if = "Option::is_none")]
        tip: Option<String>,
        /// The link the arm's joints start below (the joints above it are locked).
        #[serde(skip_serializing_if = "Option::is_none")]
        root: Option<String>,
        /// Joints held at a position (rad, or m for a prismatic joint), by name.
        #[serde(skip_serializing_if = "BTreeMap::is_empty")]
        lock: BTreeMap<String, f64>,
        /// Gravity in the base frame (m/s²), if not (0, 0, −9.81).
        #[serde(skip_serializing_if = "Option::is_none")]
        gravity: Option<[f64; 3]>,
        /// A payload on the last link.
        #[serde(skip_serializing_if = "Option::is_none")]
        payload: Option<PayloadSpec>,
        /// The chain read from the file, as `tip`, `root` and `lock` choose it.
        #[serde(skip)]
        chain: LoadedUrdf,
    },
}

/// The joint counts the front ends support.
pub const SUPPORTED_JOINTS: core::ops::RangeInclusive<usize> = 1..=mms_core::MAX_JOINTS;

impl ArmSpec {
    /// The number of joints m.
    pub fn joints(&self) -> usize {
        match self {
            ArmSpec::Planar2(_) => 2,
            ArmSpec::Planar { links, .. } => links.len(),
            ArmSpec::Urdf { chain, .. } => chain.0.dof(),
        }
    }

    /// Each joint's name and limits, from the base out: a URDF arm's as its file gives them
    /// (±∞ where it gives none); a planar arm's joints are `joint 1` … `joint m`, unlimited.
    pub fn joint_table(&self) -> Vec<(String, JointLimits)> {
        match self {
            ArmSpec::Urdf { chain, .. } => chain
                .0
                .joints
                .iter()
                .map(|j| (j.name.clone(), j.limits))
                .collect(),
            _ => (1..=self.joints())
                .map(|k| (format!("joint {k}"), JointLimits::NONE))
                .collect(),
        }
    }

    /// Reads the URDF file of a `urdf` arm (`path` as written, relative to `base`), the
    /// arm's chain as `choice` picks it. The error's message names the file; its field is
    /// the part of the choice it is about (`"tip"`, `"root"`, `"lock"`), if any.
    pub fn read_urdf(
        path: &str,
        base: &Path,
        choice: &ChainChoice,
    ) -> Result<(PathBuf, UrdfChain), (String, Option<&'static str>)> {
        let joined = base.join(path);
        let resolved = std::path::absolute(&joined).unwrap_or(joined);
        let chain = UrdfChain::from_file_with(&resolved, choice).map_err(|e| match e {
            mms_urdf::UrdfError::Io { source, .. } => (
                format!("cannot read {}: {source}", resolved.display()),
                None,
            ),
            other => (
                format!("{}: {other}", resolved.display()),
                other.choice_field(),
            ),
        })?;
        Ok((resolved, chain))
    }

    /// The core's arm with M joints (M must be [`ArmSpec::joints`]).
    pub fn build<const M: usize>(&self) -> Result<TeamArm<M>, String> {
        let wrong = || format!("the arm has {} joints, not {M}", self.joints());
        match self {
            ArmSpec::Planar2(p) => {
                if M == 2 {
                    Ok(TeamArm::Planar2(p.model()))
                } else {
                    Err(wrong())
                }
            }
            ArmSpec::Planar { links, g, payload } => {
                if links.len() != M {
                    return Err(wrong());
                }
                let mut l: [PlanarLink<f64>; M] = core::array::from_fn(|k| {
                    let s = &links[k];
                    PlanarLink::new(s.length, s.mass, s.com, s.inertia)
                });
                if let Some(p) = payload
                    && M > 0
                {
                    let last = &mut l[M - 1];
                    let d = p.com.first().copied().unwrap_or(0.0);
                    let mass = last.mass + p.mass;
                    let com = (last.mass * last.com + p.mass * d) / mass;
                    // Parallel axes: both about the new centre of mass.
                    let inertia = last.inertia
                        + last.mass * (last.com - com).powi(2)
                        + p.mass * (d - com).powi(2);
                    *last = PlanarLink::new(last.length, mass, com, inertia);
                }
                PlanarArm::new(l, *g)
                    .map(TeamArm::Planar)
                    .map_err(|e| e.to_string())
            }
            ArmSpec::Urdf {
                gravity,
                payload,
                chain,
                ..
            } => {
                let mut chain = (*chain.0).clone();
                if let Some(g) = gravity {
                    chain = chain.with_gravity(Vector3::from(*g));
                }
                let arm = chain.arm::<M>().map_err(|e| e.to_string())?;
                let arm = match payload {
                    Some(p) if M > 0 => {
                        let com = Vector3::from_fn(|k, _| p.com.get(k).copied().unwrap_or(0.0));
                        let point = RigidInertia::new(p.mass, com, Matrix3::zeros());
                        let last = arm.links()[M - 1].merged(&point);
                        arm.with_link(M, last).map_err(|e| e.to_string())?
                    }
                    _ => arm,
                };
                Ok(TeamArm::Serial(Box::new(arm)))
            }
        }
    }
}

/// One agent's arm with M joints, whatever its kind: what a mixed team holds. Its numbers
/// are `f64`, or a lane type (`mms_core::F64x4`, `F64x8`) for several runs at once
/// ([`TeamArm::to_lanes`]).
#[derive(Clone, Debug, PartialEq)]
pub enum TeamArm<const M: usize, T = f64> {
    /// The paper's closed-form 2-link arm (only for M = 2).
    Planar2(Planar2<T>),
    /// An n-link planar arm.
    Planar(PlanarArm<T, M>),
    /// A serial chain (boxed: it is large).
    Serial(Box<SerialArm<T, M>>),
}

impl<const M: usize> TeamArm<M> {
    /// The same arm with its parameters in every lane of `L`.
    pub fn to_lanes<L: Real>(&self) -> TeamArm<M, L> {
        match self {
            TeamArm::Planar2(a) => TeamArm::Planar2(a.to_lanes()),
            TeamArm::Planar(a) => TeamArm::Planar(a.to_lanes()),
            TeamArm::Serial(a) => TeamArm::Serial(Box::new(a.to_lanes())),
        }
    }
}

/// `Vector<M>` → `Vector<2>` and back for the `Planar2` variant (M = 2 there).
#[inline(always)]
fn to2<T: Real, const M: usize>(v: &Vector<T, M>) -> Vector<T, 2> {
    Vector::<T, 2>::from_fn(|k, _| v[k])
}
#[inline(always)]
fn from2<T: Real, const M: usize>(v: Vector<T, 2>) -> Vector<T, M> {
    Vector::<T, M>::from_fn(|k, _| v[k])
}
#[inline(always)]
fn from2m<T: Real, const M: usize>(h: Matrix<T, 2>) -> Matrix<T, M> {
    Matrix::<T, M>::from_fn(|i, j| h[(i, j)])
}

impl<T: Real, const M: usize> Manipulator<T, M> for TeamArm<M, T> {
    #[inline(always)]
    fn mass_matrix(&self, q: &Vector<T, M>) -> Matrix<T, M> {
        match self {
            TeamArm::Planar2(a) => from2m(a.mass_matrix(&to2(q))),
            TeamArm::Planar(a) => a.mass_matrix(q),
            TeamArm::Serial(a) => a.mass_matrix(q),
        }
    }
    #[inline(always)]
    fn bias(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M> {
        match self {
            TeamArm::Planar2(a) => from2(a.bias(&to2(q), &to2(qd))),
            TeamArm::Planar(a) => a.bias(q, qd),
            TeamArm::Serial(a) => a.bias(q, qd),
        }
    }
    #[inline(always)]
    fn gravity(&self, q: &Vector<T, M>) -> Vector<T, M> {
        match self {
            TeamArm::Planar2(a) => from2(a.gravity(&to2(q))),
            TeamArm::Planar(a) => a.gravity(q),
            TeamArm::Serial(a) => a.gravity(q),
        }
    }
    #[inline(always)]
    fn inverse_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        qdd: &Vector<T, M>,
    ) -> Vector<T, M> {
        match self {
            TeamArm::Planar2(a) => from2(a.inverse_dynamics(&to2(q), &to2(qd), &to2(qdd))),
            TeamArm::Planar(a) => a.inverse_dynamics(q, qd, qdd),
            TeamArm::Serial(a) => a.inverse_dynamics(q, qd, qdd),
        }
    }
    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        tau: &Vector<T, M>,
    ) -> Vector<T, M> {
        match self {
            TeamArm::Planar2(a) => from2(a.forward_dynamics(&to2(q), &to2(qd), &to2(tau))),
            TeamArm::Planar(a) => a.forward_dynamics(q, qd, tau),
            TeamArm::Serial(a) => a.forward_dynamics(q, qd, tau),
        }
    }
}

/// One arm whose joint count is known at run time (1 through `mms_core::MAX_JOINTS`):
/// dynamics over slices of length m.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyArm {
    /// m = 1.
    J1(TeamArm<1>),
    /// m = 2.
    J2(TeamArm<2>),
    /// m = 3.
    J3(TeamArm<3>),
    /// m = 4.
    J4(TeamArm<4>),
    /// m = 5.
    J5(TeamArm<5>),
    /// m = 6.
    J6(TeamArm<6>),
    /// m = 7.
    J7(TeamArm<7>),
}

/// `$body` with `$arm: &TeamArm<M>` and `const M` bound, for every variant.
macro_rules! on_arm {
    ($self:expr, $arm:ident, $M:ident => $body:expr) => {
        match $self {
            AnyArm::J1($arm) => {
                const $M: usize = 1;
                $body
            }
            AnyArm::J2($arm) => {
                const $M: usize = 2;
                $body
            }
            AnyArm::J3($arm) => {
                const $M: usize = 3;
                $body
            }
            AnyArm::J4($arm) => {
                const $M: usize = 4;
                $body
            }
            AnyArm::J5($arm) => {
                const $M: usize = 5;
                $body
            }
            AnyArm::J6($arm) => {
                const $M: usize = 6;
                $body
            }
            AnyArm::J7($arm) => {
                const $M: usize = 7;
                $body
            }
        }
    };
}

fn vec_of<const M: usize>(x: &[f64]) -> Vector<f64, M> {
    Vector::<f64, M>::from_column_slice(x)
}

impl AnyArm {
    /// The arm of a spec.
    pub fn from_spec(spec: &ArmSpec) -> Result<AnyArm, String> {
        Ok(match spec.joints() {
            1 => AnyArm::J1(spec.build::<1>()?),
            2 => AnyArm::J2(spec.build::<2>()?),
            3 => AnyArm::J3(spec.build::<3>()?),
            4 => AnyArm::J4(spec.build::<4>()?),
            5 => AnyArm::J5(spec.build::<5>()?),
            6 => AnyArm::J6(spec.build::<6>()?),
            7 => AnyArm::J7(spec.build::<7>()?),
            m => {
                return Err(format!(
                    "the arm has {m} joints; mms supports {} to {}",
                    SUPPORTED_JOINTS.start(),
                    SUPPORTED_JOINTS.end()
                ));
            }
        })
    }

    /// The number of joints m.
    pub fn joints(&self) -> usize {
        on_arm!(self, _a, M => M)
    }

    /// H(q), row-major m × m (H is symmetric, so either order).
    pub fn mass_matrix(&self, q: &[f64]) -> Vec<f64> {
        on_arm!(self, a, M => {
            let h = a.mass_matrix(&vec_of::<M>(q));
            h.transpose().as_slice().to_vec()
        })
    }

    /// C(q, q̇) q̇ + g(q).
    pub fn bias(&self, q: &[f64], qd: &[f64]) -> Vec<f64> {
        on_arm!(self, a, M => a.bias(&vec_of::<M>(q), &vec_of::<M>(qd)).as_slice().to_vec())
    }

    /// g(q).
    pub fn gravity(&self, q: &[f64]) -> Vec<f64> {
        on_arm!(self, a, M => a.gravity(&vec_of::<M>(q)).as_slice().to_vec())
    }

    /// τ = H q̈ + C q̇ + g.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
        on_arm!(self, a, M => a
            .inverse_dynamics(&vec_of::<M>(q), &vec_of::<M>(qd), &vec_of::<M>(qdd))
            .as_slice()
            .to_vec())
    }

    /// q̈ = H⁻¹ (τ − C q̇ − g).
    pub fn forward_dynamics(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Vec<f64> {
        on_arm!(self, a, M => a
            .forward_dynamics(&vec_of::<M>(q), &vec_of::<M>(qd), &vec_of::<M>(tau))
            .as_slice()
            .to_vec())
    }
}

impl<const M: usize> TeamArm<M> {
    /// Where the joints and the tip are at q, in the arm's base frame (m): in the x–y plane
    /// for the planar kinds, in 3-D for a serial chain (mms_core's `forward_kinematics`).
    pub fn forward_kinematics(&self, q: &Vector<f64, M>) -> mms_core::ArmPoints<M> {
        match self {
            TeamArm::Planar2(a) => {
                let p = a.forward_kinematics(&to2(q));
                mms_core::ArmPoints {
                    joints: core::array::from_fn(|k| p.joints[k]),
                    tip: p.tip,
                }
            }
            TeamArm::Planar(a) => a.forward_kinematics(q),
            TeamArm::Serial(a) => a.forward_kinematics(q),
        }
    }

    /// Whether the arm moves in its x–y plane (the planar kinds) rather than in space.
    pub fn is_planar(&self) -> bool {
        !matches!(self, TeamArm::Serial(_))
    }
}

impl AnyArm {
    /// The m joints, then the tip, at q (length m), each [x, y, z] in the base frame (m).
    pub fn forward_kinematics(&self, q: &[f64]) -> Vec<[f64; 3]> {
        on_arm!(self, a, M => a
            .forward_kinematics(&vec_of::<M>(q))
            .points()
            .map(|p| [p.x, p.y, p.z])
            .collect())
    }

    /// Whether the arm moves in its x–y plane (the planar kinds) rather than in space.
    pub fn is_planar(&self) -> bool {
        on_arm!(self, a, _M => a.is_planar())
    }

    /// The poses of a serial arm's m link frames in the base frame at q (length m); `None`
    /// for the planar kinds.
    pub fn body_poses(&self, q: &[f64]) -> Option<Vec<mms_core::Pose<f64>>> {
        on_arm!(self, a, M => match a {
            TeamArm::Serial(arm) => Some(arm.body_poses(&vec_of::<M>(q)).to_vec()),
            _ => None,
        })
    }
}
