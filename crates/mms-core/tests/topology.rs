//! Graph, pinning, formations and switching signals (docs/model.md#graph-and-pinning, #formations): the paper's spectrum,
//! reachability against a breadth-first search written here, the action of L + diag P and
//! V0 against a dense matrix, formation closure and the boundary rule of `piece_at`.

mod common;
use common::*;
use mms_core::*;
use nalgebra::{DMatrix, Vector2};
use proptest::prelude::*;
use std::collections::VecDeque;

fn paper_topology(pinning: [f64; 6]) -> TopologyBuf<f64> {
    TopologyBuf::new(6, &[paper_graph(pinning)])
}

/// Dense L + diag P from an edge list, independently of the CSR.
fn dense_pinned_laplacian(
    n: usize,
    edges: &[(usize, usize, f64)],
    pinning: &[f64],
) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    for &(i, j, w) in edges {
        m[(i, j)] -= w;
        m[(j, i)] -= w;
        m[(i, i)] += w;
        m[(j, j)] += w;
    }
    for i in 0..n {
        m[(i, i)] += pinning[i];
    }
    m
}

/// Agents with a path from the leader, by breadth-first search over edges of positive weight.
fn bfs_reached(n: usize, edges: &[(usize, usize, f64)], pinning: &[f64]) -> Vec<bool> {
    let mut reached: Vec<bool> = pinning.iter().map(|&p| p > 0.0).collect();
    let mut queue: VecDeque<usize> = (0..n).filter(|&i| reached[i]).collect();
    while let Some(i) = queue.pop_front() {
        for &(a, b, w) in edges {
            if w <= 0.0 {
                continue;
            }
            let other = if a == i {
                b
            } else if b == i {
                a
            } else {
                continue;
            };
            if !reached[other] {
                reached[other] = true;
                queue.push_back(other);
            }
        }
    }
    reached
}

#[test]
fn paper_spectrum() {
    let buf = paper_topology(PAPER_PINNING);
    let view = buf.view();
    let eig = pinned_laplacian_eigenvalues(&view.piece(0));
    // (3 ∓ √5)/2, 1, 1, (3 + √5)/2, 2 ± √3 as a set, ascending.
    let expected = [0.268, 0.382, 1.0, 1.0, 2.618, 3.732];
    assert_eq!(eig.len(), 6);
    for (e, x) in eig.iter().zip(expected) {
        assert!((e - x).abs() < 1e-3, "{eig:?}");
    }
    let (lo, hi) = laplacian_extremes(&view.piece(0));
    assert!((lo - (2.0 - 3f64.sqrt())).abs() < 1e-12 && (hi - (2.0 + 3f64.sqrt())).abs() < 1e-12);
}

#[test]
fn paper_csr_rows_and_degrees() {
    let buf = paper_topology(PAPER_PINNING);
    let g = buf.view().piece(0);
    let rows: Vec<Vec<(usize, f64)>> = (0..6).map(|i| g.neighbors(i).collect()).collect();
    assert_eq!(
        rows,
        vec![
            vec![(2, 1.0), (3, 1.0)],
            vec![],
            vec![(0, 1.0)],
            vec![(0, 1.0)],
            vec![(5, 1.0)],
            vec![(4, 1.0)],
        ]
    );
    let degrees: Vec<f64> = (0..6).map(|i| g.degree(i)).collect();
    assert_eq!(degrees, vec![3.0, 1.0, 1.0, 1.0, 2.0, 1.0]);
}

