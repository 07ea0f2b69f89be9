//! Derived facts a scenario implies, for the CLI and Python to show: sizes, α2, the graph
//! intervals with their unreachable agents and eig(L + diag P), sup‖ȧ0‖ against β, the
//! dwell intervals, and the estimator's settling bound T_f of docs/model.md#estimator-bound.

use crate::arm::ArmSpec;
use crate::initial::vectors;
use crate::spec::{InitialValueSpec, LeaderSpec, Scenario};
use crate::warnings::Warning;
use mms_core::{
    DENSE_MAX_AGENTS, Leader, MinMethod, Topology, Vector, estimator_lyapunov,
    pinned_laplacian_eigenvalues, pinned_laplacian_extremes, pinned_laplacian_matrix,
    unreachable_agents, with_joints,
};
use nalgebra::DMatrix;
use serde::Serialize;

/// A formation's dwell interval [start, end) within the run (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DwellInterval {
    /// t_s.
    pub start: f64,
    /// t_{s+1}, or the run's duration for the last.
    pub end: f64,
}

/// One graph of the schedule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphFacts {
    /// When it comes into force (s).
    pub start: f64,
    /// When it ends (s), `None` for the last.
    pub end: Option<f64>,
    /// Number of undirected edges i–j (zero weights included).
    pub edges: usize,
    /// The fewest neighbours an agent has.
    pub degree_min: usize,
    /// The most neighbours an agent has.
    pub degree_max: usize,
    /// Number of pinned agents (p_i > 0).
    pub pinned: usize,
    /// Agents with no path from the leader (A1 holds when empty), ascending.
    pub unreachable: Vec<usize>,
    /// eig(L + diag P), ascending (empty beyond `mms_core::DENSE_MAX_AGENTS` agents, where
    /// only the extremes are computed).
    pub eigenvalues: Vec<f64>,
    /// λmin(L + diag P) (> 0 exactly under A1).
    pub lambda_min: f64,
    /// λmax(L + diag P), or its Gershgorin upper bound beyond
    /// `mms_core::DENSE_MAX_AGENTS` agents.
    pub lambda_max: f64,
    /// `lambda_max` is the Gershgorin upper bound, not the eigenvalue (beyond
    /// `mms_core::DENSE_MAX_AGENTS` agents).
    pub lambda_max_is_bound: bool,
    /// `lambda_min` is a converged eigenvalue (dense, or shift-invert Lanczos), not an
    /// approximation from above.
    pub lambda_min_is_exact: bool,
    /// A proven lower bound of λmin: `lambda_min` itself when dense or where A1 fails; for
    /// shift-invert Lanczos a shift σ at which the Cholesky factorisation of
    /// L + diag P − σI succeeded, so λmin ∈ (σ, `lambda_min`]; 0 for plain Lanczos.
    pub lambda_min_lower: f64,
    /// How `lambda_min` was obtained: `"dense"`, `"unreachable"`,
    /// `"shift-invert Lanczos"` or `"plain Lanczos"` (`mms_core::MinMethod`).
    pub lambda_min_method: &'static str,
    /// Sparse solves (or products, for plain Lanczos) and Cholesky factorisations spent on
    /// λmin (0 and 0 when dense).
    pub lambda_min_solves: usize,
    /// See `lambda_min_solves`.
    pub lambda_min_factorizations: usize,
}

/// What the estimator bound T_f needs of a scenario, computed once: the extremes of
/// L + diag P in graph 0, whether A1 holds there, sup‖ȧ0‖, β and a0(0).
#[derive(Clone, Debug, PartialEq)]
pub struct BoundSetup {
    /// λmin(L + diag P) of graph 0.
    pub lambda_min: f64,
    /// λmax(L + diag P) of graph 0 (or an upper bound, for large teams).
    pub lambda_max: f64,
    /// Every agent has a path from the leader in graph 0.
    pub reachable: bool,
    /// sup‖ȧ0‖ over the horizon.
    pub jerk_sup: f64,
    /// β.
    pub beta: f64,
    /// a0(0), m entries.
    pub a0: Vec<f64>,
}

