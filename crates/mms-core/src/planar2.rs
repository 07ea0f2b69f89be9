//! The paper's agent (docs/model.md#agents): a planar arm with two revolute joints moving in a vertical
//! plane, angles measured from the horizontal.

use crate::lanes::Real;
use crate::model::{CoriolisMatrix, Manipulator};
use crate::scalar::real;
use crate::{Matrix, Vector};

/// A 2-link planar arm: link masses `m1`, `m2`, lengths `l1`, `l2`, distances of the centres
/// of mass from the joints `lc1`, `lc2`, inertias about the centres of mass `i1`, `i2`,
/// gravity `g`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planar2<T> {
    /// Mass of link 1 (kg).
    pub m1: T,
    /// Mass of link 2 (kg).
    pub m2: T,
    /// Length of link 1 (m).
    pub l1: T,
    /// Length of link 2 (m); does not enter the dynamics.
    pub l2: T,
    /// Joint 1 to the centre of mass of link 1 (m).
    pub lc1: T,
    /// Joint 2 to the centre of mass of link 2 (m).
    pub lc2: T,
    /// Inertia of link 1 about its centre of mass (kg·m²).
    pub i1: T,
    /// Inertia of link 2 about its centre of mass (kg·m²).
    pub i2: T,
    /// Gravitational acceleration (m/s²).
    pub g: T,
}

impl<T: Real> Planar2<T> {
    /// The documented uniform arm of `scenarios/paper.json`: 1 kg, 1 m links, centres of mass
    /// at mid-length, I = 1/12 kg·m², g = 9.81 m/s².
    pub fn uniform() -> Self {
        Planar2 {
            m1: T::one(),
            m2: T::one(),
            l1: T::one(),
            l2: T::one(),
            lc1: real(0.5),
            lc2: real(0.5),
            i1: real(1.0 / 12.0),
            i2: real(1.0 / 12.0),
            g: real(9.81),
        }
    }

    /// The same arm over another number type: each parameter in every lane of `L`.
    pub fn to_lanes<L: Real>(&self) -> Planar2<L> {
        let c = |x: T| L::splat(x.lane(0));
        Planar2 {
            m1: c(self.m1),
            m2: c(self.m2),
            l1: c(self.l1),
            l2: c(self.l2),
            lc1: c(self.lc1),
            lc2: c(self.lc2),
            i1: c(self.i1),
            i2: c(self.i2),
            g: c(self.g),
        }
    }

    /// The configuration-dependent terms, computed once per evaluation.
    #[inline(always)]
    fn terms(&self, q: &Vector<T, 2>) -> Terms<T> {
        let [(s1, c1), (s2, c2)] = T::sin_cos_each([q[0], q[1]]);
        let c12 = c1 * c2 - s1 * s2;
        let two = T::one() + T::one();
        let m2lc2sq = self.m2 * self.lc2 * self.lc2;
        let m2l1lc2 = self.m2 * self.l1 * self.lc2;
        let h22 = m2lc2sq + self.i2;
        let h12 = m2lc2sq + m2l1lc2 * c2 + self.i2;
        let h11 = self.m1 * self.lc1 * self.lc1
            + self.m2 * (self.l1 * self.l1 + self.lc2 * self.lc2 + two * self.l1 * self.lc2 * c2)
            + self.i1
            + self.i2;
        let g2 = self.m2 * self.lc2 * self.g * c12;
        let g1 = (self.m1 * self.lc1 + self.m2 * self.l1) * self.g * c1 + g2;
        Terms {
            h11,
            h12,
            h22,
            h: m2l1lc2 * s2,
            g1,
            g2,
        }
    }
}

#[derive(Clone, Copy)]
struct Terms<T> {
    h11: T,
    h12: T,
    h22: T,
    h: T,
    g1: T,
    g2: T,
}

impl<T: Real> Terms<T> {
    /// C(q, q̇) q̇ = h [−q̇2 q̇1 − (q̇1 + q̇2) q̇2, q̇1²].
    #[inline(always)]
    fn coriolis_times(&self, qd: &Vector<T, 2>) -> Vector<T, 2> {
        Vector::<T, 2>::new(
            self.h * (-qd[1] * qd[0] - (qd[0] + qd[1]) * qd[1]),
            self.h * qd[0] * qd[0],
        )
    }
}

impl<T: Real> Manipulator<T, 2> for Planar2<T> {
    fn mass_matrix(&self, q: &Vector<T, 2>) -> Matrix<T, 2> {
        let t = self.terms(q);
        Matrix::<T, 2>::new(t.h11, t.h12, t.h12, t.h22)
    }

    fn bias(&self, q: &Vector<T, 2>, qd: &Vector<T, 2>) -> Vector<T, 2> {
        let t = self.terms(q);
        let cqd = t.coriolis_times(qd);
        Vector::<T, 2>::new(cqd[0] + t.g1, cqd[1] + t.g2)
    }

    fn gravity(&self, q: &Vector<T, 2>) -> Vector<T, 2> {
        let t = self.terms(q);
        Vector::<T, 2>::new(t.g1, t.g2)
    }

    #[inline(always)]
    fn inverse_dynamics(
        &self,
        q: &Vector<T, 2>,
        qd: &Vector<T, 2>,
        qdd: &Vector<T, 2>,
    ) -> Vector<T, 2> {
        let t = self.terms(q);
        let cqd = t.coriolis_times(qd);
        Vector::<T, 2>::new(
            t.h11 * qdd[0] + t.h12 * qdd[1] + cqd[0] + t.g1,
            t.h12 * qdd[0] + t.h22 * qdd[1] + cqd[1] + t.g2,
        )
    }

    #[inline(always)]
    fn forward_dynamics(
        &self,
        q: &Vector<T, 2>,
        qd: &Vector<T, 2>,
        tau: &Vector<T, 2>,
    ) -> Vector<T, 2> {
        let t = self.terms(q);
        let cqd = t.coriolis_times(qd);
        let r1 = tau[0] - cqd[0] - t.g1;
        let r2 = tau[1] - cqd[1] - t.g2;
        let det = t.h11 * t.h22 - t.h12 * t.h12;
        Vector::<T, 2>::new(
            (t.h22 * r1 - t.h12 * r2) / det,
            (t.h11 * r2 - t.h12 * r1) / det,
        )
    }
}

impl<T: Real> CoriolisMatrix<T, 2> for Planar2<T> {
    fn coriolis(&self, q: &Vector<T, 2>, qd: &Vector<T, 2>) -> Matrix<T, 2> {
        let h = self.m2 * self.l1 * self.lc2 * q[1].sin_cos().0;
        Matrix::<T, 2>::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], T::zero())
    }
}
