//! # mms-core
//!
//! The system of Ge et al., "Time-varying formation tracking of multiple manipulators via
//! distributed finite-time control" (Neurocomputing 202, 2016), as a fixed-step simulation
//! core: Euler-Lagrange arms (eq. 1.1), a dynamic leader (assumption A2), an undirected
//! pinned graph that may switch (A1, Corollary 2), switching time-varying formations, the
//! distributed sliding-mode estimator and the estimator-based inverse-dynamics controller
//! (eqs. 1.5–1.8), sampled-data stepping, the five error metrics and streaming settle times.
//!
//! The crate is `no_std` without its default `std` feature. Everything the step touches is
//! borrowed from caller-owned buffers ([`Network`], [`Topology`], [`FormationSchedule`]);
//! nothing in a step allocates. With the `alloc` feature, [`Simulation`] owns those buffers
//! for you.
//!
//! The per-agent law ([`agent_command`]) sees only what agent i may use: its own
//! [`AgentMeasurement`], its neighbours' as [`Neighbor`]s, and the leader's as a
//! [`PinnedLeader`] if it is pinned.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
#![warn(clippy::std_instead_of_core, clippy::alloc_instead_of_core)]

#[cfg(feature = "alloc")]
extern crate alloc;

#[cfg(feature = "alloc")]
mod batch;
mod bound;
mod controller;
mod formation;
#[cfg(feature = "alloc")]
mod imperfect;
mod initial;
mod integrator;
mod isa;
mod kernels;
mod kinematics;
mod lanes;
mod leader;
#[cfg(feature = "alloc")]
mod master;
mod metrics;
mod model;
mod network;
mod planar;
mod planar2;
mod root;
mod scalar;
mod serial;
mod settle;
mod shaping;
#[cfg(feature = "alloc")]
mod simulation;
mod spatial;
#[cfg(feature = "alloc")]
mod spectrum;
mod switching;
mod topology;
pub mod vmath;

#[cfg(feature = "alloc")]
pub use batch::{Batch, PlantStates, States};
pub use bound::{estimator_bound, estimator_lyapunov};
pub use controller::{
    AgentCommand, AgentMeasurement, ControlLaw, Discretization, Neighbor, PinnedLeader,
    agent_command,
};
#[cfg(feature = "alloc")]
pub use formation::FormationBuf;
pub use formation::FormationSchedule;
#[cfg(feature = "alloc")]
pub use imperfect::{Disturbance, Imperfections};
pub use initial::{
    InitialStream, initial_rng, uniform_below, uniform_fill, uniform_fill_ranges,
    uniform_fill_values,
};
pub use integrator::{
    AccelerationLaw, Integrator, integrate_accelerations, integrate_held_torque,
    integrate_held_torque_from, integrate_torque_profile,
};
#[cfg(feature = "std")]
pub use isa::IsaError;
pub use isa::{Avx2, Avx512, Isa, Kernel, Portable, Simd};
pub use kinematics::ArmPoints;
pub use lanes::{F64x4, F64x8, Mask, Mask4, Mask8, Real, real};
pub use leader::{Leader, LeaderState, MAX_POLY_COEFFS, StandardLeader};
#[cfg(feature = "alloc")]
pub use master::{
    Drive, MASTER_PATH_SAMPLES, MASTER_WINDOW, MasterArm, MasterLeader, MasterSample, MeasuredJerk,
    Servo, TeamLeader,
};
pub use metrics::{Errors, Metric, record_errors};
pub use model::{CoriolisMatrix, Manipulator};
pub use network::{Diverged, Network, Stepping};
pub use planar::{PlanarArm, PlanarLink};
pub use planar2::Planar2;
pub use root::{solve_velocity_root, velocity_root_argument, velocity_root_argument_each};
pub use scalar::{sgn, sig, sig_each};
pub use serial::{ArmError, Joint, JointKind, SerialArm};
pub use settle::SettleDetector;
pub use shaping::{Shaping, ShapingKind};
#[cfg(feature = "alloc")]
pub use simulation::{Simulation, StateMut};
pub use spatial::{Pose, RigidInertia};
#[cfg(feature = "alloc")]
pub use spectrum::{
    DENSE_MAX_AGENTS, Extremes, MinMethod, laplacian_extremes, pinned_laplacian_eigenvalues,
    pinned_laplacian_extremes, pinned_laplacian_matrix, sparse_pinned_laplacian_extremes,
};
pub use switching::{Switching, piece_at};
pub use topology::{Topology, TopologySchedule, unreachable_from_leader};
#[cfg(feature = "alloc")]
pub use topology::{TopologyBuf, TopologyPiece, unreachable_agents};

/// The repository README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

/// A joint-space vector of an arm with `M` joints.
pub type Vector<T, const M: usize> = nalgebra::SVector<T, M>;
/// An `M × M` joint-space matrix.
pub type Matrix<T, const M: usize> = nalgebra::SMatrix<T, M, M>;

/// The largest joint count the front ends instantiate the generic core for.
pub const MAX_JOINTS: usize = 7;

/// Runs `$body` with `const $M: usize` set to the run-time joint count `$m` (1 through
/// [`MAX_JOINTS`]), so that code generic over the joint count can be reached from a count
/// known only at run time; evaluates `$otherwise` for any other count.
///
/// ```
/// fn zeros<const M: usize>() -> usize { mms_core::Vector::<f64, M>::zeros().len() }
/// let m = 6;
/// assert_eq!(mms_core::with_joints!(m, M => zeros::<M>(), otherwise => 0), 6);
/// ```
#[macro_export]
macro_rules! with_joints {
    ($m:expr, $M:ident => $body:expr, otherwise => $otherwise:expr) => {
        match $m {
            1 => {
                const $M: usize = 1;
                $body
            }
            2 => {
                const $M: usize = 2;
                $body
            }
            3 => {
                const $M: usize = 3;
                $body
            }
            4 => {
                const $M: usize = 4;
                $body
            }
            5 => {
                const $M: usize = 5;
                $body
            }
            6 => {
                const $M: usize = 6;
                $body
            }
            7 => {
                const $M: usize = 7;
                $body
            }
            _ => $otherwise,
        }
    };
}
