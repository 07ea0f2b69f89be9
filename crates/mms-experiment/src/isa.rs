//! The instruction set a sweep's lane kernels run in, chosen at run time on the machine that
//! runs them: AVX-512, AVX2 or the portable baseline. The kernels are the same source code
//! in each; they are inlined into one function per instruction set and the best one the CPU
//! has is called. No FMA is ever formed (Rust does not contract a·b + c), so the instruction
//! set changes the speed, never a result.

/// An instruction set the lane kernels are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// x86-64 AVX-512 (F, DQ, VL): 8 `f64` lanes per instruction.
    Avx512,
    /// x86-64 AVX2 and FMA: 4 `f64` lanes per instruction.
    Avx2,
    /// The target's baseline (SSE2 on x86-64).
    Portable,
}

impl Isa {
    /// The best instruction set this CPU has.
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
            {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Isa::Avx2;
            }
        }
        Isa::Portable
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

/// Runs `f` — whose body, inlined here, is the hot loop — compiled for the best
/// instruction set of this machine.
#[allow(unsafe_code)]
#[inline(always)]
pub(crate) fn with_best_isa<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    match Isa::detect() {
        // SAFETY: `detect` found every feature `avx512` is compiled with on this CPU.
        Isa::Avx512 => return unsafe { avx512(f) },
        // SAFETY: as above, for `avx2`.
        Isa::Avx2 => return unsafe { avx2(f) },
        Isa::Portable => {}
    }
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
fn avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
