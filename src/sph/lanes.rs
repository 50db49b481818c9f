//! The vector width of the pair loops. The loops over contiguous pair inputs (the kernel
//! values of the density pass, the fluid–fluid and fluid–wall pair scalars gᵢⱼ of eq. 3.22)
//! are compiled twice, for the x86-64 baseline (SSE2: two f64 lanes) and for AVX2 (four),
//! and the wide one runs when the CPU has AVX2.
//!
//! Both compile the same IEEE operations in the same order for each element: no fused
//! multiply–add (LLVM contracts nothing that Rust does not ask for) and no reassociation
//! (a lane holds one pair, never a partial sum), so a simulation gives the same bits on
//! either width, which `tests/it/cli.rs` checks end to end with `DROPCAL_NO_AVX2=1` (the
//! environment variable that forces the baseline, for such comparisons and benchmarks).

use std::sync::OnceLock;

/// Whether the wide loops run: the CPU has AVX2 and `DROPCAL_NO_AVX2` is not set (read once).
pub fn avx2() -> bool {
    static AVX2: OnceLock<bool> = OnceLock::new();
    *AVX2.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            std::env::var_os("DROPCAL_NO_AVX2").is_none() && is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// Run `f` compiled for AVX2 when [`avx2`] allows it, else as compiled for the target. `f`
/// is inlined into either instance, so its loops are vectorised for the width that runs.
#[inline(always)]
pub fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        if avx2() {
            // SAFETY: `avx2()` checked that the CPU has AVX2
            return unsafe { with_avx2(f) };
        }
    }
    f()
}
