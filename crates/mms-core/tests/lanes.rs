//! Every kernel computes in SIMD lanes exactly what it computes in scalar `f64`: lane r of a
//! kernel's result over `F64x4` or `F64x8` has the bits (`f64::to_bits`, NaN included) of the
//! scalar kernel's result for lane r's inputs. Each property draws eight lanes of inputs,
//! with the edge cases of the kernel next to ordinary values, and checks `F64x8` over all
//! eight and `F64x4` over the first and the last four: sgn and sig, the shaping functions,
//! the implicit-local root solve, the three arm models, the law under both
//! discretisations, the integrators, and a whole batch of the paper's team.

mod common;
use common::*;
use core::f64::consts::FRAC_PI_2;
use mms_core::*;
use nalgebra::{Matrix3, SMatrix, Vector2, Vector3};
use proptest::prelude::*;

/// Lanes drawn per case.
const W: usize = 8;

/// What a check returns.
type Checked = Result<(), TestCaseError>;

/// `check::<L>(inputs)` for `F64x8` over all eight lanes and for `F64x4` over the first and
/// the last four.
macro_rules! every_width {
    ($lanes:expr, |$l:ident| $check:expr) => {{
        let all = &$lanes[..];
        {
            type L = F64x8;
            let $l = all;
            $check?;
        }
        for $l in [&all[..4], &all[4..]] {
            type L = F64x4;
            $check?;
        }
    }};
}

/// The lane vector whose lane r is `xs[r]` (exactly `L::LANES` of them).
fn pack<L: Real>(xs: impl IntoIterator<Item = f64>) -> L {
    let mut v = L::zero();
    let mut n = 0;
    for (r, x) in xs.into_iter().enumerate() {
        v.set_lane(r, x);
        n += 1;
    }
    assert_eq!(n, L::LANES, "one input per lane");
    v
}

/// The matrix (or vector) whose lane r is `ms[r]`.
fn pack_matrix<L: Real, const R: usize, const C: usize>(
    ms: &[SMatrix<f64, R, C>],
) -> SMatrix<L, R, C> {
    SMatrix::from_fn(|i, j| pack(ms.iter().map(|m| m[(i, j)])))
}

/// Whether a NaN must have the bits of the scalar NaN too (`MMS_LANES_NAN_BITS` set), not
/// only be a NaN where the scalar result is one. Rust leaves the sign and payload of a NaN
/// that arithmetic returns unspecified, and LLVM commutes x·y and x + y as it likes: with a
/// NaN on both sides, the scalar code and the vector code may keep different ones (e.g.
/// −NaN·NaN in the root solve of a lane whose r is −NaN). Finite and infinite values, the
/// sign of zero, and which lanes are NaN are always compared bit for bit.
fn nan_bits() -> bool {
    static STRICT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *STRICT.get_or_init(|| std::env::var_os("MMS_LANES_NAN_BITS").is_some())
}

/// Lane r of `got` has the bits of `want(r)`, in every lane (NaN: see [`nan_bits`]).
fn same<L: Real>(what: &str, got: L, want: impl Fn(usize) -> f64) -> Checked {
    for r in 0..L::LANES {
        let (g, w) = (got.lane(r), want(r));
        if g.is_nan() && w.is_nan() && !nan_bits() {
            continue;
        }
        prop_assert_eq!(
            g.to_bits(),
            w.to_bits(),
            "{} in lane {} of {}: {:e} in lanes, {:e} in scalar",
            what,
            r,
            L::LANES,
            g,
            w
        );
    }
    Ok(())
}

/// Every entry of `got` in every lane r has the bits of that entry of `want(r)`.
fn same_matrix<L: Real, const R: usize, const C: usize>(
    what: &str,
    got: &SMatrix<L, R, C>,
    want: impl Fn(usize) -> SMatrix<f64, R, C>,
) -> Checked {
    let want: Vec<_> = (0..L::LANES).map(want).collect();
    for i in 0..R {
        for j in 0..C {
            same(&format!("{what}[({i}, {j})]"), got[(i, j)], |r| {
                want[r][(i, j)]
            })?;
        }
    }
    Ok(())
}

/// The mask's lane r is `want(r)`, in every lane.
fn same_mask<M: Mask>(what: &str, got: M, lanes: usize, want: impl Fn(usize) -> bool) -> Checked {
    for r in 0..lanes {
        prop_assert_eq!(got.lane(r), want(r), "{} in lane {} of {}", what, r, lanes);
    }
    Ok(())
}

/// `x` moved by `ulps` units in the last place (negative: down).
fn nudge(x: f64, ulps: i32) -> f64 {
    (0..ulps.unsigned_abs()).fold(x, |x, _| if ulps > 0 { x.next_up() } else { x.next_down() })
}

