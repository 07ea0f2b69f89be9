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
    .unwrap()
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
    let chunk = |seed, runs| one_chunk(&experiment, seed, runs);
    let summarize = |chunks: Vec<SweepChunk>| experiment.summarize(chunks, timing(&experiment, 3));
    assert!(matches!(
        summarize(vec![chunk(1, 0..1), chunk(1, 2..3)]),
        Err(SweepError::MissingRun { run: 1, runs: 2 })
    ));
    assert!(matches!(
        summarize(vec![chunk(1, 0..2), chunk(1, 1..2)]),
        Err(SweepError::DuplicateRun { run: 1 })
    ));
    let seeds = summarize(vec![chunk(1, 0..1), chunk(2, 1..2)]).unwrap_err();
    assert!(matches!(
        seeds,
        SweepError::ForeignChunk { what: "seed", .. }
    ));
    assert_eq!(
        seeds.to_string(),
        "a chunk of another sweep: seed 2 instead of 1"
    );
    assert!(matches!(summarize(vec![]), Err(SweepError::NoRuns)));
    assert!(matches!(
        summarize(vec![chunk(1, 0..0)]),
        Err(SweepError::NoRuns)
    ));
    let longer = short_paper(&["simulation.duration=3"]);
    let other = one_chunk(&longer, 1, 0..1);
    let e = summarize(vec![other]).unwrap_err();
    assert!(matches!(
        e,
        SweepError::ForeignChunk {
            what: "scenario fingerprint",
            ..
        }
    ));
    assert!(
        e.to_string()
            .ends_with("it has 300 periods instead of 200)"),
        "{e}"
    );
}

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `runs` of seed `seed` as one chunk on one thread.
fn one_chunk(experiment: &Experiment, seed: u64, runs: std::ops::Range<u64>) -> SweepChunk {
    experiment
        .sweep_chunk(seed, runs, NonZeroUsize::new(1), None, &|| {}, &NEVER)
        .unwrap()
}

/// The summary of `experiment` from one chunk's bytes.
fn summarize_bytes(
    experiment: &Experiment,
    bytes: &[u8],
) -> Result<mms_experiment::Summary, SweepError> {
    let chunk = SweepChunk::from_bytes(bytes).unwrap();
    let runs = chunk.outcomes().len() as u64;
    experiment.summarize(vec![chunk], timing(experiment, runs))
}

/// Issue 23, item 1: a chunk of another scenario of the same shape (another β; the paper's
/// chunks under the UR5 team's) is refused, naming the scenario as what differs, and the
/// chunks of the scenario itself still merge.
#[test]
fn chunks_of_another_scenario_are_refused() {
    let paper = short_paper(&[]);
    let bytes = one_chunk(&paper, 1, 0..2).to_bytes();
    let beta = short_paper(&["controller.beta=0.5"]);
    let message = summarize_bytes(&beta, &bytes).unwrap_err().to_string();
    assert!(
        message.starts_with("a chunk of another sweep: scenario fingerprint "),
        "{message}"
    );
    assert!(
        message.ends_with(
            "(the chunk was computed for another scenario, or for this one with other values)"
        ),
        "{message}"
    );
    let want = format!("{:032x}", beta.scenario().fingerprint());
    assert!(message.contains(&format!("instead of {want}")), "{message}");
    let ur5 =
        Experiment::new(Scenario::from_path(&root().join("scenarios/ur5-team.json")).unwrap())
            .unwrap();
    let e = summarize_bytes(&ur5, &bytes).unwrap_err();
    assert!(
        matches!(
            e,
            SweepError::ForeignChunk {
                what: "scenario fingerprint",
                ..
            }
        ),
        "{e}"
    );
    assert!(summarize_bytes(&paper, &bytes).is_ok());
}

