//! Tangents of four directions at once, for the derivatives the generated code takes in all
//! directions in one pass (C, ∂τ/∂q, ∂τ/∂q̇): lane j is the derivative along the group's x_j.
//!
//! The generated body is generic over [`Tangent`]: [`Avx4`] (one AVX register a tangent) when
//! the CPU has AVX2, and [`PortableTangent`] otherwise (two SSE2 registers on x86_64, plain
//! [`Lanes<4>`] elsewhere). `Avx4` spells its vector operations out
//! because in bodies of several thousand operations LLVM's SLP vectoriser gave up on plain
//! arrays and computed most lanes one by one (measured: the Panda's ∂τ ran 1.8 µs, not faster
//! than one scalar pass per direction).
//!
//! The same four lanes carry the isomorphic limbs of a floating robot (a quadruped's four legs,
//! a humanoid's two arms): one body computes their values lane by lane, so there lanes also
//! multiply each other.

use core::ops::{Add, Mul, Neg, Sub};

use crate::fused::{Arith, MulAdd, Split};
use crate::x8::Lanes;

/// A value of four lanes: sums, differences, negation, and products with f64 and lane by lane
/// (tangents are linear in the seeds and never multiply each other; limbs in lanes do).
///
/// A tangent type is also its variant's [`Arith`]: [`Avx4`] fuses a·b + c, the portable ones do
/// not.
pub trait Tangent:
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
    /// The lanes of `a`.
    ///
    /// # Safety
    /// As for [`units`](Self::units).
    unsafe fn from_array(a: [f64; 4]) -> Self;
    /// The four lanes.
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
    unsafe fn from_array(a: [f64; 4]) -> Self {
        Lanes::new(a)
    }

    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        Lanes::to_array(self)
    }
}

impl Arith for Lanes<4> {
    #[inline(always)]
    fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
        Split::mul_add(a, b, c)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx::{Avx4, Avx4Wide};
#[cfg(target_arch = "x86_64")]
pub use sse::Sse4;

/// The tangent type of the portable variants: [`Sse4`] on x86_64 (SSE2 is part of the
/// architecture), plain lanes elsewhere.
#[cfg(target_arch = "x86_64")]
pub type PortableTangent = Sse4;
#[cfg(not(target_arch = "x86_64"))]
pub type PortableTangent = Lanes<4>;

/// The tangent type of code compiled once, for the compile target: [`Avx4`] where the target
/// enables AVX2 and FMA (e.g. `-C target-cpu=native` on such a CPU), else [`PortableTangent`].
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
pub type NativeTangent = Avx4;
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
/// The tangent of code compiled once, for the compile target: the portable type, as the target does
/// not enable AVX2 and FMA.
pub type NativeTangent = PortableTangent;

/// The arithmetic of code compiled once, for the compile target: [`Fused`](crate::Fused) where
/// the target enables FMA, else [`Split`].
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
pub type NativeArith = crate::fused::Fused;
#[cfg(not(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
)))]
/// The arithmetic of code compiled once: [`Split`], as the target does not enable FMA.
pub type NativeArith = crate::fused::Split;

