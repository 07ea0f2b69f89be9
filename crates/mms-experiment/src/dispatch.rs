//! From a scenario's arm description and joint count to the concrete, monomorphised
//! simulation: the one place that picks arm types. A team of the paper's arms runs the
//! closed-form `Planar2` directly; any other team runs each agent's `TeamArm` (a new kind of
//! arm is one new variant there).

use crate::pack::{Lanes, SPLIT_AGENTS, run_pack, split_step};
use crate::run::{RunOutcome, RunSettle, drive};
use crate::setup::Setup;
use crate::simulation::AnySimulation;
use core::ops::Range;
use core::sync::atomic::AtomicBool;
use mms_core::{
    Avx2, Avx512, Batch, Disturbance, Errors, F64x4, F64x8, Imperfections, InitialStream, Isa,
    Manipulator, Planar2, Portable, Real, Simd, Simulation, TeamLeader, initial_rng, with_joints,
};
use mms_scenario::{ArmSpec, InitialState, Scenario, TeamArm, vectors};
use std::fmt::Debug;

/// The runs of one scenario for its concrete arm type: object-safe, so the experiment holds
/// one behind a `Box` whatever the arm and the joint count.
pub trait Runner: Send + Sync + Debug {
    /// A fresh simulation at t = 0 from `initial`; an imperfect one draws its random
    /// imperfections from the streams of run `run` of seed `seed`.
    fn start(&self, initial: &InitialState, seed: u64, run: u64) -> Box<dyn AnySimulation>;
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
    /// Runs `runs` of a sweep with seed `seed`, `lanes` at a time in SIMD lanes where the
    /// scenario allows (an ideal plant and network; otherwise one by one), in order; `None`
    /// once `cancel` is set.
    fn run_pack(
        &self,
        scenario: &Scenario,
        setup: &Setup,
        seed: u64,
        runs: Range<u64>,
        lanes: Lanes,
        cancel: &AtomicBool,
    ) -> Option<Vec<RunOutcome>>;

    /// Whether runs go in SIMD lane packs (an ideal plant and network), not one by one.
    fn in_lanes(&self) -> bool;

    // Batches: R runs stepped together (`mms.Batch`).
    /// Runs `runs` of seed `seed` at t = 0, stepped together in packs no wider than
    /// `lanes`: run r as [`Runner::start`] starts it from `scenario.initial_state(seed, r)`.
    fn start_batch(
        &self,
        scenario: &Scenario,
        seed: u64,
        runs: Range<u64>,
        lanes: Lanes,
    ) -> Box<dyn crate::batch::AnyBatch>;
}

/// The arms of a team, one per agent, of one concrete type.
#[derive(Clone, Debug)]
enum ArmSet {
    /// The paper's 2-link planar arm for every agent: its closed form, called directly.
    Planar2(Vec<Planar2<f64>>),
    /// Any other team (other kinds, mixed kinds, payloads): each agent's [`TeamArm`].
    Any,
}

/// An arm the plant may integrate in place of the nominal one, and that runs in lanes.
trait PlantArm<const M: usize>: Manipulator<f64, M> + Clone + Send + Sync + Debug + 'static {
    /// The arm over a lane type.
    type Lanes<L: Real>: Manipulator<L, M> + Clone + Send + Sync + Debug + 'static;
    /// The same arm, its parameters in every lane.
    fn to_lanes<L: Real>(&self) -> Self::Lanes<L>;
    /// The arm of agent i as the spec gives it.
    fn from_spec(spec: &ArmSpec) -> Option<Self>;
    /// The arm with each mass, centre-of-mass coordinate and inertia times its own 1 + δ.
    fn perturbed(&self, r: f64, rng: &mut rand_chacha::ChaCha20Rng) -> Self;
}

impl<const M: usize> PlantArm<M> for TeamArm<M> {
    type Lanes<L: Real> = TeamArm<M, L>;
    fn to_lanes<L: Real>(&self) -> TeamArm<M, L> {
        TeamArm::to_lanes(self)
    }
    fn from_spec(spec: &ArmSpec) -> Option<Self> {
        spec.build::<M>().ok()
    }
    fn perturbed(&self, r: f64, rng: &mut rand_chacha::ChaCha20Rng) -> Self {
        TeamArm::perturbed(self, r, rng)
    }
}

