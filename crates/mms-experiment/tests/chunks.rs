//! A sweep cut into chunks of any sizes, run in any order, sent as bytes and merged gives
//! the summary of the sweep run in one piece, all but `timing` bit for bit (the paper's
//! pinned fixture included); chunks that do not make up runs 0..N of one seed of this
//! scenario are refused.

use mms_experiment::{Experiment, Lanes, SweepChunk, SweepError, SweepOptions, Timing};
use mms_scenario::Scenario;
use proptest::prelude::*;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

static NEVER: AtomicBool = AtomicBool::new(false);

fn short_paper(extra: &[&str]) -> Experiment {
    let mut overrides = vec![
        "simulation.duration=2".to_owned(),
        "simulation.discretization=implicit-local".to_owned(),
    ];
    overrides.extend(extra.iter().map(|s| (*s).to_owned()));
    Experiment::new(
        Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &overrides).unwrap(),
    )
}

fn whole(experiment: &Experiment, runs: u64, seed: u64) -> String {
    let options = SweepOptions {
        runs: Some(runs),
        seed: Some(seed),
        threads: NonZeroUsize::new(2),
        lanes: None,
    };
    let summary = experiment.sweep(options, &|| {}, &NEVER).unwrap();
    serde_json::to_string(&summary.to_json_without_timing()).unwrap()
}

/// The chunks `[cuts[i], cuts[i + 1])` of runs 0..runs, computed in the order `order`
/// (indices into the chunks), each through its bytes.
fn chunked(
    experiment: &Experiment,
    seed: u64,
    cuts: &[u64],
    order: &[usize],
    threads: usize,
) -> Vec<SweepChunk> {
    let ranges: Vec<_> = cuts.windows(2).map(|w| w[0]..w[1]).collect();
    order
        .iter()
        .map(|&i| {
            let c = experiment
                .sweep_chunk(
                    seed,
                    ranges[i].clone(),
                    NonZeroUsize::new(threads),
                    // Chunks of one sweep in different lane widths.
                    Lanes::from_count([1, 4, 8][i % 3]),
                    &|| {},
                    &NEVER,
                )
                .unwrap();
            SweepChunk::from_bytes(&c.to_bytes()).unwrap()
        })
        .collect()
}

fn timing(experiment: &Experiment, runs: u64) -> Timing {
    Timing::new(
        experiment.setup(),
        runs,
        1.0,
        1,
        experiment.runs_in(Lanes::One),
    )
}

fn merged(experiment: &Experiment, chunks: Vec<SweepChunk>, runs: u64) -> String {
    let summary = experiment
        .summarize(chunks, timing(experiment, runs))
        .unwrap();
    serde_json::to_string(&summary.to_json_without_timing()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn chunks_in_any_order_merge_into_the_sweep(
        runs in 1u64..10,
        raw_cuts in proptest::collection::vec(0u64..10, 0..5),
        shuffle in any::<u64>(),
        threads in 1usize..3,
    ) {
        let experiment = short_paper(&["imperfections.torque_limit=[40, 15]"]);
        let mut cuts: Vec<u64> = raw_cuts.into_iter().map(|c| c % (runs + 1)).collect();
        cuts.extend([0, runs]);
        cuts.sort_unstable();
        // Empty chunks (repeated cuts) are allowed.
        let chunks = cuts.len() - 1;
        let mut order: Vec<usize> = (0..chunks).collect();
        let mut state = shuffle;
        for i in (1..chunks).rev() {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            order.swap(i, (state >> 33) as usize % (i + 1));
        }
        let got = merged(&experiment, chunked(&experiment, 5, &cuts, &order, threads), runs);
        prop_assert_eq!(got, whole(&experiment, runs, 5));
    }
}

#[test]
fn a_sweep_with_diverged_runs_merges_too() {
    // β = 1e300 diverges every run: their rows, the diverged list and the notes must merge.
    let experiment = short_paper(&["controller.beta=1e300"]);
    let got = merged(
        &experiment,
        chunked(&experiment, 3, &[0, 2, 3, 6], &[2, 0, 1], 1),
        6,
    );
    assert_eq!(got, whole(&experiment, 6, 3));
}

#[test]
fn chunks_must_make_up_one_sweep() {
    let experiment = short_paper(&[]);
    let chunk = |seed, runs| {
        experiment
            .sweep_chunk(seed, runs, NonZeroUsize::new(1), None, &|| {}, &NEVER)
            .unwrap()
    };
    let summarize = |chunks: Vec<SweepChunk>| experiment.summarize(chunks, timing(&experiment, 3));
    assert!(matches!(
        summarize(vec![chunk(1, 0..1), chunk(1, 2..3)]),
        Err(SweepError::MissingRun { run: 1, runs: 2 })
    ));
    assert!(matches!(
        summarize(vec![chunk(1, 0..2), chunk(1, 1..2)]),
        Err(SweepError::DuplicateRun { run: 1 })
    ));
    assert!(matches!(
        summarize(vec![chunk(1, 0..1), chunk(2, 1..2)]),
        Err(SweepError::ForeignChunk {
            what: "seed",
            found: 2,
            want: 1
        })
    ));
    assert!(matches!(summarize(vec![]), Err(SweepError::NoRuns)));
    assert!(matches!(
        summarize(vec![chunk(1, 0..0)]),
        Err(SweepError::NoRuns)
    ));
    let longer = short_paper(&["simulation.duration=3"]);
    let other = longer
        .sweep_chunk(1, 0..1, NonZeroUsize::new(1), None, &|| {}, &NEVER)
        .unwrap();
    assert!(matches!(
        summarize(vec![other]),
        Err(SweepError::ForeignChunk {
            what: "periods",
            found: 300,
            want: 200
        })
    ));
}

/// The pinned paper sweep (100 runs of seed 1), in four chunks merged backwards, is the
/// fixture of the first release.
#[test]
fn chunked_paper_sweep_is_the_fixture() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = Scenario::from_path(&root.join("scenarios/paper.json")).unwrap();
    let fixture = root.join("tests/fixtures/sweep-paper-100.json");
    let mut want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    want.as_object_mut().unwrap().remove("notes");
    let experiment = Experiment::new(scenario);
    let chunks = chunked(&experiment, 1, &[0, 7, 37, 38, 100], &[3, 2, 1, 0], 2);
    let mut got = experiment
        .summarize(chunks, timing(&experiment, 100))
        .unwrap()
        .to_json_without_timing();
    got.as_object_mut().unwrap().remove("notes");
    assert_eq!(mms_experiment::first_difference(&got, &want, ""), None);
}
