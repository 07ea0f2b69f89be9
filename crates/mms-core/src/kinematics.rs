//! Forward kinematics for drawing an arm: where every joint and the tool tip are at a
//! configuration q, in the arm's base frame (m). Not used by the simulation, so it is
//! written for `f64` only.
//!
//! - [`Planar2`] and [`PlanarArm`] move in their vertical x–y plane (gravity along −y,
//!   z = 0): joint 1 at the origin, joint k + 1 at p_(k+1) = p_k + l_k (cos θ_k, sin θ_k)
//!   with θ_k = q_1 + … + q_k, the tip at p_(M+1) (docs/model.md#agents).
//! - [`SerialArm`]: joint k at the origin of link k's frame ([`SerialArm::body_poses`]). A
//!   serial chain has no length after its last joint, so the tip is where a uniform last
//!   link would end: the last frame's origin plus twice the way to the last link's centre
//!   of mass (for a planar arm given as a serial one, [`PlanarArm::to_serial`], with centres
//!   of mass at mid-link, exactly the planar tip).

use crate::{Planar2, PlanarArm, SerialArm, Vector};
use nalgebra::Vector3;

/// The positions of an arm's M joints and of its tip in its base frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmPoints<const M: usize> {
    /// Joint k (0-based) at `joints[k]`; joint 1 is the base.
    pub joints: [Vector3<f64>; M],
    /// The tool tip.
    pub tip: Vector3<f64>,
}

impl<const M: usize> ArmPoints<M> {
    /// The joints from the base out, then the tip: the polyline of the drawn links.
    pub fn points(&self) -> impl Iterator<Item = Vector3<f64>> + '_ {
        self.joints
            .iter()
            .copied()
            .chain(core::iter::once(self.tip))
    }
}

/// p_(k+1) = p_k + l_k (cos θ_k, sin θ_k) for links of `lengths`.
fn planar_chain<const M: usize>(q: &Vector<f64, M>, lengths: [f64; M]) -> ArmPoints<M> {
    let mut joints = [Vector3::zeros(); M];
    let mut p = Vector3::zeros();
    let mut theta = 0.0;
    for k in 0..M {
        joints[k] = p;
        theta += q[k];
        let (s, c) = libm::sincos(theta);
        p += Vector3::new(c, s, 0.0) * lengths[k];
    }
    ArmPoints { joints, tip: p }
}

impl Planar2<f64> {
    /// The base, the elbow and the tip at q: (0, 0), l1 (cos q1, sin q1) and that plus
    /// l2 (cos(q1 + q2), sin(q1 + q2)), in the arm's vertical plane.
    pub fn forward_kinematics(&self, q: &Vector<f64, 2>) -> ArmPoints<2> {
        planar_chain(q, [self.l1, self.l2])
    }
}

impl<const M: usize> PlanarArm<f64, M> {
    /// The joints and the tip at q, in the arm's vertical plane (see the module docs).
    pub fn forward_kinematics(&self, q: &Vector<f64, M>) -> ArmPoints<M> {
        planar_chain(q, core::array::from_fn(|k| self.links()[k].length))
    }
}

impl<const M: usize> SerialArm<f64, M> {
    /// The joints (the origins of the link frames) and the tip (see the module docs) at q,
    /// in the base frame.
    pub fn forward_kinematics(&self, q: &Vector<f64, M>) -> ArmPoints<M> {
        let poses = self.body_poses(q);
        let joints = core::array::from_fn(|k| poses[k].translation);
        let tip = match (poses.last(), self.links().last()) {
            (Some(pose), Some(link)) => pose.transform_point(&(link.com * 2.0)),
            _ => Vector3::zeros(),
        };
        ArmPoints { joints, tip }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Joint, PlanarLink, Pose, RigidInertia};
    use nalgebra::Matrix3;

    fn close(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn planar2_is_the_closed_form() {
        let arm = Planar2 {
            l1: 0.7,
            l2: 1.3,
            ..Planar2::uniform()
        };
        for (q1, q2) in [(0.0, 0.0), (0.4, -1.1), (-2.5, 3.0), (1.0, 0.5)] {
            let p = arm.forward_kinematics(&Vector::<f64, 2>::new(q1, q2));
            let elbow = Vector3::new(0.7 * f64::cos(q1), 0.7 * f64::sin(q1), 0.0);
            let tip = elbow + Vector3::new(1.3 * f64::cos(q1 + q2), 1.3 * f64::sin(q1 + q2), 0.0);
            assert_eq!(p.joints[0], Vector3::zeros());
            assert!(
                close(&p.joints[1], &elbow),
                "{:?} vs {elbow:?}",
                p.joints[1]
            );
            assert!(close(&p.tip, &tip), "{:?} vs {tip:?}", p.tip);
            assert_eq!(p.points().count(), 3);
        }
    }

    #[test]
    fn planar_arm_agrees_with_planar2_and_with_its_serial_form() {
        let two = Planar2::uniform();
        let planar2 = PlanarArm::from_planar2(&two).unwrap();
        let q2 = Vector::<f64, 2>::new(0.3, -0.8);
        assert_eq!(planar2.forward_kinematics(&q2), two.forward_kinematics(&q2));

        // Centres of mass at mid-link: the serial form's tip is the planar tip.
        let lengths = [0.5, 1.2, 0.8, 0.3];
        let links = lengths.map(|l| PlanarLink::new(l, 1.0, l / 2.0, 0.1));
        let arm = PlanarArm::new(links, 9.81).unwrap();
        let serial = arm.to_serial();
        for q in [
            Vector::<f64, 4>::zeros(),
            Vector::<f64, 4>::new(0.1, 0.2, -0.3, 0.4),
            Vector::<f64, 4>::new(-2.0, 1.5, 3.0, -0.7),
        ] {
            let (a, b) = (arm.forward_kinematics(&q), serial.forward_kinematics(&q));
            for (x, y) in a.points().zip(b.points()) {
                assert!(close(&x, &y), "{x:?} vs {y:?} at {q:?}");
            }
        }
    }

    #[test]
    fn serial_joints_follow_the_joint_origins() {
        // Joint 2 one metre up z from joint 1, which turns about z: it stays on the axis;
        // joint 2 turns about y, the last link's centre of mass 0.25 m along x.
        let joints = [
            Joint::new(
                Pose::from_translation(Vector3::new(0.0, 0.0, 0.5)),
                Vector3::z(),
            ),
            Joint::new(
                Pose::from_translation(Vector3::new(0.0, 0.0, 1.0)),
                Vector3::y(),
            ),
        ];
        let link = |com: Vector3<f64>| RigidInertia::new(1.0, com, Matrix3::identity() * 0.01);
        let arm = SerialArm::new(
            joints,
            [link(Vector3::zeros()), link(Vector3::new(0.25, 0.0, 0.0))],
            Vector3::new(0.0, 0.0, -9.81),
        )
        .unwrap();
        let q = Vector::<f64, 2>::new(core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2);
        let p = arm.forward_kinematics(&q);
        assert!(close(&p.joints[0], &Vector3::new(0.0, 0.0, 0.5)));
        assert!(close(&p.joints[1], &Vector3::new(0.0, 0.0, 1.5)));
        // Link 2's x axis: turned +90° about y (x → −z), then +90° about z (unchanged).
        assert!(close(&p.tip, &Vector3::new(0.0, 0.0, 1.0)), "{:?}", p.tip);
    }
}
