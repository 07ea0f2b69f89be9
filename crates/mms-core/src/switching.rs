//! Switching signals (docs/model.md#formations, #sampled-data-stepping): pieces in force on [t_s, t_{s+1}), the last open-ended.

use nalgebra::RealField;

/// Index of the piece in force at t, given the pieces' end times `untils` (one fewer than
/// the pieces; piece s is in force on `[untils[s−1], untils[s])`). docs/model.md#sampled-data-stepping: t belongs to piece s
/// when t ≥ t_s − 1e-9·h and t < t_{s+1} − 1e-9·h, so that 1500 × 0.01 lands on 15.
#[inline]
pub fn piece_at<T: RealField + Copy>(untils: &[T], t: T, h: T) -> usize {
    let slack = h * nalgebra::convert::<f64, T>(1e-9);
    untils
        .iter()
        .take_while(|&&until| t >= until - slack)
        .count()
}

/// A switching signal: the end times of all pieces but the last.
#[derive(Clone, Copy, Debug)]
pub struct Switching<'a, T> {
    /// End time of each piece but the last, strictly increasing.
    pub untils: &'a [T],
}

impl<'a, T: RealField + Copy> Switching<'a, T> {
    /// Number of pieces (`untils.len() + 1`).
    pub fn pieces(&self) -> usize {
        self.untils.len() + 1
    }

    /// The piece in force at t (see [`piece_at`]).
    #[inline]
    pub fn piece_at(&self, t: T, h: T) -> usize {
        piece_at(self.untils, t, h)
    }

    /// Start time of piece s (0 for the first).
    pub fn start(&self, s: usize) -> T {
        if s == 0 {
            T::zero()
        } else {
            self.untils[s - 1]
        }
    }

    /// End time of piece s, `None` for the last.
    pub fn end(&self, s: usize) -> Option<T> {
        self.untils.get(s).copied()
    }
}
