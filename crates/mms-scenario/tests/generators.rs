//! Generated graphs, pinnings and formations (docs/scenario.md#generators): the edge counts
//! and degrees of each family, the random ones deterministic for a seed, the formations
//! closed, the pinning rules' counts, and bad generator specs reported with their field
//! paths.

use mms_scenario::{EdgeSpec, Scenario, generators};
use serde_json::{Value, json};
use std::collections::BTreeSet;

/// The paper's scenario with n agents, `graph` and `formations` replaced.
fn team(n: usize, graph: Value, formations: Value) -> Value {
    let mut v: Value = serde_json::from_str(mms_scenario::PAPER_JSON).expect("paper parses");
    v["agents"]["count"] = json!(n);
    v["graph"] = graph;
    v["formations"] = formations;
    v
}

fn polygon() -> Value {
    json!([{"polygon": {"radius": 2.0}}])
}

fn load(n: usize, graph: Value) -> Scenario {
    Scenario::from_value(team(n, graph, polygon())).unwrap_or_else(|e| panic!("{e}"))
}

/// Neighbour counts per agent.
fn degrees(n: usize, edges: &[EdgeSpec]) -> Vec<usize> {
    let mut d = vec![0; n];
    for e in edges {
        d[e.i] += 1;
        d[e.j] += 1;
    }
    d
}

/// Every edge i ≠ j in range, each pair once.
fn assert_simple(n: usize, edges: &[EdgeSpec]) {
    let mut seen = BTreeSet::new();
    for e in edges {
        assert!(e.i < n && e.j < n && e.i != e.j, "{e:?}");
        assert!(seen.insert((e.i.min(e.j), e.i.max(e.j))), "repeated {e:?}");
    }
}

fn edges_of(n: usize, graph: Value) -> Vec<EdgeSpec> {
    let s = load(n, graph);
    let edges = s.graph[0].edges.clone();
    assert_simple(n, &edges);
    edges
}

#[test]
fn ring_path_star_complete_and_grid_have_their_edges_and_degrees() {
    let pin = json!({"first": 1});
    for n in [3, 6, 1000] {
        let ring = edges_of(n, json!({"ring": {}, "pinning": pin}));
        assert_eq!(ring.len(), n);
        assert!(degrees(n, &ring).iter().all(|d| *d == 2));

        let path = edges_of(n, json!({"path": {}, "pinning": pin}));
        assert_eq!(path.len(), n - 1);
        let d = degrees(n, &path);
        assert_eq!((d[0], d[n - 1]), (1, 1));
        assert!(d[1..n - 1].iter().all(|d| *d == 2));

        let star = edges_of(n, json!({"star": {}, "pinning": pin}));
        assert_eq!(star.len(), n - 1);
        let d = degrees(n, &star);
        assert_eq!(d[0], n - 1);
        assert!(d[1..].iter().all(|d| *d == 1));
    }
    for n in [2, 7, 60] {
        let complete = edges_of(n, json!({"complete": {}, "pinning": pin}));
        assert_eq!(complete.len(), n * (n - 1) / 2);
        assert!(degrees(n, &complete).iter().all(|d| *d == n - 1));
    }
    for (rows, cols, least, most) in [(1, 6, 1, 2), (2, 3, 2, 3), (5, 7, 2, 4), (50, 20, 2, 4)] {
        let n = rows * cols;
        let grid = edges_of(
            n,
            json!({"grid": {"rows": rows, "cols": cols}, "pinning": pin}),
        );
        assert_eq!(grid.len(), rows * (cols - 1) + cols * (rows - 1));
        let d = degrees(n, &grid);
        assert_eq!(
            (*d.iter().min().unwrap(), *d.iter().max().unwrap()),
            (least, most)
        );
        // Agent r·cols + c is joined to its right and lower neighbours.
        assert!(grid.contains(&EdgeSpec {
            i: 0,
            j: 1,
            weight: 1.0
        }));
        if rows > 1 {
            assert!(grid.contains(&EdgeSpec {
                i: 0,
                j: cols,
                weight: 1.0
            }));
        }
    }
}

