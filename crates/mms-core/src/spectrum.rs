//! The extreme eigenvalues of L + diag P, which the estimator's settling bound T_f needs
//! (λmin > 0 exactly when every agent has a path from the leader, Lemma 1).
//!
//! Up to [`DENSE_MAX_AGENTS`] agents the whole spectrum comes from a dense symmetric
//! eigendecomposition. Beyond, nothing n × n is formed: λmax is replaced by its Gershgorin
//! bound max_i (p_i + 2 Σ_j w_ij) (an upper bound, so T_f stays an upper bound), and λmin is
//! computed by Lanczos iteration on (L + diag P)⁻¹, whose solves use a sparse Cholesky
//! factor in envelope form after a reverse Cuthill-McKee ordering (a ring or a grid factors
//! in O(n · bandwidth²)). A factor that would not fit in memory falls back to Lanczos on
//! L + diag P itself, flagged as approximate.

use crate::topology::Topology;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, RealField};

/// Agents up to which the spectrum is computed densely (exactly).
pub const DENSE_MAX_AGENTS: usize = 400;

/// Entries of the envelope Cholesky factor beyond which λmin is only approximated.
const ENVELOPE_MAX_ENTRIES: usize = 20_000_000;

/// Lanczos iterations at most.
const LANCZOS_MAX_ITERATIONS: usize = 120;

/// λmin and λmax of L + diag P and how they were obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes<T> {
    /// λmin (0 where A1 fails).
    pub min: T,
    /// λmax, or an upper bound of it (see [`Extremes::max_is_bound`]).
    pub max: T,
    /// `max` is the Gershgorin upper bound, not the eigenvalue.
    pub max_is_bound: bool,
    /// `min` is a converged eigenvalue (dense, or Lanczos on the inverse); `false` where the
    /// factor did not fit and plain Lanczos gave an approximation from above.
    pub min_is_exact: bool,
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
    }
}

/// The sparse method of the module docs at any size (what [`pinned_laplacian_extremes`]
/// uses beyond [`DENSE_MAX_AGENTS`] agents): the Gershgorin bound for λmax, Lanczos on the
/// inverse for λmin.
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
    // λmin = 0 exactly when some agent has no path from the leader (Lemma 1): decided by the
    // graph, not by rounding in the factorisation.
    let singular = !crate::topology::unreachable_agents(topology).is_empty();
    let factor = if singular {
        Factor::Singular
    } else {
        EnvelopeCholesky::factor(topology)
    };
    let (min, min_is_exact) = match factor {
        Factor::Singular => (T::zero(), true),
        Factor::TooLarge => (
            lanczos_largest(n, |x, y| apply(topology, x, y), true),
            false,
        ),
        Factor::Ok(chol) => {
            let inverse = lanczos_largest(n, |x, y| chol.solve(x, y), false);
            (T::one() / inverse, true)
        }
    };
    Extremes {
        min,
        max,
        max_is_bound: true,
        min_is_exact,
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

/// The extreme Ritz value of a symmetric operator by Lanczos with full
/// reorthogonalisation, from the all-ones start vector (the Perron vector of the inverse of
/// an irreducible M-matrix is positive, so it overlaps well): the largest (`smallest` =
/// false) or the smallest, iterated until it stops changing.
fn lanczos_largest<T: RealField + Copy>(
    n: usize,
    mut op: impl FnMut(&[T], &mut [T]),
    smallest: bool,
) -> T {
    let iterations = n.min(LANCZOS_MAX_ITERATIONS);
    let scale = T::one() / nalgebra::convert::<f64, T>(n as f64).sqrt();
    let mut basis: Vec<Vec<T>> = vec![vec![scale; n]];
    let (mut alpha, mut beta): (Vec<T>, Vec<T>) = (Vec::new(), Vec::new());
    let mut w = vec![T::zero(); n];
    let mut previous: Option<T> = None;
    let tolerance = nalgebra::convert::<f64, T>(1e-14);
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
        let ritz = extreme_ritz(&alpha, &beta, smallest);
        let converged = previous.is_some_and(|p| (ritz - p).abs() <= tolerance * ritz.abs());
        previous = Some(ritz);
        let b = dot(&w, &w).sqrt();
        if converged || alpha.len() >= iterations || b <= tolerance * ritz.abs() {
            return ritz;
        }
        beta.push(b);
        basis.push(w.iter().map(|x| *x / b).collect());
    }
}

