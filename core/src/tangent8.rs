//! Tangents of eight directions at once, for the AVX-512 variant of the derivatives on a core
//! whose 512-bit operations run at full rate: all of ∂τ/∂q's columns of a five- to eight-joint
//! arm in one register, and all of ∂τ/∂q̇'s in another, where four lanes take two each.
//!
//! The generated body names the trait as `__private::Tangent`, through the module
//! [`wide8`](crate::__private::wide8), so that the emitter writes the same tokens for four and
//! for eight lanes.

use core::ops::{Add, Mul, Neg, Sub};

use crate::fused::{Arith, MulAdd};

/// A value of eight lanes: [`Tangent`](crate::Tangent)'s operations, on eight directions.
pub trait Tangent8:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Mul<Output = Self>
    + Arith
    + MulAdd<f64, Self, Output = Self>
    + MulAdd<Self, Self, Output = Self>
{
    /// The seeds e_0 .. e_7.
    ///
    /// # Safety
    /// The CPU must run the type's instructions (AVX-512 F for [`Zmm8T`]).
    unsafe fn units() -> [Self; 8];
    /// `x` in every lane.
    ///
    /// # Safety
    /// As for [`units`](Self::units).
    unsafe fn splat(x: f64) -> Self;
    /// The eight lanes.
    fn to_array(self) -> [f64; 8];
}

#[cfg(target_arch = "x86_64")]
pub use avx512::Zmm8T;

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use core::arch::x86_64::{
        __m512d, _mm512_add_pd, _mm512_castpd_si512, _mm512_castsi512_pd, _mm512_fmadd_pd,
        _mm512_loadu_pd, _mm512_mul_pd, _mm512_set1_epi64, _mm512_set1_pd, _mm512_storeu_pd,
        _mm512_sub_pd, _mm512_xor_si512,
    };
    use core::ops::{Add, Mul, Neg, Sub};

    use crate::fused::{Arith, Fused, MulAdd, Wide};

    /// Eight f64 lanes in one AVX-512 register. A value exists only once
    /// [`Tangent8::units`](super::Tangent8::units) (unsafe: the caller has checked the CPU)
    /// has made the seeds, so every operation on one runs on a CPU with AVX-512 F. It fuses
    /// a·b + c, and calls the sin/cos kernel out of line on 256 bits, as [`Wide`] does.
    #[derive(Clone, Copy, Debug)]
    #[repr(transparent)]
    pub struct Zmm8T(__m512d);

    // SAFETY (every block below): a Zmm8T exists only on a CPU with AVX-512 F (see its doc).
    impl Add for Zmm8T {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            unsafe { Zmm8T(_mm512_add_pd(self.0, o.0)) }
        }
    }

    impl Sub for Zmm8T {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            unsafe { Zmm8T(_mm512_sub_pd(self.0, o.0)) }
        }
    }

    impl Neg for Zmm8T {
        type Output = Self;
        /// The sign bit flipped, as f64's negation (by the integer xor of AVX-512 F: the
        /// floating-point one is AVX-512 DQ, which the variant does not enable).
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe {
                let sign = _mm512_set1_epi64(i64::MIN);
                Zmm8T(_mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    sign,
                )))
            }
        }
    }

    impl Mul for Zmm8T {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            unsafe { Zmm8T(_mm512_mul_pd(self.0, o.0)) }
        }
    }

    impl Mul<f64> for Zmm8T {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: f64) -> Self {
            unsafe { Zmm8T(_mm512_mul_pd(self.0, _mm512_set1_pd(o))) }
        }
    }

    impl MulAdd<f64, Zmm8T> for Zmm8T {
        type Output = Zmm8T;
        #[inline(always)]
        fn fused(self, b: f64, c: Zmm8T) -> Zmm8T {
            unsafe { Zmm8T(_mm512_fmadd_pd(self.0, _mm512_set1_pd(b), c.0)) }
        }
        #[inline(always)]
        fn split(self, b: f64, c: Zmm8T) -> Zmm8T {
            self * b + c
        }
    }

    impl MulAdd<Zmm8T, Zmm8T> for Zmm8T {
        type Output = Zmm8T;
        #[inline(always)]
        fn fused(self, b: Zmm8T, c: Zmm8T) -> Zmm8T {
            unsafe { Zmm8T(_mm512_fmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn split(self, b: Zmm8T, c: Zmm8T) -> Zmm8T {
            self * b + c
        }
    }

    impl Arith for Zmm8T {
        #[inline(always)]
        fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
            Fused::mul_add(a, b, c)
        }

        #[inline(always)]
        fn sin_cos_joints<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
            Wide::sin_cos_joints(x)
        }

        #[inline(always)]
        fn sin_cos_joints_from<const N: usize>(x: &[f64; N], first: usize) -> ([f64; N], [f64; N]) {
            Wide::sin_cos_joints_from(x, first)
        }
    }

    impl super::Tangent8 for Zmm8T {
        #[inline(always)]
        unsafe fn units() -> [Self; 8] {
            let e = crate::Lanes::<8>::units::<8>();
            e.map(|u| unsafe { Zmm8T(_mm512_loadu_pd(u.to_array().as_ptr())) })
        }

        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            unsafe { Zmm8T(_mm512_set1_pd(x)) }
        }

        #[inline(always)]
        fn to_array(self) -> [f64; 8] {
            let mut out = [0.0; 8];
            unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }
}
