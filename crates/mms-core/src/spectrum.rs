//! The extreme eigenvalues of L + diag P, which the estimator's settling bound T_f needs
//! (λmin > 0 exactly when every agent has a path from the leader, Lemma 1).
//!
//! Up to [`DENSE_MAX_AGENTS`] agents the whole spectrum comes from a dense symmetric
//! eigendecomposition. Beyond, nothing n × n is formed: λmax is replaced by its Gershgorin
//! bound max_i (p_i + 2 Σ_j w_ij) (an upper bound, so T_f stays an upper bound), and λmin is
//! computed by shift-invert Lanczos: Lanczos iteration on (M − σI)⁻¹, M = L + diag P, whose
//! solves use a sparse Cholesky factor of M − σI in envelope form after a reverse
//! Cuthill-McKee ordering (a ring, a path or a grid factors in O(n · bandwidth²)).
//!
//! The shift σ is always a proven lower bound of λmin: a Cholesky factorisation of M − σI
//! succeeds exactly when M − σI is positive definite (Sylvester), i.e. when σ < λmin. A Ritz
//! value θ is an upper bound (Courant-Fischer), so λmin ∈ (σ, θ]; the iteration ends when a
//! factorisation at θ − δ, δ = 10⁻¹⁰ θ (or a few ulps of the largest degree when that is
//! larger), succeeds. While that test fails, some eigenvalue lies below θ − δ (the Ritz
//! value is stuck in a cluster, as for a ring whose pinning period does not divide n, where
//! one segment between pins is one agent longer than the rest); the shift then moves up by
//! an exponential search from θ down, every trial a proven bound of one side, so the
//! bracket shrinks at every factorisation and Lanczos from the last Ritz vector converges
//! in a few steps once λmin − σ is small against the gap to the next eigenvalue. The
//! convergence so does not hinge on the spectrum's shape: at worst the method is
//! bisection by factorisations. A factor that would not fit in memory falls back to Lanczos
//! on M itself, flagged as approximate.

use crate::topology::Topology;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, RealField};

/// Agents up to which the spectrum is computed densely (exactly).
pub const DENSE_MAX_AGENTS: usize = 400;

/// Entries of the envelope Cholesky factor beyond which λmin is only approximated: this
/// many, or [`ENVELOPE_ENTRIES_PER_AGENT`] per agent where that is more (a ring needs 3, a
/// path 2, so a ring of 10⁷ agents still factors).
const ENVELOPE_MAX_ENTRIES: usize = 20_000_000;

/// See [`ENVELOPE_MAX_ENTRIES`].
const ENVELOPE_ENTRIES_PER_AGENT: usize = 8;

/// Lanczos iterations at most on M itself (the approximate fallback).
const LANCZOS_MAX_ITERATIONS: usize = 120;

/// Lanczos steps at most between two shifts of the shift-invert iteration.
const SHIFT_INVERT_STEPS: usize = 8;

/// Cholesky factorisations at most (each one halves the bracket at least, so 64 reach the
/// rounding level from any start).
const MAX_FACTORIZATIONS: usize = 64;

/// Relative width of the certified bracket of λmin.
const CERTIFIED_WIDTH: f64 = 1e-10;

/// A Lanczos run ends when its Ritz residual is below this, relative to the Ritz value.
const RESIDUAL_TOLERANCE: f64 = 1e-12;

/// How λmin was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MinMethod {
    /// Dense symmetric eigendecomposition (up to [`DENSE_MAX_AGENTS`] agents).
    Dense,
    /// Some agent has no path from the leader: λmin = 0 exactly, decided by the graph.
    Unreachable,
    /// Shift-invert Lanczos, certified from below by a Cholesky factorisation of
    /// L + diag P − [`Extremes::min_lower`]·I.
    ShiftInvertLanczos,
    /// Lanczos on L + diag P itself (the factor did not fit): an approximation from above.
    PlainLanczos,
}