/// The largest or smallest eigenvalue of the tridiagonal matrix (alpha, beta).
fn extreme_ritz<T: RealField + Copy>(alpha: &[T], beta: &[T], smallest: bool) -> T {
    let k = alpha.len();
    let mut t = DMatrix::<T>::zeros(k, k);
    for i in 0..k {
        t[(i, i)] = alpha[i];
        if i + 1 < k {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let eig = t.symmetric_eigenvalues();
    let pick = |a: T, b: T| if smallest { a.min(b) } else { a.max(b) };
    eig.iter().copied().reduce(pick).unwrap_or(T::zero())
}

fn dot<T: RealField + Copy>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |s, (x, y)| s + *x * *y)
}

/// A Cholesky factor L Lᵀ = P (L + diag P) Pᵀ in envelope (skyline) rows: row i of L holds
/// columns `first[i]..=i`, where `first[i]` is the first non-zero of row i of the permuted
/// matrix.
struct EnvelopeCholesky<T> {
    /// `order[new]` = old agent index.
    order: Vec<usize>,
    /// `first[i]`: the first column stored in row i.
    first: Vec<usize>,
    /// `row_start[i]`: where row i starts in `values`.
    row_start: Vec<usize>,
    values: Vec<T>,
}

enum Factor<T> {
    Ok(EnvelopeCholesky<T>),
    /// Not positive definite: some agent cannot be reached from the leader (or rounding
    /// left a pivot at or below 0).
    Singular,
    /// The factor would exceed the memory budget.
    TooLarge,
}

impl<T: RealField + Copy> EnvelopeCholesky<T> {
    fn factor(topology: &Topology<'_, T>) -> Factor<T> {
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
        let mut row_start = Vec::with_capacity(n + 1);
        let mut size = 0usize;
        for (i, f) in first.iter().enumerate() {
            row_start.push(size);
            size += i - f + 1;
            if size > ENVELOPE_MAX_ENTRIES {
                return Factor::TooLarge;
            }
        }
        row_start.push(size);
        let mut values = vec![T::zero(); size];
        for (new, &old) in order.iter().enumerate() {
            values[row_start[new] + new - first[new]] = topology.degree(old);
            for (j, w) in topology.neighbors(old) {
                let col = position[j];
                if col < new {
                    values[row_start[new] + col - first[new]] -= w;
                }
            }
        }
        for i in 0..n {
            for j in first[i]..=i {
                let start = first[i].max(first[j]);
                let mut s = values[row_start[i] + j - first[i]];
                for k in start..j {
                    s -= values[row_start[i] + k - first[i]] * values[row_start[j] + k - first[j]];
                }
                let at = row_start[i] + j - first[i];
                if j < i {
                    values[at] = s / values[row_start[j] + j - first[j]];
                } else if s > T::zero() {
                    values[at] = s.sqrt();
                } else {
                    return Factor::Singular;
                }
            }
        }
        Factor::Ok(EnvelopeCholesky {
            order,
            first,
            row_start,
            values,
        })
    }

    /// Row i of L: columns `first[i]..=i`.
    fn row(&self, i: usize) -> &[T] {
        let len = i - self.first[i] + 1;
        &self.values[self.row_start[i]..self.row_start[i] + len]
    }

    /// y = (L + diag P)⁻¹ x.
    fn solve(&self, x: &[T], y: &mut [T]) {
        let n = self.order.len();
        let mut z: Vec<T> = self.order.iter().map(|&old| x[old]).collect();
        for i in 0..n {
            let (row, f) = (self.row(i), self.first[i]);
            let (diagonal, off) = (row[i - f], &row[..i - f]);
            let s = off
                .iter()
                .zip(&z[f..i])
                .fold(z[i], |s, (l, zk)| s - *l * *zk);
            z[i] = s / diagonal;
        }
        for i in (0..n).rev() {
            let (row, f) = (self.row(i), self.first[i]);
            z[i] /= row[i - f];
            let zi = z[i];
            for (zk, l) in z[f..i].iter_mut().zip(&row[..i - f]) {
                *zk -= *l * zi;
            }
        }
        for (new, &old) in self.order.iter().enumerate() {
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
