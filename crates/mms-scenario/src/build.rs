//! From a validated [`Scenario`] to the core's types, for any joint count M: the leader, the
//! graph and formation schedules, the law, the time stepping and the paper's arm. The
//! simulation itself is assembled by the experiment layer (`mms-experiment`), which picks
//! the concrete arm type and M once per scenario.

use crate::spec::*;
use mms_core::{
    ControlLaw, Drive, FormationBuf, MAX_POLY_COEFFS, MasterLeader, Planar2, StandardLeader,
    Stepping, TeamLeader, TopologyBuf, TopologyPiece, Vector,
};
use nalgebra::SMatrix;
use std::sync::Arc;

/// An M-vector from a validated coordinate list (missing entries 0).
pub fn vector<const M: usize>(v: &[f64]) -> Vector<f64, M> {
    Vector::<f64, M>::from_fn(|k, _| v.get(k).copied().unwrap_or(0.0))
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
    /// The core's analytic leader in R^M (`None` for a master arm).
    pub fn curve<const M: usize>(&self) -> Option<StandardLeader<f64, M>> {
        Some(match self {
            LeaderSpec::Circle {
                radius,
                omega,
                center,
                joints,
            } => StandardLeader::Circle {
                center: vector(center),
                radius: *radius,
                omega: *omega,
                joints: *joints,
            },
            LeaderSpec::Constant { position } => StandardLeader::Constant {
                position: vector(position),
            },
            LeaderSpec::Polynomial { coefficients } => {
                let mut c = SMatrix::<f64, M, MAX_POLY_COEFFS>::zeros();
                for (k, row) in coefficients.iter().enumerate().take(M) {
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
                amplitude: vector(amplitude),
                omega: vector(omega),
                phase: vector(phase),
                offset: vector(offset),
            },
            LeaderSpec::Arm { .. } => return None,
        })
    }
}

impl DriveSpec {
    /// The core's drive in R^M.
    pub fn drive<const M: usize>(&self) -> Drive<M> {
        match self {
            DriveSpec::Track {
                reference, kp, kd, ..
            } => Drive::Track {
                // The validator admits only analytic references.
                reference: reference.curve().unwrap_or(StandardLeader::Constant {
                    position: Vector::<f64, M>::zeros(),
                }),
                kp: *kp,
                kd: *kd,
            },
            DriveSpec::Torque {
                offset,
                amplitude,
                frequency,
                phase,
                ..
            } => Drive::Torque {
                offset: vector(offset),
                amplitude: vector(amplitude),
                frequency: *frequency,
                phase: vector(phase),
            },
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
    /// The leader x0(t) in R^M (M must be [`Scenario::joints`]): the analytic curve, or the
    /// master arm with its path integrated over the horizon (once per call: share it).
    pub fn leader_model<const M: usize>(&self) -> TeamLeader<M> {
        match &self.leader {
            LeaderSpec::Arm {
                arm,
                initial,
                drive,
            } => {
                let model = arm
                    .build::<M>()
                    .expect("a validated scenario's master arm builds");
                TeamLeader::Master(Arc::new(MasterLeader::new(
                    Arc::new(model),
                    drive.drive(),
                    drive.servo(),
                    self.stepping(),
                    vector(&initial.q),
                    vector(&initial.qd),
                )))
            }
            curve => TeamLeader::Curve(curve.curve().unwrap_or(StandardLeader::Constant {
                position: Vector::<f64, M>::zeros(),
            })),
        }
    }

    /// The analytic leader, or a master's reference (`None` for a master pushed by a torque).
    pub fn leader_curve<const M: usize>(&self) -> Option<StandardLeader<f64, M>> {
        match &self.leader {
            LeaderSpec::Arm {
                drive: DriveSpec::Track { reference, .. },
                ..
            } => reference.curve(),
            LeaderSpec::Arm { .. } => None,
            curve => curve.curve(),
        }
    }

    /// The graph schedule in compressed rows.
    pub fn topology(&self) -> TopologyBuf<f64> {
        let pieces: Vec<TopologyPiece<f64>> =
            self.graph.iter().map(GraphPieceSpec::piece).collect();
        TopologyBuf::new(self.agents(), &pieces)
    }

    /// The formation schedule in R^M (M must be [`Scenario::joints`]).
    pub fn formation_schedule<const M: usize>(&self) -> FormationBuf<f64, M> {
        let pieces: Vec<(Option<f64>, Vec<Vector<f64, M>>)> = self
            .formations
            .iter()
            .map(|f| (f.until, f.offsets.iter().map(|o| vector(o)).collect()))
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
            phi: c.phi,
            psi: c.psi,
            discretization: self.simulation.discretization,
        }
    }

    /// The time stepping.
    pub fn stepping(&self) -> Stepping<f64> {
        let s = &self.simulation;
        Stepping {
            dt: s.dt,
            substeps: s.substeps,
            integrator: s.integrator,
            duration: s.duration,
        }
    }
}
