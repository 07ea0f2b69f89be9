//! The per-agent law (docs/model.md#control-law, #discretisations): the implicit root solve, both discretisations against a
//! re-derivation of eqs. 1.5–1.8 written here (with its own bisection root), and the
//! distributed-ness of `agent_command`.

use mms_core::*;
use nalgebra::Vector2;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

type V = Vector2<f64>;

// ---------------------------------------------------------------------------------------
// Independent reference computations.

fn ref_sig(z: f64, kappa: f64) -> f64 {
    if z == 0.0 {
        0.0
    } else {
        z.abs().powf(kappa).copysign(z)
    }
}

fn ref_shape(kind: u8, gain: f64, z: f64) -> f64 {
    match kind {
        0 => gain * z,
        1 => gain * z.tanh(),
        _ => gain * z.clamp(-1.0, 1.0),
    }
}

fn shaping(kind: u8, gain: f64) -> Shaping<f64> {
    match kind {
        0 => Shaping::linear(gain),
        1 => Shaping::tanh(gain),
        _ => Shaping::sat(gain),
    }
}

/// The root of f(x) = x + k ψ(sig(x)^α2) − r by bisection over floats in x itself, down to
/// adjacent floats (so x is found to its own precision, however small it is next to r).
fn ref_root(r: f64, k: f64, alpha2: f64, kind: u8, gain: f64) -> f64 {
    let f = |x: f64| x + k * ref_shape(kind, gain, ref_sig(x, alpha2)) - r.abs();
    let (mut lo, mut hi) = (0.0f64, r.abs());
    for _ in 0..5000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 { hi = mid } else { lo = mid }
    }
    let x = if f(hi).abs() < f(lo).abs() { hi } else { lo };
    x.copysign(r)
}

/// A test agent's situation: own state, neighbours (w, state), the leader if pinned.
#[derive(Clone, Debug)]
struct Case {
    own: AgentMeasurement<f64, 2>,
    neighbors: Vec<Neighbor<f64, 2>>,
    leader: Option<PinnedLeader<f64, 2>>,
    law: ControlLaw<f64>,
    kinds: (u8, u8),
    h: f64,
}

/// Eqs. 1.5–1.8 and docs/model.md#sampled-data-stepping, re-derived: returns (q̈_r, a⁺).
fn reference_law(c: &Case) -> (V, V) {
    let own = &c.own;
    let (mut sq, mut sv, mut sa, mut d) = (V::zeros(), V::zeros(), V::zeros(), 0.0);
    for nb in &c.neighbors {
        let j = &nb.state;
        sq += nb.weight * ((own.q - own.eta) - (j.q - j.eta));
        sv += nb.weight * (own.qd - j.qd);
        sa += nb.weight * (own.a - j.a);
        d += nb.weight;
    }
    if let Some(l) = &c.leader {
        sq += l.pinning * (own.q - own.eta - l.position);
        sv += l.pinning * (own.qd - l.velocity);
        sa += l.pinning * (own.a - l.acceleration);
        d += l.pinning;
    }
    let law = &c.law;
    let (phi_gain, psi_gain) = (law.phi.gain(), law.psi.gain());
    let (mut qdd, mut next) = (V::zeros(), V::zeros());
    for k in 0..2 {
        let f = ref_shape(c.kinds.0, phi_gain, ref_sig(sq[k], law.alpha1));
        match law.discretization {
            Discretization::Explicit => {
                qdd[k] = own.a[k] - f - ref_shape(c.kinds.1, psi_gain, ref_sig(sv[k], law.alpha2));
                let sgn = if sa[k] > 0.0 {
                    1.0
                } else if sa[k] < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                next[k] = own.a[k] - c.h * law.beta * sgn;
            }
            Discretization::ImplicitLocal => {
                let gain = c.h * d;
                let x = ref_root(sv[k] - gain * f, gain, law.alpha2, c.kinds.1, psi_gain);
                qdd[k] = own.a[k] - f - ref_shape(c.kinds.1, psi_gain, ref_sig(x, law.alpha2));
                next[k] = if d > 0.0 {
                    let u = (sa[k] / (d * c.h * law.beta)).clamp(-1.0, 1.0);
                    own.a[k] - c.h * law.beta * u
                } else {
                    own.a[k]
                };
            }
        }
    }
    (qdd, next)
}