/// λmin and λmax of L + diag P and how they were obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes<T> {
    /// λmin (0 where A1 fails).
    pub min: T,
    /// λmax, or an upper bound of it (see [`Extremes::max_is_bound`]).
    pub max: T,
    /// `max` is the Gershgorin upper bound, not the eigenvalue.
    pub max_is_bound: bool,
    /// `min` is a converged eigenvalue (dense, or shift-invert Lanczos); `false` where the
    /// factor did not fit and plain Lanczos gave an approximation from above.
    pub min_is_exact: bool,
    /// A lower bound of λmin: `min` itself for [`MinMethod::Dense`] and
    /// [`MinMethod::Unreachable`]; for [`MinMethod::ShiftInvertLanczos`] a shift σ at which
    /// the Cholesky factorisation of L + diag P − σI succeeded (so λmin ∈ (σ, `min`]); 0 for
    /// [`MinMethod::PlainLanczos`].
    pub min_lower: T,
    /// How `min` was obtained.
    pub method: MinMethod,
    /// Operator applications (sparse solves, or products for plain Lanczos) spent on λmin.
    pub solves: usize,
    /// Cholesky factorisations spent on λmin.
    pub factorizations: usize,
}

/// L + diag P as a dense n × n matrix (set-up and display only).
pub fn pinned_laplacian_matrix<T: RealField + Copy>(topology: &Topology<'_, T>) -> DMatrix<T> {
    let n = topology.agents();
    let mut m = DMatrix::<T>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = topology.degree(i);
        for (j, w) in topology.neighbors(i) {
            m[(i, j)] -= w;
        }
    }
    m
}

/// The eigenvalues of L + diag P (per joint; M = (L + diag P) ⊗ I_m has the same ones),
/// ascending, by a dense decomposition: set-up only, O(n³).
pub fn pinned_laplacian_eigenvalues<T: RealField + Copy>(topology: &Topology<'_, T>) -> Vec<T> {
    let mut eig: Vec<T> = pinned_laplacian_matrix(topology)
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    eig.sort_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
    eig
}

/// (λmin, λmax) of L + diag P: dense and exact up to [`DENSE_MAX_AGENTS`], sparse beyond
/// (see the module docs and [`pinned_laplacian_extremes`]).
pub fn laplacian_extremes<T: RealField + Copy>(topology: &Topology<'_, T>) -> (T, T) {
    let e = pinned_laplacian_extremes(topology);
    (e.min, e.max)
}

/// λmin and λmax of L + diag P with how they were obtained.
pub fn pinned_laplacian_extremes<T: RealField + Copy>(topology: &Topology<'_, T>) -> Extremes<T> {
    let n = topology.agents();
    if n > DENSE_MAX_AGENTS {
        return sparse_pinned_laplacian_extremes(topology);
    }
    let eig = pinned_laplacian_eigenvalues(topology);
    let (min, max) = match (eig.first(), eig.last()) {
        (Some(&lo), Some(&hi)) => (lo, hi),
        _ => (T::zero(), T::zero()),
    };
    Extremes {
        min,
        max,
        max_is_bound: false,
        min_is_exact: true,
        min_lower: min,
        method: MinMethod::Dense,
        solves: 0,
        factorizations: 0,
    }
}

/// The sparse method of the module docs at any size (what [`pinned_laplacian_extremes`]
/// uses beyond [`DENSE_MAX_AGENTS`] agents): the Gershgorin bound for λmax, certified
/// shift-invert Lanczos for λmin.
pub fn sparse_pinned_laplacian_extremes<T: RealField + Copy>(
    topology: &Topology<'_, T>,
) -> Extremes<T> {
    let n = topology.agents();
    let max = (0..n).fold(T::zero(), |acc, i| {
        let row = topology
            .neighbors(i)
            .fold(topology.pinning[i], |s, (_, w)| s + w + w);
        acc.max(row)
    });
    let mut out = Extremes {
        min: T::zero(),
        max,
        max_is_bound: true,
        min_is_exact: true,
        min_lower: T::zero(),
        method: MinMethod::Unreachable,
        solves: 0,
        factorizations: 0,
    };
    // λmin = 0 exactly when some agent has no path from the leader (Lemma 1): decided by the
    // graph, not by rounding in the factorisation.
    if n == 0 || !crate::topology::unreachable_agents(topology).is_empty() {
        return out;
    }
    if let Some(envelope) = Envelope::new(topology) {
        if let Some(found) = shift_invert_smallest(topology, &envelope) {
            out.min = found.value;
            out.min_lower = found.lower;
            out.method = MinMethod::ShiftInvertLanczos;
            out.solves = found.solves;
            out.factorizations = found.factorizations;
            return out;
        }
        // M itself did not factor: numerically singular although every agent is reached.
        out.factorizations = 1;
    }
    // Lanczos on c·I − M, c ≥ λmax: its largest eigenvalue is c − λmin.
    let start = vec![T::one(); n];
    let ritz = lanczos_largest(
        n,
        |x, y| {
            apply(topology, x, y);
            for (yi, xi) in y.iter_mut().zip(x) {
                *yi = max * *xi - *yi;
            }
        },
        &start,
        n.min(LANCZOS_MAX_ITERATIONS),
        nalgebra::convert(RESIDUAL_TOLERANCE),
    );
    out.min = max - ritz.value;
    out.min_is_exact = false;
    out.method = MinMethod::PlainLanczos;
    out.solves = ritz.steps;
    out
}