/// The values no kernel may treat differently in a lane: NaN (both signs, a payload),
/// the infinities.
fn non_finite() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        Just(f64::NAN),
        Just(-f64::NAN),
        Just(f64::from_bits(0x7ff0_0000_0000_0001)),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
    ]
}

/// Ordinary values next to ±0, subnormal and tiny values, huge values, NaN and ±∞.
fn edgy() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        6 => -10.0f64..10.0,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => prop_oneof![
            Just(5e-324),
            Just(-5e-324),
            Just(f64::MIN_POSITIVE),
            Just(-f64::MIN_POSITIVE.next_down()),
            -1e-300f64..1e-300,
        ],
        1 => prop_oneof![
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(1e300),
            1e15f64..1e300,
            -1e300f64..-1e15,
        ],
        1 => non_finite(),
    ]
}

/// Eight lanes of `value`.
fn lanes<S: Strategy<Value = f64>>(value: S) -> impl Strategy<Value = [f64; W]> {
    proptest::array::uniform8(value)
}

/// A shaping function of any kind, slope 0.1–200 at 0.
fn shaping() -> impl Strategy<Value = Shaping<f64>> {
    (0..3u8, 0.1f64..200.0).prop_map(|(kind, gain)| match kind {
        0 => Shaping::linear(gain),
        1 => Shaping::tanh(gain),
        _ => Shaping::sat(gain),
    })
}

/// Edge cases of the unit clamp: ±1, one and two ulps either side, next to [`edgy`] values.
fn clamp_edges() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        2 => edgy(),
        1 => (prop_oneof![Just(1.0), Just(-1.0)], -2i32..=2).prop_map(|(x, u)| nudge(x, u)),
    ]
}

/// Joint angles: ordinary, within a few ulps of k·π/2 (where the lane sine-cosine hands
/// the reduction to `libm`), around the relative 2^-16 of k·π/2 where that hand-over
/// starts, around and beyond 2^20·π/2 ≈ 1.6e6 (the large reduction), huge, and NaN or ±∞.
fn angle() -> impl Strategy<Value = f64> + Clone {
    prop_oneof![
        4 => -7.0f64..7.0,
        3 => (-40i32..40, -4i32..=4).prop_map(|(k, u)| nudge(f64::from(k) * FRAC_PI_2, u)),
        1 => (-40i32..40, -1e-4f64..1e-4).prop_map(|(k, f)| (f64::from(k) + f) * FRAC_PI_2),
        1 => prop_oneof![1.6e6f64..1.7e6, -1.7e6f64..-1.6e6, 1.7e6f64..1e9, 1e9f64..1e300],
        1 => non_finite(),
    ]
}

/// A joint-space vector per lane, each entry from `value`.
fn vectors<const M: usize, S>(value: S) -> impl Strategy<Value = Vec<nalgebra::SVector<f64, M>>>
where
    S: Strategy<Value = f64> + Clone,
{
    proptest::collection::vec(
        proptest::array::uniform::<_, M>(value).prop_map(nalgebra::SVector::<f64, M>::from),
        W,
    )
}

/// Random planar arms of M links (as tests/planar.rs draws them).
fn planar_arm<const M: usize>() -> impl Strategy<Value = PlanarArm<f64, M>> {
    (
        proptest::array::uniform::<_, M>((0.1f64..3.0, 0.1f64..10.0, -0.5f64..1.5, 0.001f64..2.0)),
        0.0f64..20.0,
    )
        .prop_map(|(links, g)| {
            PlanarArm::new(links.map(|(l, m, f, i)| PlanarLink::new(l, m, f * l, i)), g).unwrap()
        })
}

/// Random spatial serial arms of M joints: joint origins anywhere within 0.5 m at any
/// orientation, axes in any direction, one joint in four prismatic, links of 0.1–10 kg with
/// their centres of mass within 0.3 m and inertias of an ellipsoidal mass distribution
/// (principal axes along the link frame).
fn serial_arm<const M: usize>() -> impl Strategy<Value = SerialArm<f64, M>> {
    let angle = -3.2f64..3.2;
    let joint = (
        proptest::array::uniform3(-0.5f64..0.5),
        proptest::array::uniform3(angle),
        proptest::array::uniform3(0.1f64..1.0),
        proptest::array::uniform3(proptest::bool::ANY),
        proptest::bool::weighted(0.25),
    )
        .prop_map(|(xyz, rpy, axis, flip, prismatic)| {
            let axis = Vector3::from_fn(|i, _| if flip[i] { -axis[i] } else { axis[i] });
            let origin = Pose::from_xyz_rpy(xyz, rpy);
            if prismatic {
                Joint::prismatic(origin, axis.normalize())
            } else {
                Joint::new(origin, axis.normalize())
            }
        });
    let link = (
        0.1f64..10.0,
        proptest::array::uniform3(-0.3f64..0.3),
        proptest::array::uniform3(0.001f64..0.1),
    )
        .prop_map(|(mass, com, [a, b, c])| {
            let inertia = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * mass;
            RigidInertia::new(mass, Vector3::from(com), inertia)
        });
    (
        proptest::array::uniform::<_, M>(joint),
        proptest::array::uniform::<_, M>(link),
    )
        .prop_map(|(joints, links)| {
            SerialArm::new(joints, links, Vector3::new(0.0, 0.0, -9.81)).expect("a valid arm")
        })
}

