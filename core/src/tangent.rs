//! Tangents of four directions at once, for the derivatives the generated code takes in all
//! directions in one pass (C, ∂τ/∂q, ∂τ/∂q̇): lane j is the derivative along the group's x_j.
//!
//! The generated body is generic over [`Tangent`]: [`Avx4`] (one AVX register a tangent) when
//! the CPU has AVX2, and plain [`Lanes<4>`] otherwise. `Avx4` spells its vector operations out
//! because in bodies of several thousand operations LLVM's SLP vectoriser gave up on plain
//! arrays and computed most lanes one by one (measured: the Panda's ∂τ ran 1.8 µs, not faster
//! than one scalar pass per direction).

use core::ops::{Add, Mul, Neg, Sub};

use crate::x8::Lanes;

/// A value of four lanes with the arithmetic of tangents: sums, differences, negation and
/// products with f64 (tangents are linear in the seeds, so never with each other).
pub trait Tangent:
    Copy + Add<Output = Self> + Sub<Output = Self> + Neg<Output = Self> + Mul<f64, Output = Self>
{
    /// The seeds e_0 .. e_3.
    ///
    /// # Safety
    /// The CPU must run the type's instructions (AVX for [`Avx4`]).
    unsafe fn units() -> [Self; 4];
    /// `x` in every lane.
    ///
    /// # Safety
    /// As for [`units`](Self::units).
    unsafe fn splat(x: f64) -> Self;
    fn to_array(self) -> [f64; 4];
}

impl Tangent for Lanes<4> {
    #[inline(always)]
    unsafe fn units() -> [Self; 4] {
        Lanes::units::<4>()
    }

    #[inline(always)]
    unsafe fn splat(x: f64) -> Self {
        Lanes::from(x)
    }

    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        Lanes::to_array(self)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx::Avx4;

#[cfg(target_arch = "x86_64")]
mod avx {
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd,
        _mm256_sub_pd, _mm256_xor_pd,
    };
    use core::ops::{Add, Mul, Neg, Sub};

    /// Four f64 lanes in one AVX register. A value exists only once [`Tangent::units`] (unsafe:
    /// the caller has checked the CPU) has made the seeds, so every operation on one runs on a
    /// CPU with AVX.
    ///
    /// [`Tangent::units`]: super::Tangent::units
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct Avx4(__m256d);

    // SAFETY (every block below): an Avx4 exists only on a CPU with AVX (see the type's doc).
    impl Add for Avx4 {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { Avx4(_mm256_add_pd(self.0, o.0)) }
        }
    }

    impl Sub for Avx4 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { Avx4(_mm256_sub_pd(self.0, o.0)) }
        }
    }

    impl Neg for Avx4 {
        type Output = Self;
        /// The sign bit flipped, as f64's negation.
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe { Avx4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Mul<f64> for Avx4 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: f64) -> Self {
            unsafe { Avx4(_mm256_mul_pd(self.0, _mm256_set1_pd(o))) }
        }
    }

    impl super::Tangent for Avx4 {
        #[inline(always)]
        unsafe fn units() -> [Self; 4] {
            let e = super::Lanes::<4>::units::<4>();
            e.map(|u| unsafe { Avx4(_mm256_loadu_pd(u.to_array().as_ptr())) })
        }

        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            unsafe { Avx4(_mm256_set1_pd(x)) }
        }

        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }
}
