//! A sweep in pieces: [`Experiment::sweep_chunk`] runs the runs `[start, stop)` of a seed
//! and gives their outcomes as a [`SweepChunk`], which travels as bytes
//! ([`SweepChunk::to_bytes`], [`SweepChunk::from_bytes`]: small, lossless, no pointers) to
//! wherever the sweep is summarised; [`Experiment::summarize`] builds the [`Summary`] from
//! chunks of any sizes gathered in any order. Since run k starts from the state drawn from
//! (seed, k) alone, a sweep cut into chunks and merged gives the summary of the sweep run
//! in one piece (all but `timing`), bit for bit; [`Experiment::sweep`] is one chunk of
//! every run, merged.
//!
//! A chunk carries the fingerprint of what determined its runs: the format version, the
//! seed and the scenario ([`Scenario::fingerprint`](mms_scenario::Scenario::fingerprint),
//! a digest of its canonical JSON with URDF files by their content). Reading a chunk of
//! another format version is a [`ChunkError::Format`]; summarising chunks of another seed
//! or scenario than the first chunk's and the experiment's is a
//! [`SweepError::ForeignChunk`] that names the part that differs.
//!
//! # The bytes (format version 5)
//!
//! The magic `mms-runs` (8 bytes) and the format version (u16, little-endian), then the
//! chunk in [postcard](https://postcard.jamesmunns.com/wire-format)'s wire format (serde's
//! data model: integers as varints, `f64` as its 8 bytes little-endian, so every value,
//! -0.0 and NaN payloads included, comes back bit for bit; an option as a tag byte 0 or 1
//! and then the value): the seed; the scenario's fingerprint (u128); the scenario's
//! periods, agents and dwell intervals I; then the runs, each its index k, T_f, the fraction
//! of clipped torques, where it diverged (time, agent), and per dwell interval the five
//! settle times, the five ultimate bounds (max, RMS), metrics in the order of
//! `mms_core::Metric::ALL`, the fraction of instants outside the position limits, and the
//! team's peak |τ| and RMS ‖τ‖. Version 4 had no limit fractions or
//! effort; version 3 was version 4's fields hand-packed at fixed
//! widths; version 2 had decimal-free settle times, version 1 no scenario fingerprint.

use crate::effort::TeamEffort;
use crate::experiment::Experiment;
use crate::pack::Lanes;
use crate::run::RunOutcome;
use crate::summary::{Summary, Timing};
use crate::sweep::SweepError;
use crate::ultimate::UltimateBound;
use core::ops::Range;
use mms_core::Diverged;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicBool, Ordering};

/// The outcomes of the runs `[start, stop)` of one seed, with the fingerprint of the
/// scenario that computed them and its shape (periods, agents, dwell intervals), so that
/// chunks of another scenario or seed are refused when merged.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepChunk {
    seed: u64,
    scenario: u128,
    shape: Shape,
    outcomes: Vec<RunOutcome>,
}

/// What a chunk must share with the experiment that summarises it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
struct Shape {
    periods: u64,
    agents: u64,
    intervals: u64,
}

impl Shape {
    fn of(experiment: &Experiment) -> Shape {
        let setup = experiment.setup();
        Shape {
            periods: setup.periods,
            agents: setup.agents as u64,
            intervals: setup.dwell_intervals.len() as u64,
        }
    }
}

/// Why bytes are not a [`SweepChunk`].
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum ChunkError {
    /// The bytes do not start with the chunk's magic.
    #[error("not a sweep chunk of mms (no `mms-runs` header)")]
    NotAChunk,
    /// Written by a version of mms with another format.
    #[error(
        "sweep chunk format version {found}, this mms reads version {CHUNK_FORMAT}: the chunk was written by another version of mms (compute it again with this one)"
    )]
    Format {
        /// The format found.
        found: u16,
    },
    /// The bytes after the header are not a chunk of this format: cut short, or corrupt.
    #[error("sweep chunk corrupt: {message}")]
    Corrupt {
        /// What the decoder found.
        message: String,
    },
    /// Bytes after the chunk's end.
    #[error("sweep chunk has {extra} bytes after its end")]
    Trailing {
        /// How many.
        extra: usize,
    },
}

const MAGIC: &[u8; 8] = b"mms-runs";

/// The version of the chunks' byte format that this mms writes and reads (see the module's
/// docs). 4: serde's data model in postcard's wire format (3 packed the same fields by
/// hand); 5: each interval carries the fraction of instants outside the position limits and
/// the agents' effort.
pub const CHUNK_FORMAT: u16 = 5;

