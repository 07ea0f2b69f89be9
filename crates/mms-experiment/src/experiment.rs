//! [`Experiment`]: a scenario built once — the concrete simulation behind [`Runner`], the
//! cached [`Setup`] — and everything the front ends do with it: one run from an initial
//! state with its trajectory, or a sweep.

use crate::dispatch::{Runner, runner};
use crate::record::{Recorder, Trajectory};
use crate::run::{RunOutcome, RunSettle, drive};
use crate::setup::Setup;
use crate::simulation::AnySimulation;
use crate::ultimate::UltimateBound;
use core::sync::atomic::AtomicBool;
use mms_core::{ControlLaw, Diverged, Isa, Stepping};
use mms_scenario::{InitialState, Scenario, ScenarioError};

/// A scenario, built once: the set-up every run shares and the dispatch to its arm type.
#[derive(Debug)]
pub struct Experiment {
    scenario: Scenario,
    setup: Setup,
    runner: Box<dyn Runner>,
    /// The instruction set its lane packs run in.
    isa: Isa,
}

/// A single run to the end of the horizon with its recorded trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedRun {
    /// Settle times per dwell interval (order of `mms_core::Metric::ALL`).
    pub settle: Vec<[Option<f64>; 5]>,
    /// Ultimate bounds per dwell interval (order of `mms_core::Metric::ALL`), `None` where
    /// the run diverged.
    pub ultimate: Vec<[Option<UltimateBound>; 5]>,
    /// Where the run diverged, if it did.
    pub diverged: Option<Diverged<f64>>,
    /// Per dwell interval, the fraction of the recorded instants (every period) with any
    /// joint outside its position limits; `None` without position limits, or where the run
    /// diverged.
    pub outside_limits: Vec<Option<f64>>,
    /// Per dwell interval, each agent's peak |τ| and RMS ‖τ‖ over the interval's periods;
    /// `None` where the run diverged.
    pub effort: Vec<Option<crate::Effort>>,
    /// The trajectory (the last row is the last finite instant).
    pub trajectory: Trajectory,
    /// The state at the end (t, q, q̇, a; non-finite after a divergence).
    pub final_state: FinalState,
}

/// The state a run ended in.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FinalState {
    /// t.
    pub t: f64,
    /// q_i (n rows of m).
    pub q: Vec<Vec<f64>>,
    /// q̇_i.
    pub qd: Vec<Vec<f64>>,
    /// a_i.
    pub a: Vec<Vec<f64>>,
}

impl Experiment {
    /// Builds the experiment of a scenario: the set-up and the simulation template, once.
    /// Its lane packs run in the instruction set of this process ([`Isa::chosen`]: the best
    /// this CPU has, or the one `MMS_ISA` names). A scenario built or edited in code is
    /// checked first ([`Scenario::check`]): the loader's error where it could not be loaded.
    pub fn new(scenario: Scenario) -> Result<Experiment, ScenarioError> {
        Experiment::new_in(scenario, Isa::chosen())
    }

    /// [`Experiment::new`] with its lane packs in instruction set `isa` (the portable build
    /// where this CPU lacks it). Every instruction set gives the same bits.
    pub fn new_in(scenario: Scenario, isa: Isa) -> Result<Experiment, ScenarioError> {
        scenario.check()?;
        Ok(Experiment::of_checked(scenario, isa))
    }

    /// The experiment of a scenario the loader made (or [`Scenario::check`] passed).
    pub(crate) fn of_checked(scenario: Scenario, isa: Isa) -> Experiment {
        let isa = if isa.is_supported() {
            isa
        } else {
            Isa::Portable
        };
        let setup = Setup::new(&scenario);
        let runner = runner(&scenario, isa);
        Experiment {
            scenario,
            setup,
            runner,
            isa,
        }
    }

