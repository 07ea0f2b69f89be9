//! Initial states: deterministic in (seed, run), explicit arrays copied, the JSON form; and
//! the estimator's worst-case settling bound over the initial box.

use mms_scenario::{InitialState, InitialValueSpec, Scenario};
use serde_json::json;

#[test]
fn same_seed_and_run_give_the_same_state() {
    let s = Scenario::paper();
    assert_eq!(s.initial_state(1, 7), s.initial_state(1, 7));
    assert_ne!(s.initial_state(1, 7), s.initial_state(1, 8));
    assert_ne!(s.initial_state(1, 7), s.initial_state(2, 7));
    let x = s.initial_state(1, 0);
    assert_eq!((x.agents, x.joints), (6, 2));
    assert_eq!((x.q.len(), x.qd.len(), x.a.len()), (12, 12, 12));
    assert_ne!(x.q, x.qd);
    assert_ne!(x.qd, x.a);
    for e in x.q.iter().chain(&x.qd).chain(&x.a) {
        assert!((-6.0..6.0).contains(e));
    }
}

#[test]
fn uniform_parts_are_the_cores_streams() {
    let s = Scenario::paper();
    let x = s.initial_state(3, 4);
    let mut q = vec![nalgebra::Vector2::zeros(); 6];
    mms_core::uniform_fill(
        &mut mms_core::initial_rng(3, 4, mms_core::InitialStream::Positions),
        -6.0,
        6.0,
        &mut q,
    );
    assert_eq!(x.q, mms_scenario::flatten(&q));
    let mut a = vec![nalgebra::Vector2::zeros(); 6];
    mms_core::uniform_fill(
        &mut mms_core::initial_rng(3, 4, mms_core::InitialStream::Estimates),
        -6.0,
        6.0,
        &mut a,
    );
    assert_eq!(x.a, mms_scenario::flatten(&a));
}

#[test]
fn explicit_arrays_are_copied_and_do_not_shift_the_other_streams() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/explicit-initial.json");
    let s = Scenario::from_path(&path).expect("valid");
    let x = s.initial_state(1, 0);
    assert_eq!(x, s.initial_state(9, 9));
    assert_eq!(x.q[0..2], [1.0, -2.0]);
    assert_eq!(x.a[10..12], [3.0, 0.0]);

    let mixed = Scenario::from_json_with_overrides(
        mms_scenario::PAPER_JSON,
        &["initial.q=[[0,0],[0,0],[0,0],[0,0],[0,0],[1,1]]".to_owned()],
    )
    .expect("valid");
    let paper = Scenario::paper();
    let (m, p) = (mixed.initial_state(1, 2), paper.initial_state(1, 2));
    assert_eq!(m.q[10..12], [1.0, 1.0]);
    assert_eq!((m.qd, m.a), (p.qd, p.a));
}

#[test]
fn initial_state_json_round_trips_with_paths_in_errors() {
    let x = Scenario::paper().initial_state(1, 0);
    let v = x.to_json_value();
    assert_eq!(serde_json::to_value(&x).expect("serialises"), v);
    assert_eq!(InitialState::from_json_value(&v, 6, 2).expect("valid"), x);

    let mut bad = v.clone();
    bad["q"][2] = json!([1, 2, 3]);
    let e = InitialState::from_json_value(&bad, 6, 2).expect_err("invalid");
    assert_eq!(e.to_string(), "q[2]: expected 2 coordinates, got 3");
    let e = InitialState::from_json_value(&v, 5, 2).expect_err("invalid");
    assert_eq!(e.to_string(), "q: expected 5 rows (agents), got 6");
    let mut bad = v.clone();
    bad["a"][0][1] = json!("x");
    assert_eq!(
        InitialState::from_json_value(&bad, 6, 2)
            .expect_err("invalid")
            .path(),
        Some("a[0][1]")
    );
    let mut bad = v;
    bad["tau"] = json!([]);
    assert_eq!(
        InitialState::from_json_value(&bad, 6, 2)
            .expect_err("invalid")
            .to_string(),
        "(root): unknown field \"tau\", expected one of q, qd, a"
    );
}

#[test]
fn worst_bound_is_exact_on_the_vertices_and_above_every_draw() {
    let s = Scenario::paper();
    let f = s.facts();
    assert!(f.worst_estimator_bound_exact);
    let worst = f.worst_estimator_bound.expect("A1 and A2 hold");
    for run in 0..500 {
        let a = s.initial_state(s.sweep.seed, run).a;
        let t = s.estimator_bound(&a).expect("A1 and A2 hold");
        assert!(t > 0.0 && t <= worst, "run {run}: {t} > {worst}");
    }
    // Brute force over all 2^12 vertices of the box.
    let mut best = 0.0f64;
    for bits in 0u32..(1 << 12) {
        let a: Vec<f64> = (0..12)
            .map(|b| if bits >> b & 1 == 1 { 6.0 } else { -6.0 })
            .collect();
        best = best.max(s.estimator_bound(&a).expect("bound"));
    }
    assert!((best - worst).abs() <= 1e-9 * worst, "{best} vs {worst}");
    // Wrong length: no bound.
    assert_eq!(s.estimator_bound(&[0.0, 0.0]), None);
}

