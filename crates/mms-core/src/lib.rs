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

mod bound;
mod controller;
mod formation;
mod initial;
mod integrator;
mod leader;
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
mod switching;
mod topology;

pub use bound::{estimator_bound, estimator_lyapunov};
pub use controller::{
    AgentCommand, AgentMeasurement, ControlLaw, Discretization, Neighbor, PinnedLeader,
    agent_command,
};
#[cfg(feature = "alloc")]
pub use formation::FormationBuf;
pub use formation::FormationSchedule;
pub use initial::{InitialStream, initial_rng, uniform_fill};
pub use integrator::{Integrator, integrate_held_torque, integrate_held_torque_from};
pub use leader::{Leader, LeaderState, MAX_POLY_COEFFS, StandardLeader};
pub use metrics::{Errors, Metric, record_errors};
pub use model::{CoriolisMatrix, Manipulator};
pub use network::{Diverged, Network, Stepping};
pub use planar::{PlanarArm, PlanarLink};
pub use planar2::Planar2;
pub use root::solve_velocity_root;
pub use scalar::{FastTrig, real, sgn, sig};
pub use serial::{ArmError, Joint, SerialArm};
pub use settle::SettleDetector;
pub use shaping::Shaping;
#[cfg(feature = "alloc")]
pub use simulation::{Simulation, StateMut};
pub use spatial::{Pose, RigidInertia};
pub use switching::{Switching, piece_at};
pub use topology::{Topology, TopologySchedule, unreachable_from_leader};
#[cfg(feature = "alloc")]
pub use topology::{TopologyBuf, TopologyPiece, laplacian_extremes, pinned_laplacian_eigenvalues};

/// The repository README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

/// A joint-space vector of an arm with `M` joints.
pub type Vector<T, const M: usize> = nalgebra::SVector<T, M>;
/// An `M × M` joint-space matrix.
pub type Matrix<T, const M: usize> = nalgebra::SMatrix<T, M, M>;
