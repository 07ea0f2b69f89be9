//! Generated graphs, pinnings and formations (docs/scenario.md#generators): the families a
//! scenario may name instead of listing edges, gains or offsets, expanded here into the same
//! edge lists, pinning vectors and offset rows as written ones. Everything is O(n + edges)
//! (the k nearest neighbours through a grid of cells, the Erdős–Rényi graph by geometric
//! skips), so a team of 10⁴ agents is generated in milliseconds.
//!
//! The random families draw from a ChaCha20 generator keyed by their own `seed` and a
//! per-family stream, separate from every stream of the runs' initial states.

use crate::spec::EdgeSpec;
use rand_chacha::ChaCha20Rng;
use rand_core::{RngCore, SeedableRng};

/// Which family a generator stream draws for.
#[derive(Clone, Copy, Debug)]
enum Stream {
    Random = 1,
    Nearest = 2,
    Fraction = 3,
}

/// The generator of one family for `seed`: key (seed, 0, "mms-gen\0") little-endian, the
/// family as the stream (the runs' generators keep the third word of the key zero).
fn rng(seed: u64, stream: Stream) -> ChaCha20Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[16..24].copy_from_slice(b"mms-gen\0");
    let mut rng = ChaCha20Rng::from_seed(key);
    rng.set_stream(stream as u64);
    rng
}

/// Uniform on [0, 1) with 53 random bits.
fn unit(rng: &mut ChaCha20Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

fn edge(i: usize, j: usize, weight: f64) -> EdgeSpec {
    EdgeSpec { i, j, weight }
}

/// Ring: i – (i + 1) mod n, n edges for n ≥ 3 (one for n = 2, none for n = 1).
pub fn ring(n: usize, weight: f64) -> Vec<EdgeSpec> {
    match n {
        0 | 1 => Vec::new(),
        2 => vec![edge(0, 1, weight)],
        _ => (0..n).map(|i| edge(i, (i + 1) % n, weight)).collect(),
    }
}

/// Path: i – i + 1, n − 1 edges.
pub fn path(n: usize, weight: f64) -> Vec<EdgeSpec> {
    (1..n).map(|i| edge(i - 1, i, weight)).collect()
}

/// Star with centre 0: 0 – i, n − 1 edges.
pub fn star(n: usize, weight: f64) -> Vec<EdgeSpec> {
    (1..n).map(|i| edge(0, i, weight)).collect()
}

/// Complete graph: every pair, n(n − 1)/2 edges.
pub fn complete(n: usize, weight: f64) -> Vec<EdgeSpec> {
    let mut out = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            out.push(edge(i, j, weight));
        }
    }
    out
}

/// Grid of `rows` × `cols`, agent r·cols + c at row r, column c, joined to its right and lower
/// neighbours: rows(cols − 1) + cols(rows − 1) edges.
pub fn grid(rows: usize, cols: usize, weight: f64) -> Vec<EdgeSpec> {
    let mut out = Vec::with_capacity(2 * rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            let i = r * cols + c;
            if c + 1 < cols {
                out.push(edge(i, i + 1, weight));
            }
            if r + 1 < rows {
                out.push(edge(i, i + cols, weight));
            }
        }
    }
    out
}

/// Erdős–Rényi G(n, p): each of the n(n − 1)/2 pairs an edge with probability p,
/// independently, from `seed`. The gaps between edges in the order (1, 0), (2, 0), (2, 1),
/// (3, 0), … are geometric, so the cost is O(n + edges) (Batagelj and Brandes 2005).
pub fn random(n: usize, p: f64, seed: u64, weight: f64) -> Vec<EdgeSpec> {
    if p <= 0.0 || n < 2 {
        return Vec::new();
    }
    if p >= 1.0 {
        return complete(n, weight);
    }
    let mut rng = rng(seed, Stream::Random);
    let log_q = (-p).ln_1p();
    let expected = p * (n as f64) * (n as f64 - 1.0) / 2.0;
    let mut out = Vec::with_capacity(expected.ceil() as usize);
    let (mut v, mut w) = (1usize, -1i64);
    while v < n {
        let skip = ((1.0 - unit(&mut rng)).ln() / log_q).floor();
        // A skip beyond every remaining pair ends the graph (and avoids overflow).
        if skip >= (n as f64) * (n as f64) {
            break;
        }
        w += 1 + skip as i64;
        while v < n && w >= v as i64 {
            w -= v as i64;
            v += 1;
        }
        if v < n {
            out.push(edge(v, w as usize, weight));
        }
    }
    out
}

