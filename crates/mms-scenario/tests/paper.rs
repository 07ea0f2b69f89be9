//! `scenarios/paper.json` is the file docs/scenario.md shows and yields exactly the numbers of
//! docs/model.md.

use mms_scenario::{DwellInterval, InitialValueSpec, LeaderSpec, Scenario};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn paper_json_is_the_example_of_docs_scenario_md() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenario.md");
    let doc = std::fs::read_to_string(&path).expect("docs/scenario.md");
    let open = doc.find("```json\n").expect("json block") + "```json\n".len();
    let close = doc[open..].find("```").expect("end of block") + open;
    let from_doc: serde_json::Value =
        serde_json::from_str(&doc[open..close]).expect("the documented JSON parses");
    let file: serde_json::Value =
        serde_json::from_str(mms_scenario::PAPER_JSON).expect("paper.json parses");
    assert_eq!(file, from_doc);
}

#[test]
fn paper_numbers() {
    let s = Scenario::paper();
    assert_eq!(s.agents(), 6);
    assert_eq!(s.joints(), 2);
    assert!(close(s.alpha2(), 1.0 / 3.0, 1e-15));
    assert_eq!(s.periods(), 5000);
    assert_eq!(s.tolerances(), [0.05; 5]);
    assert_eq!(s.settle_window(), mms_scenario::DEFAULT_SETTLE_WINDOW);
    assert_eq!(s.settle_window(), 1.0);
    assert_eq!(s.sweep.runs, 1000);
    assert_eq!(s.sweep.seed, 1);
    assert_eq!(
        s.initial.q,
        InitialValueSpec::Uniform {
            low: -6.0,
            high: 6.0
        }
    );
    assert!(matches!(s.leader, LeaderSpec::Circle { radius, .. } if radius == 30.0));

    let f = s.facts();
    assert_eq!((f.n, f.m), (6, 2));
    assert!(close(f.alpha1, 0.2, 0.0) && close(f.beta, 4.0, 0.0));
    // sup‖ȧ0‖ = R ω³ = 30 (0.05π)³.
    assert!(close(
        f.jerk_sup,
        30.0 * (0.05 * core::f64::consts::PI).powi(3),
        1e-15
    ));
    assert!(close(f.jerk_sup, 0.1163, 5e-5));
    assert_eq!(f.graph_intervals.len(), 1);
    let g = &f.graph_intervals[0];
    assert_eq!((g.start, g.end), (0.0, None));
    assert!(g.unreachable.is_empty());
    let want = [0.268, 0.382, 1.0, 1.0, 2.618, 3.732];
    assert_eq!(g.eigenvalues.len(), 6);
    for (got, want) in g.eigenvalues.iter().zip(want) {
        assert!(close(*got, want, 5e-4), "{:?}", g.eigenvalues);
    }
    // Exactly: 2 − √3, (3 − √5)/2, 1, 1, (3 + √5)/2, 2 + √3.
    assert!(close(g.lambda_min, 2.0 - 3f64.sqrt(), 1e-12));
    assert!(close(g.lambda_max, 2.0 + 3f64.sqrt(), 1e-12));
    assert_eq!(
        f.dwell_intervals,
        vec![
            DwellInterval {
                start: 0.0,
                end: 15.0
            },
            DwellInterval {
                start: 15.0,
                end: 35.0
            },
            DwellInterval {
                start: 35.0,
                end: 50.0
            },
        ]
    );
    assert!(f.worst_estimator_bound_exact);
    assert!(f.worst_estimator_bound.is_some_and(|t| t > 0.0));
    assert!(f.warnings.is_empty());
}

#[test]
fn paper_builds_the_core_parts() {
    let s = Scenario::paper();
    let law = s.control_law();
    assert!(close(law.alpha2, 1.0 / 3.0, 1e-15));
    assert_eq!(law.beta, 4.0);
    assert_eq!(law.discretization, mms_core::Discretization::Explicit);
    assert_eq!(s.stepping().dt, 0.01);
    assert_eq!(s.stepping().integrator, mms_core::Integrator::Rk4);
    let mms_scenario::ArmSpec::Planar2(arm) = s.agents.arm(0) else {
        panic!("the paper's agents are planar2 arms");
    };
    assert_eq!(arm.model(), mms_core::Planar2::uniform());
    // The formation in force at t = 15 (1500 × 0.01) is F1: agent 0 at (2, √3).
    let formations = s.formation_schedule::<2>();
    let view = formations.view();
    assert_eq!(view.switching.piece_at(15.0, 0.01), 1);
    assert_eq!(view.switching.piece_at(14.99, 0.01), 0);
    assert_eq!(view.at(15.0, 0.01)[0][0], 2.0);
}

#[test]
fn paper_to_value_is_the_file_up_to_number_types() {
    let s = Scenario::paper();
    let mut canonical = s.to_value();
    // The defaults the file leaves out (the leader's center and joints, settle.window), and the first format's `model` written as `arm`.
    assert_eq!(canonical["leader"]["center"], serde_json::json!([0.0, 0.0]));
    assert_eq!(canonical["leader"]["joints"], serde_json::json!([0, 1]));
    let leader = canonical["leader"].as_object_mut().expect("object");
    leader.remove("center");
    leader.remove("joints");
    assert_eq!(canonical["settle"]["window"], serde_json::json!(1.0));
    canonical["settle"]
        .as_object_mut()
        .expect("object")
        .remove("window");
    let agents = canonical["agents"].as_object_mut().expect("object");
    let arm = agents.remove("arm").expect("arm");
    agents.insert("model".to_owned(), arm);
    let file: serde_json::Value = serde_json::from_str(mms_scenario::PAPER_JSON).expect("parses");
    // Same keys everywhere, same numbers as f64.
    fn same(a: &serde_json::Value, b: &serde_json::Value) -> bool {
        use serde_json::Value::*;
        match (a, b) {
            (Number(x), Number(y)) => x.as_f64() == y.as_f64(),
            (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q)),
            (Object(x), Object(y)) => {
                x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| same(v, w)))
            }
            _ => a == b,
        }
    }
    assert!(same(&canonical, &file), "{canonical}");
}

/// `settle.window` is optional (1 s), can be given or overridden, and survives the canonical
/// form.
#[test]
fn settle_window_defaults_to_one_second() {
    let given = Scenario::from_json_with_overrides(
        mms_scenario::PAPER_JSON,
        &["settle.window=2.5".to_owned()],
    )
    .expect("override");
    assert_eq!(given.settle_window(), 2.5);
    assert_eq!(given.tolerances(), [0.05; 5]);
    let again = Scenario::from_value(given.to_value()).expect("canonical form loads");
    assert_eq!(again.settle_window(), 2.5);
    assert_eq!(again, given);
}
