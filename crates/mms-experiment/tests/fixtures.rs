//! The sweeps of the paper, its chattering-free variant and the switching scenario are
//! pinned: their summaries (all but `timing`, and the notes, whose remedy each front end
//! words its own way: the CLI's test checks them) must equal, value for value and bit for
//! bit, the ones saved in `tests/fixtures/` by the first release (100 runs of each
//! scenario's own seed). A change to the stepping, the law, the streams or the statistics
//! shows here.

use mms_experiment::{Experiment, SweepOptions};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn check(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = Scenario::from_path(&root.join(format!("scenarios/{name}.json"))).unwrap();
    let fixture = root.join(format!("tests/fixtures/sweep-{name}-100.json"));
    let mut want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    want.as_object_mut().unwrap().remove("notes");
    let options = SweepOptions {
        runs: Some(100),
        threads: NonZeroUsize::new(2),
        ..SweepOptions::default()
    };
    let got = Experiment::new(scenario)
        .sweep(options, &|| {}, &AtomicBool::new(false))
        .unwrap()
        .to_json_without_timing();
    let mut got = got;
    got.as_object_mut().unwrap().remove("notes");
    // serde_json's float_roundtrip makes every f64 compare exactly.
    assert!(
        got == want,
        "{name}: the sweep summary differs from {}",
        fixture.display()
    );
}

#[test]
fn paper_sweep_is_unchanged() {
    check("paper");
}

#[test]
fn paper_implicit_sweep_is_unchanged() {
    check("paper-implicit");
}

#[test]
fn switching_sweep_is_unchanged() {
    check("switching");
}
