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
//! # The bytes (format version 3)
//!
//! Little-endian throughout; an optional value is a tag byte (0: none, 1: some) followed,
//! if some, by the value.
//!
//! | bytes | what |
//! | --- | --- |
//! | 8 | the magic `mms-runs` |
//! | 2 | the format version, u16 (2; version 1 had no scenario fingerprint) |
//! | 8 | the seed, u64 |
//! | 16 | the scenario's fingerprint, u128 |
//! | 8 × 3 | the scenario's periods, agents and dwell intervals I, u64 each |
//! | 8 | the number of runs, u64, then each run: |
//! | 8 | its index k, u64 |
//! | 1 + 8 | T_f, optional f64 |
//! | 1 + 8 | the fraction of clipped torques, optional f64 |
//! | 1 + 16 | where it diverged, optional (time f64, agent u64) |
//! | I × 5 × (1 + 8) then I × 5 × (1 + 16) | per dwell interval, interleaved: the five settle times (optional f64, metrics in the order of `mms_core::Metric::ALL`), then the five ultimate bounds (optional (max f64, RMS f64 as its bits)) |

use crate::experiment::Experiment;
use crate::pack::Lanes;
use crate::run::RunOutcome;
use crate::summary::{Summary, Timing};
use crate::sweep::SweepError;
use crate::ultimate::UltimateBound;
use core::ops::Range;
use mms_core::Diverged;
use rayon::prelude::*;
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
    /// The bytes end before the chunk does.
    #[error("sweep chunk truncated at byte {at}")]
    Truncated {
        /// Where the bytes ended.
        at: usize,
    },
    /// A byte that must be 0 or 1 is not.
    #[error("sweep chunk corrupt at byte {at}: tag {tag}")]
    Tag {
        /// Where.
        at: usize,
        /// The byte found.
        tag: u8,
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
/// docs). 3: settle times are the decimals k·h − t_s (they were binary k·h − t_s).
pub const CHUNK_FORMAT: u16 = 3;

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

    /// The chunk as bytes (little-endian; every value exactly).
    pub fn to_bytes(&self) -> Vec<u8> {
        let per_run = 8 + 9 + 9 + 17 + self.shape.intervals as usize * 5 * (9 + 17);
        let mut w = Vec::with_capacity(76 + self.outcomes.len() * per_run);
        w.extend_from_slice(MAGIC);
        w.extend_from_slice(&CHUNK_FORMAT.to_le_bytes());
        w.extend_from_slice(&self.seed.to_le_bytes());
        w.extend_from_slice(&self.scenario.to_le_bytes());
        let Shape {
            periods,
            agents,
            intervals,
        } = self.shape;
        let count = self.outcomes.len() as u64;
        for v in [periods, agents, intervals, count] {
            w.extend_from_slice(&v.to_le_bytes());
        }
        for o in &self.outcomes {
            w.extend_from_slice(&o.run.to_le_bytes());
            put_f64(&mut w, o.bound);
            put_f64(&mut w, o.clip_fraction);
            put_pair(&mut w, o.diverged.map(|d| (d.time, d.agent as u64)));
            for (settle, ultimate) in o.settle.iter().zip(&o.ultimate) {
                settle.iter().for_each(|&s| put_f64(&mut w, s));
                for u in ultimate {
                    put_pair(&mut w, u.map(|b| (b.max, b.rms.to_bits())));
                }
            }
        }
        w
    }

    /// Reads a chunk written by [`SweepChunk::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<SweepChunk, ChunkError> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(MAGIC.len()).ok() != Some(MAGIC.as_slice()) {
            return Err(ChunkError::NotAChunk);
        }
        let format = u16::from_le_bytes(r.array()?);
        if format != CHUNK_FORMAT {
            return Err(ChunkError::Format { found: format });
        }
        let seed = r.u64()?;
        let scenario = u128::from_le_bytes(r.array()?);
        let shape = Shape {
            periods: r.u64()?,
            agents: r.u64()?,
            intervals: r.u64()?,
        };
        let count = r.u64()?;
        let intervals = usize::try_from(shape.intervals).map_err(|_| r.truncated())?;
        let mut outcomes = Vec::new();
        for _ in 0..count {
            let run = r.u64()?;
            let bound = r.f64()?;
            let clip_fraction = r.f64()?;
            let diverged = r.pair()?.map(|(time, agent)| Diverged {
                time,
                agent: agent as usize,
            });
            let mut settle = Vec::with_capacity(intervals.min(1 << 16));
            let mut ultimate = Vec::with_capacity(intervals.min(1 << 16));
            for _ in 0..intervals {
                let mut s = [None; 5];
                for x in &mut s {
                    *x = r.f64()?;
                }
                let mut u = [None; 5];
                for x in &mut u {
                    *x = r.pair()?.map(|(max, rms)| UltimateBound {
                        max,
                        rms: f64::from_bits(rms),
                    });
                }
                settle.push(s);
                ultimate.push(u);
            }
            outcomes.push(RunOutcome {
                run,
                settle,
                ultimate,
                bound,
                diverged,
                clip_fraction,
            });
        }
        if r.at != bytes.len() {
            return Err(ChunkError::Trailing {
                extra: bytes.len() - r.at,
            });
        }
        Ok(SweepChunk {
            seed,
            scenario,
            shape,
            outcomes,
        })
    }
}

