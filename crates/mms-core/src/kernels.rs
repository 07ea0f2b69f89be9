//! The period's pieces as kernels ([`Kernel`]): every agent's law over a range of agents,
//! every arm's plant over a range, the errors of a state, and a serial or planar arm's
//! forward and inverse dynamics. Each runs through [`Real::vectorize`], so it is one
//! function compiled for the number type's instruction set: the laws, plants and errors one
//! per (number type, arm type, leader, joint count), the dynamics one per (arm model,
//! number type) whatever the joint count, their joint vectors at the capacity
//! [`MAX_JOINTS`]. [`Batch`](crate::Batch), the one-run [`Simulation`](crate::Simulation)
//! and a caller's split of the agents over threads all call these same functions.

use crate::controller::AgentCommand;
use crate::isa::Kernel;
use crate::lanes::{Real, vector_from_fn};
use crate::leader::{Leader, LeaderState};
#[cfg(feature = "alloc")]
use crate::metrics::Errors;
use crate::model::Manipulator;
use crate::network::Network;
use crate::{MAX_JOINTS, Vector};

/// The laws of agents `first .. first + out.len()` at t_k (`x0` the leader's state then).
pub(crate) struct Commands<'a, T: Real, A, L, const M: usize> {
    pub(crate) net: Network<'a, T, A, L, M>,
    pub(crate) k: u64,
    pub(crate) first: usize,
    pub(crate) x0: &'a LeaderState<f64, M>,
    pub(crate) q: &'a [Vector<T, M>],
    pub(crate) qd: &'a [Vector<T, M>],
    pub(crate) a: &'a [Vector<T, M>],
    pub(crate) out: &'a mut [AgentCommand<T, M>],
}

impl<T, A, L, const M: usize> Kernel for Commands<'_, T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M>,
    L: Leader<f64, M>,
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let Commands {
            net,
            k,
            first,
            x0,
            q,
            qd,
            a,
            out,
        } = self;
        net.ideal_commands_inline(k, first, x0, q, qd, a, out);
    }
}

/// The plants of agents `first .. first + q.len()` over one period, their torques held.
pub(crate) struct Plant<'a, T: Real, A, L, const M: usize> {
    pub(crate) net: Network<'a, T, A, L, M>,
    pub(crate) first: usize,
    pub(crate) q: &'a mut [Vector<T, M>],
    pub(crate) qd: &'a mut [Vector<T, M>],
    pub(crate) tau: &'a [Vector<T, M>],
    pub(crate) commands: &'a [AgentCommand<T, M>],
}

impl<T, A, L, const M: usize> Kernel for Plant<'_, T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M>,
    L: Leader<f64, M>,
{
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let Plant {
            net,
            first,
            q,
            qd,
            tau,
            commands,
        } = self;
        net.advance_plant_inline(first, q, qd, tau, commands);
    }
}

/// The five errors of a state at t_k and the lanes in which it is finite.
#[cfg(feature = "alloc")]
pub(crate) struct Record<'a, T: Real, A, L, const M: usize> {
    pub(crate) net: Network<'a, T, A, L, M>,
    pub(crate) k: u64,
    pub(crate) x0: &'a LeaderState<f64, M>,
    pub(crate) q: &'a [Vector<T, M>],
    pub(crate) qd: &'a [Vector<T, M>],
    pub(crate) a: &'a [Vector<T, M>],
}

#[cfg(feature = "alloc")]
impl<T, A, L, const M: usize> Kernel for Record<'_, T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M>,
    L: Leader<f64, M>,
{
    type Output = (Errors<T>, T::Mask);
    #[inline(always)]
    fn run(self) -> (Errors<T>, T::Mask) {
        let Record {
            net,
            k,
            x0,
            q,
            qd,
            a,
        } = self;
        let finite = net.finite(q, qd, a);
        (net.errors_with(k, q, qd, a, x0), finite)
    }
}

/// A joint vector at the capacity [`MAX_JOINTS`]: an arm of n joints uses entries 0..n, the
/// rest are zero.
pub(crate) type Joints<T> = Vector<T, MAX_JOINTS>;

/// `v` at the capacity, the entries past M zero.
#[inline(always)]
pub(crate) fn padded<T: Real, const M: usize>(v: &Vector<T, M>) -> Joints<T> {
    vector_from_fn(|k| if k < M { v[k] } else { T::zero() })
}

/// The first M entries of `v`.
#[inline(always)]
pub(crate) fn unpadded<T: Real, const M: usize>(v: &Joints<T>) -> Vector<T, M> {
    vector_from_fn(|k| v[k])
}

/// An arm model whose dynamics run as kernels of their own, at the capacity
/// [`MAX_JOINTS`] with its joint count known at run time: one compiled kernel per (model,
/// number type) serves every joint count. The algorithm, always inlined; the arm's
/// [`Manipulator`] methods reach it through [`forward_dynamics`] and [`inverse_dynamics`].
pub(crate) trait InlineDynamics<T: Real> {
    /// q̈ = H⁻¹ (τ − C q̇ − g), inlined.
    fn forward_inline(&self, q: &Joints<T>, qd: &Joints<T>, tau: &Joints<T>) -> Joints<T>;
    /// τ = H q̈ + C q̇ + g, inlined.
    fn inverse_inline(&self, q: &Joints<T>, qd: &Joints<T>, qdd: &Joints<T>) -> Joints<T>;
}

/// One arm's forward dynamics.
struct Forward<'a, A, T: Real> {
    arm: &'a A,
    q: Joints<T>,
    qd: Joints<T>,
    tau: Joints<T>,
}

impl<A: InlineDynamics<T>, T: Real> Kernel for Forward<'_, A, T> {
    type Output = Joints<T>;
    #[inline(always)]
    fn run(self) -> Joints<T> {
        self.arm.forward_inline(&self.q, &self.qd, &self.tau)
    }
}

/// One arm's inverse dynamics.
struct Inverse<'a, A, T: Real> {
    arm: &'a A,
    q: Joints<T>,
    qd: Joints<T>,
    qdd: Joints<T>,
}

impl<A: InlineDynamics<T>, T: Real> Kernel for Inverse<'_, A, T> {
    type Output = Joints<T>;
    #[inline(always)]
    fn run(self) -> Joints<T> {
        self.arm.inverse_inline(&self.q, &self.qd, &self.qdd)
    }
}

/// q̈ of an M-joint arm whose model is `arm`, through its one [`Forward`] kernel.
#[inline(always)]
pub(crate) fn forward_dynamics<A: InlineDynamics<T>, T: Real, const M: usize>(
    arm: &A,
    q: &Vector<T, M>,
    qd: &Vector<T, M>,
    tau: &Vector<T, M>,
) -> Vector<T, M> {
    unpadded(&T::vectorize(Forward {
        arm,
        q: padded(q),
        qd: padded(qd),
        tau: padded(tau),
    }))
}

/// τ of an M-joint arm whose model is `arm`, through its one [`Inverse`] kernel.
#[inline(always)]
pub(crate) fn inverse_dynamics<A: InlineDynamics<T>, T: Real, const M: usize>(
    arm: &A,
    q: &Vector<T, M>,
    qd: &Vector<T, M>,
    qdd: &Vector<T, M>,
) -> Vector<T, M> {
    unpadded(&T::vectorize(Inverse {
        arm,
        q: padded(q),
        qd: padded(qd),
        qdd: padded(qdd),
    }))
}