/// An `f64` arm and the same arm over lane vectors.
trait ToLanes<const M: usize>: Manipulator<f64, M> {
    type Lanes<L: Real>: Manipulator<L, M>;
    fn lanes<L: Real>(&self) -> Self::Lanes<L>;
}

impl ToLanes<2> for Planar2<f64> {
    type Lanes<L: Real> = Planar2<L>;
    fn lanes<L: Real>(&self) -> Planar2<L> {
        self.to_lanes()
    }
}

impl<const M: usize> ToLanes<M> for PlanarArm<f64, M> {
    type Lanes<L: Real> = PlanarArm<L, M>;
    fn lanes<L: Real>(&self) -> PlanarArm<L, M> {
        self.to_lanes()
    }
}

impl<const M: usize> ToLanes<M> for SerialArm<f64, M> {
    type Lanes<L: Real> = SerialArm<L, M>;
    fn lanes<L: Real>(&self) -> SerialArm<L, M> {
        self.to_lanes()
    }
}

// ---------------------------------------------------------------------------------------
// 1. sgn and sig.

fn check_sgn_sig<L: Real>(z: &[f64], kappa: &[f64]) -> Checked {
    let (zl, kl) = (
        pack::<L>(z.iter().copied()),
        pack::<L>(kappa.iter().copied()),
    );
    same("sgn(z)", sgn(zl), |r| sgn(z[r]))?;
    same("sig(z, κ)", sig(zl, kl), |r| sig(z[r], kappa[r]))?;
    // One exponent for every lane, as the law has it.
    same("sig(z, κ₀)", sig(zl, L::splat(kappa[0])), |r| {
        sig(z[r], kappa[0])
    })
}

// ---------------------------------------------------------------------------------------
// 2. The shaping functions.