fn command(c: &Case) -> AgentCommand<f64, 2> {
    agent_command(
        &c.law,
        &Planar2::uniform(),
        &c.own,
        c.neighbors.iter().copied(),
        c.leader.as_ref(),
        c.h,
    )
}

fn close_vec(a: &V, b: &V, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
}

// ---------------------------------------------------------------------------------------
// Strategies.

fn v2(r: f64) -> impl Strategy<Value = V> {
    (-r..r, -r..r).prop_map(|(a, b)| V::new(a, b))
}

fn measurement() -> impl Strategy<Value = AgentMeasurement<f64, 2>> {
    (v2(6.0), v2(6.0), v2(6.0), v2(3.0)).prop_map(|(q, qd, a, eta)| AgentMeasurement {
        q,
        qd,
        a,
        eta,
    })
}

fn case(discretization: Discretization) -> impl Strategy<Value = Case> {
    (
        measurement(),
        proptest::collection::vec((0.1f64..3.0, measurement()), 0..5),
        proptest::option::of((0.1f64..3.0, v2(30.0), v2(5.0), v2(1.0))),
        (
            0.05f64..0.95,
            0.5f64..10.0,
            (0u8..3, 0u8..3),
            (1.0f64..200.0, 1.0f64..200.0),
        ),
        1e-4f64..0.05,
    )
        .prop_map(
            move |(own, nbs, leader, (alpha1, beta, kinds, gains), h)| Case {
                own,
                neighbors: nbs
                    .into_iter()
                    .map(|(weight, state)| Neighbor { weight, state })
                    .collect(),
                leader: leader.map(|(pinning, position, velocity, acceleration)| PinnedLeader {
                    pinning,
                    position,
                    velocity,
                    acceleration,
                }),
                law: ControlLaw {
                    alpha1,
                    alpha2: 2.0 * alpha1 / (alpha1 + 1.0),
                    beta,
                    phi: shaping(kinds.0, gains.0),
                    psi: shaping(kinds.1, gains.1),
                    discretization,
                },
                kinds,
                h,
            },
        )
}

fn either_case() -> impl Strategy<Value = Case> {
    prop_oneof![
        case(Discretization::Explicit),
        case(Discretization::ImplicitLocal)
    ]
}

// ---------------------------------------------------------------------------------------
// The root solve.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn velocity_root_solves_its_equation(
        log_r in -12.0f64..4.0,
        negative in any::<bool>(),
        log_k in -4.0f64..2.0,
        alpha2 in 0.02f64..0.99,
        kind in 0u8..3,
        log_gain in -1.0f64..3.0,
    ) {
        let r = if negative { -(10f64.powf(log_r)) } else { 10f64.powf(log_r) };
        let (k, gain) = (10f64.powf(log_k), 10f64.powf(log_gain));
        let psi = shaping(kind, gain);
        let (x, y) = solve_velocity_root(r, k, alpha2, &psi);
        prop_assert!(x.is_finite() && y.is_finite());
        // The residual of the equation as docs/model.md#discretisations writes it, with sig(x)^α2 formed here —
        // as long as x is a normal float. With α2 small, x = |y|^{1/α2} can lie below the
        // smallest float (r = 1e-11, k = 1, α2 = 0.02: x ≈ 1e-550) and rounds to 0; the
        // equation then holds through y, which the law uses.
        let normal = x.abs() >= 1e-290;
        let sx = if normal { ref_sig(x, alpha2) } else { y };
        let residual = x + k * ref_shape(kind, gain, sx) - r;
        prop_assert!(residual.abs() <= 1e-12 * r.abs(), "r = {r}, x = {x}, y = {y}, residual {residual}");
        prop_assert!(x.abs() <= r.abs(), "|x| = {} > |r| = {}", x.abs(), r.abs());
        prop_assert!(x == 0.0 || x.signum() == r.signum());
        prop_assert!(y != 0.0 && y.signum() == r.signum());
        // y is sig(x)^α2, returned so the caller need not raise x again.
        if normal {
            prop_assert!((y - ref_sig(x, alpha2)).abs() <= 1e-12 * y.abs(), "y {y} vs sig(x) {}", ref_sig(x, alpha2));
        }
        // And it is the root the bisection here finds.
        let xb = ref_root(r, k, alpha2, kind, gain);
        prop_assert!((x - xb).abs() <= 1e-12 * x.abs().max(xb.abs()) + 1e-300, "x {x} vs {xb}");
    }
}

