//! The period's pieces as kernels ([`Kernel`]): every agent's law over a range of agents,
//! every arm's plant over a range, and the errors of a state. Each runs through
//! [`Real::vectorize`], so it is one function per (number type, arm type, leader, joint
//! count), compiled for the number type's instruction set; [`Batch`](crate::Batch), the
//! one-run [`Simulation`](crate::Simulation) and a caller's split of the agents over
//! threads all call these same functions.

use crate::Vector;
use crate::controller::AgentCommand;
use crate::isa::Kernel;
use crate::lanes::Real;
use crate::leader::{Leader, LeaderState};
#[cfg(feature = "alloc")]
use crate::metrics::Errors;
use crate::model::Manipulator;
use crate::network::Network;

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

/// An arm whose dynamics run as kernels of their own: the algorithm, always inlined, that
/// its [`Manipulator`] methods call through [`Forward`] and [`Inverse`].
pub(crate) trait InlineDynamics<T: Real, const M: usize> {
    /// q̈ = H⁻¹ (τ − C q̇ − g), inlined.
    fn forward_inline(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        tau: &Vector<T, M>,
    ) -> Vector<T, M>;
    /// τ = H q̈ + C q̇ + g, inlined.
    fn inverse_inline(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        qdd: &Vector<T, M>,
    ) -> Vector<T, M>;
}

/// One arm's forward dynamics.
pub(crate) struct Forward<'a, A, T: Real, const M: usize> {
    pub(crate) arm: &'a A,
    pub(crate) q: &'a Vector<T, M>,
    pub(crate) qd: &'a Vector<T, M>,
    pub(crate) tau: &'a Vector<T, M>,
}

impl<A: InlineDynamics<T, M>, T: Real, const M: usize> Kernel for Forward<'_, A, T, M> {
    type Output = Vector<T, M>;
    #[inline(always)]
    fn run(self) -> Vector<T, M> {
        self.arm.forward_inline(self.q, self.qd, self.tau)
    }
}

/// One arm's inverse dynamics.
pub(crate) struct Inverse<'a, A, T: Real, const M: usize> {
    pub(crate) arm: &'a A,
    pub(crate) q: &'a Vector<T, M>,
    pub(crate) qd: &'a Vector<T, M>,
    pub(crate) qdd: &'a Vector<T, M>,
}

impl<A: InlineDynamics<T, M>, T: Real, const M: usize> Kernel for Inverse<'_, A, T, M> {
    type Output = Vector<T, M>;
    #[inline(always)]
    fn run(self) -> Vector<T, M> {
        self.arm.inverse_inline(self.q, self.qd, self.qdd)
    }
}