#[test]
fn weights_are_one_unless_given() {
    let unit = edges_of(6, json!({"ring": {}, "pinning": {"first": 1}}));
    assert!(unit.iter().all(|e| e.weight == 1.0));
    let heavy = edges_of(6, json!({"ring": {"weight": 2.5}, "pinning": {"first": 1}}));
    assert!(heavy.iter().all(|e| e.weight == 2.5));
}

#[test]
fn random_graph_has_about_p_of_the_pairs_and_is_fixed_by_its_seed() {
    let (n, p) = (2000usize, 0.01);
    let pairs = (n * (n - 1) / 2) as f64;
    let (mean, sd) = (p * pairs, (p * (1.0 - p) * pairs).sqrt());
    let mut counts = Vec::new();
    for seed in 0..5u64 {
        let edges = generators::random(n, p, seed, 1.0);
        assert_simple(n, &edges);
        assert!(
            (edges.len() as f64 - mean).abs() < 5.0 * sd,
            "seed {seed}: {} edges, expected {mean} ± {sd}",
            edges.len()
        );
        assert_eq!(edges, generators::random(n, p, seed, 1.0), "seed {seed}");
        counts.push(edges);
    }
    assert_ne!(
        counts[0], counts[1],
        "different seeds give different graphs"
    );
    // The mean over the seeds is closer still.
    let total: usize = counts.iter().map(Vec::len).sum();
    assert!((total as f64 / 5.0 - mean).abs() < 5.0 * sd / 5f64.sqrt());
    // Through the loader: the same graph as the generator's.
    let loaded = edges_of(
        n,
        json!({"random": {"p": p, "seed": 3}, "pinning": {"every": 100}}),
    );
    assert_eq!(loaded, generators::random(n, p, 3, 1.0));
    assert!(generators::random(n, 0.0, 3, 1.0).is_empty());
    assert_eq!(generators::random(30, 1.0, 3, 1.0).len(), 30 * 29 / 2);
}

/// The symmetrised k-nearest-neighbour graph by brute force.
fn brute_nearest(n: usize, k: usize, seed: u64) -> BTreeSet<(usize, usize)> {
    let points = generators::nearest_points(n, seed);
    let mut out = BTreeSet::new();
    for i in 0..n {
        let mut others: Vec<(f64, usize)> = (0..n)
            .filter(|&j| j != i)
            .map(|j| {
                let (dx, dy) = (points[j][0] - points[i][0], points[j][1] - points[i][1]);
                (dx * dx + dy * dy, j)
            })
            .collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, j) in &others[..k] {
            out.insert((i.min(j), i.max(j)));
        }
    }
    out
}

#[test]
fn nearest_graph_is_the_symmetrised_k_nearest_neighbours_fixed_by_its_seed() {
    for (n, k, seed) in [
        (2, 1, 0),
        (10, 9, 1),
        (300, 4, 3),
        (500, 1, 9),
        (400, 12, 5),
    ] {
        let edges = generators::nearest(n, k, seed, 1.0);
        assert_simple(n, &edges);
        let set: BTreeSet<(usize, usize)> = edges.iter().map(|e| (e.i, e.j)).collect();
        assert_eq!(set, brute_nearest(n, k, seed), "n {n}, k {k}, seed {seed}");
        assert!(degrees(n, &edges).iter().all(|d| *d >= k));
        assert_eq!(edges, generators::nearest(n, k, seed, 1.0));
    }
    assert_ne!(
        generators::nearest(300, 4, 3, 1.0),
        generators::nearest(300, 4, 4, 1.0)
    );
    let s = load(
        300,
        json!({"nearest": {"k": 4, "seed": 3}, "pinning": {"first": 1}}),
    );
    assert_eq!(s.graph[0].edges, generators::nearest(300, 4, 3, 1.0));
    // Symmetric: the core's rows list j under i exactly when they list i under j.
    let buf = s.topology();
    let t = buf.view().piece(0);
    for i in 0..300 {
        for (j, _) in t.neighbors(i) {
            assert!(t.neighbors(j).any(|(back, _)| back == i), "{i}-{j}");
        }
    }
}

