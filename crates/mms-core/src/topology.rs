//! The communication graph and pinning (docs/model.md#graph-and-pinning): undirected weights w_ij = w_ji ≥ 0,
//! pinning gains p_i ≥ 0 (p_i > 0: agent i hears the leader), L = D − W and
//! M = (L + diag P) ⊗ I_m; a switching schedule of (W, P) for Corollary 2.
//!
//! Neighbour lists are compressed rows (CSR) in borrowed slices, so the step reads them
//! without owning or allocating anything.

use crate::switching::Switching;
#[cfg(feature = "alloc")]
use alloc::vec::Vec;
use nalgebra::RealField;

/// One graph: neighbour lists in compressed rows and pinning gains.
#[derive(Clone, Copy, Debug)]
pub struct Topology<'a, T> {
    /// `row_start[i]..row_start[i + 1]` indexes agent i's neighbours in `neighbor`/`weight`
    /// (n + 1 entries; offsets may start anywhere in a shared array).
    pub row_start: &'a [u32],
    /// Neighbour index j of each entry.
    pub neighbor: &'a [u32],
    /// Weight w_ij of each entry.
    pub weight: &'a [T],
    /// Pinning gain p_i of each agent.
    pub pinning: &'a [T],
}

impl<'a, T: RealField + Copy> Topology<'a, T> {
    /// Number of agents n.
    #[inline]
    pub fn agents(&self) -> usize {
        self.pinning.len()
    }

    /// Agent i's neighbours (j, w_ij).
    #[inline]
    pub fn neighbors(&self, i: usize) -> impl Iterator<Item = (usize, T)> + 'a {
        let (a, b) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
        let (neighbor, weight) = (self.neighbor, self.weight);
        (a..b).map(move |e| (neighbor[e] as usize, weight[e]))
    }

    /// Agent i's neighbours with their entry index e (into the shared `neighbor`/`weight`
    /// arrays): (e, j, w_ij).
    #[inline]
    pub fn entries(&self, i: usize) -> impl Iterator<Item = (usize, usize, T)> + 'a {
        let (a, b) = (self.row_start[i] as usize, self.row_start[i + 1] as usize);
        let (neighbor, weight) = (self.neighbor, self.weight);
        (a..b).map(move |e| (e, neighbor[e] as usize, weight[e]))
    }

    /// d_i = Σ_j w_ij + p_i.
    pub fn degree(&self, i: usize) -> T {
        self.neighbors(i).fold(self.pinning[i], |d, (_, w)| d + w)
    }

    /// (M x)_i = d_i x_i − Σ_j w_ij x_j for one agent, with x given per agent: the action of
    /// L + diag P without forming it.
    pub fn apply<const M: usize>(
        &self,
        x: &[crate::Vector<T, M>],
        i: usize,
    ) -> crate::Vector<T, M> {
        let mut out = x[i] * self.pinning[i];
        for (j, w) in self.neighbors(i) {
            out += (x[i] - x[j]) * w;
        }
        out
    }
}

