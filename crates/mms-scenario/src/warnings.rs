//! Warnings for the paper's assumptions: breaking them is legitimate to study (Corollary 1
//! drops A1 on purpose), so the loader accepts the scenario and says what is broken.

use crate::reader::num;
use crate::spec::{ArmSpec, Scenario};
use core::fmt;
use mms_core::unreachable_agents;
use serde::Serialize;

/// An assumption of the paper's Theorem 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Assumption {
    /// A1: every agent has a path from the leader (in every graph interval).
    A1,
    /// A2: β > sup‖ȧ0‖.
    A2,
    /// 0 < α1 < 1.
    Alpha1,
    /// α2 = 2α1/(α1 + 1).
    Alpha2,
    /// The law's model is the plant (exact inverse dynamics).
    ExactModel,
    /// The actuators deliver any torque the law asks for.
    UnlimitedTorque,
    /// No disturbance acts on the plant.
    NoDisturbance,
    /// Each agent measures its state exactly.
    ExactMeasurement,
    /// Neighbours' values arrive at once and always.
    IdealCommunication,
    /// Every arm is a physical rigid-body chain (a URDF link's principal moments satisfy the
    /// triangle inequality). Not one of Theorem 1's assumptions: an implausible inertia still
    /// gives a positive definite H, but the model is no real robot.
    PhysicalInertia,
    /// The reference x0 + η_i stays within the joint limits of each URDF arm (position and
    /// velocity). Not one of Theorem 1's assumptions (its plant has no limits), but a real
    /// robot would stop there.
    JointLimits,
}

impl fmt::Display for Assumption {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Assumption::A1 => "A1",
            Assumption::A2 => "A2",
            Assumption::Alpha1 => "alpha1",
            Assumption::Alpha2 => "alpha2",
            Assumption::ExactModel => "exact model",
            Assumption::UnlimitedTorque => "unlimited torque",
            Assumption::NoDisturbance => "no disturbance",
            Assumption::ExactMeasurement => "exact measurement",
            Assumption::IdealCommunication => "ideal communication",
            Assumption::PhysicalInertia => "physical inertia",
            Assumption::JointLimits => "joint limits",
        })
    }
}

/// One broken assumption. `Display` is `<assumption>: <message>`, e.g.
/// `A1: agents [1] cannot be reached from the leader in graph interval 0`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// Which assumption.
    pub assumption: Assumption,
    /// What is broken, with the numbers (without the assumption's name).
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.assumption, self.message)
    }
}

/// A master arm's A2 before the run, where it can only be estimated: its reference's jerk
/// against β, a start off the reference, a sampled servo (the run measures the real one).
fn master_warnings(master: &crate::MasterFacts, beta: f64, reference: f64) -> Vec<Warning> {
    let mut out = Vec::new();
    let a2 = |message: String| Warning {
        assumption: Assumption::A2,
        message: format!("{message} (an estimate before the run; every run measures it)"),
    };
    if reference.is_finite() && beta <= reference {
        out.push(a2(format!(
            "beta = {} is not above the master's reference's sup|jerk| = {}",
            num(beta),
            num(reference)
        )));
    }
    if let Some(off) = master.reference_offset.filter(|&d| d > 1e-9) {
        out.push(a2(format!(
            "the master starts {} off its reference: its jerk while it closes the gap is far above the reference's",
            num(off)
        )));
    }
    if master.servo == "sampled" {
        out.push(a2(
            "the master's torque is sampled and held over each period: a0 jumps at every t_k, and the sampled jerk can reach beta".to_owned(),
        ));
    }
    out
}

/// Relative tolerance of the α2 = 2α1/(α1 + 1) check.
const ALPHA2_TOLERANCE: f64 = 1e-12;

impl Scenario {
    /// The paper's assumptions this scenario breaks, in the order A1 (per graph interval),
    /// A2, α1, α2.
    pub fn warnings(&self) -> Vec<Warning> {
        let mut out = Vec::new();
        let buf = self.topology();
        let view = buf.view();
        for s in 0..self.graph.len() {
            let lost = unreachable_agents(&view.piece(s));
            if !lost.is_empty() {
                out.push(Warning {
                    assumption: Assumption::A1,
                    message: format!(
                        "agents {} cannot be reached from the leader in graph interval {s}",
                        agent_list(&lost)
                    ),
                });
            }
        }
        let (beta, jerk) = (self.controller.beta, self.jerk_sup());
        if let Some(master) = self.master_facts() {
            out.extend(master_warnings(&master, beta, jerk));
        } else if beta.partial_cmp(&jerk) != Some(core::cmp::Ordering::Greater) {
            out.push(Warning {
                assumption: Assumption::A2,
                message: format!(
                    "beta = {} is not above sup|jerk| = {}",
                    num(beta),
                    num(jerk)
                ),
            });
        }
        let alpha1 = self.controller.alpha1;
        if !(alpha1 > 0.0 && alpha1 < 1.0) {
            out.push(Warning {
                assumption: Assumption::Alpha1,
                message: format!("{} is not in (0, 1) (Theorem 1)", num(alpha1)),
            });
        }
        if let Some(alpha2) = self.controller.alpha2 {
            let want = theorem_alpha2(alpha1);
            if (alpha2 - want).abs() > ALPHA2_TOLERANCE * want.abs().max(1.0) {
                out.push(Warning {
                    assumption: Assumption::Alpha2,
                    message: format!(
                        "{} differs from 2 alpha1/(alpha1 + 1) = {} (Theorem 1)",
                        num(alpha2),
                        num(want)
                    ),
                });
            }
        }
        if let Some(imp) = &self.imperfections {
            out.extend(imperfection_warnings(imp));
        }
        out.extend(self.inertia_warnings());
        out.extend(self.joint_limit_warnings());
        out
    }

