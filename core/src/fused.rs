//! a·b + c in the generated bodies: fused into one rounding (an FMA instruction) in the AVX2
//! variants, whose CPUs all have FMA, and a product then a sum in the portable ones.
//!
//! The choice is a type, [`Arith`], so that one generic body serves both variants and the
//! batched forms fuse exactly the operations the scalar ones do (equal bits lane by lane).
//! Measured on the UR5 and the Panda: τ 1.14×, g 1.10-1.2×, C and ∂τ 1.13-1.18× faster.

use crate::trig::KernelTrig;
use crate::x8::Lanes;

/// How a body computes a·b + c: [`Fused`] or [`Split`]. The tangent types are one too (their
/// variant's choice), so a body generic over `T: Tangent` calls `T::mul_add`.
pub trait Arith: Copy {
    /// a·b + c.
    fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output;

    /// sin and cos of all joint angles in one pass, by the kernel of
    /// [`sin_cos_joints`](crate::sin_cos_joints) with these multiply-adds.
    #[inline(always)]
    fn sin_cos_joints<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
        crate::trig::sin_cos_joints_by::<Self, N>(x, 0)
    }

    /// The same from element `first` on, those before it left 0 (a floating robot's bodies
    /// take no sine of the base's position and quaternion).
    #[inline(always)]
    fn sin_cos_joints_from<const N: usize>(x: &[f64; N], first: usize) -> ([f64; N], [f64; N]) {
        crate::trig::sin_cos_joints_by::<Self, N>(x, first)
    }

    /// The same for the lanes of the batched forms, of the joints `joints` alone (see
    /// [`Lanes::sin_cos_joints_of`]): each lane is the scalar value's bits.
    #[inline(always)]
    fn sin_cos_lanes<const L: usize, const N: usize, const M: usize>(
        q: &[Lanes<L>; N],
        joints: &[usize; M],
    ) -> ([Lanes<L>; N], [Lanes<L>; N]) {
        Lanes::sin_cos_joints_by::<Self, N, M>(q, joints)
    }

    /// sin x of an angle that is not a joint coordinate, by the same kernel.
    #[inline(always)]
    fn kernel_sin<K: KernelTrig>(x: K) -> K {
        x.kernel_sin_cos::<Self>().0
    }

    /// cos x by the same kernel.
    #[inline(always)]
    fn kernel_cos<K: KernelTrig>(x: K) -> K {
        x.kernel_sin_cos::<Self>().1
    }
}

/// One rounding, by FMA instructions. It exists only in code compiled with FMA (the AVX2
/// variants, for a CPU whose FMA [`has_avx2`](crate::has_avx2) checked).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Fused;

/// A product then a sum, as f64 arithmetic (the portable variants).
#[derive(Clone, Copy, Debug)]
pub struct Split;

#[cfg(target_arch = "x86_64")]
impl Arith for Fused {
    #[inline(always)]
    fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
        a.fused(b, c)
    }
}

/// The arithmetic of the AVX-512 variants of the scalar functions: [`Fused`]'s, with the sin/cos
/// kernel called out of line on 256-bit vectors. Inlined into an AVX-512 body, the compiler
/// runs the kernel's eight-lane block in one 512-bit register, and the core's 512-bit mode then
/// slowed the whole function (the UR5's τ: 69 → 112 ns).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Wide;

#[cfg(target_arch = "x86_64")]
impl Arith for Wide {
    #[inline(always)]
    fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
        a.fused(b, c)
    }

    #[inline(always)]
    fn sin_cos_joints<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
        #[inline(never)]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn kernel<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
            crate::trig::sin_cos_joints_by::<Fused, N>(x, 0)
        }
        // SAFETY: `Wide` is the arithmetic of variants that run only where the CPU has AVX-512,
        // and with it AVX2 and FMA.
        unsafe { kernel(x) }
    }

    #[inline(always)]
    fn sin_cos_joints_from<const N: usize>(x: &[f64; N], first: usize) -> ([f64; N], [f64; N]) {
        #[inline(never)]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn kernel<const N: usize>(x: &[f64; N], first: usize) -> ([f64; N], [f64; N]) {
            crate::trig::sin_cos_joints_by::<Fused, N>(x, first)
        }
        // SAFETY: as for `sin_cos_joints`.
        unsafe { kernel(x, first) }
    }
}

impl Arith for Split {
    #[inline(always)]
    fn mul_add<A: MulAdd<B, C>, B, C>(a: A, b: B, c: C) -> A::Output {
        a.split(b, c)
    }
}

/// `self · b + c` for the operand types of a generated body: f64, [`Lanes`] and tangents.
pub trait MulAdd<B, C> {
    /// The sum's type.
    type Output;
    /// With one rounding. Call it only where the CPU has FMA.
    fn fused(self, b: B, c: C) -> Self::Output;
    /// A product and a sum, each rounded: what a CPU without FMA computes.
    fn split(self, b: B, c: C) -> Self::Output;
}

/// a·b + c rounded once: LLVM's `fma` intrinsic (std's `f64::mul_add`), which the FMA target
/// feature of the bodies that call it lowers to one instruction. Spelt as `_mm_fmadd_sd` on
/// `_mm_set_sd` registers, as it once was, it made LLVM's time grow far faster than a body's
/// size: TALOS's C (32 joints) took over 300 s of LLVM passes in its AVX2 variant, 0.5 s now.
#[inline(always)]
pub(crate) fn fma(a: f64, b: f64, c: f64) -> f64 {
    extern crate std;
    a.mul_add(b, c)
}

impl MulAdd<f64, f64> for f64 {
    type Output = f64;
    #[inline(always)]
    fn fused(self, b: f64, c: f64) -> f64 {
        fma(self, b, c)
    }
    #[inline(always)]
    fn split(self, b: f64, c: f64) -> f64 {
        self * b + c
    }
}

/// Lanes mixed with f64 (a θ or constant operand): the f64 is splatted, which leaves every
/// lane's result the scalar one.
macro_rules! lanes_mul_add {
    ($a:ty, $b:ty, $c:ty) => {
        impl<const L: usize> MulAdd<$b, $c> for $a {
            type Output = Lanes<L>;
            #[inline(always)]
            fn fused(self, b: $b, c: $c) -> Lanes<L> {
                Lanes::fma(Lanes::from(self), Lanes::from(b), Lanes::from(c))
            }
            #[inline(always)]
            fn split(self, b: $b, c: $c) -> Lanes<L> {
                self * b + c
            }
        }
    };
}

lanes_mul_add!(Lanes<L>, Lanes<L>, Lanes<L>);
lanes_mul_add!(Lanes<L>, Lanes<L>, f64);
lanes_mul_add!(Lanes<L>, f64, Lanes<L>);
lanes_mul_add!(Lanes<L>, f64, f64);
lanes_mul_add!(f64, Lanes<L>, Lanes<L>);
lanes_mul_add!(f64, Lanes<L>, f64);
lanes_mul_add!(f64, f64, Lanes<L>);