/// The n points of [`nearest`]: uniform in the unit square, (x, y) in agent order.
pub fn nearest_points(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = rng(seed, Stream::Nearest);
    (0..n).map(|_| [unit(&mut rng), unit(&mut rng)]).collect()
}

/// k nearest neighbours of n random points in the unit square ([`nearest_points`] of
/// `seed`), symmetrised: i – j when j is among i's k nearest or i among j's (distance ties
/// broken by the lower index), so every agent has at least k neighbours. Needs k < n.
/// Candidates come from a grid of about n/k cells searched outwards ring by ring, so the
/// cost is O(n k log k) for points this evenly spread.
pub fn nearest(n: usize, k: usize, seed: u64, weight: f64) -> Vec<EdgeSpec> {
    if k == 0 || n < 2 {
        return Vec::new();
    }
    let k = k.min(n - 1);
    let points = nearest_points(n, seed);
    let side = ((n as f64 / k as f64).sqrt().floor() as usize).max(1);
    let cell_of = |x: f64| ((x * side as f64) as usize).min(side - 1);
    // Points bucketed by cell, in compressed rows.
    let mut start = vec![0usize; side * side + 1];
    let cells: Vec<usize> = points
        .iter()
        .map(|p| cell_of(p[1]) * side + cell_of(p[0]))
        .collect();
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..side * side {
        start[c + 1] += start[c];
    }
    let mut members = vec![0usize; n];
    let mut fill = start.clone();
    for (i, &c) in cells.iter().enumerate() {
        members[fill[c]] = i;
        fill[c] += 1;
    }
    let h = 1.0 / side as f64;
    let mut pairs: Vec<(usize, usize)> = Vec::with_capacity(n * k);
    let mut best: Vec<(f64, usize)> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let (cx, cy) = (cell_of(p[0]) as i64, cell_of(p[1]) as i64);
        best.clear();
        for radius in 0..=side as i64 {
            for gy in cy - radius..=cy + radius {
                for gx in cx - radius..=cx + radius {
                    let on_ring = (gy - cy).abs() == radius || (gx - cx).abs() == radius;
                    if !on_ring || gx < 0 || gy < 0 || gx >= side as i64 || gy >= side as i64 {
                        continue;
                    }
                    let c = gy as usize * side + gx as usize;
                    for &j in &members[start[c]..start[c + 1]] {
                        if j != i {
                            let (dx, dy) = (points[j][0] - p[0], points[j][1] - p[1]);
                            best.push((dx * dx + dy * dy, j));
                        }
                    }
                }
            }
            if best.len() > k {
                best.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                best.truncate(k);
            }
            // Every cell beyond this ring is at least `radius` cells away from the point.
            let reach = radius as f64 * h;
            if best.len() == k && best.iter().all(|b| b.0 <= reach * reach) {
                break;
            }
        }
        pairs.extend(best.iter().map(|&(_, j)| (i.min(j), i.max(j))));
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs.into_iter().map(|(i, j)| edge(i, j, weight)).collect()
}

/// p_i = gain for the agents `pinned` says, 0 for the others.
fn gains(n: usize, gain: f64, pinned: impl Fn(usize) -> bool) -> Vec<f64> {
    (0..n).map(|i| if pinned(i) { gain } else { 0.0 }).collect()
}

