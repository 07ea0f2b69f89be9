//! From a validated [`Scenario`] to the core's types: the arm, the leader, the graph and
//! formation schedules, the law and the time stepping, and the owned [`Sim`].

use crate::spec::*;
use mms_core::{
    ControlLaw, Discretization, FormationBuf, Integrator, MAX_POLY_COEFFS, Planar2, Shaping,
    Simulation, StandardLeader, Stepping, TopologyBuf, TopologyPiece,
};
use nalgebra::{SMatrix, Vector2};

/// The simulation a scenario builds: `planar2` arms (m = 2), a standard leader.
pub type Sim = Simulation<f64, Planar2<f64>, StandardLeader<f64, 2>, 2>;

/// A 2-vector from a validated coordinate list (missing entries 0).
pub(crate) fn vec2(v: &[f64]) -> Vector2<f64> {
    Vector2::new(
        v.first().copied().unwrap_or(0.0),
        v.get(1).copied().unwrap_or(0.0),
    )
}

impl Planar2Spec {
    /// The core's arm.
    pub fn model(&self) -> Planar2<f64> {
        Planar2 {
            m1: self.m1,
            m2: self.m2,
            l1: self.l1,
            l2: self.l2,
            lc1: self.lc1,
            lc2: self.lc2,
            i1: self.i1,
            i2: self.i2,
            g: self.g,
        }
    }
}

impl LeaderSpec {
    /// The core's leader.
    pub fn standard(&self) -> StandardLeader<f64, 2> {
        match self {
            LeaderSpec::Circle {
                radius,
                omega,
                center,
            } => StandardLeader::Circle {
                center: vec2(center),
                radius: *radius,
                omega: *omega,
            },
            LeaderSpec::Constant { position } => StandardLeader::Constant {
                position: vec2(position),
            },
            LeaderSpec::Polynomial { coefficients } => {
                let mut c = SMatrix::<f64, 2, MAX_POLY_COEFFS>::zeros();
                for (k, row) in coefficients.iter().enumerate().take(2) {
                    for (i, x) in row.iter().enumerate().take(MAX_POLY_COEFFS) {
                        c[(k, i)] = *x;
                    }
                }
                StandardLeader::Polynomial { coefficients: c }
            }
            LeaderSpec::Sinusoid {
                amplitude,
                omega,
                phase,
                offset,
            } => StandardLeader::Sinusoid {
                amplitude: vec2(amplitude),
                omega: vec2(omega),
                phase: vec2(phase),
                offset: vec2(offset),
            },
        }
    }
}

impl ShapingSpec {
    /// The core's shaping function.
    pub fn shaping(&self) -> Shaping<f64> {
        match self.kind {
            ShapingKind::Linear => Shaping::Linear { gain: self.gain },
            ShapingKind::Tanh => Shaping::Tanh { gain: self.gain },
            ShapingKind::Sat => Shaping::Sat { gain: self.gain },
        }
    }
}

impl IntegratorKind {
    /// The core's integrator.
    pub fn integrator(self) -> Integrator {
        match self {
            IntegratorKind::Rk4 => Integrator::Rk4,
            IntegratorKind::SemiImplicitEuler => Integrator::SemiImplicitEuler,
            IntegratorKind::Euler => Integrator::Euler,
        }
    }
}

impl DiscretizationKind {
    /// The core's discretisation.
    pub fn discretization(self) -> Discretization {
        match self {
            DiscretizationKind::Explicit => Discretization::Explicit,
            DiscretizationKind::ImplicitLocal => Discretization::ImplicitLocal,
        }
    }
}

impl GraphPieceSpec {
    /// The core's description of this graph.
    pub fn piece(&self) -> TopologyPiece<f64> {
        TopologyPiece {
            until: self.until,
            edges: self.edges.iter().map(|e| (e.i, e.j, e.weight)).collect(),
            pinning: self.pinning.clone(),
        }
    }
}

impl Scenario {
    /// Every agent's arm.
    pub fn model(&self) -> Planar2<f64> {
        match &self.agents.model {
            ModelSpec::Planar2(p) => p.model(),
        }
    }

    /// The leader x0(t).
    pub fn leader_model(&self) -> StandardLeader<f64, 2> {
        self.leader.standard()
    }

    /// The graph schedule in compressed rows.
    pub fn topology(&self) -> TopologyBuf<f64> {
        let pieces: Vec<TopologyPiece<f64>> =
            self.graph.iter().map(GraphPieceSpec::piece).collect();
        TopologyBuf::new(self.agents(), &pieces)
    }

    /// The formation schedule.
    pub fn formation_schedule(&self) -> FormationBuf<f64, 2> {
        let pieces: Vec<(Option<f64>, Vec<Vector2<f64>>)> = self
            .formations
            .iter()
            .map(|f| (f.until, f.offsets.iter().map(|o| vec2(o)).collect()))
            .collect();
        FormationBuf::new(&pieces)
    }

    /// The law's gains and discretisation (α2 filled in, see [`Scenario::alpha2`]).
    pub fn control_law(&self) -> ControlLaw<f64> {
        let c = &self.controller;
        ControlLaw {
            alpha1: c.alpha1,
            alpha2: self.alpha2(),
            beta: c.beta,
            phi: c.phi.shaping(),
            psi: c.psi.shaping(),
            discretization: self.simulation.discretization.discretization(),
        }
    }

    /// The time stepping.
    pub fn stepping(&self) -> Stepping<f64> {
        let s = &self.simulation;
        Stepping {
            dt: s.dt,
            substeps: s.substeps,
            integrator: s.integrator.integrator(),
            duration: s.duration,
        }
    }

    /// The simulation at t = 0, every state zero (set it with
    /// [`Scenario::initial_state`] and `Simulation::set_state`).
    pub fn build(&self) -> Sim {
        Simulation::new(
            vec![self.model(); self.agents()],
            self.leader_model(),
            self.topology(),
            self.formation_schedule(),
            self.control_law(),
            self.stepping(),
        )
    }
}
