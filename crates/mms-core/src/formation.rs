//! Switching time-varying formations (docs/model.md#formations): a finite set F_s = {η_s1 … η_sn} of offsets,
//! each closed (Σ_i η_si = 0), and the switching signal σ(t) that picks one.

use crate::Vector;
use crate::switching::Switching;
#[cfg(feature = "alloc")]
use alloc::vec::Vec;
use nalgebra::RealField;

/// Borrowed formations: `offsets` holds piece after piece, `n` offsets each.
#[derive(Clone, Copy, Debug)]
pub struct FormationSchedule<'a, T: RealField + Copy, const M: usize> {
    /// When each formation but the last ends.
    pub switching: Switching<'a, T>,
    /// η_si, row-major: piece s, agent i at index s·n + i.
    pub offsets: &'a [Vector<T, M>],
    /// Number of agents n.
    pub agents: usize,
}

impl<'a, T: RealField + Copy, const M: usize> FormationSchedule<'a, T, M> {
    /// The offsets of formation s.
    #[inline]
    pub fn piece(&self, s: usize) -> &'a [Vector<T, M>] {
        &self.offsets[s * self.agents..(s + 1) * self.agents]
    }

    /// The offsets in force at t.
    #[inline]
    pub fn at(&self, t: T, h: T) -> &'a [Vector<T, M>] {
        self.piece(self.switching.piece_at(t, h))
    }

    /// ‖Σ_i η_si‖ for formation s: 0 for a closed formation.
    pub fn closure_residual(&self, s: usize) -> T {
        let mut sum = Vector::<T, M>::zeros();
        for eta in self.piece(s) {
            sum += eta;
        }
        sum.norm()
    }
}

/// Owned formations: end times and offsets, viewed as a [`FormationSchedule`].
#[cfg(feature = "alloc")]
#[derive(Clone, Debug)]
pub struct FormationBuf<T: RealField + Copy, const M: usize> {
    /// When each formation but the last ends.
    pub untils: Vec<T>,
    /// η_si, piece after piece.
    pub offsets: Vec<Vector<T, M>>,
    /// Number of agents n.
    pub agents: usize,
}

#[cfg(feature = "alloc")]
impl<T: RealField + Copy, const M: usize> FormationBuf<T, M> {
    /// From formations (`(until, offsets)`, the last `until` `None`).
    pub fn new(pieces: &[(Option<T>, Vec<Vector<T, M>>)]) -> Self {
        let agents = pieces.first().map_or(0, |p| p.1.len());
        FormationBuf {
            untils: pieces.iter().filter_map(|p| p.0).collect(),
            offsets: pieces.iter().flat_map(|p| p.1.iter().copied()).collect(),
            agents,
        }
    }

    /// The borrowed view the step uses.
    pub fn view(&self) -> FormationSchedule<'_, T, M> {
        FormationSchedule {
            switching: Switching {
                untils: &self.untils,
            },
            offsets: &self.offsets,
            agents: self.agents,
        }
    }
}