fn check_shaping<L: Real>(psi: &Shaping<f64>, z: &[f64]) -> Checked {
    let zl = pack::<L>(z.iter().copied());
    same("apply", psi.apply(zl), |r| psi.apply(z[r]))?;
    same("derivative", psi.derivative(zl), |r| psi.derivative(z[r]))?;
    // The inverse at w = z (its clamp edges at u = z / c) and at w = c·z (at u ≈ z: the
    // saturation limits w = ±c, and a few ulps off them).
    for w in [z.to_vec(), z.iter().map(|z| z * psi.gain).collect()] {
        let (y, exists) = psi.upper_inverse(pack::<L>(w.iter().copied()));
        same("upper_inverse", y, |r| psi.upper_inverse(w[r]).0)?;
        same_mask("upper_inverse exists", exists, L::LANES, |r| {
            psi.upper_inverse(w[r]).1
        })?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// 3. The implicit-local root solve.

/// (ψ, k, α2, r in every lane): r ordinary, ±0, tiny, large, at the ends of ψ's inverse
/// (|r| = k·c, where the bracket changes) and a few ulps off them, and in one lane NaN or
/// ±∞ (or, a quarter of the time, no such lane).
fn root_case() -> impl Strategy<Value = (Shaping<f64>, f64, f64, [f64; W])> {
    let k = prop_oneof![Just(0.0), 0.0f64..0.2, 0.2f64..50.0];
    let alpha2 = prop_oneof![Just(1.0 / 3.0), 0.05f64..1.0, Just(1.0)];
    (shaping(), k, alpha2).prop_flat_map(|(psi, k, alpha2)| {
        let edge = k * psi.gain;
        let r = prop_oneof![
            6 => -20.0f64..20.0,
            1 => Just(0.0),
            1 => Just(-0.0),
            1 => prop_oneof![Just(5e-324), Just(-1e-300), -1e-12f64..1e-12],
            1 => prop_oneof![1e6f64..1e12, -1e300f64..-1e12, Just(f64::MAX)],
            2 => (prop_oneof![Just(edge), Just(-edge)], -2i32..=2)
                .prop_map(|(x, u)| nudge(x, u)),
        ];
        let bad = (0..W * 4 / 3, non_finite());
        (lanes(r), bad).prop_map(move |(mut r, (lane, value))| {
            if lane < W {
                r[lane] = value;
            }
            (psi, k, alpha2, r)
        })
    })
}

fn check_root<L: Real>(psi: &Shaping<f64>, k: f64, alpha2: f64, r: &[f64]) -> Checked {
    let (x, y) = solve_velocity_root(pack::<L>(r.iter().copied()), k, alpha2, psi);
    let scalar: Vec<(f64, f64)> = r
        .iter()
        .map(|&r| solve_velocity_root(r, k, alpha2, psi))
        .collect();
    same("root x", x, |l| scalar[l].0)?;
    same("root y", y, |l| scalar[l].1)
}

// ---------------------------------------------------------------------------------------
// 4. The arm models.

type ArmInputs<const M: usize> = (
    Vec<nalgebra::SVector<f64, M>>,
    Vec<nalgebra::SVector<f64, M>>,
    Vec<nalgebra::SVector<f64, M>>,
);

/// q from [`angle`], q̇ mostly ordinary (sometimes ±0 or non-finite), τ (also used as q̈).
fn arm_inputs<const M: usize>() -> impl Strategy<Value = ArmInputs<M>> {
    let velocity = prop_oneof![8 => -10.0f64..10.0, 1 => Just(0.0), 1 => edgy()];
    (
        vectors::<M, _>(angle()),
        vectors::<M, _>(velocity),
        vectors::<M, _>(-50.0f64..50.0),
    )
}

/// One joint-space vector per lane.
type PerLane<'a, const M: usize> = &'a [Vector<f64, M>];

fn check_arm<L: Real, A: ToLanes<M>, const M: usize>(
    arm: &A,
    (q, qd, tau): (PerLane<'_, M>, PerLane<'_, M>, PerLane<'_, M>),
) -> Checked {
    let lanes = arm.lanes::<L>();
    let (ql, qdl, taul) = (pack_matrix::<L, M, 1>(q), pack_matrix(qd), pack_matrix(tau));
    same_matrix("H(q)", &lanes.mass_matrix(&ql), |r| arm.mass_matrix(&q[r]))?;
    same_matrix("bias", &lanes.bias(&ql, &qdl), |r| arm.bias(&q[r], &qd[r]))?;
    same_matrix("g(q)", &lanes.gravity(&ql), |r| arm.gravity(&q[r]))?;
    same_matrix(
        "inverse dynamics",
        &lanes.inverse_dynamics(&ql, &qdl, &taul),
        |r| arm.inverse_dynamics(&q[r], &qd[r], &tau[r]),
    )?;
    same_matrix(
        "forward dynamics",
        &lanes.forward_dynamics(&ql, &qdl, &taul),
        |r| arm.forward_dynamics(&q[r], &qd[r], &tau[r]),
    )
}

/// The arm property for one arm type: `check_arm` at both widths.
macro_rules! arm_lanes {
    ($arm:expr, $inputs:expr) => {{
        let (q, qd, tau) = &$inputs;
        let arm = &$arm;
        every_width!((0..W).collect::<Vec<_>>(), |ix| {
            let (a, b) = (ix[0], ix[0] + ix.len());
            check_arm::<L, _, _>(arm, (&q[a..b], &qd[a..b], &tau[a..b]))
        });
    }};
}

// ---------------------------------------------------------------------------------------
// 5. The law.

/// A law of random gains and shaping functions (α2 = 2α1/(α1 + 1)).
fn law(discretization: Discretization) -> impl Strategy<Value = ControlLaw<f64>> {
    (0.05f64..0.95, 0.1f64..10.0, shaping(), shaping()).prop_map(move |(alpha1, beta, phi, psi)| {
        ControlLaw {
            alpha1,
            alpha2: 2.0 * alpha1 / (alpha1 + 1.0),
            beta,
            phi,
            psi,
            discretization,
        }
    })
}

/// A lane's (q, q̇, a, η) as 8 numbers: q = [0, 1], q̇ = [2, 3], a = [4, 5], η = [6, 7].
fn measurement(x: &[f64; 8]) -> AgentMeasurement<f64, 2> {
    AgentMeasurement {
        q: Vector2::new(x[0], x[1]),
        qd: Vector2::new(x[2], x[3]),
        a: Vector2::new(x[4], x[5]),
        eta: Vector2::new(x[6], x[7]),
    }
}

/// Per lane r, `of(r)` packed.
fn pack_measurement<L: Real>(of: impl Fn(usize) -> [f64; 8]) -> AgentMeasurement<L, 2> {
    let xs: Vec<[f64; 8]> = (0..L::LANES).map(of).collect();
    let v = |i: usize| {
        Vector2::new(
            pack(xs.iter().map(|x| x[i])),
            pack(xs.iter().map(|x| x[i + 1])),
        )
    };
    AgentMeasurement {
        q: v(0),
        qd: v(2),
        a: v(4),
        eta: v(6),
    }
}

/// One lane of a law case: its own state, its neighbours' (or, where `copy`, its own again:
/// the sliding variables exactly 0) and the leader's (x0, v0, a0).
#[derive(Clone, Debug)]
struct LawLane {
    own: [f64; 8],
    neighbors: Vec<[f64; 8]>,
    copy: bool,
    leader: [f64; 6],
}

impl LawLane {
    fn neighbor(&self, j: usize) -> [f64; 8] {
        if self.copy {
            self.own
        } else {
            self.neighbors[j]
        }
    }
}

/// A law case: the law, h, the neighbours' weights, the pinning, and eight lanes.
type LawCase = (ControlLaw<f64>, f64, Vec<f64>, Option<f64>, Vec<LawLane>);

fn law_case(discretization: Discretization) -> impl Strategy<Value = LawCase> {
    let value = || prop_oneof![30 => -6.0f64..6.0, 3 => Just(0.0), 1 => edgy()];
    let weights = proptest::collection::vec(0.1f64..3.0, 0..=3);
    let pinning = proptest::option::of(0.1f64..3.0);
    let h = prop_oneof![Just(0.01), 0.001f64..0.05];
    (law(discretization), h, weights, pinning).prop_flat_map(move |(law, h, weights, pin)| {
        let n = weights.len();
        let lane = (
            proptest::array::uniform8(value()),
            proptest::collection::vec(proptest::array::uniform8(value()), n),
            proptest::bool::weighted(0.2),
            proptest::array::uniform6(value()),
        )
            .prop_map(|(own, neighbors, copy, leader)| LawLane {
                own,
                neighbors,
                copy,
                leader,
            });
        (
            Just(law),
            Just(h),
            Just(weights),
            Just(pin),
            proptest::collection::vec(lane, W),
        )
    })
}

fn check_law<L: Real>(arm: &Planar2<f64>, case: &LawCase, lanes: &[LawLane]) -> Checked {
    let (law, h, weights, pin, _) = case;
    let model = arm.to_lanes::<L>();
    let own = pack_measurement::<L>(|r| lanes[r].own);
    let neighbors: Vec<Neighbor<L, 2>> = (0..weights.len())
        .map(|j| Neighbor {
            weight: weights[j],
            state: pack_measurement(|r| lanes[r].neighbor(j)),
        })
        .collect();
    let leader_vec = |i: usize| {
        Vector2::new(
            pack(lanes.iter().map(|l| l.leader[i])),
            pack(lanes.iter().map(|l| l.leader[i + 1])),
        )
    };
    let leader = pin.map(|pinning| PinnedLeader {
        pinning,
        position: leader_vec(0),
        velocity: leader_vec(2),
        acceleration: leader_vec(4),
    });
    let got = agent_command(law, &model, &own, neighbors, leader.as_ref(), *h);
    let want: Vec<AgentCommand<f64, 2>> = lanes
        .iter()
        .map(|lane| {
            let neighbors = (0..weights.len()).map(|j| Neighbor {
                weight: weights[j],
                state: measurement(&lane.neighbor(j)),
            });
            let l = &lane.leader;
            let leader = pin.map(|pinning| PinnedLeader {
                pinning,
                position: Vector2::new(l[0], l[1]),
                velocity: Vector2::new(l[2], l[3]),
                acceleration: Vector2::new(l[4], l[5]),
            });
            agent_command(
                law,
                arm,
                &measurement(&lane.own),
                neighbors,
                leader.as_ref(),
                *h,
            )
        })
        .collect();
    same_matrix("torque", &got.torque, |r| want[r].torque)?;
    same_matrix("next estimate", &got.next_estimate, |r| {
        want[r].next_estimate
    })?;
    same_matrix("q̈_r", &got.reference_acceleration, |r| {
        want[r].reference_acceleration
    })
}

// ---------------------------------------------------------------------------------------
// 6. The integrators.

/// One period of every integrator: (integrator, h, sub-steps, lane that diverges).
fn integration() -> impl Strategy<Value = (Integrator, f64, u32, usize)> {
    (
        prop_oneof![
            3 => Just(Integrator::Rk4),
            1 => Just(Integrator::SemiImplicitEuler),
            1 => Just(Integrator::Euler)
        ],
        prop_oneof![Just(0.01), 0.001f64..0.05],
        1..=3u32,
        0..W,
    )
}

/// One period per lane, with the torque held and as a ramp τ + t·τ̇, from a given first
/// acceleration or not; lane `diverge` has q̇ multiplied by `boost` (huge): every lane, the
/// healthy ones included, must be the scalar run of its own inputs.
fn check_integrator<L: Real, A: ToLanes<M>, const M: usize>(
    arm: &A,
    (integrator, h, substeps): (Integrator, f64, u32),
    (q, qd, tau, slope): (
        PerLane<'_, M>,
        PerLane<'_, M>,
        PerLane<'_, M>,
        PerLane<'_, M>,
    ),
) -> Checked {
    let lanes = arm.lanes::<L>();
    let (tau_l, slope_l) = (pack_matrix::<L, M, 1>(tau), pack_matrix::<L, M, 1>(slope));
    for first in [false, true] {
        for ramp in [false, true] {
            let (mut ql, mut qdl) = (pack_matrix::<L, M, 1>(q), pack_matrix::<L, M, 1>(qd));
            let start = first.then(|| lanes.forward_dynamics(&ql, &qdl, &slope_l));
            integrate_torque_profile(
                integrator,
                &lanes,
                &mut ql,
                &mut qdl,
                |t| {
                    if ramp {
                        tau_l + slope_l * L::splat(t)
                    } else {
                        tau_l
                    }
                },
                start,
                h,
                substeps,
            );
            let scalar: Vec<_> = (0..L::LANES)
                .map(|r| {
                    let (mut q, mut qd) = (q[r], qd[r]);
                    let start = first.then(|| arm.forward_dynamics(&q, &qd, &slope[r]));
                    integrate_torque_profile(
                        integrator,
                        arm,
                        &mut q,
                        &mut qd,
                        |t| if ramp { tau[r] + slope[r] * t } else { tau[r] },
                        start,
                        h,
                        substeps,
                    );
                    (q, qd)
                })
                .collect();
            let what = format!("{integrator:?} ×{substeps}, first {first}, ramp {ramp}");
            same_matrix(&format!("{what}: q"), &ql, |r| scalar[r].0)?;
            same_matrix(&format!("{what}: q̇"), &qdl, |r| scalar[r].1)?;
        }
    }
    // The held torque's own entry point is the constant profile.
    let (mut ql, mut qdl) = (pack_matrix::<L, M, 1>(q), pack_matrix::<L, M, 1>(qd));
    integrate_held_torque(integrator, &lanes, &mut ql, &mut qdl, &tau_l, h, substeps);
    same_matrix("held torque: q", &ql, |r| {
        let (mut q, mut qd) = (q[r], qd[r]);
        integrate_held_torque(integrator, arm, &mut q, &mut qd, &tau[r], h, substeps);
        q
    })?;
    same_matrix("held torque: q̇", &qdl, |r| {
        let (mut q, mut qd) = (q[r], qd[r]);
        integrate_held_torque(integrator, arm, &mut q, &mut qd, &tau[r], h, substeps);
        qd
    })
}

/// (q, q̇, τ, τ̇) per lane, with lane `diverge`'s q̇ huge.
type IntegratorInputs<const M: usize> = (
    Vec<Vector<f64, M>>,
    Vec<Vector<f64, M>>,
    Vec<Vector<f64, M>>,
    Vec<Vector<f64, M>>,
);

fn integrator_inputs<const M: usize>() -> impl Strategy<Value = (IntegratorInputs<M>, f64)> {
    (
        (
            vectors::<M, _>(-7.0f64..7.0),
            vectors::<M, _>(-10.0f64..10.0),
            vectors::<M, _>(-50.0f64..50.0),
            vectors::<M, _>(-100.0f64..100.0),
        ),
        prop_oneof![Just(1e6), Just(1e150), 1e3f64..1e300],
    )
}

macro_rules! integrator_lanes {
    ($arm:expr, $inputs:expr, $setting:expr) => {{
        let ((q, mut qd, tau, slope), boost) = $inputs;
        let (integrator, h, substeps, diverge) = $setting;
        qd[diverge] *= boost;
        let arm = &$arm;
        every_width!((0..W).collect::<Vec<_>>(), |ix| {
            let (a, b) = (ix[0], ix[0] + ix.len());
            check_integrator::<L, _, _>(
                arm,
                (integrator, h, substeps),
                (&q[a..b], &qd[a..b], &tau[a..b], &slope[a..b]),
            )
        });
    }};
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn sgn_and_sig_are_lanewise(z in lanes(edgy()), kappa in lanes(prop_oneof![
        4 => 0.01f64..2.0, 1 => Just(1.0), 1 => Just(0.2), 1 => edgy()
    ])) {
        every_width!(z.iter().zip(&kappa).collect::<Vec<_>>(), |x| {
            let (z, k): (Vec<f64>, Vec<f64>) = x.iter().map(|(z, k)| (**z, **k)).unzip();
            check_sgn_sig::<L>(&z, &k)
        });
    }

    /// A mask's operations are each lane's bool operations, for masks built from arrays and
    /// from comparisons.
    #[test]
    fn masks_are_lanewise_bools(a in prop::array::uniform8(any::<bool>()),
                                b in prop::array::uniform8(any::<bool>()),
                                x in lanes(edgy()), y in lanes(edgy())) {
        let (ma, mb) = (Mask8::from_array(a), Mask8::from_array(b));
        prop_assert_eq!(ma.to_array(), a);
        let lanewise = |m: Mask8, f: &dyn Fn(usize) -> bool| -> Checked {
            for i in 0..8 {
                prop_assert_eq!(m.lane(i), f(i), "lane {}", i);
                prop_assert_eq!(m.to_array()[i], f(i), "lane {}", i);
            }
            prop_assert_eq!(m.any(), (0..8).any(f));
            prop_assert_eq!(m.all(), (0..8).all(f));
            Ok(())
        };
        lanewise(ma & mb, &|i| a[i] & b[i])?;
        lanewise(ma | mb, &|i| a[i] | b[i])?;
        lanewise(!ma, &|i| !a[i])?;
        lanewise(Mask8::splat(a[0]), &|_| a[0])?;
        let (vx, vy) = (<F64x8>::new(x), <F64x8>::new(y));
        lanewise(vx.lt(vy), &|i| x[i] < y[i])?;
        lanewise(vy.le(vx), &|i| y[i] <= x[i])?;
        lanewise(!vx.equal(vy), &|i| x[i] != y[i])?;
        lanewise(vx.is_finite(), &|i| x[i].is_finite())?;
        let picked = F64x8::select(Mask8::from_array(a), vx, vy);
        for i in 0..8 {
            let want = if a[i] { x[i] } else { y[i] };
            prop_assert_eq!(picked.0[i].to_bits(), want.to_bits());
        }
        let m4 = Mask4::from_array([a[0], a[1], a[2], a[3]]);
        prop_assert_eq!((!m4 | m4).all(), true);
        prop_assert_eq!((!m4 & m4).any(), false);
        prop_assert_eq!(m4.to_array(), [a[0], a[1], a[2], a[3]]);
    }

    #[test]
    fn shaping_is_lanewise(psi in shaping(), z in lanes(clamp_edges())) {
        every_width!(z, |z| check_shaping::<L>(&psi, z));
    }

    #[test]
    fn the_root_solve_is_lanewise((psi, k, alpha2, r) in root_case()) {
        every_width!(r, |r| check_root::<L>(&psi, k, alpha2, r));
    }

    /// An agent's joints solved together are each joint's solve alone: joints that stop
    /// at different iterations, one of them at r = 0 or NaN in some lanes.
    #[test]
    fn the_joints_root_solves_together_are_each_alone(
        (psi, k, alpha2, r0) in root_case(),
        r1 in lanes(prop_oneof![4 => -20.0f64..20.0, 1 => Just(0.0), 1 => edgy()]),
        r2 in lanes(-1e3f64..1e3),
    ) {
        check_joint_roots::<F64x8>(&psi, k, alpha2, [&r0, &r1, &r2])?;
        for h in [0..4, 4..8] {
            let part = [&r0[h.clone()], &r1[h.clone()], &r2[h]];
            check_joint_roots::<F64x4>(&psi, k, alpha2, part)?;
        }
    }

    /// The joints' sig(z)^κ computed together are each one's [`sig`].
    #[test]
    fn sig_of_the_joints_together_is_each_alone(
        z0 in lanes(edgy()),
        z1 in lanes(-50.0f64..50.0),
        kappa in prop_oneof![Just(0.2), Just(1.0 / 3.0), 0.01f64..2.0],
    ) {
        check_joint_sigs::<F64x8>([&z0, &z1], kappa)?;
        for h in [0..4, 4..8] {
            check_joint_sigs::<F64x4>([&z0[h.clone()], &z1[h]], kappa)?;
        }
    }
}

fn check_joint_roots<L: Real>(psi: &Shaping<f64>, k: f64, alpha2: f64, r: [&[f64]; 3]) -> Checked {
    let joints = r.map(|r| pack::<L>(r.iter().copied()));
    let together = velocity_root_argument_each(joints, k, alpha2, psi);
    for j in 0..3 {
        let alone = velocity_root_argument(joints[j], k, alpha2, psi);
        same("a joint's root", together[j], |l| alone.lane(l))?;
        same("a joint's root (scalar)", together[j], |l| {
            velocity_root_argument(r[j][l], k, alpha2, psi)
        })?;
    }
    Ok(())
}

fn check_joint_sigs<L: Real>(z: [&[f64]; 2], kappa: f64) -> Checked {
    let joints = z.map(|z| pack::<L>(z.iter().copied()));
    let together = sig_each(joints, L::splat(kappa));
    for j in 0..2 {
        same("sig of a joint", together[j], |l| sig(z[j][l], kappa))?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn planar2_is_lanewise(arm in planar2_strategy(), inputs in arm_inputs::<2>()) {
        arm_lanes!(arm, inputs);
    }

    #[test]
    fn planar_arm_is_lanewise(arm in planar_arm::<4>(), inputs in arm_inputs::<4>()) {
        arm_lanes!(arm, inputs);
    }

    #[test]
    fn serial_arm_is_lanewise(
        arm3 in serial_arm::<3>(),
        inputs3 in arm_inputs::<3>(),
        arm7 in serial_arm::<7>(),
        inputs7 in arm_inputs::<7>(),
    ) {
        arm_lanes!(arm3, inputs3);
        arm_lanes!(arm7, inputs7);
    }

    #[test]
    fn the_explicit_law_is_lanewise(
        arm in planar2_strategy(),
        case in law_case(Discretization::Explicit),
    ) {
        every_width!(case.4, |lanes| check_law::<L>(&arm, &case, lanes));
    }

    #[test]
    fn the_implicit_local_law_is_lanewise(
        arm in planar2_strategy(),
        case in law_case(Discretization::ImplicitLocal),
    ) {
        every_width!(case.4, |lanes| check_law::<L>(&arm, &case, lanes));
    }

    #[test]
    fn planar2_integration_is_lanewise(
        arm in planar2_strategy(),
        inputs in integrator_inputs::<2>(),
        setting in integration(),
    ) {
        integrator_lanes!(arm, inputs, setting);
    }

    #[test]
    fn serial_integration_is_lanewise(
        arm in serial_arm::<3>(),
        inputs in integrator_inputs::<3>(),
        setting in integration(),
    ) {
        integrator_lanes!(arm, inputs, setting);
    }
}

// ---------------------------------------------------------------------------------------
// 7. A whole batch of the paper's team.

/// The paper's team in 8 lanes, lane r started where run r of seed 5 starts (lane
/// `diverge` with agent 2's q̇ = (1e6, −1e6)), stepped 50 periods next to the 8 scalar
/// runs: every lane's q, q̇, a and errors have the bits of its run's, and the mask flags
/// exactly the lanes whose run has left the finite numbers.
fn batch_matches_its_runs(discretization: Discretization, diverge: Option<usize>) {
    let mut runs: Vec<PaperSim> = (0..W)
        .map(|r| {
            let mut sim = paper_sim(discretization, 0.01);
            draw_initial(&mut sim, 5, r as u64);
            if diverge == Some(r) {
                sim.state_mut().1[2] = Vector2::new(1e6, -1e6);
            }
            sim
        })
        .collect();
    let mut batch = paper_batch::<F64x8>(discretization, &runs);
    let mut finite = [true; W];
    for k in 0..50 {
        let (errors, mask) = batch.step();
        for (r, run) in runs.iter_mut().enumerate() {
            finite[r] = run.step().is_ok();
            let what = format!("{discretization:?}, period {k}, lane {r}");
            assert_eq!(mask.lane(r), finite[r], "{what}: mask");
            let lane = |v: &[Vector2<F64x8>]| -> Vec<Vector2<f64>> {
                v.iter().map(|x| x.map(|y| y.lane(r))).collect()
            };
            for (name, got, want) in [
                ("q", batch.q(), run.q()),
                ("q̇", batch.qd(), run.qd()),
                ("a", batch.a(), run.a()),
            ] {
                for (i, (g, w)) in lane(got).iter().zip(want).enumerate() {
                    same_matrix(&format!("{what}: {name} of agent {i}"), g, |_| *w).unwrap();
                }
            }
            let want = run.errors().values();
            for (m, e) in errors.values().iter().enumerate() {
                same(&format!("{what}: error {m}"), e.lane(r), |_| want[m]).unwrap();
            }
        }
    }
    let expected: [bool; W] = core::array::from_fn(|r| diverge != Some(r));
    assert_eq!(
        finite, expected,
        "{discretization:?}: the lanes left finite"
    );
}

#[test]
fn a_batch_in_lanes_is_its_runs() {
    for discretization in [Discretization::Explicit, Discretization::ImplicitLocal] {
        batch_matches_its_runs(discretization, None);
    }
}

#[test]
fn a_diverging_lane_leaves_the_others_alone() {
    for discretization in [Discretization::Explicit, Discretization::ImplicitLocal] {
        batch_matches_its_runs(discretization, Some(3));
    }
}
