//! Derived facts a scenario implies, for the CLI and Python to show: sizes, α2, the graph
//! intervals with their unreachable agents and eig(L + diag P), sup‖ȧ0‖ against β, the
//! dwell intervals, and the estimator's settling bound T_f of SPEC §5.

use crate::spec::{InitialValueSpec, Scenario};
use crate::warnings::Warning;
use mms_core::{
    Leader, Topology, estimator_lyapunov, laplacian_extremes, pinned_laplacian_eigenvalues,
    unreachable_from_leader,
};
use nalgebra::{DMatrix, Vector2};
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
    /// Agents with no path from the leader (A1 holds when empty), ascending.
    pub unreachable: Vec<usize>,
    /// eig(L + diag P), ascending.
    pub eigenvalues: Vec<f64>,
    /// λmin(L + diag P) (> 0 exactly under A1).
    pub lambda_min: f64,
    /// λmax(L + diag P).
    pub lambda_max: f64,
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
    /// sup‖ȧ0‖ over [0, duration] (an upper bound for polynomial leaders).
    pub jerk_sup: f64,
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
    /// T_f of SPEC §5 for the worst initial estimates the scenario can draw (`None` where
    /// A1 or A2 fails in graph 0).
    pub worst_estimator_bound: Option<f64>,
    /// Whether `worst_estimator_bound` is exact (explicit `initial.a`, or the maximum of V0
    /// over all vertices of the box) or an upper bound (½ λmax Σ of the farthest corner).
    pub worst_estimator_bound_exact: bool,
    /// The assumption warnings, as text.
    pub warnings: Vec<String>,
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

    /// sup‖ȧ0‖ over [0, duration] (the leader's jerk bound).
    pub fn jerk_sup(&self) -> f64 {
        self.leader_model().jerk_bound(self.simulation.duration)
    }

    /// Per graph interval: its times, unreachable agents and eig(L + diag P).
    pub fn graph_facts(&self) -> Vec<GraphFacts> {
        let buf = self.topology();
        let view = buf.view();
        let mut start = 0.0;
        let mut out = Vec::with_capacity(self.graph.len());
        for (s, piece) in self.graph.iter().enumerate() {
            let topology = view.piece(s);
            let eigenvalues = pinned_laplacian_eigenvalues(&topology);
            out.push(GraphFacts {
                start,
                end: piece.until,
                unreachable: unreachable(&topology),
                lambda_min: eigenvalues.first().copied().unwrap_or(0.0),
                lambda_max: eigenvalues.last().copied().unwrap_or(0.0),
                eigenvalues,
            });
            start = piece.until.unwrap_or(start);
        }
        out
    }

    /// T_f of SPEC §5 at t0 = 0 for initial estimates `a` (n entries): graph 0, the
    /// extremes of its L + diag P, V0 = ½ āᵀ M ā with ā = a − a0(0), the jerk bound over
    /// [0, duration], β. `None` where A1 or A2 fails (or `a` has the wrong length).
    pub fn estimator_bound(&self, a: &[Vector2<f64>]) -> Option<f64> {
        if a.len() != self.agents() {
            return None;
        }
        let buf = self.topology();
        let topology = buf.view().piece(0);
        let a0 = self.leader_model().state(0.0).acceleration;
        self.bound_for(&topology, estimator_lyapunov(&topology, a, &a0))
    }

    /// T_f for V0 in graph 0, `None` where A1 or A2 fails.
    fn bound_for(&self, topology: &Topology<'_, f64>, v0: f64) -> Option<f64> {
        if !unreachable(topology).is_empty() {
            return None;
        }
        let (lambda_min, lambda_max) = laplacian_extremes(topology);
        mms_core::estimator_bound(
            0.0,
            lambda_min,
            lambda_max,
            v0,
            self.controller.beta,
            self.jerk_sup(),
        )
    }

    /// T_f for the worst initial estimates the scenario can draw, and whether it is exact.
    /// V0 is a convex quadratic of the estimates, so its maximum over the box
    /// [low, high]^(n·m) is at a vertex; M = (L + diag P) ⊗ I_m separates the joints, so
    /// each joint's 2^n vertices are enumerated when n ≤ 20; beyond, V0 is bounded by
    /// ½ λmax Σ_i ‖ā_i‖² at the farthest corner.
    pub fn worst_estimator_bound(&self) -> (Option<f64>, bool) {
        let (low, high) = match &self.initial.a {
            InitialValueSpec::Explicit(_) => {
                let a = self.initial_state(self.sweep.seed, 0).a;
                return (self.estimator_bound(&a), true);
            }
            InitialValueSpec::Uniform { low, high } => (*low, *high),
        };
        let buf = self.topology();
        let topology = buf.view().piece(0);
        let a0 = self.leader_model().state(0.0).acceleration;
        let n = self.agents();
        if n <= EXACT_MAX_AGENTS {
            let matrix = pinned_laplacian(&topology);
            let v0: f64 = (0..2)
                .map(|k| 0.5 * max_vertex_quadratic(&matrix, low - a0[k], high - a0[k]))
                .sum();
            (self.bound_for(&topology, v0), true)
        } else {
            let (_, lambda_max) = laplacian_extremes(&topology);
            let corner: f64 = (0..2)
                .map(|k| (low - a0[k]).abs().max((high - a0[k]).abs()).powi(2))
                .sum();
            (
                self.bound_for(&topology, 0.5 * lambda_max * corner * n as f64),
                false,
            )
        }
    }

    /// Everything derived, for display.
    pub fn facts(&self) -> Facts {
        let (worst_estimator_bound, worst_estimator_bound_exact) = self.worst_estimator_bound();
        Facts {
            name: self.name.clone(),
            n: self.agents(),
            m: self.joints(),
            alpha1: self.controller.alpha1,
            alpha2: self.alpha2(),
            beta: self.controller.beta,
            jerk_sup: self.jerk_sup(),
            dt: self.simulation.dt,
            duration: self.simulation.duration,
            periods: self.periods(),
            graph_intervals: self.graph_facts(),
            dwell_intervals: self.dwell_intervals(),
            worst_estimator_bound,
            worst_estimator_bound_exact,
            warnings: self.warnings().iter().map(Warning::to_string).collect(),
        }
    }
}

/// The agents of `topology` with no path from the leader.
pub(crate) fn unreachable(topology: &Topology<'_, f64>) -> Vec<usize> {
    let mut reached = vec![false; topology.agents()];
    unreachable_from_leader(topology, &mut reached);
    reached
        .iter()
        .enumerate()
        .filter(|(_, r)| !**r)
        .map(|(i, _)| i)
        .collect()
}

/// L + diag P as a dense matrix.
fn pinned_laplacian(topology: &Topology<'_, f64>) -> DMatrix<f64> {
    let n = topology.agents();
    let mut m = DMatrix::<f64>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = topology.degree(i);
        for (j, w) in topology.neighbors(i) {
            m[(i, j)] -= w;
        }
    }
    m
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