    /// One warning per URDF link, in the team's and the plant's arms, whose inertia no rigid
    /// body has (each file once, however many agents carry it).
    fn inertia_warnings(&self) -> Vec<Warning> {
        let n = self.agents();
        let plant = self.imperfections.as_ref();
        let arms = (0..n)
            .map(|i| self.agents.arm(i))
            .chain((0..n).filter_map(|i| plant.and_then(|p| p.plant_arm(i))));
        // Once per file and link: two arms of one file (a two-arm robot's, chosen by their
        // tips) carry different links.
        let mut seen: Vec<(&std::path::Path, &str)> = Vec::new();
        let mut out = Vec::new();
        for arm in arms {
            let ArmSpec::Urdf { path, chain, .. } = arm else {
                continue;
            };
            for bad in &chain.0.implausible_inertias {
                let key = (path.as_path(), bad.link.as_str());
                if !seen.contains(&key) {
                    seen.push(key);
                    out.push(Warning {
                        assumption: Assumption::PhysicalInertia,
                        message: format!("{}: {bad}", path.display()),
                    });
                }
            }
        }
        out
    }
}

/// What each non-neutral imperfection breaks (Theorem 1 is proved for the ideal plant and
/// network): studying exactly that is what the block is for, so these are warnings.
fn imperfection_warnings(imp: &crate::ImperfectionsSpec) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut warn = |assumption, message: String| {
        out.push(Warning {
            assumption,
            message,
        })
    };
    if imp.changes_plant() {
        warn(
            Assumption::ExactModel,
            format!(
                "the plant integrates other arms than the law's model (imperfections.plant{}): \
                 the inverse dynamics no longer cancel the plant's",
                if imp.mismatch() > 0.0 {
                    format!(", mismatch up to {} %", num(100.0 * imp.mismatch()))
                } else {
                    String::new()
                }
            ),
        );
    }
    if imp.torque_limit.is_some() {
        warn(
            Assumption::UnlimitedTorque,
            "torques are clipped (imperfections.torque_limit): the law's torque is not always applied"
                .to_owned(),
        );
    }
    if imp
        .disturbance
        .as_ref()
        .is_some_and(|d| d.amplitude.iter().any(|a| *a != 0.0))
    {
        warn(
            Assumption::NoDisturbance,
            "a disturbance torque acts on every arm (imperfections.disturbance)".to_owned(),
        );
    }
    if imp.noise.is_some_and(|n| n.q > 0.0 || n.qd > 0.0) {
        warn(
            Assumption::ExactMeasurement,
            "agents measure q and q̇ with noise (imperfections.noise)".to_owned(),
        );
    }
    let mut faults = Vec::new();
    if imp.delay > 0 {
        faults.push(format!(
            "arrive {} period{} late (imperfections.delay)",
            imp.delay,
            if imp.delay == 1 { "" } else { "s" }
        ));
    }
    if imp.packet_loss > 0.0 {
        faults.push(format!(
            "are lost with probability {} (imperfections.packet_loss)",
            num(imp.packet_loss)
        ));
    }
    if !faults.is_empty() {
        warn(
            Assumption::IdealCommunication,
            format!("neighbours' packets {}", faults.join(" and ")),
        );
    }
    out
}

/// α2 = 2α1/(α1 + 1) of Theorem 1.
pub(crate) fn theorem_alpha2(alpha1: f64) -> f64 {
    2.0 * alpha1 / (alpha1 + 1.0)
}

/// Agents in a message: `[1, 4]`, or for a long list its first 20 and the count
/// (`[3, 4, …] (120 in all)`), so a large team's message stays readable.
pub fn agent_list(agents: &[usize]) -> String {
    const SHOWN: usize = 20;
    let head: Vec<String> = agents.iter().take(SHOWN).map(usize::to_string).collect();
    if agents.len() <= SHOWN {
        format!("[{}]", head.join(", "))
    } else {
        format!("[{}, …] ({} in all)", head.join(", "), agents.len())
    }
}