    /// What runs of a sweep asked for `lanes` lanes run in: that width and the instruction
    /// set of the packs where the scenario goes in lanes, else one run at a time in the
    /// portable build (an imperfect scenario's runs, or one lane).
    pub fn runs_in(&self, lanes: crate::Lanes) -> (crate::Lanes, Isa) {
        if self.runner.in_lanes() && lanes != crate::Lanes::One {
            (lanes, self.isa)
        } else {
            (crate::Lanes::One, Isa::Portable)
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The cached set-up.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// The law's gains and discretisation.
    pub fn control_law(&self) -> ControlLaw<f64> {
        self.scenario.control_law()
    }

    /// The time stepping.
    pub fn stepping(&self) -> Stepping<f64> {
        self.scenario.stepping()
    }

    /// A simulation at t = 0 from `initial` (which must have the scenario's n and m), its
    /// random imperfections (noise, losses, mismatch) those of run `run` of seed `seed`.
    pub fn start(&self, initial: &InitialState, seed: u64, run: u64) -> Box<dyn AnySimulation> {
        self.runner.start(initial, seed, run)
    }

    /// A simulation at t = 0 from the initial state of run `run` of seed `seed`.
    pub fn start_run(&self, seed: u64, run: u64) -> Box<dyn AnySimulation> {
        self.start(&self.scenario.initial_state(seed, run), seed, run)
    }

    /// Runs `runs` of seed `seed` at t = 0, stepped together in packs of this machine's
    /// default width ([`Lanes::default_for_this_machine`](crate::Lanes::default_for_this_machine));
    /// run r of it is bit for bit [`Experiment::start_run`]`(seed, r)`.
    pub fn start_batch(&self, seed: u64, runs: core::ops::Range<u64>) -> Box<dyn crate::AnyBatch> {
        self.start_batch_in(seed, runs, crate::Lanes::default_for_this_machine())
    }

    /// [`Experiment::start_batch`] in packs no wider than `lanes` (the same results for
    /// every width; `Lanes::One` steps each run alone). Imperfect scenarios step each run
    /// alone whatever the width.
    pub fn start_batch_in(
        &self,
        seed: u64,
        runs: core::ops::Range<u64>,
        lanes: crate::Lanes,
    ) -> Box<dyn crate::AnyBatch> {
        self.runner.start_batch(&self.scenario, seed, runs, lanes)
    }

    /// T_f for initial estimates `a` (n × m), `None` where A1 or A2 fails.
    pub fn estimator_bound(&self, a: &[f64]) -> Option<f64> {
        self.runner.bound(&self.setup, a)
    }

    /// Run `run` of a sweep with seed `seed`: settle times, ultimate bounds and T_f, no
    /// trajectory.
    pub fn run_one(&self, seed: u64, run: u64) -> RunOutcome {
        let never = AtomicBool::new(false);
        let out = self.run_one_cancellable(seed, run, &never);
        out.expect("a run that is never cancelled finishes")
    }

    /// [`Experiment::run_one`] that gives up (`None`) once `cancel` is set.
    pub fn run_one_cancellable(
        &self,
        seed: u64,
        run: u64,
        cancel: &AtomicBool,
    ) -> Option<RunOutcome> {
        self.runner
            .run_one(&self.scenario, &self.setup, seed, run, cancel)
    }

    /// Runs `runs` of a sweep with seed `seed` (settle times, ultimate bounds, T_f), `lanes`
    /// at a time in SIMD lanes where the scenario allows; the outcomes are in run order and
    /// the same for every width. `None` once `cancel` is set.
    pub fn run_pack(
        &self,
        seed: u64,
        runs: core::ops::Range<u64>,
        lanes: crate::Lanes,
        cancel: &AtomicBool,
    ) -> Option<Vec<RunOutcome>> {
        self.runner
            .run_pack(&self.scenario, &self.setup, seed, runs, lanes, cancel)
    }

    /// One run from `initial` (random imperfections of run `run` of seed `seed`) to the end
    /// of the horizon, recorded every `every` periods (and at the last instant).
    pub fn simulate(&self, initial: &InitialState, seed: u64, run: u64, every: u64) -> RecordedRun {
        let mut sim = self.start(initial, seed, run);
        let samples = usize::try_from(self.setup.periods / every.max(1) + 2).unwrap_or(0);
        let mut rec = Recorder::start(sim.as_ref(), every, samples.min(1 << 20));
        let never = AtomicBool::new(false);
        let RunSettle {
            settle,
            ultimate,
            diverged,
            outside_limits,
            effort,
        } = drive(sim.as_mut(), &self.setup, |s, e| rec.observe(s, e), &never)
            .expect("a run that is never cancelled finishes");
        let trajectory = rec.finish(sim.as_mut(), diverged.is_some());
        let rows = |v: Vec<f64>| -> Vec<Vec<f64>> {
            v.chunks(sim.joints().max(1)).map(<[f64]>::to_vec).collect()
        };
        let final_state = FinalState {
            t: sim.time(),
            q: rows(sim.to_vec(crate::Var::Q)),
            qd: rows(sim.to_vec(crate::Var::Qd)),
            a: rows(sim.to_vec(crate::Var::A)),
        };
        RecordedRun {
            settle,
            ultimate,
            diverged,
            outside_limits,
            effort,
            trajectory,
            final_state,
        }
    }
}