impl BoundSetup {
    /// T_f at t0 = 0 for V0, `None` where A1 or A2 fails.
    pub fn bound(&self, v0: f64) -> Option<f64> {
        if !self.reachable {
            return None;
        }
        mms_core::estimator_bound(
            0.0,
            self.lambda_min,
            self.lambda_max,
            v0,
            self.beta,
            self.jerk_sup,
        )
    }

    /// T_f for initial estimates `a` (n vectors) in graph 0 of `topology`.
    pub fn bound_for<const M: usize>(
        &self,
        topology: &Topology<'_, f64>,
        a: &[Vector<f64, M>],
    ) -> Option<f64> {
        if a.len() != topology.agents() {
            return None;
        }
        let a0 = crate::build::vector::<M>(&self.a0);
        self.bound(estimator_lyapunov(topology, a, &a0))
    }
}

/// Everything the loader derives from a scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Facts {
    /// The scenario's name.
    pub name: String,
    /// Number of agents n.
    pub n: usize,
    /// Joints per agent m.
    pub m: usize,
    /// α1.
    pub alpha1: f64,
    /// α2 (given, or 2α1/(α1 + 1)).
    pub alpha2: f64,
    /// β.
    pub beta: f64,
    /// sup‖ȧ0‖ over [0, duration] (an upper bound for polynomial leaders; for a master arm
    /// the estimate of [`Scenario::jerk_sup`], NaN (`null`) where there is none).
    pub jerk_sup: f64,
    /// The leader is a master arm (`None`: an analytic curve).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub master: Option<MasterFacts>,
    /// Sampling period h (s).
    pub dt: f64,
    /// Horizon (s).
    pub duration: f64,
    /// round(duration / dt).
    pub periods: u64,
    /// Per graph interval.
    pub graph_intervals: Vec<GraphFacts>,
    /// The formations' dwell intervals within [0, duration].
    pub dwell_intervals: Vec<DwellInterval>,
    /// T_f of docs/model.md#estimator-bound for the worst initial estimates the scenario can draw (`None` where
    /// A1 or A2 fails in graph 0).
    pub worst_estimator_bound: Option<f64>,
    /// Whether `worst_estimator_bound` is exact (explicit `initial.a`, or the maximum of V0
    /// over all vertices of the box) or an upper bound (½ λmax Σ of the farthest corner).
    pub worst_estimator_bound_exact: bool,
    /// The team's URDF arms, one entry per distinct arm: which agents carry it and its
    /// joints with their limits (planar arms have none and are not listed).
    pub urdf_arms: Vec<UrdfArmFacts>,
    /// The assumption warnings, as text.
    pub warnings: Vec<String>,
}

/// A master arm as the leader.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MasterFacts {
    /// Its arm's type (`planar2`, `planar`, `urdf`).
    pub arm: String,
    /// Its drive's type (`track`, `torque`).
    pub drive: String,
    /// `continuous` or `sampled`.
    pub servo: String,
    /// For `track`: how far it starts from its reference, max(‖q0(0) − q_r(0)‖,
    /// ‖q̇0(0) − q̇_r(0)‖) (0: on it).
    pub reference_offset: Option<f64>,
}

/// One URDF arm of the team.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UrdfArmFacts {
    /// The agents carrying it, ascending.
    pub agents: Vec<usize>,
    /// The file (absolute).
    pub path: String,
    /// The robot's name in the file.
    pub robot: String,
    /// Its moving joints from the base out.
    pub joints: Vec<JointFacts>,
    /// The file's other moving joints, held still, in file order.
    pub locked: Vec<LockedFacts>,
}

/// A joint of a URDF file that is not the arm's, and where it is held.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LockedFacts {
    /// The URDF joint name.
    pub name: String,
    /// Its position (rad, or m for a prismatic joint).
    pub value: f64,
}