/// Agents 0..k pinned with `gain` (k ≤ n).
pub fn pin_first(n: usize, k: usize, gain: f64) -> Vec<f64> {
    gains(n, gain, |i| i < k)
}

/// Every k-th agent pinned (0, k, 2k, …: ⌈n/k⌉ agents) with `gain` (k ≥ 1).
pub fn pin_every(n: usize, k: usize, gain: f64) -> Vec<f64> {
    gains(n, gain, |i| i % k.max(1) == 0)
}

/// The number of agents a fraction f of n pins: round(f n), at least 1 when f > 0.
pub fn fraction_count(n: usize, fraction: f64) -> usize {
    let c = (fraction * n as f64).round() as usize;
    if fraction > 0.0 { c.clamp(1, n) } else { 0 }
}

/// [`fraction_count`] agents pinned with `gain`, drawn without replacement from `seed` (a
/// partial Fisher–Yates shuffle).
pub fn pin_fraction(n: usize, fraction: f64, seed: u64, gain: f64) -> Vec<f64> {
    let count = fraction_count(n, fraction);
    let mut rng = rng(seed, Stream::Fraction);
    let mut order: Vec<usize> = (0..n).collect();
    let mut out = vec![0.0; n];
    for s in 0..count {
        let pick = s + mms_core::uniform_below(&mut rng, (n - s) as u64) as usize;
        order.swap(s, pick);
        out[order[s]] = gain;
    }
    out
}

/// Σ x, compensated (Neumaier): exact to about one rounding of the result, whatever the
/// running sums reach on the way (round a polygon, n r / π).
pub fn compensated_sum(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut carry) = (0.0f64, 0.0f64);
    for x in values {
        let t = sum + x;
        carry += if sum.abs() >= x.abs() {
            (sum - t) + x
        } else {
            (x - t) + sum
        };
        sum = t;
    }
    sum + carry
}

/// Subtracts the mean row (by [`compensated_sum`]) from every row, so the offsets are
/// closed: Σ_i η_i = 0 up to rounding.
pub fn close(offsets: &mut [Vec<f64>]) {
    let Some(m) = offsets.first().map(Vec::len) else {
        return;
    };
    let n = offsets.len() as f64;
    for k in 0..m {
        let mean = compensated_sum(offsets.iter().map(|row| row[k])) / n;
        for row in offsets.iter_mut() {
            row[k] -= mean;
        }
    }
}

/// Rows of m zeros with (a, b) set per agent, then closed.
fn planar(n: usize, m: usize, joints: [usize; 2], at: impl Fn(usize) -> [f64; 2]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row = vec![0.0; m];
            let [x, y] = at(i);
            row[joints[0]] = x;
            row[joints[1]] = y;
            row
        })
        .collect();
    close(&mut out);
    out
}

/// Regular polygon: η_i = r (cos(2πi/n + θ), sin(2πi/n + θ)) on `joints`, 0 on the other
/// joints, less the mean.
pub fn polygon(n: usize, m: usize, radius: f64, phase: f64, joints: [usize; 2]) -> Vec<Vec<f64>> {
    planar(n, m, joints, |i| {
        let angle = core::f64::consts::TAU * i as f64 / n as f64 + phase;
        [radius * angle.cos(), radius * angle.sin()]
    })
}

/// Line: η_i = d i on `joint`, 0 on the others, less the mean (d (i − (n − 1)/2)).
pub fn line(n: usize, m: usize, spacing: f64, joint: usize) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row = vec![0.0; m];
            row[joint] = spacing * i as f64;
            row
        })
        .collect();
    close(&mut out);
    out
}

/// Grid: agent r·cols + c at (d c, d r) on `joints`, 0 on the other joints, less the mean.
pub fn grid_formation(
    n: usize,
    m: usize,
    cols: usize,
    spacing: f64,
    joints: [usize; 2],
) -> Vec<Vec<f64>> {
    planar(n, m, joints, |i| {
        [spacing * (i % cols) as f64, spacing * (i / cols) as f64]
    })
}