/// λmin of M = L + diag P found by [`shift_invert_smallest`].
struct Smallest<T> {
    /// The last Ritz value (an upper bound of λmin).
    value: T,
    /// A shift σ < λmin proven by a successful factorisation of M − σI.
    lower: T,
    solves: usize,
    factorizations: usize,
}

/// λmin of M by shift-invert Lanczos with certified shifts (module docs), or `None` when M
/// itself does not factor.
fn shift_invert_smallest<T: RealField + Copy>(
    topology: &Topology<'_, T>,
    envelope: &Envelope,
) -> Option<Smallest<T>> {
    let n = topology.agents();
    let mut factor = envelope.factor(topology, T::zero())?;
    let mut factorizations = 1;
    let mut solves = 0;
    // λmin ∈ (lo, hi]; `shift` = lo is where `factor` was taken.
    let (mut lo, mut hi) = (
        T::zero(),
        T::max_value().unwrap_or(T::one() / T::default_epsilon()),
    );
    let largest_degree = (0..n).fold(T::zero(), |d, i| d.max(topology.degree(i)));
    let floor = largest_degree * T::default_epsilon() * nalgebra::convert::<f64, T>(64.0);
    let relative: T = nalgebra::convert(CERTIFIED_WIDTH);
    let eight: T = nalgebra::convert(8.0);
    let mut start = vec![T::one(); n];
    loop {
        let shift = lo;
        let ritz = lanczos_largest(
            n,
            |x, y| factor.solve(envelope, x, y),
            &start,
            n.min(SHIFT_INVERT_STEPS),
            nalgebra::convert(RESIDUAL_TOLERANCE),
        );
        solves += ritz.steps;
        start = ritz.vector;
        // The largest Ritz value of (M − σI)⁻¹ is at most 1/(λmin − σ).
        let value = if ritz.value > T::zero() {
            (shift + T::one() / ritz.value).min(hi)
        } else {
            hi
        };
        hi = value;
        let width = (relative * value).max(floor);
        // Move lo up to within `width` of the Ritz value (certified: λmin ∈ (lo, value]),
        // or find eigenvalues below it, each failed trial a bound from above, at distances
        // growing eightfold (bisection once they pass lo).
        let mut distance = width;
        loop {
            if hi - lo <= width || factorizations >= MAX_FACTORIZATIONS {
                return Some(Smallest {
                    value: value.min(hi),
                    lower: lo,
                    solves,
                    factorizations,
                });
            }
            let mut trial = value - distance;
            if trial <= lo {
                trial = lo + (hi - lo) / nalgebra::convert(2.0);
            }
            factorizations += 1;
            if let Some(f) = envelope.factor(topology, trial) {
                lo = trial;
                factor = f;
                if distance == width {
                    return Some(Smallest {
                        value,
                        lower: lo,
                        solves,
                        factorizations,
                    });
                }
                // Lanczos again from the new shift.
                break;
            }
            hi = trial;
            distance *= eight;
        }
    }
}

/// y = (L + diag P) x.
fn apply<T: RealField + Copy>(topology: &Topology<'_, T>, x: &[T], y: &mut [T]) {
    for (i, yi) in y.iter_mut().enumerate() {
        let mut s = x[i] * topology.pinning[i];
        for (j, w) in topology.neighbors(i) {
            s += (x[i] - x[j]) * w;
        }
        *yi = s;
    }
}

/// The largest Ritz pair of a Lanczos run.
struct Ritz<T> {
    value: T,
    /// The unit Ritz vector.
    vector: Vec<T>,
    /// Operator applications.
    steps: usize,
}