#[test]
fn velocity_root_degenerate_cases() {
    let psi = Shaping::<f64>::linear(100.0);
    assert_eq!(solve_velocity_root(0.0, 1.0, 1.0 / 3.0, &psi), (0.0, 0.0));
    let (x, y) = solve_velocity_root(-8.0, 0.0, 1.0 / 3.0, &psi);
    assert_eq!(x, -8.0);
    assert!((y + 2.0).abs() < 1e-15);
    // x + 2 sig(x)^{1/2} = 3 with linear ψ, c = 1, k = 2: √x = 1, x = 1.
    let (x, _) = solve_velocity_root(3.0f64, 2.0, 0.5, &Shaping::linear(1.0));
    assert!((x - 1.0).abs() < 1e-15, "{x}");
    // ψ saturated at the root: x + k c = r.
    let (x, _) = solve_velocity_root(10.0f64, 1.0, 0.5, &Shaping::sat(2.0));
    assert!((x - 8.0).abs() < 1e-14, "{x}");
}

// ---------------------------------------------------------------------------------------
// The law.

proptest! {
    #[test]
    fn agent_command_matches_the_rederived_law(c in either_case()) {
        let cmd = command(&c);
        let (qdd, next) = reference_law(&c);
        prop_assert!(close_vec(&cmd.reference_acceleration, &qdd, 1e-9),
            "q̈_r {} vs reference {}", cmd.reference_acceleration, qdd);
        prop_assert!(close_vec(&cmd.next_estimate, &next, 1e-12),
            "a⁺ {} vs reference {}", cmd.next_estimate, next);
        // τ = H q̈_r + C q̇ + g (eq. 1.6), with the matrices.
        let arm = Planar2::<f64>::uniform();
        let tau = arm.mass_matrix(&c.own.q) * cmd.reference_acceleration
            + arm.coriolis(&c.own.q, &c.own.qd) * c.own.qd
            + arm.gravity(&c.own.q);
        prop_assert!(close_vec(&cmd.torque, &tau, 1e-12));
    }

    #[test]
    fn zero_weight_neighbour_is_no_neighbour(c in either_case(), extra in measurement(), at in 0usize..5) {
        let base = command(&c);
        let mut with = c.clone();
        let at = at.min(with.neighbors.len());
        with.neighbors.insert(at, Neighbor { weight: 0.0, state: extra });
        prop_assert_eq!(command(&with), base);
    }

    #[test]
    fn neighbour_order_does_not_matter(c in either_case(), seed in any::<u64>()) {
        let base = command(&c);
        let mut shuffled = c.clone();
        // A seeded Fisher-Yates shuffle.
        let mut s = seed | 1;
        for i in (1..shuffled.neighbors.len()).rev() {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            shuffled.neighbors.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let cmd = command(&shuffled);
        prop_assert!(close_vec(&cmd.reference_acceleration, &base.reference_acceleration, 1e-12));
        prop_assert!(close_vec(&cmd.next_estimate, &base.next_estimate, 1e-12));
        prop_assert!(close_vec(&cmd.torque, &base.torque, 1e-12));
    }

    /// Splitting a neighbour of weight w into two of weights w/2 with the same state changes
    /// only rounding: the law is linear in the weights through s_q, s_v, s_a and d_i.
    #[test]
    fn weights_enter_only_through_the_sums(c in either_case()) {
        if c.neighbors.is_empty() {
            return Ok(());
        }
        let base = command(&c);
        let mut split = c.clone();
        let first = split.neighbors[0];
        split.neighbors[0].weight = 0.5 * first.weight;
        split.neighbors.push(Neighbor { weight: 0.5 * first.weight, state: first.state });
        let cmd = command(&split);
        prop_assert!(close_vec(&cmd.reference_acceleration, &base.reference_acceleration, 1e-9));
        prop_assert!(close_vec(&cmd.next_estimate, &base.next_estimate, 1e-12));
    }

    /// With d_i = 0 (no neighbours, unpinned) both discretisations reduce to q̈_r = a_i,
    /// a⁺ = a_i.
    #[test]
    fn isolated_agent_same_under_both_discretizations(c in case(Discretization::Explicit)) {
        let mut c = c;
        c.neighbors.clear();
        c.leader = None;
        let explicit = command(&c);
        c.law.discretization = Discretization::ImplicitLocal;
        let implicit = command(&c);
        prop_assert_eq!(explicit, implicit);
        prop_assert_eq!(explicit.reference_acceleration, c.own.a);
        prop_assert_eq!(explicit.next_estimate, c.own.a);
    }

    /// The implicit estimator update is the explicit one whenever |s_a,k| ≥ d_i h β (the
    /// clamp is active), and the implicit velocity term tends to the explicit one as h → 0.
    #[test]
    fn implicit_local_tends_to_explicit(c in case(Discretization::Explicit)) {
        let mut c = c;
        let explicit_small_h = { let mut e = c.clone(); e.h = 1e-12; command(&e) };
        c.law.discretization = Discretization::ImplicitLocal;
        c.h = 1e-12;
        let implicit = command(&c);
        // s_a is O(1) here, so d h β ≪ |s_a| and the clamp is at ±1.
        prop_assert_eq!(implicit.next_estimate, explicit_small_h.next_estimate);
        prop_assert!(close_vec(&implicit.reference_acceleration,
            &explicit_small_h.reference_acceleration, 1e-6));
    }
}

/// An agent and its neighbours exactly on the formation around the leader, with dyadic
/// values so that every s is exactly 0: q̈_r = a0 and a⁺ = a0, under both schemes.
#[test]
fn on_formation_at_the_leader_the_command_is_the_leader_acceleration() {
    let x0 = V::new(1.5, -2.25);
    let v0 = V::new(0.75, 0.125);
    let a0 = V::new(-0.5, 0.0625);
    let leader = PinnedLeader {
        pinning: 1.0,
        position: x0,
        velocity: v0,
        acceleration: a0,
    };
    let agent = |eta: V| AgentMeasurement {
        q: x0 + eta,
        qd: v0,
        a: a0,
        eta,
    };
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        for (own_eta, nb_etas) in [
            (V::zeros(), vec![]),
            (
                V::new(0.5, 0.25),
                vec![V::new(-1.0, 2.0), V::new(0.125, -0.5)],
            ),
        ] {
            let law = ControlLaw {
                alpha1: 0.2,
                alpha2: 1.0 / 3.0,
                beta: 4.0,
                phi: Shaping::linear(100.0),
                psi: Shaping::linear(100.0),
                discretization: disc,
            };
            let own = agent(own_eta);
            let neighbors = nb_etas.iter().map(|&e| Neighbor {
                weight: 1.0,
                state: agent(e),
            });
            let arm = Planar2::<f64>::uniform();
            let cmd = agent_command(&law, &arm, &own, neighbors, Some(&leader), 0.01);
            assert_eq!(cmd.reference_acceleration, a0, "{disc:?}");
            assert_eq!(cmd.next_estimate, a0, "{disc:?}");
            let tau = arm.inverse_dynamics(&own.q, &own.qd, &a0);
            assert_eq!(cmd.torque, tau);
        }
    }
}

/// An unpinned agent does not use the leader even if one is offered with p = 0 by a caller
/// that always passes it: `Some` with pinning 0 is the same as `None`.
#[test]
fn leader_with_zero_pinning_is_no_leader() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    for _ in 0..200 {
        let c = either_case().new_tree(&mut runner).unwrap().current();
        let mut a = c.clone();
        a.leader = None;
        let mut b = c.clone();
        b.leader = Some(PinnedLeader {
            pinning: 0.0,
            position: V::new(7.0, -3.0),
            velocity: V::new(1.0, 2.0),
            acceleration: V::new(0.5, 0.5),
        });
        assert_eq!(command(&a), command(&b));
    }
}
