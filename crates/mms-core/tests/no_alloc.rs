//! Stepping allocates nothing: a counting global allocator around the system one. Its own
//! test binary, since the allocator is global; allocations are counted per thread, and only
//! while the thread asks for it, so tests running in parallel do not see each other's.
#![allow(unsafe_code)]

mod common;
use common::*;
use mms_core::*;
use nalgebra::Vector2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: during thread teardown the slots may be gone; nothing is counted then.
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a
// side effect only.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread while `f` runs.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn the_counter_counts() {
    let n = allocations_in(|| {
        let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
        drop(v);
    });
    assert_eq!(n, 1);
}

#[test]
fn simulation_steps_allocate_nothing() {
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let mut sim = paper_sim(disc, 0.01);
        draw_initial(&mut sim, 2, 3);
        let mut last = None;
        let n = allocations_in(|| {
            for _ in 0..1600 {
                last = Some(sim.step().expect("finite"));
            }
            // The two-phase step as well.
            for _ in 0..100 {
                sim.control();
                sim.tau_mut()[1] = Vector2::zeros();
                sim.advance().expect("finite");
            }
        });
        assert_eq!(n, 0, "{disc:?}: {n} allocations in 1100 steps");
        assert!(last.unwrap().formation.is_finite());
    }
}

/// Eight runs of the paper's team in the lanes of a `Batch<F64x8, …>`: after the first step
/// (the only one that may set anything up), stepping allocates nothing, in one step or in
/// its two phases.
#[test]
fn batch_steps_in_lanes_allocate_nothing() {
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let runs: Vec<PaperSim> = (0..8)
            .map(|r| {
                let mut sim = paper_sim(disc, 0.01);
                draw_initial(&mut sim, 2, r);
                sim
            })
            .collect();
        let mut batch = paper_batch::<F64x8>(disc, &runs);
        batch.step();
        let mut finite = Mask8::splat(true);
        let n = allocations_in(|| {
            for _ in 0..1600 {
                finite = finite & batch.step().1;
            }
            for _ in 0..100 {
                batch.control();
                batch.tau_mut()[1] = Vector2::zeros();
                finite = finite & batch.advance().1;
            }
        });
        assert_eq!(n, 0, "{disc:?}: {n} allocations in 1700 steps of 8 lanes");
        assert!(finite.all(), "{disc:?}: every lane finite");
    }
}

/// Every imperfection at once (true arms, a torque limit, a disturbance, noise, a delay of
/// 3 periods, packet loss): the buffers are sized when the imperfections are set, and
/// stepping allocates nothing.
#[test]
fn imperfect_steps_allocate_nothing() {
    let mut sim = paper_sim(Discretization::ImplicitLocal, 0.01);
    let mut heavy = Planar2::<f64>::uniform();
    heavy.m2 = 1.4;
    sim.set_imperfections(Imperfections {
        plant: Some(vec![heavy; 6]),
        torque_limit: Some(vec![Vector2::new(60.0, 25.0); 6]),
        disturbance: Some(Disturbance {
            amplitude: Vector2::new(2.0, 1.0),
            frequency: 0.5,
            phase_step: 1.0,
        }),
        noise_q: 1e-3,
        noise_qd: 1e-2,
        delay: 3,
        packet_loss: 0.1,
    });
    draw_initial(&mut sim, 2, 3);
    sim.reseed(2, 3);
    let n = allocations_in(|| {
        for _ in 0..1500 {
            sim.step().expect("finite");
        }
    });
    assert_eq!(n, 0, "{n} allocations in 1500 imperfect steps");
    assert!(sim.clip_fraction().is_some() && sim.loss_rate().is_some());
}

/// The paper's network from plain arrays only, as a `no_std` caller would build it.
mod borrowed {
    use super::*;

    pub const ROW_START: [u32; 7] = [0, 2, 2, 3, 4, 5, 6];
    pub const NEIGHBOR: [u32; 6] = [2, 3, 0, 0, 5, 4];
    pub const WEIGHT: [f64; 6] = [1.0; 6];
    pub const PINNING: [f64; 6] = PAPER_PINNING;
    pub const FORMATION_UNTILS: [f64; 2] = [15.0, 35.0];

    pub fn offsets() -> [Vector2<f64>; 18] {
        let mut out = [Vector2::zeros(); 18];
        for (s, (_, piece)) in paper_formations().iter().enumerate() {
            out[6 * s..6 * s + 6].copy_from_slice(piece);
        }
        out
    }
}

#[test]
fn borrowed_network_steps_allocate_nothing_and_match_the_simulation() {
    let models = [Planar2::<f64>::uniform(); 6];
    let leader = paper_leader();
    let offsets = borrowed::offsets();
    for disc in [Discretization::Explicit, Discretization::ImplicitLocal] {
        let net = Network {
            models: &models,
            leader: &leader,
            topology: TopologySchedule {
                switching: Switching { untils: &[] },
                row_start: &borrowed::ROW_START,
                neighbor: &borrowed::NEIGHBOR,
                weight: &borrowed::WEIGHT,
                pinning: &borrowed::PINNING,
                agents: 6,
            },
            formations: FormationSchedule {
                switching: Switching {
                    untils: &borrowed::FORMATION_UNTILS,
                },
                offsets: &offsets,
                agents: 6,
            },
            law: paper_law(disc),
            stepping: stepping(0.01, 50.0),
            lanes: core::marker::PhantomData,
        };
        let mut sim = paper_sim(disc, 0.01);
        draw_initial(&mut sim, 2, 3);
        let (mut q, mut qd, mut a) = (
            [Vector2::zeros(); 6],
            [Vector2::zeros(); 6],
            [Vector2::zeros(); 6],
        );
        q.copy_from_slice(sim.q());
        qd.copy_from_slice(sim.qd());
        a.copy_from_slice(sim.a());
        let mut tau = [Vector2::zeros(); 6];
        let mut commands = [AgentCommand {
            torque: Vector2::zeros(),
            next_estimate: Vector2::zeros(),
            reference_acceleration: Vector2::zeros(),
        }; 6];
        // 1600 periods: across the formation switch at t = 15.
        let mut errors = [None; 1600];
        let n = allocations_in(|| {
            for (k, slot) in errors.iter_mut().enumerate() {
                *slot = Some(
                    net.step(k as u64, &mut q, &mut qd, &mut a, &mut tau, &mut commands)
                        .expect("finite"),
                );
            }
        });
        assert_eq!(n, 0, "{disc:?}: {n} allocations");
        // The same operations in the same order as the owned Simulation: bit for bit.
        for (k, e) in errors.iter().enumerate() {
            assert_eq!(sim.step().unwrap(), e.unwrap(), "{disc:?}, period {k}");
        }
        assert_eq!((sim.q(), sim.qd(), sim.a()), (&q[..], &qd[..], &a[..]));
    }
}