#[cfg(target_arch = "x86_64")]
mod sse {
    use core::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd,
        _mm_xor_pd,
    };
    use core::ops::{Add, Mul, Neg, Sub};

    use super::Tangent as _;
    use crate::fused::{Arith, MulAdd, Split};

    /// Four f64 lanes in two SSE2 registers, which every x86_64 CPU has. Spelt out rather than
    /// left to the vectoriser for the reason [`Avx4`](super::Avx4) is: measured, the Panda's
    /// portable ∂τ as plain arrays was 106 KB of machine code, most of it scalar.
    #[derive(Clone, Copy, Debug)]
    pub struct Sse4(__m128d, __m128d);

    // SAFETY (every block below): SSE2 is part of x86_64.
    macro_rules! lanewise {
        ($tr:ident, $f:ident, $op:ident) => {
            impl $tr for Sse4 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    unsafe { Sse4($op(self.0, o.0), $op(self.1, o.1)) }
                }
            }
        };
    }
    lanewise!(Add, add, _mm_add_pd);
    lanewise!(Sub, sub, _mm_sub_pd);
    lanewise!(Mul, mul, _mm_mul_pd);

    impl Neg for Sse4 {
        type Output = Self;
        /// The sign bit flipped, as f64's negation.
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe {
                let sign = _mm_set1_pd(-0.0);
                Sse4(_mm_xor_pd(self.0, sign), _mm_xor_pd(self.1, sign))
            }
        }
    }

    impl Mul<f64> for Sse4 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: f64) -> Self {
            unsafe {
                let o = _mm_set1_pd(o);
                Sse4(_mm_mul_pd(self.0, o), _mm_mul_pd(self.1, o))
            }
        }
    }

    impl Arith for Sse4 {
        #[inline(always)]
        fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
            Split::mul_add(a, b, c)
        }
    }

    impl MulAdd<f64, Sse4> for Sse4 {
        type Output = Sse4;
        /// Lane by lane (never on a hot path: the portable variants split).
        #[inline(always)]
        fn fused(self, b: f64, c: Sse4) -> Sse4 {
            let (x, y) = (self.to_array(), c.to_array());
            let r: [f64; 4] = core::array::from_fn(|i| crate::fused::fma(x[i], b, y[i]));
            unsafe { Sse4(_mm_loadu_pd(r.as_ptr()), _mm_loadu_pd(r[2..].as_ptr())) }
        }
        #[inline(always)]
        fn split(self, b: f64, c: Sse4) -> Sse4 {
            self * b + c
        }
    }

    impl MulAdd<Sse4, Sse4> for Sse4 {
        type Output = Sse4;
        /// Lane by lane (never on a hot path: the portable variants split).
        #[inline(always)]
        fn fused(self, b: Sse4, c: Sse4) -> Sse4 {
            let (x, y, z) = (self.to_array(), b.to_array(), c.to_array());
            let r: [f64; 4] = core::array::from_fn(|i| crate::fused::fma(x[i], y[i], z[i]));
            unsafe { Sse4(_mm_loadu_pd(r.as_ptr()), _mm_loadu_pd(r[2..].as_ptr())) }
        }
        #[inline(always)]
        fn split(self, b: Sse4, c: Sse4) -> Sse4 {
            self * b + c
        }
    }

    impl super::Tangent for Sse4 {
        #[inline(always)]
        unsafe fn units() -> [Self; 4] {
            super::Lanes::<4>::units::<4>().map(|u| {
                let a = u.to_array();
                unsafe { Sse4(_mm_loadu_pd(a.as_ptr()), _mm_loadu_pd(a[2..].as_ptr())) }
            })
        }

        #[inline(always)]
        unsafe fn splat(x: f64) -> Self {
            unsafe { Sse4(_mm_set1_pd(x), _mm_set1_pd(x)) }
        }

        #[inline(always)]
        unsafe fn from_array(a: [f64; 4]) -> Self {
            unsafe { Sse4(_mm_loadu_pd(a.as_ptr()), _mm_loadu_pd(a[2..].as_ptr())) }
        }

        #[inline(always)]
        fn to_array(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe {
                _mm_storeu_pd(out.as_mut_ptr(), self.0);
                _mm_storeu_pd(out[2..].as_mut_ptr(), self.1);
            }
            out
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use core::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd,
        _mm256_storeu_pd, _mm256_sub_pd, _mm256_xor_pd,
    };
    use core::ops::{Add, Mul, Neg, Sub};

    use crate::fused::{Arith, Fused, MulAdd, Wide};

    /// The type `$ty`, four f64 lanes in one AVX register, and its operations; the two types
    /// differ only in their `Arith` (below).
    macro_rules! avx4 {
        ($(#[$doc:meta])* $ty:ident) => {
            $(#[$doc])*
            #[derive(Clone, Copy, Debug)]
            #[repr(transparent)]
            pub struct $ty(__m256d);

            // SAFETY (every block below): a value of the type exists only on a CPU with AVX2 and
            // FMA (see the type's doc).
            impl Add for $ty {
                type Output = Self;
                #[inline(always)]
                fn add(self, o: Self) -> Self {
                    unsafe { $ty(_mm256_add_pd(self.0, o.0)) }
                }
            }

            impl Sub for $ty {
                type Output = Self;
                #[inline(always)]
                fn sub(self, o: Self) -> Self {
                    unsafe { $ty(_mm256_sub_pd(self.0, o.0)) }
                }
            }

            impl Neg for $ty {
                type Output = Self;
                /// The sign bit flipped, as f64's negation.
                #[inline(always)]
                fn neg(self) -> Self {
                    unsafe { $ty(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
                }
            }

            impl Mul for $ty {
                type Output = Self;
                #[inline(always)]
                fn mul(self, o: Self) -> Self {
                    unsafe { $ty(_mm256_mul_pd(self.0, o.0)) }
                }
            }

            impl Mul<f64> for $ty {
                type Output = Self;
                #[inline(always)]
                fn mul(self, o: f64) -> Self {
                    unsafe { $ty(_mm256_mul_pd(self.0, _mm256_set1_pd(o))) }
                }
            }

            impl MulAdd<f64, $ty> for $ty {
                type Output = $ty;
                #[inline(always)]
                fn fused(self, b: f64, c: $ty) -> $ty {
                    unsafe { $ty(_mm256_fmadd_pd(self.0, _mm256_set1_pd(b), c.0)) }
                }
                #[inline(always)]
                fn split(self, b: f64, c: $ty) -> $ty {
                    self * b + c
                }
            }

            impl MulAdd<$ty, $ty> for $ty {
                type Output = $ty;
                #[inline(always)]
                fn fused(self, b: $ty, c: $ty) -> $ty {
                    unsafe { $ty(_mm256_fmadd_pd(self.0, b.0, c.0)) }
                }
                #[inline(always)]
                fn split(self, b: $ty, c: $ty) -> $ty {
                    self * b + c
                }
            }

            impl super::Tangent for $ty {
                #[inline(always)]
                unsafe fn units() -> [Self; 4] {
                    let e = super::Lanes::<4>::units::<4>();
                    e.map(|u| unsafe { $ty(_mm256_loadu_pd(u.to_array().as_ptr())) })
                }

                #[inline(always)]
                unsafe fn splat(x: f64) -> Self {
                    unsafe { $ty(_mm256_set1_pd(x)) }
                }

                #[inline(always)]
                unsafe fn from_array(a: [f64; 4]) -> Self {
                    unsafe { $ty(_mm256_loadu_pd(a.as_ptr())) }
                }

                #[inline(always)]
                fn to_array(self) -> [f64; 4] {
                    let mut out = [0.0; 4];
                    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
                    out
                }
            }
        };
    }

    avx4!(
        /// Four f64 lanes in one AVX register. A value exists only once [`Tangent::units`] (unsafe:
        /// the caller has checked the CPU) has made the seeds, so every operation on one runs on a
        /// CPU with AVX2 and FMA. It is the AVX2 variants' [`Arith`]: it fuses a·b + c.
        ///
        /// [`Tangent::units`]: super::Tangent::units
        Avx4
    );

    avx4!(
        /// [`Avx4`] for the AVX-512 variants of the functions with tangents: the same
        /// operations, which the compiler gives 32 vector registers instead of 16, with the
        /// sin/cos kernel called out of line on 256-bit vectors, as [`Wide`]'s (the kernel
        /// inlined there runs in a 512-bit register, the mode that slowed τ on a Xeon).
        Avx4Wide
    );

    impl Arith for Avx4 {
        #[inline(always)]
        fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
            Fused::mul_add(a, b, c)
        }
    }

    impl Arith for Avx4Wide {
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
}

/// `l[at..][..4·chunks] = d · r[at..][..4·chunks]`: a row of L from its row of the generated
/// sparse LDLᵀ and the inverse of its diagonal `d` (see [`ltdl_update`]).
///
/// # Safety
/// The CPU must run `T`'s instructions, as for [`Tangent::units`].
#[inline(always)]
pub unsafe fn ltdl_scale<T: Tangent, const N: usize>(
    r: &[f64; N],
    l: &mut [f64; N],
    at: usize,
    chunks: usize,
    d: f64,
) {
    for c in 0..chunks {
        let s = at + 4 * c;
        let mut x = [0.0; 4];
        x.copy_from_slice(&r[s..s + 4]);
        // SAFETY: the caller's CPU runs `T`'s instructions.
        let x = unsafe { T::from_array(x) };
        l[s..s + 4].copy_from_slice(&(x * d).to_array());
    }
}

/// One step of the generated sparse LDLᵀ (Featherstone's LTDL) on rows packed four entries a
/// chunk: `r[dst..][..4·chunks] −= a · r[src..][..4·chunks]`, a chunk one operation of `T`.
/// The generated code calls it with constant offsets, so that it unrolls into straight-line
/// vector code (see the generator's `packed_ltdl`).
///
/// # Safety
/// The CPU must run `T`'s instructions, as for [`Tangent::units`].
#[inline(always)]
pub unsafe fn ltdl_update<T: Tangent, const N: usize>(
    r: &mut [f64; N],
    dst: usize,
    src: usize,
    chunks: usize,
    a: f64,
) {
    // SAFETY: the caller's CPU runs `T`'s instructions.
    let na = unsafe { T::splat(-a) };
    for c in 0..chunks {
        let (d, s) = (dst + 4 * c, src + 4 * c);
        let mut x = [0.0; 4];
        let mut y = [0.0; 4];
        x.copy_from_slice(&r[s..s + 4]);
        y.copy_from_slice(&r[d..d + 4]);
        // SAFETY: as above.
        let (x, y) = unsafe { (T::from_array(x), T::from_array(y)) };
        r[d..d + 4].copy_from_slice(&T::mul_add(na, x, y).to_array());
    }
}
