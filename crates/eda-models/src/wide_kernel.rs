//! [`wide`]: a kernel compiled for AVX2 and FMA where the CPU has them. The crate builds for
//! baseline x86-64, whose loops are 4 lanes wide (SSE2); the host passes' element-wise loops
//! are a quarter of a step or more.

/// Runs `kernel` compiled for AVX2 and FMA where the CPU has them. LLVM inlines the kernel into
/// the AVX2 function; the arithmetic, and so every result, is the same either way (Rust fuses
/// no multiply-add on its own).
#[inline(always)]
pub(crate) fn wide<R>(kernel: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        #[target_feature(enable = "avx2,fma")]
        fn avx2<R>(kernel: impl FnOnce() -> R) -> R {
            kernel()
        }
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        return unsafe { avx2(kernel) };
    }
    kernel()
}