/// A chunk as it travels: [`SweepChunk`] with its runs as [`WireRun`]s.
#[derive(Serialize, Deserialize)]
struct WireChunk {
    seed: u64,
    scenario: u128,
    shape: Shape,
    runs: Vec<WireRun>,
}

/// A [`RunOutcome`] as it travels: a diverged run as (time, agent), a bound as (max, RMS).
#[derive(Serialize, Deserialize)]
struct WireRun {
    run: u64,
    bound: Option<f64>,
    clip_fraction: Option<f64>,
    diverged: Option<(f64, u64)>,
    intervals: Vec<WireInterval>,
}

/// One dwell interval of a [`WireRun`]: the five settle times, the five (max, RMS) bounds,
/// the fraction of instants outside the position limits, the team's (peak, RMS) effort.
type WireInterval = (
    [Option<f64>; 5],
    [Option<(f64, f64)>; 5],
    Option<f64>,
    Option<(f64, f64)>,
);

impl WireRun {
    fn of(o: &RunOutcome) -> WireRun {
        WireRun {
            run: o.run,
            bound: o.bound,
            clip_fraction: o.clip_fraction,
            diverged: o.diverged.map(|d| (d.time, d.agent as u64)),
            intervals: o
                .settle
                .iter()
                .zip(&o.ultimate)
                .zip(&o.outside_limits)
                .zip(&o.effort)
                .map(|(((s, u), &f), e)| {
                    let bounds = u.map(|b| b.map(|b| (b.max, b.rms)));
                    let effort = e.map(|e| (e.peak, e.rms));
                    (*s, bounds, f, effort)
                })
                .collect(),
        }
    }

    fn outcome(self) -> RunOutcome {
        let mut settle = Vec::with_capacity(self.intervals.len());
        let mut ultimate = Vec::with_capacity(self.intervals.len());
        let mut outside_limits = Vec::with_capacity(self.intervals.len());
        let mut effort = Vec::with_capacity(self.intervals.len());
        for (s, u, f, e) in self.intervals {
            settle.push(s);
            ultimate.push(u.map(|b| b.map(|(max, rms)| UltimateBound { max, rms })));
            outside_limits.push(f);
            effort.push(e.map(|(peak, rms)| TeamEffort { peak, rms }));
        }
        RunOutcome {
            run: self.run,
            settle,
            ultimate,
            bound: self.bound,
            diverged: self.diverged.map(|(time, agent)| Diverged {
                time,
                agent: agent as usize,
            }),
            clip_fraction: self.clip_fraction,
            outside_limits,
            effort,
        }
    }
}

impl SweepChunk {
    /// The seed of the runs.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The [`Scenario::fingerprint`](mms_scenario::Scenario::fingerprint) of the scenario
    /// that computed the runs.
    pub fn scenario_fingerprint(&self) -> u128 {
        self.scenario
    }

    /// The runs' outcomes, in run order.
    pub fn outcomes(&self) -> &[RunOutcome] {
        &self.outcomes
    }

    /// The chunk as bytes (every value exactly; see the module's docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + self.outcomes.len() * 32);
        w.extend_from_slice(MAGIC);
        w.extend_from_slice(&CHUNK_FORMAT.to_le_bytes());
        let wire = WireChunk {
            seed: self.seed,
            scenario: self.scenario,
            shape: self.shape,
            runs: self.outcomes.iter().map(WireRun::of).collect(),
        };
        // Serialising plain integers, floats, options and sequences cannot fail.
        postcard::to_extend(&wire, w).unwrap_or_default()
    }

    /// Reads a chunk written by [`SweepChunk::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<SweepChunk, ChunkError> {
        let Some(rest) = bytes.strip_prefix(MAGIC.as_slice()) else {
            return Err(ChunkError::NotAChunk);
        };
        let Some((format, body)) = rest.split_first_chunk::<2>() else {
            return Err(ChunkError::Corrupt {
                message: "cut short in its format version".into(),
            });
        };
        let format = u16::from_le_bytes(*format);
        if format != CHUNK_FORMAT {
            return Err(ChunkError::Format { found: format });
        }
        let corrupt = |message: String| ChunkError::Corrupt { message };
        let (wire, extra) =
            postcard::take_from_bytes::<WireChunk>(body).map_err(|e| corrupt(format!("{e}")))?;
        if !extra.is_empty() {
            return Err(ChunkError::Trailing { extra: extra.len() });
        }
        if let Some(r) = wire
            .runs
            .iter()
            .find(|r| r.intervals.len() as u64 != wire.shape.intervals)
        {
            return Err(corrupt(format!(
                "run {} has {} dwell intervals, the chunk's scenario {}",
                r.run,
                r.intervals.len(),
                wire.shape.intervals
            )));
        }
        Ok(SweepChunk {
            seed: wire.seed,
            scenario: wire.scenario,
            shape: wire.shape,
            outcomes: wire.runs.into_iter().map(WireRun::outcome).collect(),
        })
    }
}