/// A joint's name and limits (`null` in JSON, ±∞ in Rust, where the file gives none).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointFacts {
    /// The URDF joint name.
    pub name: String,
    /// `"revolute"` (positions in rad, torques in N·m) or `"prismatic"` (m, N).
    pub kind: &'static str,
    /// Lowest position (rad, or m).
    pub lower: f64,
    /// Highest position (rad, or m).
    pub upper: f64,
    /// Largest |q̇| (rad/s, or m/s).
    pub velocity: f64,
    /// Largest |τ| (N·m, or N).
    pub effort: f64,
}

/// Exact vertex enumeration of the box when n is at most this (2^n vertices per joint).
const EXACT_MAX_AGENTS: usize = 20;

impl Scenario {
    /// The formations' switching intervals clipped to [0, duration], those starting before
    /// the end of the run only.
    pub fn dwell_intervals(&self) -> Vec<DwellInterval> {
        let duration = self.simulation.duration;
        let mut out = Vec::new();
        let mut start = 0.0;
        for f in &self.formations {
            if start >= duration {
                break;
            }
            let end = f.until.unwrap_or(duration).min(duration);
            out.push(DwellInterval { start, end });
            start = end;
        }
        out
    }

    /// sup‖ȧ0‖ over [0, duration]: the analytic leader's jerk bound. A master arm's jerk is
    /// known only after the run; this is the estimate before it, its reference's bound
    /// (`track`), or NaN for an open-loop torque.
    pub fn jerk_sup(&self) -> f64 {
        let d = self.simulation.duration;
        with_joints!(
            self.joints(),
            M => self.leader_curve::<M>().map_or(f64::NAN, |c| c.jerk_bound(d)),
            otherwise => f64::NAN
        )
    }

    /// a0(0), m entries (a master's: its forward dynamics at its initial state).
    fn leader_acceleration_at_zero(&self) -> Vec<f64> {
        with_joints!(
            self.joints(),
            M => self.leader_model::<M>().state(0.0).acceleration.iter().copied().collect(),
            otherwise => vec![0.0; self.joints()]
        )
    }

    /// What the facts say of a master arm (`None` for an analytic leader).
    pub fn master_facts(&self) -> Option<MasterFacts> {
        let LeaderSpec::Arm {
            arm,
            initial,
            drive,
        } = &self.leader
        else {
            return None;
        };
        let reference_offset = with_joints!(self.joints(), M => self.leader_curve::<M>().map(|c| {
            let r = c.state(0.0);
            let dq = (crate::build::vector::<M>(&initial.q) - r.position).norm();
            let dv = (crate::build::vector::<M>(&initial.qd) - r.velocity).norm();
            dq.max(dv)
        }), otherwise => None);
        Some(MasterFacts {
            arm: crate::names::type_of(&**arm),
            drive: crate::names::type_of(drive),
            servo: crate::names::name_of(&drive.servo()),
            reference_offset,
        })
    }

    /// What T_f needs, computed once (λ's of graph 0 by `mms_core::pinned_laplacian_extremes`).
    pub fn bound_setup(&self) -> BoundSetup {
        let buf = self.topology();
        let topology = buf.view().piece(0);
        let reachable = unreachable_agents(&topology).is_empty();
        let extremes = pinned_laplacian_extremes(&topology);
        BoundSetup {
            lambda_min: extremes.min,
            lambda_max: extremes.max,
            reachable,
            jerk_sup: self.jerk_sup(),
            beta: self.controller.beta,
            a0: self.leader_acceleration_at_zero(),
        }
    }