/// Marks in `reached` the agents that have a path from the leader (assumption A1: all of
/// them). No allocation; O(n · edges) at worst.
pub fn unreachable_from_leader<T: RealField + Copy>(
    topology: &Topology<'_, T>,
    reached: &mut [bool],
) -> usize {
    let n = topology.agents();
    for (i, r) in reached.iter_mut().enumerate().take(n) {
        *r = topology.pinning[i] > T::zero();
    }
    loop {
        let mut changed = false;
        for i in 0..n {
            if !reached[i]
                && topology
                    .neighbors(i)
                    .any(|(j, w)| w > T::zero() && reached[j])
            {
                reached[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    reached[..n].iter().filter(|r| !**r).count()
}

/// The agents of `topology` with no path from the leader (A1 holds when empty), ascending:
/// a breadth-first search from the pinned agents, O(n + edges).
#[cfg(feature = "alloc")]
pub fn unreachable_agents<T: RealField + Copy>(topology: &Topology<'_, T>) -> Vec<usize> {
    let n = topology.agents();
    let mut reached: Vec<bool> = topology.pinning.iter().map(|p| *p > T::zero()).collect();
    let mut queue: Vec<usize> = (0..n).filter(|&i| reached[i]).collect();
    let mut head = 0;
    while head < queue.len() {
        let i = queue[head];
        head += 1;
        for (j, w) in topology.neighbors(i) {
            if w > T::zero() && !reached[j] {
                reached[j] = true;
                queue.push(j);
            }
        }
    }
    (0..n).filter(|&i| !reached[i]).collect()
}

/// A switching schedule of graphs, all pieces in shared arrays.
#[derive(Clone, Copy, Debug)]
pub struct TopologySchedule<'a, T> {
    /// When each graph but the last ends.
    pub switching: Switching<'a, T>,
    /// Per piece, n + 1 row offsets into `neighbor`/`weight`.
    pub row_start: &'a [u32],
    /// Neighbour indices of all pieces.
    pub neighbor: &'a [u32],
    /// Weights of all pieces.
    pub weight: &'a [T],
    /// Per piece, n pinning gains.
    pub pinning: &'a [T],
    /// Number of agents n.
    pub agents: usize,
}

impl<'a, T: RealField + Copy> TopologySchedule<'a, T> {
    /// Graph s.
    #[inline]
    pub fn piece(&self, s: usize) -> Topology<'a, T> {
        let n = self.agents;
        Topology {
            row_start: &self.row_start[s * (n + 1)..(s + 1) * (n + 1)],
            neighbor: self.neighbor,
            weight: self.weight,
            pinning: &self.pinning[s * n..(s + 1) * n],
        }
    }

    /// The graph in force at t.
    #[inline]
    pub fn at(&self, t: T, h: T) -> Topology<'a, T> {
        self.piece(self.switching.piece_at(t, h))
    }
}

/// One graph of a schedule, as edges: `until` (`None` for the last), undirected edges
/// (i, j, w_ij), pinning gains.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug, PartialEq)]
pub struct TopologyPiece<T> {
    /// End of this graph's interval, `None` for the last.
    pub until: Option<T>,
    /// Undirected weighted edges.
    pub edges: Vec<(usize, usize, T)>,
    /// p_i per agent.
    pub pinning: Vec<T>,
}

/// Owned graphs in compressed rows, viewed as a [`TopologySchedule`].
#[cfg(feature = "alloc")]
#[derive(Clone, Debug)]
pub struct TopologyBuf<T> {
    untils: Vec<T>,
    row_start: Vec<u32>,
    neighbor: Vec<u32>,
    weight: Vec<T>,
    pinning: Vec<T>,
    agents: usize,
}

#[cfg(feature = "alloc")]
impl<T: RealField + Copy> TopologyBuf<T> {
    /// Builds the compressed rows of every piece; each agent's neighbours in increasing
    /// index order. Agents out of range must have been rejected before (it panics).
    pub fn new(agents: usize, pieces: &[TopologyPiece<T>]) -> Self {
        let mut buf = TopologyBuf {
            untils: pieces.iter().filter_map(|p| p.until).collect(),
            row_start: Vec::new(),
            neighbor: Vec::new(),
            weight: Vec::new(),
            pinning: Vec::new(),
            agents,
        };
        for piece in pieces {
            let mut rows: Vec<Vec<(u32, T)>> = (0..agents).map(|_| Vec::new()).collect();
            for &(i, j, w) in &piece.edges {
                rows[i].push((j as u32, w));
                rows[j].push((i as u32, w));
            }
            for row in &mut rows {
                row.sort_by_key(|e| e.0);
            }
            for row in rows {
                buf.row_start.push(buf.neighbor.len() as u32);
                for (j, w) in row {
                    buf.neighbor.push(j);
                    buf.weight.push(w);
                }
            }
            buf.row_start.push(buf.neighbor.len() as u32);
            buf.pinning.extend_from_slice(&piece.pinning);
        }
        buf
    }

    /// The borrowed view the step uses.
    pub fn view(&self) -> TopologySchedule<'_, T> {
        TopologySchedule {
            switching: Switching {
                untils: &self.untils,
            },
            row_start: &self.row_start,
            neighbor: &self.neighbor,
            weight: &self.weight,
            pinning: &self.pinning,
            agents: self.agents,
        }
    }
}