/// The largest Ritz pair of a symmetric operator by Lanczos with full reorthogonalisation
/// from `start` (for the inverse of an M-matrix the all-ones vector overlaps its positive
/// Perron vector well; later runs start from the last Ritz vector), after at most `steps`
/// applications or once the Ritz residual ‖op y − θ y‖ = β_k |s_k| is below
/// `tolerance` · θ.
fn lanczos_largest<T: RealField + Copy>(
    n: usize,
    mut op: impl FnMut(&[T], &mut [T]),
    start: &[T],
    steps: usize,
    tolerance: T,
) -> Ritz<T> {
    let norm = dot(start, start).sqrt();
    let mut basis: Vec<Vec<T>> = vec![start.iter().map(|x| *x / norm).collect()];
    let (mut alpha, mut beta): (Vec<T>, Vec<T>) = (Vec::new(), Vec::new());
    let mut w = vec![T::zero(); n];
    loop {
        let k = basis.len() - 1;
        op(&basis[k], &mut w);
        let a = dot(&w, &basis[k]);
        alpha.push(a);
        // Full reorthogonalisation (twice is enough) keeps the Ritz values clean.
        for _ in 0..2 {
            for v in &basis {
                let c = dot(&w, v);
                for (wi, vi) in w.iter_mut().zip(v) {
                    *wi -= c * *vi;
                }
            }
        }
        let (value, s) = largest_ritz(&alpha, &beta);
        let b = dot(&w, &w).sqrt();
        let residual = b * s[k].abs();
        let breakdown = b <= T::default_epsilon() * value.abs();
        if residual <= tolerance * value.abs() || alpha.len() >= steps || breakdown {
            let mut vector = vec![T::zero(); n];
            for (v, sj) in basis.iter().zip(s.iter()) {
                for (yi, vi) in vector.iter_mut().zip(v) {
                    *yi += *sj * *vi;
                }
            }
            let norm = dot(&vector, &vector).sqrt();
            vector.iter_mut().for_each(|y| *y /= norm);
            return Ritz {
                value,
                vector,
                steps: alpha.len(),
            };
        }
        beta.push(b);
        basis.push(w.iter().map(|x| *x / b).collect());
    }
}