    /// Per graph interval: its times, unreachable agents and eig(L + diag P).
    pub fn graph_facts(&self) -> Vec<GraphFacts> {
        let buf = self.topology();
        let view = buf.view();
        let mut start = 0.0;
        let mut out = Vec::with_capacity(self.graph.len());
        for (s, piece) in self.graph.iter().enumerate() {
            let topology = view.piece(s);
            let extremes = pinned_laplacian_extremes(&topology);
            let eigenvalues = if topology.agents() <= DENSE_MAX_AGENTS {
                pinned_laplacian_eigenvalues(&topology)
            } else {
                Vec::new()
            };
            let neighbours = (0..topology.agents()).map(|i| topology.neighbors(i).count());
            let (degree_min, degree_max) = neighbours
                .fold(None, |range: Option<(usize, usize)>, d| {
                    Some(range.map_or((d, d), |(lo, hi)| (lo.min(d), hi.max(d))))
                })
                .unwrap_or((0, 0));
            out.push(GraphFacts {
                start,
                end: piece.until,
                edges: piece.edges.len(),
                degree_min,
                degree_max,
                pinned: piece.pinning.iter().filter(|p| **p > 0.0).count(),
                unreachable: unreachable_agents(&topology),
                lambda_min: extremes.min,
                lambda_max: extremes.max,
                lambda_max_is_bound: extremes.max_is_bound,
                lambda_min_is_exact: extremes.min_is_exact,
                lambda_min_lower: extremes.min_lower,
                lambda_min_method: match extremes.method {
                    MinMethod::Dense => "dense",
                    MinMethod::Unreachable => "unreachable",
                    MinMethod::ShiftInvertLanczos => "shift-invert Lanczos",
                    MinMethod::PlainLanczos => "plain Lanczos",
                },
                lambda_min_solves: extremes.solves,
                lambda_min_factorizations: extremes.factorizations,
                eigenvalues,
            });
            start = piece.until.unwrap_or(start);
        }
        out
    }

    /// T_f at t0 = 0 for initial estimates `a` (a row-major n × m array), `None` where A1 or
    /// A2 fails or `a` has the wrong length. Builds [`Scenario::bound_setup`] on every call:
    /// a sweep uses the experiment layer's, built once.
    pub fn estimator_bound(&self, a: &[f64]) -> Option<f64> {
        if a.len() != self.agents() * self.joints() {
            return None;
        }
        self.bound_for_flat(&self.bound_setup(), a)
    }

    /// T_f for `a` (row-major n × m) with `setup`, in graph 0.
    fn bound_for_flat(&self, setup: &BoundSetup, a: &[f64]) -> Option<f64> {
        let buf = self.topology();
        let topology = buf.view().piece(0);
        with_joints!(
            self.joints(),
            M => setup.bound_for(&topology, &vectors::<M>(a)),
            otherwise => None
        )
    }

    /// T_f for the worst initial estimates the scenario can draw, and whether it is exact.
    /// V0 is a convex quadratic of the estimates, so its maximum over the box (each joint's
    /// [low, high] for every agent) is at a vertex; M = (L + diag P) ⊗ I_m separates the joints, so
    /// each joint's 2^n vertices are enumerated when n ≤ 20; beyond, V0 is bounded by
    /// ½ λmax Σ_i ‖ā_i‖² at the farthest corner.
    pub fn worst_estimator_bound(&self) -> (Option<f64>, bool) {
        self.worst_estimator_bound_in(&self.bound_setup())
    }

    /// [`Scenario::worst_estimator_bound`] with graph 0's extremes already computed.
    fn worst_estimator_bound_in(&self, setup: &BoundSetup) -> (Option<f64>, bool) {
        if let InitialValueSpec::Explicit(_) = &self.initial.a {
            let a = self.initial_state(self.sweep.seed, 0).a;
            return (self.bound_for_flat(setup, &a), true);
        }
        // Joint k's estimates are drawn on their own range (the same for every joint, or one
        // per joint).
        let ranges = self.initial.a.ranges();
        let per_joint = setup.a0.iter().zip(ranges.iter().cycle());
        let n = self.agents();
        if n <= EXACT_MAX_AGENTS {
            let buf = self.topology();
            let matrix = pinned_laplacian_matrix(&buf.view().piece(0));
            let v0: f64 = per_joint
                .map(|(a0k, (low, high))| {
                    0.5 * max_vertex_quadratic(&matrix, low - a0k, high - a0k)
                })
                .sum();
            (setup.bound(v0), true)
        } else {
            let corner: f64 = per_joint
                .map(|(a0k, (low, high))| (low - a0k).abs().max((high - a0k).abs()).powi(2))
                .sum();
            (
                setup.bound(0.5 * setup.lambda_max * corner * n as f64),
                false,
            )
        }
    }

