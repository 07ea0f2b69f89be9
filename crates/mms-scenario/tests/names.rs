//! Every name of every enum of the core that the format spells round-trips through a
//! scenario (override in, canonical value out, loaded again); an unknown name is an error
//! that names the allowed ones. The names come from the core's serde derive, so there is
//! no second table to fall out of step.

use mms_core::{Discretization, Integrator, ShapingKind};
use mms_scenario::{Scenario, ScenarioError, name_of, variants};

fn load(set: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &[set.to_owned()])
}

/// Loads each name at `key`, checks what `read` takes from the scenario is that name and that
/// the canonical JSON loads back equal; then an unknown name.
fn round_trip<E: serde::Serialize>(key: &str, names: &[&str], read: impl Fn(&Scenario) -> E) {
    assert!(!names.is_empty(), "{key}: no names");
    for name in names {
        let s = load(&format!("{key}={name}")).unwrap_or_else(|e| panic!("{key}={name}: {e}"));
        assert_eq!(name_of(&read(&s)), *name, "{key}");
        let again = Scenario::from_value(s.to_value()).expect("canonical form loads");
        assert_eq!(again, s);
    }
    let e = load(&format!("{key}=no-such-name")).expect_err("unknown name");
    match &e {
        ScenarioError::UnknownVariant {
            path,
            value,
            expected,
        } => {
            assert_eq!(path, key);
            assert_eq!(value, "no-such-name");
            assert_eq!(expected, names);
        }
        other => panic!("{key}: {other:?}"),
    }
    assert!(e.to_string().contains(&names.join(", ")), "{e}");
}

#[test]
fn integrator_names() {
    round_trip("simulation.integrator", variants::<Integrator>(), |s| {
        s.simulation.integrator
    });
}

#[test]
fn discretization_names() {
    round_trip(
        "simulation.discretization",
        variants::<Discretization>(),
        |s| s.simulation.discretization,
    );
}

#[test]
fn shaping_names() {
    for key in ["controller.phi.type", "controller.psi.type"] {
        round_trip(key, variants::<ShapingKind>(), |s| {
            if key.contains("phi") {
                s.controller.phi.kind
            } else {
                s.controller.psi.kind
            }
        });
    }
}
