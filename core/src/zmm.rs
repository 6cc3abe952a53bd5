//! Eight f64 lanes in one AVX-512 register, the lane type of the batched forms' AVX-512 variant.
//! Spelt out because on plain eight-lane arrays LLVM's SLP vectoriser assembled many values
//! from 128- and 256-bit pieces (measured: the UR5's forward dynamics x8, 3685 instructions
//! with 268 inserts and 1549 stack accesses, against 2267 for the larger Panda). The type is
//! [`register_lanes!`](crate::register)'s over the AVX-512 primitives below.

/// The AVX-512 F operations [`Zmm8`] is made of.
mod prim {
    use core::arch::x86_64::*;

    pub(super) const LANES: usize = 8;
    pub(super) type V = __m512d;
    pub(super) type I = __m512i;

    // SAFETY (each function): the caller runs on a CPU with AVX-512 F; a pointer points at
    // eight f64.
    #[inline(always)]
    pub(super) unsafe fn load(p: *const f64) -> V {
        unsafe { _mm512_loadu_pd(p) }
    }
    #[inline(always)]
    pub(super) unsafe fn store(p: *mut f64, v: V) {
        unsafe { _mm512_storeu_pd(p, v) }
    }
    #[inline(always)]
    pub(super) unsafe fn set1(x: f64) -> V {
        unsafe { _mm512_set1_pd(x) }
    }
    #[inline(always)]
    pub(super) unsafe fn fmadd(a: V, b: V, c: V) -> V {
        unsafe { _mm512_fmadd_pd(a, b, c) }
    }
    #[inline(always)]
    pub(super) unsafe fn add(a: V, b: V) -> V {
        unsafe { _mm512_add_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn sub(a: V, b: V) -> V {
        unsafe { _mm512_sub_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn mul(a: V, b: V) -> V {
        unsafe { _mm512_mul_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn div(a: V, b: V) -> V {
        unsafe { _mm512_div_pd(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn to_bits(a: V) -> I {
        unsafe { _mm512_castpd_si512(a) }
    }
    #[inline(always)]
    pub(super) unsafe fn from_bits(a: I) -> V {
        unsafe { _mm512_castsi512_pd(a) }
    }
    #[inline(always)]
    pub(super) unsafe fn set1_i(x: i64) -> I {
        unsafe { _mm512_set1_epi64(x) }
    }
    #[inline(always)]
    pub(super) unsafe fn add_i(a: I, b: I) -> I {
        unsafe { _mm512_add_epi64(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn sub_i(a: I, b: I) -> I {
        unsafe { _mm512_sub_epi64(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn and_i(a: I, b: I) -> I {
        unsafe { _mm512_and_si512(a, b) }
    }
    /// `!a & b`.
    #[inline(always)]
    pub(super) unsafe fn andnot_i(a: I, b: I) -> I {
        unsafe { _mm512_andnot_si512(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn or_i(a: I, b: I) -> I {
        unsafe { _mm512_or_si512(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn xor_i(a: I, b: I) -> I {
        unsafe { _mm512_xor_si512(a, b) }
    }
    #[inline(always)]
    pub(super) unsafe fn shift62(a: I) -> I {
        unsafe { _mm512_slli_epi64::<62>(a) }
    }
    /// A bit per lane, set where |x| ≤ limit.
    #[inline(always)]
    pub(super) unsafe fn within(x: V, limit: f64) -> u32 {
        unsafe {
            u32::from(_mm512_cmp_pd_mask::<_CMP_LE_OQ>(
                _mm512_abs_pd(x),
                set1(limit),
            ))
        }
    }
}

crate::register::register_lanes! {
    /// Eight f64 lanes in one AVX-512 register. A value exists only once [`Zmm8::rows`] or
    /// [`Zmm8::splat`] (unsafe: the caller has checked [`has_avx512`](crate::has_avx512)) has
    /// made one, so every operation on one runs on a CPU with AVX-512.
    Zmm8, ZmmValue, zmm, prim,
    cpu: "AVX-512 F", features: "avx2,fma,avx512f,avx512vl", has: crate::has_avx512
}