#[test]
fn a_large_nearest_graph_is_quick() {
    let start = std::time::Instant::now();
    let edges = generators::nearest(10_000, 4, 1, 1.0);
    assert!(degrees(10_000, &edges).iter().all(|d| *d >= 4));
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
}

/// Σ_i η_i per joint, compensated, so the test measures the offsets' closure and not its
/// own rounding.
fn sum(offsets: &[Vec<f64>]) -> Vec<f64> {
    let m = offsets[0].len();
    (0..m)
        .map(|k| generators::compensated_sum(offsets.iter().map(|r| r[k])))
        .collect()
}

#[test]
fn generated_formations_are_closed_and_where_they_should_be() {
    for n in [1, 2, 5, 6, 100, 1000, 10_000] {
        for f in [
            generators::polygon(n, 2, 2.0, 0.3, [0, 1]),
            generators::polygon(n, 3, 1.0, 0.0, [2, 0]),
            generators::line(n, 2, 0.5, 1),
            generators::grid_formation(n, 3, n.div_ceil(4).max(1), 0.25, [0, 2]),
        ] {
            assert_eq!(f.len(), n);
            // Within 1e-12 of the offsets' scale (a polygon of radius ≤ 2: absolutely).
            let scale = f.iter().flatten().fold(1.0f64, |a, x| a.max(x.abs()));
            for s in sum(&f) {
                assert!(s.abs() <= 1e-12 * scale, "n {n}: sum {s}, scale {scale}");
            }
        }
    }
    let square = generators::polygon(4, 2, 1.0, 0.0, [0, 1]);
    for (row, want) in square
        .iter()
        .zip([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    {
        assert!((row[0] - want[0]).abs() < 1e-15 && (row[1] - want[1]).abs() < 1e-15);
    }
    // The other joints are 0; a line is centred on its middle agent.
    let tilted = generators::polygon(6, 3, 1.0, 0.0, [0, 2]);
    assert!(tilted.iter().all(|r| r[1] == 0.0));
    let line = generators::line(5, 2, 0.5, 1);
    let along: Vec<f64> = line.iter().map(|r| r[1]).collect();
    assert_eq!(along, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    assert!(line.iter().all(|r| r[0] == 0.0));
    // A grid of 2 × 3: agent r·3 + c at (0.5 c, 0.5 r), less the mean (0.5, 0.25).
    let grid = generators::grid_formation(6, 2, 3, 0.5, [0, 1]);
    assert_eq!(grid[4], vec![0.0, 0.25]);
    assert_eq!(grid[0], vec![-0.5, -0.25]);
    // Through the loader, with an `until`.
    let s = Scenario::from_value(team(
        6,
        json!({"ring": {}, "pinning": {"first": 1}}),
        json!([
            {"until": 10.0, "polygon": {"radius": 2.0, "phase": 0.5, "joints": [1, 0]}},
            {"until": 20.0, "line": {"spacing": 0.5}},
            {"grid": {"rows": 2, "cols": 3, "spacing": 0.5}}
        ]),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.formations[0].until, Some(10.0));
    assert_eq!(
        s.formations[0].offsets,
        generators::polygon(6, 2, 2.0, 0.5, [1, 0])
    );
    assert_eq!(s.formations[1].offsets, generators::line(6, 2, 0.5, 0));
    assert_eq!(s.formations[2].offsets, grid);
}

fn pinning_of(n: usize, rule: Value) -> Vec<f64> {
    load(n, json!({"ring": {}, "pinning": rule})).graph[0]
        .pinning
        .clone()
}

fn pinned(p: &[f64]) -> Vec<usize> {
    (0..p.len()).filter(|&i| p[i] > 0.0).collect()
}

#[test]
fn pinning_rules_pin_the_agents_they_say() {
    assert_eq!(pinned(&pinning_of(10, json!({"first": 3}))), vec![0, 1, 2]);
    assert_eq!(
        pinned(&pinning_of(10, json!({"first": 0}))),
        Vec::<usize>::new()
    );
    assert_eq!(pinned(&pinning_of(10, json!({"every": 4}))), vec![0, 4, 8]);
    assert_eq!(pinned(&pinning_of(1000, json!({"every": 50}))).len(), 20);
    assert_eq!(pinned(&pinning_of(10, json!({"every": 1}))).len(), 10);
    let gains = pinning_of(6, json!({"every": 2, "gain": 2.5}));
    assert_eq!(gains, vec![2.5, 0.0, 2.5, 0.0, 2.5, 0.0]);
    for (n, f, count) in [
        (1000, 0.1, 100),
        (10, 0.25, 3),
        (10, 0.01, 1),
        (10, 0.0, 0),
        (7, 1.0, 7),
    ] {
        let a = pinning_of(n, json!({"fraction": f, "seed": 4}));
        assert_eq!(pinned(&a).len(), count, "n {n}, f {f}");
        assert_eq!(a, pinning_of(n, json!({"fraction": f, "seed": 4})));
        assert!(a.iter().all(|p| *p == 0.0 || *p == 1.0));
    }
    assert_ne!(
        pinning_of(1000, json!({"fraction": 0.1, "seed": 4})),
        pinning_of(1000, json!({"fraction": 0.1, "seed": 5}))
    );
}

#[test]
fn switching_graphs_take_generators_piece_by_piece() {
    let s = load(
        6,
        json!([
            {"until": 10.0, "ring": {}, "pinning": {"first": 1}},
            {"until": 20.0, "edges": [[0, 1]], "pinning": [1, 1, 1, 1, 1, 1]},
            {"star": {"weight": 2}, "pinning": {"fraction": 0.5, "seed": 1}}
        ]),
    );
    assert_eq!(s.graph.len(), 3);
    assert_eq!(s.graph[0].edges, generators::ring(6, 1.0));
    assert_eq!(s.graph[2].edges, generators::star(6, 2.0));
    assert_eq!(pinned(&s.graph[2].pinning).len(), 3);
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
}

#[test]
fn generated_scenarios_round_trip_through_their_canonical_lists() {
    let s = Scenario::from_value(team(
        100,
        json!({"nearest": {"k": 3, "seed": 2}, "pinning": {"fraction": 0.05, "seed": 7}}),
        polygon(),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let again = Scenario::from_value(s.to_value()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again, s);
}

#[test]
fn facts_count_edges_degrees_and_pinned_agents() {
    let s = load(1000, json!({"ring": {}, "pinning": {"every": 50}}));
    let g = &s.facts().graph_intervals[0];
    assert_eq!(
        (g.edges, g.degree_min, g.degree_max, g.pinned),
        (1000, 2, 2, 20)
    );
    assert!(g.unreachable.is_empty());
    assert!(
        g.eigenvalues.is_empty(),
        "beyond the dense size only the extremes"
    );
    assert!(g.lambda_min > 0.0 && g.lambda_min_is_exact);
    assert!(g.lambda_max_is_bound && g.lambda_max <= 5.0 + 1e-12);
    let small = load(6, json!({"path": {}, "pinning": {"first": 1}}));
    let g = &small.facts().graph_intervals[0];
    assert_eq!(
        (g.edges, g.degree_min, g.degree_max, g.pinned),
        (5, 1, 2, 1)
    );
    assert_eq!(g.eigenvalues.len(), 6);
}

/// The paper with `graph` (or `formations`) replaced, and the exact message expected.
#[rustfmt::skip]
fn bad_cases() -> Vec<(Value, &'static str)> {
    let g = |graph: Value| team(6, graph, polygon());
    let f = |formations: Value| team(6, json!({"ring": {}, "pinning": {"first": 1}}), formations);
    let pin = json!({"first": 1});
    vec![
        (g(json!({"grid": {"rows": 0, "cols": 6}, "pinning": pin})), "graph.grid.rows: expected a positive integer, got 0"),
        (g(json!({"grid": {"rows": 2, "cols": 1.5}, "pinning": pin})), "graph.grid.cols: expected a positive integer, got 1.5"),
        (g(json!({"grid": {"rows": 2, "cols": "3"}, "pinning": pin})), "graph.grid.cols: expected a positive integer, got a string"),
        (g(json!({"grid": {"rows": 2, "cols": 4}, "pinning": pin})), "graph.grid: rows × cols = 2 × 4 = 8 agents, but agents.count = 6"),
        (g(json!({"grid": {"rows": 2}, "pinning": pin})), "graph.grid: missing field \"cols\""),
        (g(json!({"grid": {"rows": 2, "cols": 3, "colums": 3}, "pinning": pin})), "graph.grid: unknown field \"colums\", expected one of rows, cols, weight"),
        (g(json!({"ring": {"weight": -1}, "pinning": pin})), "graph.ring.weight: must be >= 0, got -1"),
        (g(json!({"ring": 3, "pinning": pin})), "graph.ring: expected an object, got a number"),
        (g(json!({"ring": {}, "path": {}, "pinning": pin})), "graph: give one of \"edges\" or a generator (ring, path, star, complete, grid, random, nearest), not both \"ring\" and \"path\""),
        (g(json!({"edges": [[0, 1]], "star": {}, "pinning": pin})), "graph: give one of \"edges\" or a generator (ring, path, star, complete, grid, random, nearest), not both \"edges\" and \"star\""),
        (g(json!({"pinning": pin})), "graph: missing field \"edges\""),
        (g(json!({"circle": {}, "pinning": pin})), "graph: unknown field \"circle\", expected one of edges, ring, path, star, complete, grid, random, nearest, pinning"),
        (g(json!({"random": {"p": 1.5, "seed": 1}, "pinning": pin})), "graph.random.p: must be <= 1 (a probability), got 1.5"),
        (g(json!({"random": {"p": -0.1, "seed": 1}, "pinning": pin})), "graph.random.p: must be >= 0, got -0.1"),
        (g(json!({"random": {"p": 0.5}, "pinning": pin})), "graph.random: missing field \"seed\""),
        (g(json!({"random": {"p": 0.5, "seed": -2}, "pinning": pin})), "graph.random.seed: must be >= 0, got -2"),
        (g(json!({"nearest": {"k": 6, "seed": 1}, "pinning": pin})), "graph.nearest.k: must be < agents.count = 6 (an agent has at most 5 others), got 6"),
        (g(json!({"nearest": {"k": 0, "seed": 1}, "pinning": pin})), "graph.nearest.k: expected a positive integer, got 0"),
        (g(json!([{"until": 5.0, "ring": {}, "pinning": pin}, {"grid": {"rows": 4, "cols": 2}, "pinning": pin}])), "graph[1].grid: rows × cols = 4 × 2 = 8 agents, but agents.count = 6"),
        (g(json!({"ring": {}, "pinning": {"first": 7}})), "graph.pinning.first: must be <= agents.count = 6, got 7"),
        (g(json!({"ring": {}, "pinning": {"every": 0}})), "graph.pinning.every: expected a positive integer, got 0"),
        (g(json!({"ring": {}, "pinning": {"fraction": 1.5, "seed": 1}})), "graph.pinning.fraction: must be <= 1 (a fraction of the agents), got 1.5"),
        (g(json!({"ring": {}, "pinning": {"fraction": 0.5}})), "graph.pinning: missing field \"seed\""),
        (g(json!({"ring": {}, "pinning": {"first": 1, "seed": 3}})), "graph.pinning.seed: \"seed\" only goes with \"fraction\""),
        (g(json!({"ring": {}, "pinning": {"first": 1, "every": 2}})), "graph.pinning: expected exactly one rule of \"first\", \"every\", \"fraction\", got 2"),
        (g(json!({"ring": {}, "pinning": {"gain": 2}})), "graph.pinning: expected exactly one rule of \"first\", \"every\", \"fraction\", got 0"),
        (g(json!({"ring": {}, "pinning": {"every": 2, "gain": 0}})), "graph.pinning.gain: must be > 0, got 0"),
        (g(json!({"ring": {}, "pinning": {"last": 2}})), "graph.pinning: unknown field \"last\", expected one of first, every, fraction, seed, gain"),
        (g(json!({"ring": {}, "pinning": [1, 0]})), "graph.pinning: expected 6 entries (agents.count), got 2"),
        (f(json!([{"polygon": {"radius": -1}}])), "formations[0].polygon.radius: must be >= 0, got -1"),
        (f(json!([{"polygon": {}}])), "formations[0].polygon: missing field \"radius\""),
        (f(json!([{"polygon": {"radius": 1, "joints": [0, 2]}}])), "formations[0].polygon.joints: expected two different joints in 0..2, got [0, 2]"),
        (f(json!([{"polygon": {"radius": 1, "joints": [1]}}])), "formations[0].polygon.joints: expected 2 joint indices [i, j], got 1"),
        (f(json!([{"until": 5.0, "offsets": [[0, 0], [0, 0], [0, 0], [0, 0], [0, 0], [0, 0]]}, {"line": {"spacing": 1, "joint": 2}}])), "formations[1].line.joint: expected a joint in 0..2, got 2"),
        (f(json!([{"line": {"joint": 1}}])), "formations[0].line: missing field \"spacing\""),
        (f(json!([{"grid": {"rows": 4, "cols": 2, "spacing": 1}}])), "formations[0].grid: rows × cols = 4 × 2 = 8 agents, but agents.count = 6"),
        (f(json!([{"grid": {"rows": 2, "cols": 3}}])), "formations[0].grid: missing field \"spacing\""),
        (f(json!([{"polygon": {"radius": 1}, "line": {"spacing": 1}}])), "formations[0]: give one of \"offsets\" or a generator (polygon, line, grid), not both \"polygon\" and \"line\""),
        (f(json!([{"circle": {"radius": 1}}])), "formations[0]: unknown field \"circle\", expected one of until, offsets, polygon, line, grid"),
        (f(json!([{}])), "formations[0]: missing field \"offsets\""),
    ]
}

#[test]
fn bad_generator_specs_name_their_field_paths() {
    for (value, message) in bad_cases() {
        match Scenario::from_value(value) {
            Ok(_) => panic!("accepted, expected {message}"),
            Err(e) => assert_eq!(e.to_string(), message),
        }
    }
}

#[test]
fn a_one_joint_team_cannot_have_a_polygon() {
    let mut v = team(6, json!({"ring": {}, "pinning": {"first": 1}}), polygon());
    v["agents"] = json!({"count": 6, "arm": {"type": "planar", "links": [
        {"length": 1.0, "mass": 1.0, "com": 0.5, "inertia": 0.1}]}});
    v["leader"] = json!({"type": "constant", "position": [0.0]});
    let e = Scenario::from_value(v).expect_err("m = 1");
    assert_eq!(
        e.to_string(),
        "formations[0].polygon: a polygon needs at least 2 joints, the model has 1"
    );
}

#[test]
fn too_dense_a_generated_graph_is_an_error_not_an_allocation() {
    let e = Scenario::from_value(team(
        10_000,
        json!({"complete": {}, "pinning": {"first": 1}}),
        polygon(),
    ))
    .expect_err("5e7 edges");
    assert_eq!(
        e.to_string(),
        "graph.complete: would make 49995000 edges for 10000 agents, at most 5000000"
    );
}

#[test]
fn a_ring_may_have_more_edges_than_the_dense_generators_cap() {
    // MAX_GENERATED_EDGES bounds complete, random and nearest; a ring of n agents makes n
    // edges and is bounded by n alone (docs/scenario.md#generators).
    let n = mms_scenario::MAX_GENERATED_EDGES as usize + 1;
    let s = load(n, json!({"ring": {}, "pinning": {"every": 5}}));
    assert_eq!(s.agents(), n);
    assert!(s.graph[0].edges.len() > mms_scenario::MAX_GENERATED_EDGES as usize);
}

#[test]
fn overrides_reach_generator_fields() {
    let text = serde_json::to_string(&team(
        6,
        json!({"grid": {"rows": 2, "cols": 3}, "pinning": {"every": 3}}),
        json!([{"polygon": {"radius": 2.0}}]),
    ))
    .unwrap();
    let with = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| (*s).to_owned()).collect();
        Scenario::from_json_with_overrides(&text, &sets)
    };
    let s = with(&[
        "graph.grid.rows=3",
        "graph.grid.cols=2",
        "graph.grid.weight=0.5",
        "graph.pinning.every=2",
        "formations[0].polygon.phase=0.25",
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.graph[0].edges, generators::grid(3, 2, 0.5));
    assert_eq!(pinned(&s.graph[0].pinning), vec![0, 2, 4]);
    assert_eq!(
        s.formations[0].offsets,
        generators::polygon(6, 2, 2.0, 0.25, [0, 1])
    );
    let e = with(&["graph.grid.rows=0"]).expect_err("rows 0");
    assert_eq!(
        e.to_string(),
        "graph.grid.rows: expected a positive integer, got 0"
    );
    let e = with(&["graph.grid.colums=3"]).expect_err("typo");
    assert_eq!(
        e.to_string(),
        "override graph.grid.colums: unknown field \"colums\" in graph.grid, expected one of rows, cols, weight"
    );
    // From a generator to another, and to a written list: the old key set to null.
    let s = with(&["graph.grid=null", "graph.ring={}"]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.graph[0].edges, generators::ring(6, 1.0));
    let s = with(&[
        "graph.grid=null",
        "graph.edges=[[0, 1]]",
        "graph.pinning=[1, 1, 1, 1, 1, 1]",
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.graph[0].edges.len(), 1);
    let e = with(&["graph.ring={}"]).expect_err("two graphs");
    assert!(
        e.to_string().contains("not both \"ring\" and \"grid\""),
        "{e}"
    );
}

#[test]
fn a_large_unpinned_team_gets_a_short_a1_warning() {
    let s = load(1000, json!({"ring": {}, "pinning": {"first": 0}}));
    let w = s.warnings();
    assert_eq!(
        w[0].to_string(),
        "A1: agents [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, …] \
         (1000 in all) cannot be reached from the leader in graph interval 0"
    );
    assert_eq!(s.facts().graph_intervals[0].unreachable.len(), 1000);
}

#[test]
fn a_generated_team_is_the_team_written_out() {
    let n = 50;
    let generated = Scenario::from_value(team(
        n,
        json!({"ring": {"weight": 0.5}, "pinning": {"every": 10, "gain": 2.0}}),
        json!([{"polygon": {"radius": 2.0, "phase": 0.1}}]),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let edges: Vec<Value> = (0..n).map(|i| json!([i, (i + 1) % n, 0.5])).collect();
    let pinning: Vec<f64> = (0..n)
        .map(|i| if i % 10 == 0 { 2.0 } else { 0.0 })
        .collect();
    let offsets = generators::polygon(n, 2, 2.0, 0.1, [0, 1]);
    let written = Scenario::from_value(team(
        n,
        json!({"edges": edges, "pinning": pinning}),
        json!([{"offsets": offsets}]),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(generated, written);
    // The polygon before centring is the one of the definition.
    for (i, row) in offsets.iter().enumerate() {
        let angle = std::f64::consts::TAU * i as f64 / n as f64 + 0.1;
        assert!((row[0] - 2.0 * angle.cos()).abs() < 1e-12);
        assert!((row[1] - 2.0 * angle.sin()).abs() < 1e-12);
    }
}