impl PlantArm<2> for Planar2<f64> {
    type Lanes<L: Real> = Planar2<L>;
    fn to_lanes<L: Real>(&self) -> Planar2<L> {
        Planar2::to_lanes(self)
    }
    fn from_spec(spec: &ArmSpec) -> Option<Self> {
        match spec {
            ArmSpec::Planar2(p) => Some(p.model()),
            _ => None,
        }
    }
    fn perturbed(&self, r: f64, rng: &mut rand_chacha::ChaCha20Rng) -> Self {
        match TeamArm::<2>::Planar2(*self).perturbed(r, rng) {
            TeamArm::Planar2(a) => a,
            _ => *self,
        }
    }
}

/// The lane vector types of an instruction set: a pack of 4 and one of 8 runs. (AVX-512's
/// packs of 4 run AVX2's kernels: 4 lanes fill one AVX2 register.) An instruction set
/// without packs has plain `f64` for both, and its runs go one at a time.
pub(crate) trait Widths: Simd {
    /// 4 lanes.
    type Four: Real;
    /// 8 lanes.
    type Eight: Real;
}
/// On x86-64 the portable baseline (SSE2) runs one run at a time: every x86-64 CPU with
/// packs worth having has AVX2, and lanes of two `f64` would cost every arm and joint
/// count two more compiled periods for no user.
#[cfg(target_arch = "x86_64")]
impl Widths for Portable {
    type Four = f64;
    type Eight = f64;
}
/// Elsewhere (aarch64's NEON, say) the portable lanes are the only packs there are.
#[cfg(not(target_arch = "x86_64"))]
impl Widths for Portable {
    type Four = F64x4<Portable>;
    type Eight = F64x8<Portable>;
}

/// The widest pack no wider than `lanes` that instruction set `S` runs.
fn widest<S: Widths>(lanes: Lanes) -> Lanes {
    if <S::Eight as Real>::LANES == 1 {
        Lanes::One
    } else {
        lanes
    }
}
impl Widths for Avx2 {
    type Four = F64x4<Avx2>;
    type Eight = F64x8<Avx2>;
}
impl Widths for Avx512 {
    type Four = F64x4<Avx2>;
    type Eight = F64x8<Avx512>;
}

/// A scenario's simulation template (set-up done, state zero, imperfections sized) for arm
/// type `A` and `M` joints, its packs in instruction set `S`; cloned per run.
#[derive(Clone, Debug)]
struct Typed<A: PlantArm<M>, const M: usize, S: Widths> {
    template: Simulation<f64, A, TeamLeader<M>, M>,
    /// Model mismatch r > 0 and the arms it perturbs (the true arms given, or the nominal).
    mismatch: Option<(f64, Vec<A>)>,
    /// The lane templates of an ideal plant and network (`None`: runs go one by one).
    packs: Option<Box<Packs<A, M, S>>>,
}

/// A batch of 1, one of 4 and one of 8 runs at t = 0 (the wider ones in instruction set
/// `S`): the templates the lane packs are cloned from.
#[derive(Clone, Debug)]
struct Packs<A: PlantArm<M>, const M: usize, S: Widths> {
    one: LaneBatch<A::Lanes<f64>, f64, M>,
    four: LaneBatch<A::Lanes<S::Four>, S::Four, M>,
    eight: LaneBatch<A::Lanes<S::Eight>, S::Eight, M>,
}

/// A batch of the scenario's leader over lane type `T`.
type LaneBatch<A, T, const M: usize> = Batch<T, A, TeamLeader<M>, M>;

/// The batch of `T::LANES` runs of a scenario with arms `arms`.
fn lane_batch<A: PlantArm<M>, T: Real, const M: usize>(
    scenario: &Scenario,
    arms: &[A],
    leader: &TeamLeader<M>,
) -> LaneBatch<A::Lanes<T>, T, M> {
    Batch::new(
        arms.iter().map(A::to_lanes::<T>).collect(),
        leader.clone(),
        scenario.topology(),
        scenario.formation_schedule::<M>(),
        scenario.control_law(),
        scenario.stepping(),
    )
}

