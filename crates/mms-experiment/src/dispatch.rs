//! From a scenario's arm description and joint count to the concrete, monomorphised
//! simulation: the one place that picks arm types. A team of the paper's arms runs the
//! closed-form `Planar2` directly; any other team runs each agent's `TeamArm` (a new kind of
//! arm is one new variant there).

use crate::run::{RunOutcome, drive};
use crate::setup::Setup;
use crate::simulation::AnySimulation;
use core::sync::atomic::AtomicBool;
use mms_core::{Manipulator, Planar2, Simulation, StandardLeader, with_joints};
use mms_scenario::{ArmSpec, InitialState, Scenario, TeamArm, vectors};
use std::fmt::Debug;

/// The runs of one scenario for its concrete arm type: object-safe, so the experiment holds
/// one behind a `Box` whatever the arm and the joint count.
pub trait Runner: Send + Sync + Debug {
    /// A fresh simulation at t = 0 from `initial`.
    fn start(&self, initial: &InitialState) -> Box<dyn AnySimulation>;
    /// T_f for initial estimates `a` (n × m), `None` where A1 or A2 fails.
    fn bound(&self, setup: &Setup, a: &[f64]) -> Option<f64>;
    /// Run `run` of a sweep with seed `seed`, stepped in monomorphised code; `None` once
    /// `cancel` is set.
    fn run_one(
        &self,
        scenario: &Scenario,
        setup: &Setup,
        seed: u64,
        run: u64,
        cancel: &AtomicBool,
    ) -> Option<RunOutcome>;
}

/// The arms of a team, one per agent, of one concrete type.
#[derive(Clone, Debug)]
enum ArmSet {
    /// The paper's 2-link planar arm for every agent: its closed form, called directly.
    Planar2(Vec<Planar2<f64>>),
    /// Any other team (other kinds, mixed kinds, payloads): each agent's [`TeamArm`].
    Any,
}

/// A scenario's simulation template (set-up done, state zero) for arm type `A` and `M`
/// joints; cloned per run.
#[derive(Clone, Debug)]
struct Typed<A, const M: usize> {
    template: Simulation<f64, A, StandardLeader<f64, M>, M>,
}

impl<A, const M: usize> Typed<A, M>
where
    A: Manipulator<f64, M> + Clone + Send + Sync + Debug + 'static,
{
    fn new(scenario: &Scenario, arms: Vec<A>) -> Self {
        Typed {
            template: Simulation::new(
                arms,
                scenario.leader_model::<M>(),
                scenario.topology(),
                scenario.formation_schedule::<M>(),
                scenario.control_law(),
                scenario.stepping(),
            ),
        }
    }

    fn started(&self, initial: &InitialState) -> Simulation<f64, A, StandardLeader<f64, M>, M> {
        let mut sim = self.template.clone();
        sim.set_state(
            0,
            &vectors::<M>(&initial.q),
            &vectors::<M>(&initial.qd),
            &vectors::<M>(&initial.a),
        );
        sim
    }
}

impl<A, const M: usize> Runner for Typed<A, M>
where
    A: Manipulator<f64, M> + Clone + Send + Sync + Debug + 'static,
{
    fn start(&self, initial: &InitialState) -> Box<dyn AnySimulation> {
        Box::new(self.started(initial))
    }

    fn bound(&self, setup: &Setup, a: &[f64]) -> Option<f64> {
        let net = self.template.network();
        setup
            .bound
            .bound_for(&net.topology.piece(0), &vectors::<M>(a))
    }

    fn run_one(
        &self,
        scenario: &Scenario,
        setup: &Setup,
        seed: u64,
        run: u64,
        cancel: &AtomicBool,
    ) -> Option<RunOutcome> {
        let initial = scenario.initial_state(seed, run);
        let bound = self.bound(setup, &initial.a);
        let mut sim = self.started(&initial);
        let out = drive(&mut sim, setup, |_, _| {}, cancel)?;
        Some(RunOutcome {
            run,
            settle: out.settle,
            ultimate: out.ultimate,
            bound,
            diverged: out.diverged,
        })
    }
}

/// Every agent's arm, of one concrete type where the team allows.
fn arm_set(scenario: &Scenario) -> ArmSet {
    let n = scenario.agents();
    let planar2: Option<Vec<Planar2<f64>>> = (0..n)
        .map(|i| match scenario.agents.arm(i) {
            ArmSpec::Planar2(p) => Some(p.model()),
            _ => None,
        })
        .collect();
    match planar2 {
        Some(arms) => ArmSet::Planar2(arms),
        None => ArmSet::Any,
    }
}

/// Agent by agent, the [`TeamArm`]s of a validated scenario with M joints.
fn team_arms<const M: usize>(scenario: &Scenario) -> Vec<TeamArm<M>> {
    (0..scenario.agents())
        .map(|i| {
            scenario
                .agents
                .arm(i)
                .build::<M>()
                .expect("a validated scenario's arms build")
        })
        .collect()
}

/// The runner of a validated scenario.
pub(crate) fn runner(scenario: &Scenario) -> Box<dyn Runner> {
    match arm_set(scenario) {
        ArmSet::Planar2(arms) => Box::new(Typed::<Planar2<f64>, 2>::new(scenario, arms)),
        ArmSet::Any => with_joints!(
            scenario.joints(),
            M => Box::new(Typed::<TeamArm<M>, M>::new(scenario, team_arms::<M>(scenario))),
            otherwise => unreachable!("validation keeps m in 1..=MAX_JOINTS")
        ),
    }
}