/// The chunk's bytes carry the format version 5 and the scenario's fingerprint; bytes of
/// format 1 (no fingerprint) are refused, saying that the version differs.
#[test]
fn chunks_carry_the_format_version_and_the_scenario_fingerprint() {
    let paper = short_paper(&[]);
    let chunk = one_chunk(&paper, 4, 0..1);
    assert_eq!(chunk.seed(), 4);
    assert_eq!(chunk.scenario_fingerprint(), paper.scenario().fingerprint());
    let mut bytes = chunk.to_bytes();
    assert_eq!(&bytes[8..10], &mms_experiment::CHUNK_FORMAT.to_le_bytes());
    assert_eq!(mms_experiment::CHUNK_FORMAT, 5);
    // The seed follows the header, as postcard's varint (4 is one byte).
    assert_eq!(bytes[10], 4);
    let back = SweepChunk::from_bytes(&bytes).unwrap();
    assert_eq!(back.seed(), 4);
    assert_eq!(back.scenario_fingerprint(), paper.scenario().fingerprint());
    bytes[8..10].copy_from_slice(&1u16.to_le_bytes());
    let e = SweepChunk::from_bytes(&bytes).unwrap_err().to_string();
    assert!(
        e.starts_with("sweep chunk format version 1, this mms reads version 5"),
        "{e}"
    );
}

/// The fingerprint is of what determines the runs: the same after the canonical JSON's
/// round trip (a pickled scenario), and for a URDF team read from a copy of its files in
/// another folder (a cluster's worker); another value anywhere changes it.
#[test]
fn the_fingerprint_is_of_what_determines_the_runs() {
    let paper = Scenario::paper();
    let again = Scenario::from_value(paper.to_value()).unwrap();
    assert_eq!(again.fingerprint(), paper.fingerprint());
    for set in [
        "controller.beta=0.5",
        "sweep.seed=2",
        "simulation.duration=3",
    ] {
        let other = Scenario::from_json_with_overrides(mms_scenario::PAPER_JSON, &[set.to_owned()])
            .unwrap();
        assert_ne!(other.fingerprint(), paper.fingerprint(), "{set}");
    }

    let scenarios = root().join("scenarios");
    let ur5 = Scenario::from_path(&scenarios.join("ur5-team.json")).unwrap();
    let copy = tempfile::tempdir().unwrap();
    std::fs::create_dir(copy.path().join("robots")).unwrap();
    std::fs::copy(
        scenarios.join("robots/ur5.urdf"),
        copy.path().join("robots/ur5.urdf"),
    )
    .unwrap();
    std::fs::copy(
        scenarios.join("ur5-team.json"),
        copy.path().join("ur5-team.json"),
    )
    .unwrap();
    let moved = Scenario::from_path(&copy.path().join("ur5-team.json")).unwrap();
    assert_ne!(moved.to_value(), ur5.to_value(), "the paths differ");
    assert_eq!(moved.fingerprint(), ur5.fingerprint());
    // Another robot under the same name is another scenario.
    let text = std::fs::read_to_string(scenarios.join("robots/ur5.urdf")).unwrap();
    let edited = text.replacen("<mass value=\"", "<mass value=\"1", 1);
    assert_ne!(edited, text);
    std::fs::write(copy.path().join("robots/ur5.urdf"), edited).unwrap();
    let heavier = Scenario::from_path(&copy.path().join("ur5-team.json")).unwrap();
    assert_eq!(heavier.to_value(), moved.to_value());
    assert_ne!(heavier.fingerprint(), ur5.fingerprint());
}

/// The pinned paper sweep (100 runs of seed 1), in four chunks merged backwards, is the
/// fixture of the first release.
#[test]
fn chunked_paper_sweep_is_the_fixture() {
    let scenario = Scenario::from_path(&root().join("scenarios/paper.json")).unwrap();
    let fixture = root().join("tests/fixtures/sweep-paper-100.json");
    let mut want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    want.as_object_mut().unwrap().remove("notes");
    let experiment = Experiment::new(scenario).unwrap();
    let chunks = chunked(&experiment, 1, &[0, 7, 37, 38, 100], &[3, 2, 1, 0], 2);
    let mut got = experiment
        .summarize(chunks, timing(&experiment, 100))
        .unwrap()
        .to_json_without_timing();
    got.as_object_mut().unwrap().remove("notes");
    assert_eq!(mms_experiment::first_difference(&got, &want, ""), None);
}