/// The largest eigenvalue of the tridiagonal matrix (alpha, beta) and its unit eigenvector.
fn largest_ritz<T: RealField + Copy>(alpha: &[T], beta: &[T]) -> (T, Vec<T>) {
    let k = alpha.len();
    let mut t = DMatrix::<T>::zeros(k, k);
    for i in 0..k {
        t[(i, i)] = alpha[i];
        if i + 1 < k {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let eig = t.symmetric_eigen();
    let mut best = 0;
    for (i, e) in eig.eigenvalues.iter().enumerate() {
        if *e > eig.eigenvalues[best] {
            best = i;
        }
    }
    (
        eig.eigenvalues[best],
        eig.eigenvectors.column(best).iter().copied().collect(),
    )
}

/// a · b, in four interleaved partial sums (independent additions pipeline; one running sum
/// would wait on each addition's latency, and the dots of the reorthogonalisation are most
/// of a Lanczos step).
fn dot<T: RealField + Copy>(a: &[T], b: &[T]) -> T {
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .fold(T::zero(), |s, (x, y)| s + *x * *y);
    let s = a4.zip(b4).fold([T::zero(); 4], |s, (x, y)| {
        [
            s[0] + x[0] * y[0],
            s[1] + x[1] * y[1],
            s[2] + x[2] * y[2],
            s[3] + x[3] * y[3],
        ]
    });
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

/// The envelope (skyline) structure of P (L + diag P) Pᵀ for a reverse Cuthill-McKee
/// permutation P: row i of its Cholesky factor holds columns `first[i]..=i`, where
/// `first[i]` is the first non-zero of row i of the permuted matrix. One structure serves
/// every shift σ of L + diag P − σI.
struct Envelope {
    /// `order[new]` = old agent index.
    order: Vec<usize>,
    /// `position[old]` = new index.
    position: Vec<usize>,
    /// `first[i]`: the first column stored in row i.
    first: Vec<usize>,
    /// `row_start[i]`: where row i starts in a factor's values (n + 1 entries).
    row_start: Vec<usize>,
}

/// The values of one Cholesky factor L Lᵀ = P (L + diag P − σI) Pᵀ in [`Envelope`] rows.
struct EnvelopeFactor<T> {
    values: Vec<T>,
}

impl Envelope {
    /// The structure, or `None` when the factor would exceed the memory budget.
    fn new<T: RealField + Copy>(topology: &Topology<'_, T>) -> Option<Self> {
        let n = topology.agents();
        let order = reverse_cuthill_mckee(topology);
        let mut position = vec![0usize; n];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        let mut first: Vec<usize> = (0..n).collect();
        for (new, &old) in order.iter().enumerate() {
            for (j, w) in topology.neighbors(old) {
                if w != T::zero() {
                    first[new] = first[new].min(position[j]);
                }
            }
        }
        let budget = ENVELOPE_MAX_ENTRIES.max(ENVELOPE_ENTRIES_PER_AGENT.saturating_mul(n));
        let mut row_start = Vec::with_capacity(n + 1);
        let mut size = 0usize;
        for (i, f) in first.iter().enumerate() {
            row_start.push(size);
            size += i - f + 1;
            if size > budget {
                return None;
            }
        }
        row_start.push(size);
        Some(Envelope {
            order,
            position,
            first,
            row_start,
        })
    }

    /// The Cholesky factor of L + diag P − σI, or `None` where a pivot is at or below 0
    /// (σ ≥ λmin, up to rounding).
    fn factor<T: RealField + Copy>(
        &self,
        topology: &Topology<'_, T>,
        shift: T,
    ) -> Option<EnvelopeFactor<T>> {
        let n = self.order.len();
        let (first, row_start) = (&self.first, &self.row_start);
        let mut values = vec![T::zero(); row_start[n]];
        for (new, &old) in self.order.iter().enumerate() {
            values[row_start[new] + new - first[new]] = topology.degree(old) - shift;
            for (j, w) in topology.neighbors(old) {
                let col = self.position[j];
                if col < new {
                    values[row_start[new] + col - first[new]] -= w;
                }
            }
        }
        for i in 0..n {
            let (fi, ri) = (first[i], row_start[i]);
            for j in fi..=i {
                let (fj, rj) = (first[j], row_start[j]);
                let start = fi.max(fj);
                let mut s = values[ri + j - fi];
                for k in start..j {
                    s -= values[ri + k - fi] * values[rj + k - fj];
                }
                if j < i {
                    values[ri + j - fi] = s / values[rj + j - fj];
                } else if s > T::zero() {
                    values[ri + j - fi] = s.sqrt();
                } else {
                    return None;
                }
            }
        }
        Some(EnvelopeFactor { values })
    }
}

impl<T: RealField + Copy> EnvelopeFactor<T> {
    /// Row i of L: columns `first[i]..=i`.
    fn row<'a>(&'a self, envelope: &Envelope, i: usize) -> &'a [T] {
        let start = envelope.row_start[i];
        &self.values[start..start + i - envelope.first[i] + 1]
    }

    /// y = (L + diag P − σI)⁻¹ x.
    fn solve(&self, envelope: &Envelope, x: &[T], y: &mut [T]) {
        let n = envelope.order.len();
        let mut z: Vec<T> = envelope.order.iter().map(|&old| x[old]).collect();
        for i in 0..n {
            let (row, f) = (self.row(envelope, i), envelope.first[i]);
            let (diagonal, off) = (row[i - f], &row[..i - f]);
            let s = off
                .iter()
                .zip(&z[f..i])
                .fold(z[i], |s, (l, zk)| s - *l * *zk);
            z[i] = s / diagonal;
        }
        for i in (0..n).rev() {
            let (row, f) = (self.row(envelope, i), envelope.first[i]);
            z[i] /= row[i - f];
            let zi = z[i];
            for (zk, l) in z[f..i].iter_mut().zip(&row[..i - f]) {
                *zk -= *l * zi;
            }
        }
        for (new, &old) in envelope.order.iter().enumerate() {
            y[old] = z[new];
        }
    }
}

/// A reverse Cuthill-McKee ordering (each connected component from a vertex of least
/// degree, neighbours by increasing degree), which keeps a sparse graph's envelope narrow.
fn reverse_cuthill_mckee<T: RealField + Copy>(topology: &Topology<'_, T>) -> Vec<usize> {
    let n = topology.agents();
    let degree: Vec<usize> = (0..n).map(|i| topology.neighbors(i).count()).collect();
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&i| (degree[i], i));
    let mut visited = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut next: Vec<usize> = Vec::new();
    for &start in &by_degree {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        let mut head = order.len();
        order.push(start);
        while head < order.len() {
            let i = order[head];
            head += 1;
            next.clear();
            next.extend(
                topology
                    .neighbors(i)
                    .map(|(j, _)| j)
                    .filter(|&j| !visited[j]),
            );
            next.sort_by_key(|&j| (degree[j], j));
            next.dedup();
            for &j in &next {
                visited[j] = true;
                order.push(j);
            }
        }
    }
    order.reverse();
    order
}
