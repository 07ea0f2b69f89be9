//! The instruction set the vectorised kernels run in, chosen at run time on the machine that
//! runs them: AVX-512, AVX2 or the portable baseline. A kernel is the same source code in
//! each. No FMA is ever formed (Rust does not contract a·b + c), so the instruction set
//! changes the speed, never a result.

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

impl Isa {
    /// Every instruction set, best first.
    pub const ALL: [Isa; 3] = [Isa::Avx512, Isa::Avx2, Isa::Portable];

    /// The best instruction set this CPU has (detected once, then remembered).
    #[inline]
    pub fn detect() -> Isa {
        #[cfg(feature = "std")]
        {
            use core::sync::atomic::{AtomicU8, Ordering};
            /// 0: not yet detected, else 1 + the index in [`Isa::ALL`].
            static DETECTED: AtomicU8 = AtomicU8::new(0);
            let known = DETECTED.load(Ordering::Relaxed);
            if known > 0 {
                return Isa::ALL[usize::from(known - 1)];
            }
            let best = Isa::ALL
                .into_iter()
                .position(Isa::has_features)
                .unwrap_or(Isa::ALL.len() - 1);
            DETECTED.store(best as u8 + 1, Ordering::Relaxed);
            Isa::ALL[best]
        }
        #[cfg(not(feature = "std"))]
        Isa::Portable
    }

    /// Whether this CPU has every feature the instruction set is compiled with (cheap: the
    /// sets are nested, so it is whether `self` is not better than [`Isa::detect`]'s).
    #[inline]
    pub fn is_supported(self) -> bool {
        self as u8 >= Isa::detect() as u8
    }

    /// Whether this CPU has every feature the instruction set is compiled with, asked of it.
    #[cfg(feature = "std")]
    fn has_features(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            Isa::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && Isa::Avx2.has_features()
            }
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(all(feature = "std", target_arch = "x86_64")))]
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