#[test]
fn worst_bound_of_a_large_network_is_an_upper_bound() {
    let n = 24;
    let edges: Vec<serde_json::Value> = (0..n - 1).map(|i| json!([i, i + 1])).collect();
    let mut pinning = vec![0.0; n];
    pinning[0] = 1.0;
    let offsets = vec![json!([0, 0]); n];
    let text = json!({
        "name": "chain", "agents": {"count": n, "model": {"type": "planar2", "m1": 1, "m2": 1, "l1": 1, "l2": 1,
            "lc1": 0.5, "lc2": 0.5, "i1": 0.1, "i2": 0.1, "g": 9.81}},
        "graph": {"edges": edges, "pinning": pinning},
        "leader": {"type": "circle", "radius": 1, "omega": 0.1},
        "formations": [{"offsets": offsets}],
        "controller": {"alpha1": 0.5, "beta": 1, "phi": {"type": "linear", "gain": 1}, "psi": {"type": "linear", "gain": 1}},
        "simulation": {"dt": 0.01, "duration": 1},
        "initial": {"q": {"uniform": [-1, 1]}, "qd": {"uniform": [-1, 1]}, "a": {"uniform": [-2, 3]}},
        "settle": {"formation": 0.1, "centroid": 0.1, "velocity": 0.1, "estimator": 0.1, "tracking": 0.1},
        "sweep": {"runs": 1, "seed": 0}
    })
    .to_string();
    let s = Scenario::from_json(&text).expect("valid");
    assert_eq!(
        s.initial.a,
        InitialValueSpec::Uniform {
            low: -2.0,
            high: 3.0
        }
    );
    let f = s.facts();
    assert!(!f.worst_estimator_bound_exact);
    let worst = f.worst_estimator_bound.expect("A1 and A2 hold");
    for run in 0..200 {
        let t = s
            .estimator_bound(&s.initial_state(5, run).a)
            .expect("bound");
        assert!(t <= worst);
    }
    let corner: Vec<f64> = (0..2 * n)
        .map(|b| if (b / 2) % 2 == 0 { 3.0 } else { -2.0 })
        .collect();
    assert!(s.estimator_bound(&corner).expect("bound") <= worst);
}

fn paper_with(overrides: &[&str]) -> Scenario {
    let overrides: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &overrides).expect("valid")
}

/// One range per joint draws joint j of every agent on its own range from the same stream:
/// equal ranges are the single range bit for bit, and the form survives the canonical JSON.
#[test]
fn per_joint_ranges_draw_each_joint_on_its_own() {
    let paper = Scenario::paper();
    let same = paper_with(&["initial.q={\"uniform\": [[-6, 6], [-6, 6]]}"]);
    assert_eq!(
        same.initial.q,
        InitialValueSpec::PerJoint(vec![(-6.0, 6.0); 2])
    );
    for run in 0..5 {
        assert_eq!(same.initial_state(1, run), paper.initial_state(1, run));
    }
    let split = paper_with(&[
        "initial.q={\"uniform\": [[-0.1, 0.1], [2, 3]]}",
        "initial.a={\"uniform\": [[0, 0], [-6, 6]]}",
    ]);
    for run in 0..50 {
        let x = split.initial_state(1, run);
        for row in x.q.chunks(2) {
            assert!(
                (-0.1..0.1).contains(&row[0]) && (2.0..3.0).contains(&row[1]),
                "{row:?}"
            );
        }
        assert!(x.a.chunks(2).all(|row| row[0] == 0.0));
        // q's stream is unchanged: the same u, scaled into each joint's range.
        let p = paper.initial_state(1, run);
        for (k, (&q, &q_paper)) in x.q.iter().zip(&p.q).enumerate() {
            let u = (q_paper + 6.0) / 12.0;
            let (low, high) = if k % 2 == 0 { (-0.1, 0.1) } else { (2.0, 3.0) };
            assert!((q - (low + (high - low) * u)).abs() < 1e-12);
        }
    }
    let back = Scenario::from_value(split.to_value()).expect("round trip");
    assert_eq!(back.initial, split.initial);
    assert_eq!(
        split.to_value()["initial"]["q"],
        json!({"uniform": [[-0.1, 0.1], [2.0, 3.0]]})
    );
}

/// With one range per joint the worst-case bound is still the maximum over the box's
/// vertices, brute-forced here, and is above every draw.
#[test]
fn the_worst_bound_takes_each_joints_own_range() {
    let s = paper_with(&["initial.a={\"uniform\": [[-1, 5], [-6, 2]]}"]);
    let f = s.facts();
    assert!(f.worst_estimator_bound_exact);
    let worst = f.worst_estimator_bound.expect("A1 and A2 hold");
    let mut best = 0.0f64;
    for bits in 0u32..(1 << 12) {
        let a: Vec<f64> = (0..12)
            .map(|b| match (b % 2, bits >> b & 1) {
                (0, 1) => 5.0,
                (0, _) => -1.0,
                (_, 1) => 2.0,
                _ => -6.0,
            })
            .collect();
        best = best.max(s.estimator_bound(&a).expect("bound"));
    }
    assert!((best - worst).abs() <= 1e-9 * worst, "{best} vs {worst}");
    for run in 0..200 {
        assert!(s.estimator_bound(&s.initial_state(1, run).a).unwrap() <= worst);
    }
    // Narrower than the paper's [-6, 6] in both joints: a smaller bound.
    assert!(worst < Scenario::paper().facts().worst_estimator_bound.unwrap());
}