fn put_f64(w: &mut Vec<u8>, v: Option<f64>) {
    match v {
        None => w.push(0),
        Some(x) => {
            w.push(1);
            w.extend_from_slice(&x.to_le_bytes());
        }
    }
}

/// An optional (f64, 64 bits) pair: a diverged run's time and agent, a bound's max and RMS.
fn put_pair(w: &mut Vec<u8>, v: Option<(f64, u64)>) {
    match v {
        None => w.push(0),
        Some((x, y)) => {
            w.push(1);
            w.extend_from_slice(&x.to_le_bytes());
            w.extend_from_slice(&y.to_le_bytes());
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn truncated(&self) -> ChunkError {
        ChunkError::Truncated {
            at: self.bytes.len(),
        }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], ChunkError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or_else(|| self.truncated())?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], ChunkError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }

    fn u64(&mut self) -> Result<u64, ChunkError> {
        self.array().map(u64::from_le_bytes)
    }

    fn present(&mut self) -> Result<bool, ChunkError> {
        let at = self.at;
        match self.array::<1>()? {
            [0] => Ok(false),
            [1] => Ok(true),
            [tag] => Err(ChunkError::Tag { at, tag }),
        }
    }

    fn f64(&mut self) -> Result<Option<f64>, ChunkError> {
        if self.present()? {
            self.array().map(|b| Some(f64::from_le_bytes(b)))
        } else {
            Ok(None)
        }
    }

    fn pair(&mut self) -> Result<Option<(f64, u64)>, ChunkError> {
        if self.present()? {
            let x = f64::from_le_bytes(self.array()?);
            Ok(Some((x, self.u64()?)))
        } else {
            Ok(None)
        }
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
        let threads = resolve_threads(threads);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("mms-sweep-{i}"))
            .build()
            .map_err(|e| SweepError::ThreadPool {
                threads,
                message: e.to_string(),
            })?;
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
        Ok(SweepChunk {
            seed,
            scenario: self.scenario().fingerprint(),
            shape: Shape::of(self),
            outcomes,
        })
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
        assert_eq!(
            SweepChunk::from_bytes(&bytes[..bytes.len() - 1]),
            Err(ChunkError::Truncated {
                at: bytes.len() - 1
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
        let mut tag = bytes;
        let first_tag = 8 + 2 + 8 + 16 + 4 * 8 + 8;
        tag[first_tag] = 2;
        assert_eq!(
            SweepChunk::from_bytes(&tag),
            Err(ChunkError::Tag {
                at: first_tag,
                tag: 2
            })
        );
    }
}