#[test]
fn paper_reachability_and_corollary_1() {
    let mut reached = [false; 6];
    let buf = paper_topology(PAPER_PINNING);
    assert_eq!(
        unreachable_from_leader(&buf.view().piece(0), &mut reached),
        0
    );
    assert!(reached.iter().all(|&r| r));
    // The paper's "agent 2" (index 1) has no neighbours: unpinned, nothing reaches it.
    let buf = paper_topology([1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let g = buf.view().piece(0);
    assert_eq!(unreachable_from_leader(&g, &mut reached), 1);
    assert_eq!(reached, [true, false, true, true, true, true]);
    let (lo, _) = laplacian_extremes(&g);
    assert!(lo.abs() < 1e-12, "λmin = {lo} with an unreachable agent");
    // Unpinning agent 4 cuts off the component {4, 5}.
    let buf = paper_topology([1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(
        unreachable_from_leader(&buf.view().piece(0), &mut reached),
        2
    );
    assert_eq!(reached, [true, true, true, true, false, false]);
}

#[test]
fn paper_formations_are_closed() {
    let buf = FormationBuf::new(&paper_formations());
    let view = buf.view();
    assert_eq!(view.switching.pieces(), 3);
    for s in 0..3 {
        // Independently of closure_residual: sum the table here.
        let sum: Vector2<f64> = view.piece(s).iter().sum();
        assert!(sum.norm() < 1e-12, "formation {s}: Σ η = {sum}");
        assert!(view.closure_residual(s) < 1e-12);
    }
    // closure_residual sees an open formation.
    let mut open = paper_formations();
    open[1].1[0].x += 0.5;
    let buf = FormationBuf::new(&open);
    assert!((buf.view().closure_residual(1) - 0.5).abs() < 1e-12);
}

#[test]
fn paper_switching_instants() {
    let untils = [15.0, 35.0];
    let h = 0.01;
    assert_eq!(piece_at(&untils, 1500.0 * h, h), 1);
    assert_eq!(piece_at(&untils, 1499.0 * h, h), 0);
    assert_eq!(piece_at(&untils, 3500.0 * h, h), 2);
    assert_eq!(piece_at(&untils, 3499.0 * h, h), 1);
    assert_eq!(piece_at(&untils, 0.0, h), 0);
    assert_eq!(piece_at(&untils, 1e6, h), 2);
    // Through the network, with t_k = k·h by multiplication.
    let sim = paper_sim(Discretization::Explicit, h);
    let net = sim.network();
    assert_eq!(net.dwell_interval(1499), 0);
    assert_eq!(net.dwell_interval(1500), 1);
    assert_eq!(net.dwell_interval(3500), 2);
    assert_eq!(
        net.formations.at(net.stepping.time(1500), h)[0],
        Vector2::new(2.0, SQRT3)
    );
    // At 1 ms too.
    assert_eq!(piece_at(&untils, 15000.0 * 0.001, 0.001), 1);
    assert_eq!(piece_at(&untils, 14999.0 * 0.001, 0.001), 0);
    // Accumulated time would miss it: Σ 0.01 (1500 times) < 15.
    let accumulated = (0..1500).fold(0.0, |t, _| t + h);
    assert!(accumulated != 15.0);
}

#[test]
fn switching_topology_schedule() {
    let pieces = [
        TopologyPiece {
            until: Some(2.0),
            edges: vec![(0, 1, 1.0)],
            pinning: vec![1.0, 0.0, 0.0],
        },
        TopologyPiece {
            until: None,
            edges: vec![(1, 2, 0.5), (0, 2, 2.0)],
            pinning: vec![0.0, 3.0, 0.0],
        },
    ];
    let buf = TopologyBuf::new(3, &pieces);
    let view = buf.view();
    let g0 = view.at(1.99, 0.01);
    assert_eq!(g0.neighbors(0).collect::<Vec<_>>(), vec![(1, 1.0)]);
    assert_eq!(g0.neighbors(2).count(), 0);
    assert_eq!(g0.pinning, &[1.0, 0.0, 0.0]);
    let g1 = view.at(200.0 * 0.01, 0.01);
    assert_eq!(g1.neighbors(0).collect::<Vec<_>>(), vec![(2, 2.0)]);
    assert_eq!(
        g1.neighbors(2).collect::<Vec<_>>(),
        vec![(0, 2.0), (1, 0.5)]
    );
    assert_eq!(g1.pinning, &[0.0, 3.0, 0.0]);
    assert_eq!(g1.degree(2), 2.5);
}

/// A random undirected graph: n agents, edges with weight 0 (present in the rows but
/// ignored) or in [0.1, 3], pinning 0 or in [0.1, 3].
fn random_graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>, Vec<f64>)> {
    (1usize..9).prop_flat_map(|n| {
        let pairs: Vec<(usize, usize)> =
            (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).collect();
        let m = pairs.len();
        (
            Just(n),
            proptest::collection::vec(
                prop_oneof![3 => Just(None), 1 => Just(Some(0.0)), 2 => (0.1f64..3.0).prop_map(Some)],
                m,
            )
            .prop_map(move |ws| {
                pairs
                    .iter()
                    .zip(ws)
                    .filter_map(|(&(i, j), w)| w.map(|w| (i, j, w)))
                    .collect::<Vec<_>>()
            }),
            proptest::collection::vec(prop_oneof![2 => Just(0.0), 1 => 0.1f64..3.0], n),
        )
    })
}

proptest! {
    #[test]
    fn lambda_min_positive_iff_every_agent_reachable(g in random_graph()) {
        let (n, edges, pinning) = g;
        let buf = TopologyBuf::new(n, &[TopologyPiece { until: None, edges: edges.clone(), pinning: pinning.clone() }]);
        let view = buf.view();
        let topo = view.piece(0);
        let expected = bfs_reached(n, &edges, &pinning);
        let mut reached = vec![false; n];
        let unreachable = unreachable_from_leader(&topo, &mut reached);
        prop_assert_eq!(&reached, &expected);
        prop_assert_eq!(unreachable, expected.iter().filter(|r| !**r).count());
        let (lo, hi) = laplacian_extremes(&topo);
        // Weights ≥ 0.1 on ≤ 8 agents keep λmin of a connected, pinned graph far above 1e-6.
        prop_assert_eq!(lo > 1e-6, unreachable == 0, "λmin = {}, reached {:?}", lo, reached);
        prop_assert!(lo > -1e-9);
        // Against the dense matrix built here.
        let dense = dense_pinned_laplacian(n, &edges, &pinning);
        let mut eig: Vec<f64> = dense.symmetric_eigenvalues().iter().copied().collect();
        eig.sort_by(f64::total_cmp);
        let ours = pinned_laplacian_eigenvalues(&topo);
        for (a, b) in ours.iter().zip(&eig) {
            prop_assert!((a - b).abs() < 1e-9, "{ours:?} vs {eig:?}");
        }
        prop_assert!((hi - eig[n - 1]).abs() < 1e-9);
    }

    #[test]
    fn apply_and_lyapunov_match_the_dense_matrix(
        g in random_graph(),
        xs in proptest::collection::vec((-5.0f64..5.0, -5.0f64..5.0), 8),
        a0 in (-2.0f64..2.0, -2.0f64..2.0),
    ) {
        let (n, edges, pinning) = g;
        let buf = TopologyBuf::new(n, &[TopologyPiece { until: None, edges: edges.clone(), pinning: pinning.clone() }]);
        let view = buf.view();
        let topo = view.piece(0);
        let dense = dense_pinned_laplacian(n, &edges, &pinning);
        let x: Vec<Vector2<f64>> = xs[..n].iter().map(|&(a, b)| Vector2::new(a, b)).collect();
        let a0 = Vector2::new(a0.0, a0.1);
        let mut v0 = 0.0;
        for axis in 0..2 {
            let col = nalgebra::DVector::from_iterator(n, x.iter().map(|v| v[axis]));
            let mx = &dense * &col;
            for i in 0..n {
                prop_assert!((topo.apply(&x, i)[axis] - mx[i]).abs() < 1e-10);
            }
            let abar = nalgebra::DVector::from_iterator(n, x.iter().map(|v| v[axis] - a0[axis]));
            v0 += 0.5 * abar.dot(&(&dense * &abar));
        }
        let ours = estimator_lyapunov(&topo, &x, &a0);
        prop_assert!((ours - v0).abs() < 1e-10 * (1.0 + v0.abs()), "{ours} vs {v0}");
    }

    /// docs/model.md#sampled-data-stepping's rule: with t_k = k·h and a boundary at K·h however it was rounded (as the
    /// product, as a quotient, or read from decimals as a scenario file gives it), k < K is
    /// before the switch and k ≥ K after it.
    #[test]
    fn piece_at_boundary_rule(
        big_k in 1u64..2_000_000, mantissa in 1u64..100, exponent in 1u32..5, how in 0usize..3
    ) {
        let h: f64 = format!("{mantissa}e-{exponent}").parse().unwrap();
        let kf = big_k as f64;
        let until = match how {
            0 => kf * h,
            1 => kf / (1.0 / h),
            _ => format!("{}e-{exponent}", big_k * mantissa).parse::<f64>().unwrap(),
        };
        let untils = [until];
        prop_assert_eq!(piece_at(&untils, kf * h, h), 1, "k = K = {}, h = {}, until = {}", big_k, h, until);
        prop_assert_eq!(piece_at(&untils, (kf - 1.0) * h, h), 0);
        prop_assert_eq!(piece_at(&untils, (kf + 1.0) * h, h), 1);
    }

    #[test]
    fn piece_at_counts_passed_boundaries(
        mut untils in proptest::collection::vec(0.0f64..100.0, 0..6),
        t in -1.0f64..101.0,
    ) {
        untils.sort_by(f64::total_cmp);
        untils.dedup();
        let h = 0.01;
        let expected = untils.iter().filter(|&&u| t >= u - 1e-9 * h).count();
        prop_assert_eq!(piece_at(&untils, t, h), expected);
    }
}

/// A random sparse graph on many agents: a random spanning-ish set of edges (each agent
/// linked to a few random others), random weights and a few pinned agents.
fn sparse_graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>, Vec<f64>)> {
    (20usize..120, any::<u64>()).prop_map(|(n, seed)| {
        let mut state = seed | 1;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut seen = std::collections::HashSet::new();
        let mut edges = Vec::new();
        for i in 1..n {
            for _ in 0..2 {
                let j = (next() % i as u64) as usize;
                if seen.insert((j, i)) {
                    edges.push((j, i, 0.1 + (next() % 1000) as f64 / 300.0));
                }
            }
        }
        let mut pinning = vec![0.0; n];
        for _ in 0..3 {
            pinning[(next() % n as u64) as usize] = 0.5 + (next() % 100) as f64 / 50.0;
        }
        (n, edges, pinning)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The sparse method (used beyond DENSE_MAX_AGENTS) against the dense spectrum: λmin
    /// to 1e-9 relative, λmax bounded from above, and A1's failure seen as λmin = 0.
    #[test]
    fn sparse_extremes_match_the_dense_spectrum(g in sparse_graph(), unpin in any::<bool>()) {
        let (n, edges, mut pinning) = g;
        if unpin {
            pinning.iter_mut().for_each(|p| *p = 0.0);
        }
        let buf = TopologyBuf::new(n, &[TopologyPiece { until: None, edges, pinning }]);
        let view = buf.view();
        let topo = view.piece(0);
        let eig = pinned_laplacian_eigenvalues(&topo);
        let sparse = sparse_pinned_laplacian_extremes(&topo);
        prop_assert!(sparse.min_is_exact);
        if unpin {
            prop_assert_eq!(sparse.min, 0.0);
        } else {
            prop_assert!((sparse.min - eig[0]).abs() <= 1e-9 * eig[0], "{} vs {}", sparse.min, eig[0]);
        }
        prop_assert!(sparse.max >= eig[n - 1] * (1.0 - 1e-12));
    }
}

/// A ring of 10⁴ agents pinned at one agent: λmin is tiny (about (π/2n)²·…), the
/// sparse method still resolves it, and the closed form of the path-like spectrum checks it:
/// for a ring pinned at agent 0 with p = 1 the dense value is out of reach, so compare with
/// a ring of 2000 done both ways.
#[test]
fn sparse_extremes_of_large_rings() {
    let ring = |n: usize| {
        let edges: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, (i + 1) % n, 1.0)).collect();
        let mut pinning = vec![0.0; n];
        pinning[0] = 1.0;
        TopologyBuf::new(
            n,
            &[TopologyPiece {
                until: None,
                edges,
                pinning,
            }],
        )
    };
    let buf = ring(600);
    let topo = buf.view().piece(0);
    let dense = pinned_laplacian_eigenvalues(&topo);
    let sparse = sparse_pinned_laplacian_extremes(&topo);
    assert!(
        (sparse.min - dense[0]).abs() <= 1e-9 * dense[0],
        "{} vs {}",
        sparse.min,
        dense[0]
    );
    assert!((sparse.max - 5.0).abs() < 1e-12 && dense[599] <= 5.0);
    let buf = ring(10_000);
    let topo = buf.view().piece(0);
    let e = pinned_laplacian_extremes(&topo);
    assert!(e.min_is_exact && e.max_is_bound);
    assert!(e.min > 0.0 && e.min < 1e-6, "λmin = {}", e.min);
}

/// A ring of n agents (weights 1) pinned at every k-th agent (gain 1): 0, k, 2k, …
fn periodically_pinned_ring(n: usize, k: usize) -> TopologyBuf<f64> {
    let edges: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, (i + 1) % n, 1.0)).collect();
    let pinning = (0..n)
        .map(|i| if i.is_multiple_of(k) { 1.0 } else { 0.0 })
        .collect();
    TopologyBuf::new(
        n,
        &[TopologyPiece {
            until: None,
            edges,
            pinning,
        }],
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Rings pinned every k-th agent, k dividing n or not (then one segment between pins is
    /// longer than the rest and λmin sits just below a cluster of nearly equal eigenvalues,
    /// where Lanczos without shifts stalls): the sparse method against a dense solve of the
    /// matrix built from the edge list, and its certified bracket holds the dense value.
    #[test]
    fn sparse_extremes_of_periodically_pinned_rings(n in 20usize..300, k in 1usize..80) {
        let k = k.min(n);
        let buf = periodically_pinned_ring(n, k);
        let topo = buf.view().piece(0);
        let edges: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, (i + 1) % n, 1.0)).collect();
        let mut eig: Vec<f64> = dense_pinned_laplacian(n, &edges, topo.pinning)
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .collect();
        eig.sort_by(f64::total_cmp);
        let e = sparse_pinned_laplacian_extremes(&topo);
        prop_assert_eq!(e.method, MinMethod::ShiftInvertLanczos);
        prop_assert!(e.min_is_exact);
        prop_assert!((e.min - eig[0]).abs() <= 1e-9 * eig[0], "{} vs {}", e.min, eig[0]);
        let slack = 1e-13 * eig[n - 1];
        prop_assert!(e.min_lower <= eig[0] + slack && e.min >= eig[0] - slack,
            "({}, {}] vs {}", e.min_lower, e.min, eig[0]);
        prop_assert!(e.min - e.min_lower <= 1e-9 * e.min + 1e-12);
        prop_assert!(e.max >= eig[n - 1] * (1.0 - 1e-12));
    }
}

