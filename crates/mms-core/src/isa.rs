//! The instruction set the vectorised kernels run in, and the kernels themselves.
//!
//! A *kernel* ([`Kernel`]) is one piece of the period — an agent's law over a range of
//! agents, a plant over a range, one arm's forward or inverse dynamics — written once over
//! the number type `T: Real`. The number type carries its instruction set as a type-level
//! token ([`Simd`]: [`Portable`], [`Avx2`], [`Avx512`]), and [`Real::vectorize`] runs a
//! kernel as one real function compiled for that instruction set, out of line. So each
//! kernel is compiled once per (kernel, number type), every front end calls that one copy,
//! and nothing inside a kernel chooses an instruction set again: the type already has.
//!
//! Which set runs is chosen once per process: the best this CPU has, or the one the
//! environment variable `MMS_ISA` names (`portable`, `avx2`, `avx512`; [`Isa::from_env`]).
//! No FMA is ever formed (Rust does not contract a·b + c), so the instruction set changes the
//! speed, never a result.
//!
//! [`Real::vectorize`]: crate::Real::vectorize

use core::fmt;

/// An instruction set the vectorised kernels are compiled for, best first (each has every
/// feature of the ones after it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// x86-64 AVX-512 (F, DQ, VL): 8 `f64` lanes per instruction.
    Avx512 = 0,
    /// x86-64 AVX2 and FMA: 4 `f64` lanes per instruction.
    Avx2 = 1,
    /// The target's baseline (SSE2 on x86-64); always without `std`, which detects the CPU.
    Portable = 2,
}

/// `MMS_ISA` names no instruction set, or one this CPU lacks.
#[cfg(feature = "std")]
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IsaError {
    /// The value of `MMS_ISA`.
    pub requested: String,
    /// The instruction sets this CPU can run, best first.
    pub supported: Vec<Isa>,
    /// Whether `requested` is a known name (then this CPU lacks it).
    pub known: bool,
}

#[cfg(feature = "std")]
impl fmt::Display for IsaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.supported.iter().map(|i| i.name()).collect();
        if self.known {
            write!(
                f,
                "MMS_ISA={}: this CPU cannot run it (it runs {})",
                self.requested,
                names.join(", ")
            )
        } else {
            write!(
                f,
                "MMS_ISA={:?}: expected one of avx512, avx2, portable (this CPU runs {})",
                self.requested,
                names.join(", ")
            )
        }
    }
}

#[cfg(feature = "std")]
impl core::error::Error for IsaError {}

impl Isa {
    /// Every instruction set, best first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// The best instruction set this CPU has (asked once, then remembered); always
    /// [`Isa::Portable`] without `std`, which detects the CPU.
    #[inline]
    pub fn best() -> Isa {
        #[cfg(feature = "std")]
        {
            use core::sync::atomic::{AtomicU8, Ordering};
            /// 0: not yet asked, else 1 + the index in [`Isa::ALL`].
            static BEST: AtomicU8 = AtomicU8::new(0);
            let known = BEST.load(Ordering::Relaxed);
            if known > 0 {
                return Isa::ALL[usize::from(known - 1)];
            }
            let best = Isa::ALL
                .into_iter()
                .position(Isa::has_features)
                .unwrap_or(Isa::ALL.len() - 1);
            BEST.store(best as u8 + 1, Ordering::Relaxed);
            Isa::ALL[best]
        }
        #[cfg(not(feature = "std"))]
        Isa::Portable
    }

    /// The best instruction set this CPU has ([`Isa::best`]).
    #[inline]
    pub fn detect() -> Isa {
        Isa::best()
    }

    #[cfg(feature = "std")]
    /// The instruction set `MMS_ISA` asks for, or [`Isa::best`] where it is unset or empty;
    /// an error where it names no instruction set or one this CPU lacks.
    pub fn from_env() -> Result<Isa, IsaError> {
        match std::env::var("MMS_ISA") {
            Ok(v) if !v.trim().is_empty() => Isa::named(v.trim()),
            _ => Ok(Isa::best()),
        }
    }

