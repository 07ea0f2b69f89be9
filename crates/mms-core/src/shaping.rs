//! The shaping functions φ and ψ of eq. 1.6 (Remark 3): continuous, odd, componentwise,
//! with slope `gain` at 0.

use nalgebra::RealField;

/// Which shaping function: `linear` c·z (the paper, c = 100), `tanh` c·tanh z, `sat`
/// c·sat z with sat z = clamp(z, −1, 1). The names are the scenario format's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum ShapingKind {
    /// c·z.
    Linear,
    /// c·tanh(z).
    Tanh,
    /// c·clamp(z, −1, 1).
    Sat,
}

/// A shaping function φ or ψ: its kind and its slope c > 0 at 0.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Shaping<T> {
    /// Which function.
    #[cfg_attr(feature = "serde", serde(rename = "type"))]
    pub kind: ShapingKind,
    /// The slope c at 0.
    pub gain: T,
}

impl<T: RealField + Copy> Shaping<T> {
    /// c·z.
    pub fn linear(gain: T) -> Self {
        Shaping {
            kind: ShapingKind::Linear,
            gain,
        }
    }

    /// c·tanh(z).
    pub fn tanh(gain: T) -> Self {
        Shaping {
            kind: ShapingKind::Tanh,
            gain,
        }
    }

    /// c·clamp(z, −1, 1).
    pub fn sat(gain: T) -> Self {
        Shaping {
            kind: ShapingKind::Sat,
            gain,
        }
    }

    /// The slope c at 0.
    pub fn gain(&self) -> T {
        self.gain
    }

    /// The function's value at z.
    #[inline(always)]
    pub fn apply(&self, z: T) -> T {
        let gain = self.gain;
        match self.kind {
            ShapingKind::Linear => gain * z,
            ShapingKind::Tanh => gain * z.tanh(),
            ShapingKind::Sat => gain * z.clamp(-T::one(), T::one()),
        }
    }

    /// Its derivative at z (one-sided 0 outside the linear part of `Sat`).
    #[inline(always)]
    pub fn derivative(&self, z: T) -> T {
        let gain = self.gain;
        match self.kind {
            ShapingKind::Linear => gain,
            ShapingKind::Tanh => {
                let t = z.tanh();
                gain * (T::one() - t * t)
            }
            ShapingKind::Sat => {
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
        let u = w / self.gain;
        match self.kind {
            ShapingKind::Linear => Some(u),
            ShapingKind::Tanh => {
                if u < T::one() {
                    Some(u.atanh())
                } else {
                    None
                }
            }
            ShapingKind::Sat => {
                if u <= T::one() {
                    Some(u)
                } else {
                    None
                }
            }
        }
    }
}
