//! Imperfect plants and networks (docs/model.md#imperfect-plants-and-networks): model
//! mismatch (the plant integrates true arms, the law uses the nominal ones), torque limits,
//! a sinusoidal disturbance inside the plant integration, measurement noise, communication
//! delay and packet loss. Each is optional; with none the simulation takes the ideal path,
//! bit for bit.
//!
//! Per period t_k: every agent measures q̃_i = q_i + σ_q ξ, q̇̃_i = q̇_i + σ_v ξ' and samples
//! its packet (q̃_i, q̇̃_i, a_i, η_i(t_k)) into a ring of d + 1 periods; agent i's law uses its
//! own packet, neighbour j's packet of t_max(k−d, 0) — or, if the link j → i lost this
//! period's packet, the last one it received — and the leader's current values; the torque
//! is clipped to ±τmax; the true arm is integrated with τ + d_i(t) at each stage's time.
//! Noise and losses come from ChaCha streams keyed by (seed, run) alone, drawn in a fixed
//! order (noise: every agent's q then every agent's q̇, joint by joint; losses: agent by
//! agent, entry by entry, from k = 1 on), so a run's results depend on (seed, run) only.

use crate::Vector;
use crate::controller::AgentMeasurement;
use crate::initial::{InitialStream, initial_rng};
use crate::lanes::Real;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::RealField;
use rand_chacha::ChaCha20Rng;
use rand_core::RngCore;

/// d_i(t) = A ⊙ sin(2π f t + i φ), added to τ_i inside the plant integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance<T: RealField + Copy, const M: usize> {
    /// A, per joint (N·m).
    pub amplitude: Vector<T, M>,
    /// f (Hz).
    pub frequency: T,
    /// φ, the phase step from agent to agent (rad).
    pub phase_step: T,
}

impl<T: RealField + Copy, const M: usize> Disturbance<T, M> {
    /// d_i(t).
    #[inline]
    pub fn at(&self, agent: usize, t: T) -> Vector<T, M> {
        let phase = nalgebra::convert::<f64, T>(2.0) * T::pi() * self.frequency * t
            + nalgebra::convert::<f64, T>(agent as f64) * self.phase_step;
        self.amplitude * phase.sin()
    }
}

/// What is imperfect about a run: every part optional (`None`, 0: ideal).
#[derive(Clone, Debug, PartialEq)]
pub struct Imperfections<T: RealField + Copy, A, const M: usize> {
    /// The true arms the plant integrates, one per agent (`None`: the nominal ones).
    pub plant: Option<Vec<A>>,
    /// τmax per agent and joint (`None`: no limit).
    pub torque_limit: Option<Vec<Vector<T, M>>>,
    /// A disturbance torque.
    pub disturbance: Option<Disturbance<T, M>>,
    /// σ_q of the position measurement noise (rad).
    pub noise_q: T,
    /// σ_v of the velocity measurement noise (rad/s).
    pub noise_qd: T,
    /// Communication delay in periods.
    pub delay: usize,
    /// Probability that a directed link loses a period's packet, in [0, 1).
    pub packet_loss: T,
}

impl<T: RealField + Copy, A, const M: usize> Imperfections<T, A, M> {
    /// Nothing imperfect.
    pub fn none() -> Self {
        Imperfections {
            plant: None,
            torque_limit: None,
            disturbance: None,
            noise_q: T::zero(),
            noise_qd: T::zero(),
            delay: 0,
            packet_loss: T::zero(),
        }
    }

    /// Every part is neutral (the run is the ideal one).
    pub fn is_none(&self) -> bool {
        self.plant.is_none()
            && self.torque_limit.is_none()
            && self.disturbance.is_none()
            && self.noise_q == T::zero()
            && self.noise_qd == T::zero()
            && self.delay == 0
            && self.packet_loss == T::zero()
    }

    /// The measured state differs from the true one.
    pub(crate) fn noisy(&self) -> bool {
        self.noise_q != T::zero() || self.noise_qd != T::zero()
    }

    /// The law's torque drives the nominal arm exactly (so q̈_r is the plant's acceleration
    /// at the start of the period, where the torque was not clipped).
    pub(crate) fn plant_is_nominal(&self) -> bool {
        self.plant.is_none() && self.disturbance.is_none() && !self.noisy()
    }
}

