//! ns per call of the arm models' inverse dynamics (RNEA), forward dynamics (CRBA + RNEA +
//! LDLᵀ), mass matrix (CRBA), bias and gravity: a UR5-like 6-joint arm, a 7-joint arm with
//! seeded random geometry and inertias, and the paper's Planar2 with its n-link twin.
//! Each call evaluates one of 64 seeded states in turn, so that no result can be hoisted.
//! The bench prints ns per call: the best of 10 timed loops of 200 000 calls.
//!
//! Run: `cargo bench -p mms-core --bench dynamics`.

use mms_core::{Joint, Manipulator, Planar2, PlanarArm, Pose, RigidInertia, SerialArm, Vector};
use nalgebra::{Matrix3, Vector3};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::hint::black_box;
use std::time::Instant;

const STATES: usize = 64;

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

/// A UR5-like arm: the joint origins and axes of the UR5's URDF, its link masses, diagonal
/// inertias of roughly its size.
fn ur5_like() -> SerialArm<f64, 6> {
    let half_pi = core::f64::consts::FRAC_PI_2;
    let joint = |xyz: [f64; 3], rpy: [f64; 3], axis: Vector3<f64>| {
        Joint::new(Pose::from_xyz_rpy(xyz, rpy), axis)
    };
    let joints = [
        joint([0.0, 0.0, 0.089159], [0.0; 3], Vector3::z()),
        joint([0.0, 0.13585, 0.0], [0.0, half_pi, 0.0], Vector3::y()),
        joint([0.0, -0.1197, 0.425], [0.0; 3], Vector3::y()),
        joint([0.0, 0.0, 0.39225], [0.0, half_pi, 0.0], Vector3::y()),
        joint([0.0, 0.093, 0.0], [0.0; 3], Vector3::z()),
        joint([0.0, 0.0, 0.09465], [0.0; 3], Vector3::y()),
    ];
    let link = |m: f64, com: [f64; 3], i: [f64; 3]| {
        RigidInertia::new(
            m,
            Vector3::from(com),
            Matrix3::from_diagonal(&Vector3::from(i)),
        )
    };
    let links = [
        link(3.7, [0.0, 0.0, 0.0], [0.0103, 0.0103, 0.0067]),
        link(8.393, [0.0, 0.0, 0.28], [0.2269, 0.2269, 0.0151]),
        link(2.275, [0.0, 0.0, 0.25], [0.0494, 0.0494, 0.0041]),
        link(1.219, [0.0, 0.0, 0.0], [0.0021, 0.0021, 0.0022]),
        link(1.219, [0.0, 0.0, 0.0], [0.0021, 0.0021, 0.0022]),
        link(0.1879, [0.0, 0.0, 0.0], [0.0001, 0.0001, 0.0001]),
    ];
    SerialArm::new(joints, links, Vector3::new(0.0, 0.0, -9.81)).unwrap()
}

/// A 7-joint arm with seeded random origins, axes, masses, centres of mass and inertias.
fn random7() -> SerialArm<f64, 7> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut r = |lo: f64, hi: f64| uniform(&mut rng, lo, hi);
    let pi = core::f64::consts::PI;
    let joints = core::array::from_fn(|_| {
        let xyz = [r(-0.3, 0.3), r(-0.3, 0.3), r(-0.3, 0.3)];
        let rpy = [r(-pi, pi), r(-pi, pi), r(-pi, pi)];
        let axis = Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(0.5, 1.0));
        Joint::new(Pose::from_xyz_rpy(xyz, rpy), axis)
    });
    let links = core::array::from_fn(|_| {
        let m = r(0.5, 5.0);
        let (a, b, c) = (r(0.001, 0.05), r(0.001, 0.05), r(0.001, 0.05));
        let rot = Pose::from_xyz_rpy([0.0; 3], [r(-pi, pi), r(-pi, pi), r(-pi, pi)]).rotation;
        let inertia =
            rot * Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * m * rot.transpose();
        RigidInertia::new(
            m,
            Vector3::new(r(-0.2, 0.2), r(-0.2, 0.2), r(-0.2, 0.2)),
            inertia,
        )
    });
    SerialArm::new(joints, links, Vector3::new(0.0, 0.0, -9.81)).unwrap()
}

type States<const M: usize> = Vec<(Vector<f64, M>, Vector<f64, M>, Vector<f64, M>)>;

fn states<const M: usize>(seed: u64) -> States<M> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..STATES)
        .map(|_| {
            let mut v =
                |range: f64| Vector::<f64, M>::from_fn(|_, _| uniform(&mut rng, -range, range));
            (v(3.0), v(2.0), v(10.0))
        })
        .collect()
}

/// One named call over state `k`.
type Call<'a> = (&'static str, Box<dyn Fn(usize) -> f64 + 'a>);

/// The five calls, each as a closure over state `k`.
fn calls<'a, A: Manipulator<f64, M>, const M: usize>(
    arm: &'a A,
    states: &'a States<M>,
) -> [Call<'a>; 5] {
    [
        (
            "inverse_dynamics",
            Box::new(move |k| {
                let (q, qd, qdd) = &states[k];
                arm.inverse_dynamics(black_box(q), black_box(qd), black_box(qdd))[0]
            }),
        ),
        (
            "forward_dynamics",
            Box::new(move |k| {
                let (q, qd, tau) = &states[k];
                arm.forward_dynamics(black_box(q), black_box(qd), black_box(tau))[0]
            }),
        ),
        (
            "mass_matrix",
            Box::new(move |k| arm.mass_matrix(black_box(&states[k].0))[(0, 0)]),
        ),
        (
            "bias",
            Box::new(move |k| {
                let (q, qd, _) = &states[k];
                arm.bias(black_box(q), black_box(qd))[0]
            }),
        ),
        (
            "gravity",
            Box::new(move |k| arm.gravity(black_box(&states[k].0))[0]),
        ),
    ]
}

/// ns per call: the best of 10 loops of 200 000 calls.
fn report<A: Manipulator<f64, M>, const M: usize>(name: &str, arm: &A) {
    let states = states::<M>(M as u64);
    for (call, f) in calls(arm, &states) {
        let calls = 200_000;
        let mut best = f64::INFINITY;
        for _ in 0..10 {
            let start = Instant::now();
            let mut sink = 0.0;
            for i in 0..calls {
                sink += f(i % STATES);
            }
            black_box(sink);
            best = best.min(start.elapsed().as_nanos() as f64 / calls as f64);
        }
        println!("{name}/{call}: {best:.1} ns per call");
    }
}

fn main() {
    report("ur5_like", &ur5_like());
    report("random7", &random7());
    report("planar2", &Planar2::<f64>::uniform());
    report(
        "planar_arm2",
        &PlanarArm::from_planar2(&Planar2::uniform()).unwrap(),
    );
    report(
        "planar2_as_serial",
        &PlanarArm::from_planar2(&Planar2::uniform())
            .unwrap()
            .to_serial(),
    );
}