    #[cfg(feature = "std")]
    /// The instruction set of a name (`avx512`, `avx2`, `portable`), if this CPU runs it.
    pub fn named(name: &str) -> Result<Isa, IsaError> {
        let error = |known| IsaError {
            requested: name.to_string(),
            supported: Isa::ALL.into_iter().filter(|i| i.is_supported()).collect(),
            known,
        };
        match Isa::ALL.into_iter().find(|i| i.name() == name) {
            Some(isa) if isa.is_supported() => Ok(isa),
            Some(_) => Err(error(true)),
            None => Err(error(false)),
        }
    }

    #[cfg(feature = "std")]
    /// The instruction set the kernels of this process run in: [`Isa::from_env`], or
    /// [`Isa::best`] where `MMS_ISA` is not valid (the front ends report that error first).
    /// Asked once, then remembered.
    pub fn chosen() -> Isa {
        static CHOSEN: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| Isa::from_env().unwrap_or_else(|_| Isa::best()))
    }

    /// Whether this CPU has every feature the instruction set is compiled with (cheap: the
    /// sets are nested, so it is whether `self` is not better than [`Isa::best`]).
    #[inline]
    pub fn is_supported(self) -> bool {
        self as u8 >= Isa::best() as u8
    }

    /// Whether this CPU has every feature the instruction set is compiled with, asked of it.
    #[cfg(feature = "std")]
    fn has_features(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && Isa::Avx2.has_features()
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Its name: `avx512`, `avx2` or `portable`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Portable => "portable",
        }
    }
}

/// One piece of the period, run by [`Simd::vectorize`]: `run` is always inlined into the
/// instruction set's out-of-line function, so that the whole piece is compiled for it.
pub trait Kernel {
    /// What the piece returns.
    type Output;
    /// The piece itself (implementations are `#[inline(always)]`).
    fn run(self) -> Self::Output;
}

/// An instruction set as a type: what a lane vector type is compiled for.
pub trait Simd: Copy + Clone + fmt::Debug + PartialEq + Send + Sync + 'static {
    /// The instruction set.
    const ISA: Isa;
    /// Runs `kernel` as one out-of-line function compiled for this instruction set (the
    /// portable build where this CPU lacks it: a value of a lane type can be made anywhere,
    /// so the one check that the CPU has the set stays, a well-predicted branch).
    fn vectorize<K: Kernel>(kernel: K) -> K::Output;
}

/// The target's baseline instruction set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Portable;
/// x86-64 AVX2 and FMA.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Avx2;
/// x86-64 AVX-512 (F, DQ, VL).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Avx512;

/// A kernel in the baseline instruction set, out of line.
#[inline(never)]
pub(crate) fn run_portable<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

impl Simd for Portable {
    const ISA: Isa = Isa::Portable;
    #[inline(always)]
    fn vectorize<K: Kernel>(kernel: K) -> K::Output {
        run_portable(kernel)
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod x86 {
    use super::Kernel;

    /// A kernel compiled for AVX2 and FMA, out of line.
    #[inline(never)]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn run_avx2<K: Kernel>(kernel: K) -> K::Output {
        kernel.run()
    }

    /// A kernel compiled for AVX-512, out of line.
    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
    pub(super) fn run_avx512<K: Kernel>(kernel: K) -> K::Output {
        kernel.run()
    }
}

impl Simd for Avx2 {
    const ISA: Isa = Isa::Avx2;
    #[inline(always)]
    #[allow(unsafe_code)]
    fn vectorize<K: Kernel>(kernel: K) -> K::Output {
        #[cfg(target_arch = "x86_64")]
        if Isa::Avx2.is_supported() {
            // SAFETY: this CPU has every feature `run_avx2` is compiled with.
            return unsafe { x86::run_avx2(kernel) };
        }
        run_portable(kernel)
    }
}

impl Simd for Avx512 {
    const ISA: Isa = Isa::Avx512;
    #[inline(always)]
    #[allow(unsafe_code)]
    fn vectorize<K: Kernel>(kernel: K) -> K::Output {
        #[cfg(target_arch = "x86_64")]
        if Isa::Avx512.is_supported() {
            // SAFETY: this CPU has every feature `run_avx512` is compiled with.
            return unsafe { x86::run_avx512(kernel) };
        }
        run_portable(kernel)
    }
}