/// The per-run state of an imperfect network: the packet ring, the last packet each link
/// received, the random streams, the clip count.
#[derive(Clone, Debug)]
pub(crate) struct NetworkState<T: RealField + Real, const M: usize> {
    /// (d + 1) × n packets: slot k mod (d + 1) holds every agent's packet of period k.
    pub(crate) history: Vec<AgentMeasurement<T, M>>,
    /// The links' side: what each received last, and the loss stream.
    pub(crate) links: Links<T, M>,
    noise: Normals,
    /// Agent-periods whose torque the limit changed, and all agent-periods.
    pub(crate) clipped: u64,
    pub(crate) agent_periods: u64,
}

/// Per graph entry (directed link j → i), the last packet received; the loss stream.
#[derive(Clone, Debug)]
pub(crate) struct Links<T: RealField + Real, const M: usize> {
    received: Vec<AgentMeasurement<T, M>>,
    /// Whether `received[e]` holds a packet yet.
    valid: Vec<bool>,
    loss: ChaCha20Rng,
    /// Packets lost, and packets sent over links that can lose them (k ≥ 1).
    pub(crate) lost: u64,
    pub(crate) sent: u64,
}

/// (q, q̇, a), one entry per agent.
pub(crate) type State<'a, T, const M: usize> =
    (&'a [Vector<T, M>], &'a [Vector<T, M>], &'a [Vector<T, M>]);

/// A uniform on [0, 1) with 53 random bits.
fn uniform(rng: &mut ChaCha20Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Standard normals in pairs (Box-Muller: r cos θ, then r sin θ; fdlibm's log, sincos and
/// sqrt, so the draws are the same on every platform), the second kept for the next call.
#[derive(Clone, Debug)]
struct Normals {
    rng: ChaCha20Rng,
    spare: Option<f64>,
}

impl Normals {
    fn new(rng: ChaCha20Rng) -> Self {
        Normals { rng, spare: None }
    }

    fn next(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let u1 = 1.0 - uniform(&mut self.rng);
        let u2 = uniform(&mut self.rng);
        let r = libm::sqrt(-2.0 * libm::log(u1));
        let (s, c) = libm::sincos(2.0 * core::f64::consts::PI * u2);
        self.spare = Some(r * s);
        r * c
    }
}

impl<T: RealField + Real, const M: usize> NetworkState<T, M> {
    /// Buffers for n agents, `entries` graph entries (all pieces) and a delay of d periods.
    pub(crate) fn new(agents: usize, entries: usize, delay: usize) -> Self {
        let blank = AgentMeasurement {
            q: Vector::<T, M>::zeros(),
            qd: Vector::<T, M>::zeros(),
            a: Vector::<T, M>::zeros(),
            eta: Vector::<T, M>::zeros(),
        };
        NetworkState {
            history: vec![blank; (delay + 1) * agents],
            links: Links {
                received: vec![blank; entries],
                valid: vec![false; entries],
                loss: initial_rng(0, 0, InitialStream::Loss),
                lost: 0,
                sent: 0,
            },
            noise: Normals::new(initial_rng(0, 0, InitialStream::Noise)),
            clipped: 0,
            agent_periods: 0,
        }
    }

    /// Starts run `run` of seed `seed`: fresh streams, no packet received, no clip counted.
    pub(crate) fn reseed(&mut self, seed: u64, run: u64) {
        self.noise = Normals::new(initial_rng(seed, run, InitialStream::Noise));
        self.links.loss = initial_rng(seed, run, InitialStream::Loss);
        self.links.valid.iter_mut().for_each(|v| *v = false);
        (self.links.lost, self.links.sent) = (0, 0);
        self.clipped = 0;
        self.agent_periods = 0;
    }

    /// Fills every slot of the ring with the state at k (as if it had been so for d periods)
    /// and forgets what the links received: a run (re)starting at period k.
    pub(crate) fn restart(&mut self, state: State<'_, T, M>, eta: &[Vector<T, M>]) {
        let (q, qd, a) = state;
        let n = q.len();
        for (s, p) in self.history.iter_mut().enumerate() {
            let i = s % n.max(1);
            *p = AgentMeasurement {
                q: q[i],
                qd: qd[i],
                a: a[i],
                eta: eta[i],
            };
        }
        self.links.valid.iter_mut().for_each(|v| *v = false);
    }

    /// Samples every agent's packet of period k (measured q, q̇; a; η in force) into the ring.
    pub(crate) fn sample<A>(
        &mut self,
        imp: &Imperfections<T, A, M>,
        k: u64,
        state: State<'_, T, M>,
        eta: &[Vector<T, M>],
    ) {
        let (q, qd, a) = state;
        let n = q.len();
        let slot = slot(imp.delay, k, n);
        for i in 0..n {
            self.history[slot + i] = AgentMeasurement {
                q: q[i],
                qd: qd[i],
                a: a[i],
                eta: eta[i],
            };
        }
        if imp.noise_q != T::zero() {
            for p in &mut self.history[slot..slot + n] {
                for x in p.q.iter_mut() {
                    *x += imp.noise_q * nalgebra::convert::<f64, T>(self.noise.next());
                }
            }
        }
        if imp.noise_qd != T::zero() {
            for p in &mut self.history[slot..slot + n] {
                for x in p.qd.iter_mut() {
                    *x += imp.noise_qd * nalgebra::convert::<f64, T>(self.noise.next());
                }
            }
        }
    }
}

/// The ring slot of period k's packets, as an offset into the history.
#[inline]
pub(crate) fn slot(delay: usize, k: u64, n: usize) -> usize {
    (k as usize % (delay + 1)) * n
}

impl<T: RealField + Real, const M: usize> Links<T, M> {
    /// What agent i hears from j over entry e at period k: j's packet of t_max(k−d, 0), or,
    /// when this period's packet is lost, the last one received (a link's first packet
    /// always arrives: at k = 0 every packet does).
    pub(crate) fn heard<A>(
        &mut self,
        imp: &Imperfections<T, A, M>,
        history: &[AgentMeasurement<T, M>],
        k: u64,
        e: usize,
        j: usize,
    ) -> AgentMeasurement<T, M> {
        let n = history.len() / (imp.delay + 1);
        let packet = history[slot(imp.delay, k.saturating_sub(imp.delay as u64), n) + j];
        if imp.packet_loss == T::zero() {
            return packet;
        }
        let lost = k > 0 && nalgebra::convert::<f64, T>(uniform(&mut self.loss)) < imp.packet_loss;
        // A link's first packet (at k = 0, or the first after a graph switch brings the link
        // in) always arrives: there is nothing older to reuse. Counted are the losses that
        // happened.
        self.sent += u64::from(k > 0 && self.valid[e]);
        if lost && self.valid[e] {
            self.lost += 1;
            return self.received[e];
        }
        self.received[e] = packet;
        self.valid[e] = true;
        packet
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With a delay of d periods, what is heard at period k is the packet of period
    /// max(k − d, 0) — never a newer one, never an older one.
    #[test]
    fn delay_uses_packets_exactly_d_periods_old() {
        for delay in [0usize, 1, 2, 5] {
            let mut imp = Imperfections::<f64, (), 1>::none();
            imp.delay = delay;
            let mut state = NetworkState::<f64, 1>::new(2, 2, delay);
            for k in 0..12u64 {
                // Agent j's q at period k is 100 j + k: the packet names its period.
                let q: Vec<_> = (0..2)
                    .map(|j| Vector::<f64, 1>::new(100.0 * j as f64 + k as f64))
                    .collect();
                state.sample(&imp, k, (&q, &q, &q), &[Vector::zeros(); 2]);
                let (history, links) = (&state.history, &mut state.links);
                let heard = links.heard(&imp, history, k, 0, 1);
                let sent = k.saturating_sub(delay as u64) as f64;
                assert_eq!(heard.q[0], 100.0 + sent, "d = {delay}, k = {k}");
                let own = history[slot(delay, k, 2)];
                assert_eq!(own.q[0], k as f64);
            }
        }
    }

    /// A lost packet is replaced by the last one received over that link.
    #[test]
    fn a_lost_packet_is_the_last_one_received() {
        let mut imp = Imperfections::<f64, (), 1>::none();
        imp.packet_loss = 0.5;
        let mut state = NetworkState::<f64, 1>::new(2, 1, 0);
        let mut last = None;
        for k in 0..200u64 {
            let q = [
                Vector::<f64, 1>::new(k as f64),
                Vector::<f64, 1>::new(1000.0 + k as f64),
            ];
            state.sample(&imp, k, (&q, &q, &q), &[Vector::zeros(); 2]);
            let (history, links) = (&state.history, &mut state.links);
            let heard = links.heard(&imp, history, k, 0, 1).q[0];
            if k == 0 {
                assert_eq!(heard, 1000.0, "at k = 0 every packet arrives");
            }
            // Either this period's packet, or exactly the one heard before.
            assert!(heard == 1000.0 + k as f64 || Some(heard) == last, "k = {k}");
            last = Some(heard);
        }
        let rate = state.links.lost as f64 / state.links.sent as f64;
        assert!((rate - 0.5).abs() < 0.15, "{rate}");
    }
}
