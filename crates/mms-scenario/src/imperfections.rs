//! The `imperfections` block of a scenario (docs/scenario.md#imperfections): what makes the
//! plant or the network differ from the paper's ideal, each part optional and neutral by
//! default; and how a run's true arms are drawn under model mismatch.

use crate::arm::{ArmSpec, TeamArm};
use crate::spec::Team;
use mms_core::{Planar2, PlanarArm, PlanarLink, RigidInertia, SerialArm};
use rand_core::RngCore;
use serde::Serialize;

/// `imperfections`.
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
pub struct ImperfectionsSpec {
    /// `plant`: the true arms and/or a random relative mismatch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantSpec>,
    /// `torque_limit`: τmax per joint (N·m), one list for all or one per agent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<TorqueLimitSpec>,
    /// `disturbance`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<DisturbanceSpec>,
    /// `noise`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseSpec>,
    /// `delay`: periods (default 0).
    pub delay: u64,
    /// `packet_loss`: probability in [0, 1) (default 0).
    pub packet_loss: f64,
}

/// `imperfections.plant`.
#[derive(Clone, Debug, PartialEq, Serialize, Default)]
pub struct PlantSpec {
    /// `arm` / `arms`: the true arms (default: the nominal ones).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub team: Option<Team>,
    /// `mismatch.relative`: r ≥ 0; every mass, centre-of-mass coordinate and inertia tensor
    /// of the true arm times its own 1 + δ, δ ~ U[−r, r] per (seed, run, agent, parameter).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mismatch: Option<MismatchSpec>,
}

/// `imperfections.plant.mismatch`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MismatchSpec {
    /// r.
    pub relative: f64,
}

/// `imperfections.torque_limit`.
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueLimitSpec {
    /// One τmax per joint for every agent.
    Same(Vec<f64>),
    /// Per agent, one τmax per joint.
    PerAgent(Vec<Vec<f64>>),
    /// `"urdf"`: per agent, the effort limits of its true arm's URDF file (the plant's arm
    /// where `imperfections.plant` gives one, else the agent's), read at load time.
    Urdf(Vec<Vec<f64>>),
}

impl Serialize for TorqueLimitSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TorqueLimitSpec::Same(v) => v.serialize(s),
            TorqueLimitSpec::PerAgent(rows) => rows.serialize(s),
            TorqueLimitSpec::Urdf(_) => s.serialize_str("urdf"),
        }
    }
}

impl TorqueLimitSpec {
    /// Agent i's limits (`None` for an agent a hand-built per-agent list leaves out).
    pub fn of(&self, i: usize) -> Option<&[f64]> {
        match self {
            TorqueLimitSpec::Same(v) => Some(v),
            TorqueLimitSpec::PerAgent(rows) | TorqueLimitSpec::Urdf(rows) => {
                rows.get(i).map(Vec::as_slice)
            }
        }
    }
}

/// `imperfections.disturbance`: d_i(t) = A ⊙ sin(2π f t + i φ).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DisturbanceSpec {
    /// `type`: `sinusoid`.
    #[serde(rename = "type")]
    pub kind: DisturbanceKind,
    /// A per joint (N·m).
    pub amplitude: Vec<f64>,
    /// f (Hz).
    pub frequency: f64,
    /// φ (rad).
    pub phase_step: f64,
}

/// The kinds of disturbance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceKind {
    /// A ⊙ sin(2π f t + i φ).
    Sinusoid,
}

/// `imperfections.noise`: standard deviations of the measurement noise.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct NoiseSpec {
    /// σ_q (rad).
    pub q: f64,
    /// σ_v (rad/s).
    pub qd: f64,
}

impl ImperfectionsSpec {
    /// The relative mismatch r (0 when not given).
    pub fn mismatch(&self) -> f64 {
        self.plant
            .as_ref()
            .and_then(|p| p.mismatch)
            .map_or(0.0, |m| m.relative)
    }

    /// The true arm of agent i as given (before any mismatch): `plant.arm(s)`, if given.
    pub fn plant_arm(&self, i: usize) -> Option<&ArmSpec> {
        self.plant.as_ref()?.team.as_ref()?.arm(i)
    }

    /// The plant differs from the nominal arms (true arms given, or r > 0).
    pub fn changes_plant(&self) -> bool {
        self.mismatch() > 0.0 || self.plant.as_ref().is_some_and(|p| p.team.is_some())
    }

    /// Every value neutral: the run is the ideal one.
    pub fn is_neutral(&self) -> bool {
        !self.changes_plant()
            && self.torque_limit.is_none()
            && self
                .disturbance
                .as_ref()
                .is_none_or(|d| d.amplitude.iter().all(|a| *a == 0.0))
            && self.noise.is_none_or(|n| n.q == 0.0 && n.qd == 0.0)
            && self.delay == 0
            && self.packet_loss == 0.0
    }
}

/// 1 + δ, δ uniform on [−r, r] (53 random bits).
fn factor(rng: &mut impl RngCore, r: f64) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    1.0 + r * (2.0 * u - 1.0)
}

impl<const M: usize> TeamArm<M> {
    /// The arm with every link mass, centre-of-mass coordinate and inertia (the tensor as a
    /// whole) times its own 1 + δ, δ ~ U[−r, r], drawn link by link in that order from
    /// `rng`; lengths and joint geometry unchanged.
    pub fn perturbed(&self, r: f64, rng: &mut impl RngCore) -> TeamArm<M> {
        let mut f = || factor(rng, r);
        match self {
            TeamArm::Planar2(a) => {
                let (m1, lc1, i1) = (a.m1 * f(), a.lc1 * f(), a.i1 * f());
                let (m2, lc2, i2) = (a.m2 * f(), a.lc2 * f(), a.i2 * f());
                TeamArm::Planar2(Planar2 {
                    m1,
                    lc1,
                    i1,
                    m2,
                    lc2,
                    i2,
                    ..*a
                })
            }
            TeamArm::Planar(a) => {
                let links: [PlanarLink<f64>; M] = core::array::from_fn(|k| {
                    let l = a.links()[k];
                    let (mass, com, inertia) = (l.mass * f(), l.com * f(), l.inertia * f());
                    PlanarLink::new(l.length, mass, com, inertia)
                });
                // Factors near 1 keep every value positive; r < 1 is validated.
                TeamArm::Planar(PlanarArm::new(links, a.g()).unwrap_or(*a))
            }
            TeamArm::Serial(a) => {
                let links: [RigidInertia<f64>; M] = core::array::from_fn(|k| {
                    let l = a.links()[k];
                    let mass = l.mass * f();
                    let com = l.com.map(|c| c * f());
                    RigidInertia::new(mass, com, l.inertia * f())
                });
                let arm = SerialArm::new(*a.joints(), links, a.gravity_vector());
                TeamArm::Serial(Box::new(arm.unwrap_or(**a)))
            }
        }
    }
}