impl<A: PlantArm<M>, const M: usize, S: Widths> Typed<A, M, S> {
    fn new(scenario: &Scenario, arms: Vec<A>) -> Self {
        // A master arm's path is integrated once here and shared by every run.
        let leader = scenario.leader_model::<M>();
        let mut template = Simulation::new(
            arms.clone(),
            leader.clone(),
            scenario.topology(),
            scenario.formation_schedule::<M>(),
            scenario.control_law(),
            scenario.stepping(),
        );
        let mut mismatch = None;
        let imperfect = scenario.imperfections.as_ref().filter(|i| !i.is_neutral());
        let packs = imperfect.is_none().then(|| {
            Box::new(Packs {
                one: lane_batch::<A, f64, M>(scenario, &arms, &leader),
                four: lane_batch::<A, S::Four, M>(scenario, &arms, &leader),
                eight: lane_batch::<A, S::Eight, M>(scenario, &arms, &leader),
            })
        });
        if let Some(spec) = imperfect {
            let n = scenario.agents();
            let given: Option<Vec<A>> = (0..n)
                .map(|i| spec.plant_arm(i).and_then(A::from_spec))
                .collect();
            let r = spec.mismatch();
            if r > 0.0 {
                mismatch = Some((r, given.clone().unwrap_or(arms)));
            }
            // Under mismatch the plant has its own arms (drawn per run in `started`).
            let plant = given.or_else(|| mismatch.as_ref().map(|(_, a)| a.clone()));
            let limit = spec.torque_limit.as_ref().map(|l| {
                (0..n)
                    .map(|i| match l.of(i) {
                        Some(limit) => mms_scenario::vector::<M>(limit),
                        None => mms_core::Vector::<f64, M>::repeat(f64::INFINITY),
                    })
                    .collect()
            });
            let noise = spec
                .noise
                .unwrap_or(mms_scenario::NoiseSpec { q: 0.0, qd: 0.0 });
            template.set_imperfections(Imperfections {
                plant,
                torque_limit: limit,
                disturbance: spec.disturbance.as_ref().map(|d| Disturbance {
                    amplitude: mms_scenario::vector::<M>(&d.amplitude),
                    frequency: d.frequency,
                    phase_step: d.phase_step,
                }),
                noise_q: noise.q,
                noise_qd: noise.qd,
                // The loader caps the delay; a hand-built scenario must not overflow the ring.
                delay: usize::try_from(spec.delay).map_or(100_000, |d| d.min(100_000)),
                packet_loss: spec.packet_loss,
            });
        }
        Typed {
            template,
            mismatch,
            packs,
        }
    }

    fn started(
        &self,
        initial: &InitialState,
        seed: u64,
        run: u64,
    ) -> Simulation<f64, A, TeamLeader<M>, M> {
        let mut sim = self.template.clone();
        sim.set_state(
            0,
            &vectors::<M>(&initial.q),
            &vectors::<M>(&initial.qd),
            &vectors::<M>(&initial.a),
        );
        sim.reseed(seed, run);
        if let Some((r, arms)) = &self.mismatch {
            let mut rng = initial_rng(seed, run, InitialStream::Mismatch);
            sim.set_plant(arms.iter().map(|a| a.perturbed(*r, &mut rng)).collect());
        }
        sim
    }
}

impl<A: PlantArm<M>, const M: usize, S: Widths> Typed<A, M, S> {
    /// The outcome of run `run` of an ideal pack from `initial`.
    fn outcome(
        &self,
        setup: &Setup,
        run: u64,
        initial: &InitialState,
        out: RunSettle,
    ) -> RunOutcome {
        RunOutcome::new(run, out, self.bound(setup, &initial.a), None)
    }
}

impl<A: PlantArm<M>, const M: usize, S: Widths> Runner for Typed<A, M, S> {
    fn start(&self, initial: &InitialState, seed: u64, run: u64) -> Box<dyn AnySimulation> {
        Box::new(self.started(initial, seed, run))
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
        let mut sim = self.started(&initial, seed, run);
        let out = drive(&mut sim, setup, |_, _| {}, cancel)?;
        Some(RunOutcome::new(run, out, bound, sim.clip_fraction()))
    }

    fn run_pack(
        &self,
        scenario: &Scenario,
        setup: &Setup,
        seed: u64,
        runs: Range<u64>,
        lanes: Lanes,
        cancel: &AtomicBool,
    ) -> Option<Vec<RunOutcome>> {
        // A pack no wider than its runs: lanes past the last run would be work thrown away.
        let lanes = match (runs.end - runs.start, widest::<S>(lanes)) {
            (0..=1, _) => Lanes::One,
            (2..=4, Lanes::Eight) => Lanes::Four,
            _ => lanes,
        };
        let threads = rayon::current_num_threads();
        let split = setup.agents >= SPLIT_AGENTS && (runs.end - runs.start) < threads as u64;
        let packs = match (&self.packs, lanes) {
            (Some(packs), _) if split => {
                // A large team and fewer runs than threads: each run on all of them.
                return runs
                    .map(|run| {
                        let initial = scenario.initial_state(seed, run);
                        let out = run_pack(
                            &packs.one,
                            setup,
                            core::slice::from_ref(&initial),
                            cancel,
                            split_step,
                        )?;
                        Some(self.outcome(setup, run, &initial, out.into_iter().next()?))
                    })
                    .collect();
            }
            (Some(packs), Lanes::Four | Lanes::Eight) => packs,
            _ => {
                return runs
                    .map(|run| self.run_one(scenario, setup, seed, run, cancel))
                    .collect();
            }
        };
        let initial: Vec<InitialState> = runs
            .clone()
            .map(|run| scenario.initial_state(seed, run))
            .collect();
        let settled = if lanes == Lanes::Four {
            in_packs(&packs.four, setup, &initial, cancel, LaneBatch::step)?
        } else {
            in_packs(&packs.eight, setup, &initial, cancel, LaneBatch::step)?
        };
        Some(
            runs.zip(initial.iter().zip(settled))
                .map(|(run, (init, out))| self.outcome(setup, run, init, out))
                .collect(),
        )
    }