/// The eigenvalues below σ of a ring of n agents (weights 1) pinned every k-th agent (gain
/// 1): the negative pivots of LDLᵀ of the cyclic tridiagonal M − σI in natural order
/// (Sylvester), eliminating agent i into agent i + 1 and into the last agent (the corner).
fn ring_eigenvalues_below(n: usize, k: usize, sigma: f64) -> usize {
    let diagonal = |i: usize| 2.0 + if i.is_multiple_of(k) { 1.0 } else { 0.0 } - sigma;
    let (mut negative, mut d, mut corner, mut last) = (0, diagonal(0), -1.0, diagonal(n - 1));
    for i in 0..n - 2 {
        negative += usize::from(d < 0.0);
        let next_corner = if i + 1 == n - 2 { -1.0 } else { 0.0 } + corner / d;
        last -= corner * corner / d;
        (d, corner) = (diagonal(i + 1) - 1.0 / d, next_corner);
    }
    negative += usize::from(d < 0.0);
    last -= corner * corner / d;
    negative + usize::from(last < 0.0)
}

/// λmin of that ring by bisection on [`ring_eigenvalues_below`], independent of the
/// envelope factor and of Lanczos.
fn ring_lambda_min_by_bisection(n: usize, k: usize) -> f64 {
    let (mut lo, mut hi) = (0.0, 3.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ring_eigenvalues_below(n, k, mid) > 0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Regression for issue 23 (item 4): n = 100001 pinned every 50th agent (one segment of 50
/// free agents among 1999 of 49) took 120 Lanczos steps on the inverse, the cap, with full
/// reorthogonalisation: 3.4 s in validate, 45 s at 10⁶ + 1. The work must stay bounded,
/// whatever the pinning, and λmin agrees with bisection on the inertia of the cyclic
/// tridiagonal matrix.
#[test]
fn shift_invert_work_stays_bounded_when_the_period_does_not_divide_n() {
    for (n, k) in [(100_000, 50), (100_001, 50), (100_001, 7), (100_003, 1000)] {
        let buf = periodically_pinned_ring(n, k);
        let e = pinned_laplacian_extremes(&buf.view().piece(0));
        let reference = ring_lambda_min_by_bisection(n, k);
        assert_eq!(e.method, MinMethod::ShiftInvertLanczos, "n = {n}, k = {k}");
        assert!(
            (e.min - reference).abs() <= 1e-11 * reference + 1e-15,
            "n = {n}, k = {k}: {} vs bisection {reference}",
            e.min
        );
        // The bracket: 1e-10 relative, or 64 ulps of the largest degree (3) when wider.
        assert!(
            e.min_lower <= reference + 1e-15 && e.min - e.min_lower <= 1e-9 * e.min + 1e-13,
            "n = {n}, k = {k}: ({}, {}] vs bisection {reference}",
            e.min_lower,
            e.min
        );
        assert!(
            e.solves <= 40 && e.factorizations <= 20,
            "n = {n}, k = {k}: {} solves, {} factorisations",
            e.solves,
            e.factorizations
        );
    }
}