    /// Everything derived, for display.
    pub fn facts(&self) -> Facts {
        let graph_intervals = self.graph_facts();
        // Graph 0's extremes once: beyond 400 agents they are the set-up's costly part.
        let setup = match graph_intervals.first() {
            Some(g) => BoundSetup {
                lambda_min: g.lambda_min,
                lambda_max: g.lambda_max,
                reachable: g.unreachable.is_empty(),
                jerk_sup: self.jerk_sup(),
                beta: self.controller.beta,
                a0: self.leader_acceleration_at_zero(),
            },
            None => self.bound_setup(),
        };
        let (worst_estimator_bound, worst_estimator_bound_exact) =
            self.worst_estimator_bound_in(&setup);
        Facts {
            name: self.name.clone(),
            n: self.agents(),
            m: self.joints(),
            alpha1: self.controller.alpha1,
            alpha2: self.alpha2(),
            beta: self.controller.beta,
            jerk_sup: self.jerk_sup(),
            master: self.master_facts(),
            dt: self.simulation.dt,
            duration: self.simulation.duration,
            periods: self.periods(),
            graph_intervals,
            dwell_intervals: self.dwell_intervals(),
            worst_estimator_bound,
            worst_estimator_bound_exact,
            urdf_arms: self.urdf_arms(),
            warnings: self.warnings().iter().map(Warning::to_string).collect(),
        }
    }

    /// The distinct URDF arms of the team and who carries them, in order of first agent.
    fn urdf_arms(&self) -> Vec<UrdfArmFacts> {
        let mut groups: Vec<(&ArmSpec, Vec<usize>)> = Vec::new();
        for i in 0..self.agents() {
            let arm = self.agents.arm(i);
            if !matches!(arm, ArmSpec::Urdf { .. }) {
                continue;
            }
            match groups.iter_mut().find(|(a, _)| *a == arm) {
                Some((_, agents)) => agents.push(i),
                None => groups.push((arm, vec![i])),
            }
        }
        groups
            .into_iter()
            .filter_map(|(arm, agents)| {
                let ArmSpec::Urdf { path, chain, .. } = arm else {
                    return None;
                };
                let joints = arm
                    .joint_table()
                    .into_iter()
                    .zip(&chain.0.joints)
                    .map(|((name, l), joint)| JointFacts {
                        name,
                        kind: joint.kind.name(),
                        lower: l.lower,
                        upper: l.upper,
                        velocity: l.velocity,
                        effort: l.effort,
                    })
                    .collect();
                Some(UrdfArmFacts {
                    agents,
                    path: path.display().to_string(),
                    robot: chain.0.name.clone(),
                    joints,
                    locked: chain
                        .0
                        .locked
                        .iter()
                        .map(|j| LockedFacts {
                            name: j.name.clone(),
                            value: j.value,
                        })
                        .collect(),
                })
            })
            .collect()
    }
}

/// max xᵀ A x over x ∈ {lo, hi}^n, by a Gray-code walk over the vertices that keeps A x
/// up to date (O(n) per vertex).
fn max_vertex_quadratic(a: &DMatrix<f64>, lo: f64, hi: f64) -> f64 {
    let n = a.nrows();
    let mut x = vec![lo; n];
    let mut ax: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| a[(i, j)] * lo).sum())
        .collect();
    let mut value: f64 = (0..n).map(|i| x[i] * ax[i]).sum();
    let mut best = value;
    for step in 1u64..(1u64 << n) {
        let i = step.trailing_zeros() as usize;
        let gray = step ^ (step >> 1);
        let now = if (gray >> i) & 1 == 1 { hi } else { lo };
        let delta = now - x[i];
        // (x + δ e_i)ᵀ A (x + δ e_i) = xᵀAx + 2δ (Ax)_i + δ² A_ii.
        value += 2.0 * delta * ax[i] + delta * delta * a[(i, i)];
        x[i] = now;
        for (k, y) in ax.iter_mut().enumerate() {
            *y += a[(k, i)] * delta;
        }
        best = best.max(value);
    }
    best
}