    fn in_lanes(&self) -> bool {
        self.packs.is_some() && widest::<S>(Lanes::Eight) != Lanes::One
    }

    // Batches: R runs stepped together (`mms.Batch`).
    fn start_batch(
        &self,
        scenario: &Scenario,
        seed: u64,
        runs: Range<u64>,
        lanes: Lanes,
    ) -> Box<dyn crate::batch::AnyBatch> {
        use crate::batch::{Batched, OneRun, Unit, lane_units};
        let initial: Vec<InitialState> = runs
            .clone()
            .map(|run| scenario.initial_state(seed, run))
            .collect();
        // A master arm is one per pack in lanes: a batch whose masters may each be pushed
        // (`AnyBatch::hold_leader_torques`) steps its runs one by one.
        let packs = self
            .packs
            .as_ref()
            .filter(|_| !matches!(scenario.leader, mms_scenario::LeaderSpec::Arm { .. }));
        let units: Vec<Box<dyn Unit>> = match packs {
            Some(p) => lane_units(
                (&p.one, LaneBatch::step),
                (&p.four, LaneBatch::step),
                (&p.eight, LaneBatch::step),
                widest::<S>(lanes),
                &initial,
            ),
            None => runs
                .clone()
                .zip(&initial)
                .map(|(run, init)| Box::new(OneRun::new(self.start(init, seed, run))) as _)
                .collect(),
        };
        Box::new(Batched::new(runs, scenario.agents(), M, units))
    }
}

/// The runs of `initial` in packs of `T::LANES`, each period stepped by `step`.
fn in_packs<T: Real, A: Manipulator<T, M> + Clone, const M: usize>(
    template: &LaneBatch<A, T, M>,
    setup: &Setup,
    initial: &[InitialState],
    cancel: &AtomicBool,
    step: impl Fn(&mut LaneBatch<A, T, M>) -> (Errors<T>, T::Mask) + Copy,
) -> Option<Vec<RunSettle>> {
    let mut out = Vec::with_capacity(initial.len());
    for pack in initial.chunks(T::LANES) {
        out.extend(run_pack(template, setup, pack, cancel, step)?);
    }
    Some(out)
}

/// Every agent's arm, of one concrete type where the team allows.
fn arm_set(scenario: &Scenario) -> ArmSet {
    let n = scenario.agents();
    // True arms of another kind than the nominal need the common type.
    if scenario
        .imperfections
        .as_ref()
        .is_some_and(|i| i.plant_arm(0).is_some())
    {
        return ArmSet::Any;
    }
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

/// The runner of a validated scenario, its packs in instruction set `isa` (which this CPU
/// must have; the portable build where it does not).
pub(crate) fn runner(scenario: &Scenario, isa: Isa) -> Box<dyn Runner> {
    match isa {
        Isa::Avx512 => runner_in::<Avx512>(scenario),
        Isa::Avx2 => runner_in::<Avx2>(scenario),
        Isa::Portable => runner_in::<Portable>(scenario),
    }
}

/// [`runner`] with its packs in instruction set `S`.
fn runner_in<S: Widths>(scenario: &Scenario) -> Box<dyn Runner> {
    match arm_set(scenario) {
        ArmSet::Planar2(arms) => Box::new(Typed::<Planar2<f64>, 2, S>::new(scenario, arms)),
        ArmSet::Any => with_joints!(
            scenario.joints(),
            M => Box::new(Typed::<TeamArm<M>, M, S>::new(scenario, team_arms::<M>(scenario))),
            otherwise => unreachable!("validation keeps m in 1..=MAX_JOINTS")
        ),
    }
}