impl Experiment {
    /// Runs the runs `runs` (`[start, stop)`) of seed `seed` on a rayon pool of its own of
    /// `threads` (default: the machine's available parallelism), never the global one, so it
    /// is safe after a fork. `progress` is called once per finished run; setting `cancel`
    /// stops the chunk (runs in flight stop within 1024 periods). An empty range gives an
    /// empty chunk.
    pub fn sweep_chunk(
        &self,
        seed: u64,
        runs: Range<u64>,
        threads: Option<NonZeroUsize>,
        lanes: Option<Lanes>,
        progress: &(dyn Fn() + Sync),
        cancel: &AtomicBool,
    ) -> Result<SweepChunk, SweepError> {
        let pool = sweep_pool(resolve_threads(threads))?;
        let lanes = lanes.unwrap_or_else(Lanes::default_for_this_machine);
        let width = lanes.count() as u64;
        let (first, stop) = (runs.start, runs.end.max(runs.start));
        // Pack p holds runs first + p·w .. first + (p + 1)·w; packs are spread over the pool
        // and come back in order, and a lane computes what its run computes alone, so the
        // outcomes do not depend on the width or the thread count.
        let packs: Vec<Option<Vec<RunOutcome>>> = pool.install(|| {
            (0..(stop - first).div_ceil(width))
                .into_par_iter()
                .map(|p| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let start = first + p * width;
                    let out =
                        self.run_pack(seed, start..(start + width).min(stop), lanes, cancel)?;
                    out.iter().for_each(|_| progress());
                    Some(out)
                })
                .collect()
        });
        let outcomes: Option<Vec<RunOutcome>> = packs
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .map(|p| p.into_iter().flatten().collect());
        let outcomes = outcomes.ok_or(SweepError::Cancelled)?;
        Ok(self.chunk_of(seed, outcomes))
    }

    /// The chunk of `outcomes`, runs of this experiment's sweep with seed `seed`.
    pub(crate) fn chunk_of(&self, seed: u64, outcomes: Vec<RunOutcome>) -> SweepChunk {
        SweepChunk {
            seed,
            scenario: self.scenario().fingerprint(),
            shape: Shape::of(self),
            outcomes,
        }
    }

    /// The summary of a sweep from its chunks, of any sizes and in any order: together they
    /// must hold the runs 0..N of one seed, each once, computed for this scenario (the same
    /// [`Scenario::fingerprint`](mms_scenario::Scenario::fingerprint)); a chunk of another
    /// scenario or seed is a [`SweepError::ForeignChunk`] naming which. `timing` is the
    /// caller's wall clock (see [`Timing::new`]).
    pub fn summarize(
        &self,
        chunks: impl IntoIterator<Item = SweepChunk>,
        timing: Timing,
    ) -> Result<Summary, SweepError> {
        let expected = Shape::of(self);
        let fingerprint = self.scenario().fingerprint();
        let mut seed = None;
        let mut outcomes = Vec::new();
        for chunk in chunks {
            if chunk.scenario != fingerprint {
                return Err(SweepError::ForeignChunk {
                    what: "scenario fingerprint",
                    found: format!("{:032x}", chunk.scenario),
                    want: format!("{fingerprint:032x}"),
                    note: foreign_scenario_note(chunk.shape, expected),
                });
            }
            match seed {
                Some(first) if first != chunk.seed => {
                    return Err(SweepError::ForeignChunk {
                        what: "seed",
                        found: chunk.seed.to_string(),
                        want: format!("{first}"),
                        note: String::new(),
                    });
                }
                _ => seed = Some(chunk.seed),
            }
            outcomes.extend(chunk.outcomes);
        }
        let seed = seed.ok_or(SweepError::NoRuns)?;
        Summary::from_outcomes(self.setup(), seed, outcomes, timing)
    }
}

