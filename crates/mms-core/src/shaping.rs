//! The shaping functions φ and ψ of eq. 1.6 (Remark 3): continuous, odd, componentwise,
//! with slope `gain` at 0.

use nalgebra::RealField;

/// A shaping function φ or ψ: `Linear` c·z (the paper, c = 100), `Tanh` c·tanh z,
/// `Sat` c·sat z with sat z = clamp(z, −1, 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shaping<T> {
    /// c·z.
    Linear {
        /// Slope c > 0.
        gain: T,
    },
    /// c·tanh(z).
    Tanh {
        /// Slope at 0, c > 0.
        gain: T,
    },
    /// c·clamp(z, −1, 1).
    Sat {
        /// Slope at 0, c > 0.
        gain: T,
    },
}

impl<T: RealField + Copy> Shaping<T> {
    /// The slope c at 0.
    pub fn gain(&self) -> T {
        match *self {
            Shaping::Linear { gain } | Shaping::Tanh { gain } | Shaping::Sat { gain } => gain,
        }
    }

    /// The function's value at z.
    #[inline(always)]
    pub fn apply(&self, z: T) -> T {
        match *self {
            Shaping::Linear { gain } => gain * z,
            Shaping::Tanh { gain } => gain * z.tanh(),
            Shaping::Sat { gain } => gain * z.clamp(-T::one(), T::one()),
        }
    }

    /// Its derivative at z (one-sided 0 outside the linear part of `Sat`).
    #[inline(always)]
    pub fn derivative(&self, z: T) -> T {
        match *self {
            Shaping::Linear { gain } => gain,
            Shaping::Tanh { gain } => {
                let t = z.tanh();
                gain * (T::one() - t * t)
            }
            Shaping::Sat { gain } => {
                if z.abs() <= T::one() {
                    gain
                } else {
                    T::zero()
                }
            }
        }
    }

    /// For w ≥ 0, a y ≥ 0 with apply(y) ≥ w if one exists (the exact inverse where the
    /// function is invertible), used to bracket roots.
    #[inline(always)]
    pub fn upper_inverse(&self, w: T) -> Option<T> {
        match *self {
            Shaping::Linear { gain } => Some(w / gain),
            Shaping::Tanh { gain } => {
                let u = w / gain;
                if u < T::one() { Some(u.atanh()) } else { None }
            }
            Shaping::Sat { gain } => {
                let u = w / gain;
                if u <= T::one() { Some(u) } else { None }
            }
        }
    }
}
