//! The shaping functions φ and ψ of eq. 1.6 (Remark 3): continuous, odd, componentwise,
//! with slope `gain` at 0.

use crate::lanes::{Mask, Real};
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
}

impl Shaping<f64> {
    /// The function's value at z (lane by lane).
    #[inline(always)]
    pub fn apply<L: Real>(&self, z: L) -> L {
        let gain = L::splat(self.gain);
        match self.kind {
            ShapingKind::Linear => gain * z,
            ShapingKind::Tanh => gain * z.tanh(),
            ShapingKind::Sat => gain * clamp_unit(z),
        }
    }

    /// Its derivative at z (one-sided 0 outside the linear part of `Sat`).
    #[inline(always)]
    pub fn derivative<L: Real>(&self, z: L) -> L {
        let gain = L::splat(self.gain);
        match self.kind {
            ShapingKind::Linear => gain,
            ShapingKind::Tanh => {
                let t = z.tanh();
                gain * (L::one() - t * t)
            }
            ShapingKind::Sat => L::select(z.abs().le(L::one()), gain, L::zero()),
        }
    }

    /// For w ≥ 0, a y ≥ 0 with apply(y) ≥ w where one exists (the exact inverse where the
    /// function is invertible), used to bracket roots: the value and the lanes where it
    /// exists.
    #[inline(always)]
    pub fn upper_inverse<L: Real>(&self, w: L) -> (L, L::Mask) {
        let u = w / L::splat(self.gain);
        match self.kind {
            ShapingKind::Linear => (u, L::Mask::splat(true)),
            ShapingKind::Tanh => (u.atanh(), u.lt(L::one())),
            ShapingKind::Sat => (u, u.le(L::one())),
        }
    }
}

/// z clamped to [−1, 1] as `f64::clamp` does it (a NaN stays NaN).
#[inline(always)]
pub(crate) fn clamp_unit<L: Real>(z: L) -> L {
    let one = L::one();
    L::select(z.lt(-one), -one, L::select(z.gt(one), one, z))
}