/// What a chunk of another scenario says about it: how its shape differs, if it does.
fn foreign_scenario_note(found: Shape, want: Shape) -> String {
    let differences: Vec<String> = [
        ("periods", found.periods, want.periods),
        ("agents", found.agents, want.agents),
        ("dwell intervals", found.intervals, want.intervals),
    ]
    .into_iter()
    .filter(|(_, f, w)| f != w)
    .map(|(what, f, w)| format!("{f} {what} instead of {w}"))
    .collect();
    let mut note =
        " (the chunk was computed for another scenario, or for this one with other values"
            .to_owned();
    if !differences.is_empty() {
        note += &format!(": it has {}", differences.join(", "));
    }
    note + ")"
}

/// The worker pool of a sweep: `threads` threads named `mms-sweep-i`.
pub(crate) fn sweep_pool(threads: usize) -> Result<rayon::ThreadPool, SweepError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("mms-sweep-{i}"))
        .build()
        .map_err(|e| SweepError::ThreadPool {
            threads,
            message: e.to_string(),
        })
}

/// `threads`, or the machine's available parallelism (1 if unknown).
pub(crate) fn resolve_threads(threads: Option<NonZeroUsize>) -> usize {
    threads
        .or_else(|| std::thread::available_parallelism().ok())
        .map_or(1, NonZeroUsize::get)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(run: u64) -> RunOutcome {
        let b = |x: f64| {
            Some(UltimateBound {
                max: x,
                rms: x / 2.0,
            })
        };
        RunOutcome {
            run,
            settle: vec![[Some(1.5), None, Some(0.0), Some(-0.0), None]; 2],
            ultimate: vec![[b(0.25), None, b(f64::INFINITY), b(1e-300), None]; 2],
            bound: Some(3.0),
            diverged: (run % 2 == 1).then_some(Diverged {
                time: 0.5,
                agent: 3,
            }),
            clip_fraction: (run == 2).then_some(0.125),
            outside_limits: vec![(run == 2).then_some(0.375), Some(0.0)],
            effort: vec![
                Some(TeamEffort {
                    peak: 1e300,
                    rms: -0.0,
                }),
                None,
            ],
        }
    }

    fn chunk(runs: Range<u64>) -> SweepChunk {
        SweepChunk {
            seed: 9,
            scenario: 0x0123_4567_89ab_cdef_fedc_ba98_7654_3210,
            shape: Shape {
                periods: 100,
                agents: 6,
                intervals: 2,
            },
            outcomes: runs.map(outcome).collect(),
        }
    }

    #[test]
    fn bytes_round_trip_exactly() {
        let c = chunk(0..4);
        let back = SweepChunk::from_bytes(&c.to_bytes()).unwrap();
        assert_eq!(back, c);
        // -0.0 == 0.0 for PartialEq: compare the bits too.
        let bits = |c: &SweepChunk| c.outcomes[0].settle[0][3].map(f64::to_bits);
        assert_eq!(bits(&back), bits(&c));
        let empty = chunk(0..0);
        assert_eq!(SweepChunk::from_bytes(&empty.to_bytes()).unwrap(), empty);
    }

    #[test]
    fn bad_bytes_are_refused() {
        let bytes = chunk(0..2).to_bytes();
        assert_eq!(
            SweepChunk::from_bytes(b"not a chunk"),
            Err(ChunkError::NotAChunk)
        );
        for cut in [bytes.len() - 1, 11, 10, 9] {
            assert!(
                matches!(
                    SweepChunk::from_bytes(&bytes[..cut]),
                    Err(ChunkError::Corrupt { .. })
                ),
                "cut at {cut}"
            );
        }
        assert_eq!(
            SweepChunk::from_bytes(&bytes[..9]),
            Err(ChunkError::Corrupt {
                message: "cut short in its format version".into()
            })
        );
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(
            SweepChunk::from_bytes(&longer),
            Err(ChunkError::Trailing { extra: 1 })
        );
        let mut format = bytes.clone();
        format[8] = 7;
        assert_eq!(
            SweepChunk::from_bytes(&format),
            Err(ChunkError::Format { found: 7 })
        );
        // A run whose interval count is not the chunk's.
        let mut short = chunk(0..2);
        short.outcomes[1].settle.pop();
        short.outcomes[1].ultimate.pop();
        assert_eq!(
            SweepChunk::from_bytes(&short.to_bytes()),
            Err(ChunkError::Corrupt {
                message: "run 1 has 1 dwell intervals, the chunk's scenario 2".into()
            })
        );
        // Every single-byte corruption of the body is an error or a chunk, never a panic.
        for at in 10..bytes.len() {
            for byte in [0u8, 1, 2, 0x7f, 0x80, 0xff] {
                let mut bad = bytes.clone();
                bad[at] = byte;
                let _ = SweepChunk::from_bytes(&bad);
            }
        }
    }
}
