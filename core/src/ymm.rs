//! Four f64 lanes in one AVX2 register, the lane type of the batched forms' AVX2 variant (two
//! passes of four states): [`Zmm8`](crate::Zmm8)'s operations on half its width, the type
//! [`register_lanes!`](crate::register) writes over the AVX2 primitives below. On plain lane
//! arrays LLVM's SLP vectoriser packed and unpacked values around the arithmetic of large
//! bodies, so that they ran at 1.4-2.4x their scalar form per state.

/// The AVX2 and FMA operations [`Ymm4`] is made of.
mod prim {
    use core::arch::x86_64::*;

    pub(super) const LANES: usize = 4;
    pub(super) type V = __m256d;
    pub(super) type I = __m256i;

    // SAFETY (each function): the caller runs on a CPU with AVX2 and FMA; a pointer points at
    // four f64.
    #[inline(always)]
    pub(super) unsafe fn load(p: *const f64) -> V {
        unsafe { _mm256_loadu_pd(p) }
    }
    #[inline(always)]
    pub(super) unsafe fn store(p: *mut f64, v: V) {
        unsafe { _mm256_storeu_pd(p, v) }
    }
    #[inline(always)]
    pub(super) unsafe fn set1(x: f64) -> V {
        unsafe { _mm256_set1_pd(x) }
    }
    #[inline(always)]
    pub(super) unsafe fn fmadd(a: V, b: V, c: V) -> V {
        unsafe { _mm256_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    pub(super) unsafe fn add(a: V, b: V) -> V {
        unsafe { _mm256_add_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn sub(a: V, b: V) -> V {
        unsafe { _mm256_sub_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn mul(a: V, b: V) -> V {
        unsafe { _mm256_mul_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn div(a: V, b: V) -> V {
        unsafe { _mm256_div_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn to_bits(a: V) -> I {
        unsafe { _mm256_castpd_si256(a) }
    }
    #[inline(always)]
    pub(super) unsafe fn from_bits(a: I) -> V {
        unsafe { _mm256_castsi256_pd(a) }
    }
    #[inline(always)]
    pub(super) unsafe fn set1_i(x: i64) -> I {
        unsafe { _mm256_set1_epi64x(x) }
    }
    #[inline(always)]
    pub(super) unsafe fn add_i(a: I, b: I) -> I {
        unsafe { _mm256_add_epi64(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn sub_i(a: I, b: I) -> I {
        unsafe { _mm256_sub_epi64(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn and_i(a: I, b: I) -> I {
        unsafe { _mm256_and_si256(a, b) }
    }
    /// `!a & b`.
    #[inline(always)]
    pub(super) unsafe fn andnot_i(a: I, b: I) -> I {
        unsafe { _mm256_andnot_si256(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn or_i(a: I, b: I) -> I {
        unsafe { _mm256_or_si256(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn xor_i(a: I, b: I) -> I {
        unsafe { _mm256_xor_si256(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn shift62(a: I) -> I {
        unsafe { _mm256_slli_epi64::<62>(a) }
    }
    /// A bit per lane, set where |x| ≤ limit.
    #[inline(always)]
    pub(super) unsafe fn within(x: V, limit: f64) -> u32 {
        unsafe {
            let abs = _mm256_andnot_pd(set1(-0.0), x);
            _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(abs, set1(limit))) as u32
        }
    }
}

crate::register::register_lanes! {
    /// Four f64 lanes in one AVX2 register. A value exists only once [`Ymm4::rows`] or
    /// [`Ymm4::splat`] (unsafe: the caller has checked [`has_avx2`](crate::has_avx2)) has made
    /// one, so every operation on one runs on a CPU with AVX2 and FMA.
    Ymm4, YmmValue, ymm, prim,
    cpu: "AVX2 and FMA", features: "avx2,fma", has: crate::has_avx2
}
