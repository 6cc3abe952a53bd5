//! Four f64 lanes in one AVX2 register, the lane type of the batched forms' AVX2 variant (two
//! passes of four states): [`Zmm8`](crate::Zmm8)'s operations on half its width. On plain lane
//! arrays LLVM's SLP vectoriser packed and unpacked values around the arithmetic of large
//! bodies, so that they ran at 1.4-2.4x their scalar form per state.
//!
//! Every operation is the one the scalar AVX2 variant runs, lane by lane: fused multiply-adds
//! where it fuses, and the sin/cos kernel of [`trig`](crate::trig) step for step, so each lane
//! is the scalar result's bits.

use core::arch::x86_64::*;
use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::fused::MulAdd;
use crate::trig::{self, FRAC_2_PI, PIO2_1, PIO2_2, PIO2_3, REDUCTION_LIMIT, ROUND_MAGIC};
use crate::trig::{C1, C2, C3, C4, C5, C6, S1, S2, S3, S4, S5, S6};

/// Four f64 lanes in one AVX2 register. A value exists only once [`Ymm4::rows`] or
/// [`Ymm4::splat`] (unsafe: the caller has checked [`has_avx2`](crate::has_avx2)) has made
/// one, so every operation on one runs on a CPU with AVX2 and FMA.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Ymm4(__m256d);

// SAFETY (every `unsafe` block in this module): a Ymm4 exists only on a CPU with AVX2 and FMA
// (see the type's doc), and the operations below take or return one.
impl Ymm4 {
    /// Every row of a structure-of-arrays argument as a register.
    ///
    /// # Safety
    /// The CPU has AVX2 and FMA.
    #[inline(always)]
    pub unsafe fn rows<const N: usize>(v: &[[f64; 4]; N]) -> [Self; N] {
        // No closures in this module: a closure is compiled without the caller's AVX2, so the
        // intrinsics in it would stay calls.
        let mut out = [unsafe { Ymm4(_mm256_setzero_pd()) }; N];
        for i in 0..N {
            out[i] = unsafe { Ymm4(_mm256_loadu_pd(v[i].as_ptr())) };
        }
        out
    }

    /// `x` in every lane.
    ///
    /// # Safety
    /// The CPU has AVX2 and FMA.
    #[inline(always)]
    pub unsafe fn splat(x: f64) -> Self {
        unsafe { Ymm4(_mm256_set1_pd(x)) }
    }

    #[inline(always)]
    fn with(self, x: f64) -> Self {
        unsafe { Ymm4::splat(x) }
    }

    #[inline(always)]
    /// The eight lanes as an array.
    pub fn to_array(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }

    #[inline(always)]
    fn fma(self, b: Self, c: Self) -> Self {
        unsafe { Ymm4(_mm256_fmadd_pd(self.0, b.0, c.0)) }
    }

    #[inline(always)]
    fn bits(self) -> __m256i {
        unsafe { _mm256_castpd_si256(self.0) }
    }

    #[inline(always)]
    fn from_bits(b: __m256i) -> Self {
        unsafe { Ymm4(_mm256_castsi256_pd(b)) }
    }

    /// sin and cos of every lane: [`trig`]'s kernel with fused multiply-adds, as the AVX2
    /// variants run it per angle.
    #[inline(always)]
    fn kernel(x: Self) -> (Self, Self) {
        let y = x.fma(x.with(FRAC_2_PI), x.with(ROUND_MAGIC));
        let quadrant = y.bits();
        let k = y - ROUND_MAGIC;
        let r = (-k).fma(
            x.with(PIO2_3),
            (-k).fma(x.with(PIO2_2), (-k).fma(x.with(PIO2_1), x)),
        );
        let z = r * r;
        let z2 = z * z;
        let sin_r = (r * z).fma(estrin(z, z2, [S1, S2, S3, S4, S5, S6]), r);
        let hz = z * 0.5;
        let w = 1.0 - hz;
        let cos_r = w + z2.fma(estrin(z, z2, [C1, C2, C3, C4, C5, C6]), (1.0 - w) - hz);
        unsafe {
            let one = _mm256_set1_epi64x(1);
            let two = _mm256_set1_epi64x(2);
            let swap = _mm256_sub_epi64(_mm256_setzero_si256(), _mm256_and_si256(quadrant, one));
            let (sb, cb) = (sin_r.bits(), cos_r.bits());
            let sin_bits =
                _mm256_or_si256(_mm256_andnot_si256(swap, sb), _mm256_and_si256(cb, swap));
            let cos_bits =
                _mm256_or_si256(_mm256_andnot_si256(swap, cb), _mm256_and_si256(sb, swap));
            let sin_sign = _mm256_slli_epi64::<62>(_mm256_and_si256(quadrant, two));
            let cos_sign =
                _mm256_slli_epi64::<62>(_mm256_and_si256(_mm256_add_epi64(quadrant, one), two));
            (
                Ymm4::from_bits(_mm256_xor_si256(sin_bits, sin_sign)),
                Ymm4::from_bits(_mm256_xor_si256(cos_bits, cos_sign)),
            )
        }
    }

    /// sin and cos of all joints' lanes in one pass; a lane (state) with an angle out of the
    /// kernel's range is libm's throughout, as the scalar functions compute it.
    #[inline(always)]
    pub fn sin_cos_joints<const N: usize>(q: &[Self; N]) -> ([Self; N], [Self; N]) {
        let mut s = *q;
        let mut c = *q;
        let mut inside: i32 = 0xf;
        for j in 0..N {
            (s[j], c[j]) = Ymm4::kernel(q[j]);
            unsafe {
                let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), q[j].0);
                let limit = _mm256_set1_pd(REDUCTION_LIMIT);
                inside &= _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(abs, limit));
            }
        }
        if inside != 0xf {
            Ymm4::libm_lanes(q, &mut s, &mut c, inside);
        }
        (s, c)
    }

    /// The lanes whose bit in `inside` is clear, by libm (beyond the kernel's range).
    #[cold]
    #[inline(never)]
    fn libm_lanes<const N: usize>(
        q: &[Self; N],
        s: &mut [Self; N],
        c: &mut [Self; N],
        inside: i32,
    ) {
        for j in 0..N {
            let (qa, mut sa, mut ca) = (q[j].to_array(), s[j].to_array(), c[j].to_array());
            for l in 0..4 {
                if inside >> l & 1 == 0 {
                    (sa[l], ca[l]) = trig::libm_sin_cos(qa[l]);
                }
            }
            unsafe {
                s[j] = Ymm4(_mm256_loadu_pd(sa.as_ptr()));
                c[j] = Ymm4(_mm256_loadu_pd(ca.as_ptr()));
            }
        }
    }
}

/// c0 + c1 z + ... + c5 z⁵ by Estrin's scheme, as [`trig`]'s kernel evaluates it.
#[inline(always)]
fn estrin(z: Ymm4, z2: Ymm4, c: [f64; 6]) -> Ymm4 {
    let (a, b, d) = (
        z.fma(z.with(c[1]), z.with(c[0])),
        z.fma(z.with(c[3]), z.with(c[2])),
        z.fma(z.with(c[5]), z.with(c[4])),
    );
    z2.fma(z2.fma(d, b), a)
}

macro_rules! binary {
    ($tr:ident, $f:ident, $op:ident) => {
        impl $tr for Ymm4 {
            type Output = Ymm4;
            #[inline(always)]
            fn $f(self, o: Ymm4) -> Ymm4 {
                unsafe { Ymm4($op(self.0, o.0)) }
            }
        }
        impl $tr<f64> for Ymm4 {
            type Output = Ymm4;
            #[inline(always)]
            fn $f(self, o: f64) -> Ymm4 {
                self.$f(self.with(o))
            }
        }
        impl $tr<Ymm4> for f64 {
            type Output = Ymm4;
            #[inline(always)]
            fn $f(self, o: Ymm4) -> Ymm4 {
                o.with(self).$f(o)
            }
        }
    };
}

binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for Ymm4 {
    type Output = Ymm4;
    /// The sign bit flipped, as f64's negation.
    #[inline(always)]
    fn neg(self) -> Ymm4 {
        unsafe {
            Ymm4(_mm256_castsi256_pd(_mm256_xor_si256(
                self.bits(),
                _mm256_set1_epi64x(i64::MIN),
            )))
        }
    }
}

/// a·b + c with at least one register operand; the f64 ones are splatted.
trait Operand: Copy {
    fn on(self, like: Ymm4) -> Ymm4;
}

impl Operand for Ymm4 {
    #[inline(always)]
    fn on(self, _: Ymm4) -> Ymm4 {
        self
    }
}

impl Operand for f64 {
    #[inline(always)]
    fn on(self, like: Ymm4) -> Ymm4 {
        like.with(self)
    }
}

macro_rules! mul_add {
    ($a:ty, $b:ty, $c:ty, $like:ident) => {
        impl MulAdd<$b, $c> for $a {
            type Output = Ymm4;
            #[inline(always)]
            fn fused(self, b: $b, c: $c) -> Ymm4 {
                let like = mul_add!(@pick self, b, c, $like);
                self.on(like).fma(b.on(like), c.on(like))
            }
            #[inline(always)]
            fn split(self, b: $b, c: $c) -> Ymm4 {
                self * b + c
            }
        }
    };
    (@pick $a:ident, $b:ident, $c:ident, a) => { $a };
    (@pick $a:ident, $b:ident, $c:ident, b) => { $b };
    (@pick $a:ident, $b:ident, $c:ident, c) => { $c };
}

mul_add!(Ymm4, Ymm4, Ymm4, a);
mul_add!(Ymm4, Ymm4, f64, a);
mul_add!(Ymm4, f64, Ymm4, a);
mul_add!(Ymm4, f64, f64, a);
mul_add!(f64, Ymm4, Ymm4, b);
mul_add!(f64, Ymm4, f64, b);
mul_add!(f64, f64, Ymm4, c);

impl crate::trig::KernelTrig for Ymm4 {
    /// The fused kernel whatever `A` is: a Ymm4 exists only in the AVX2 variants, which fuse.
    #[inline(always)]
    fn kernel_sin_cos<A: crate::Arith>(self) -> (Self, Self) {
        let ([s], [c]) = Ymm4::sin_cos_joints(&[self]);
        (s, c)
    }
}

/// What a batched body's output leaf is: a register, or an f64 (a θ-only or constant entry).
pub trait YmmValue: Copy {
    /// # Safety
    /// The CPU has AVX2 and FMA.
    unsafe fn ymm(self) -> Ymm4;
}

impl YmmValue for Ymm4 {
    #[inline(always)]
    unsafe fn ymm(self) -> Ymm4 {
        self
    }
}

impl YmmValue for f64 {
    #[inline(always)]
    unsafe fn ymm(self) -> Ymm4 {
        unsafe { Ymm4::splat(self) }
    }
}

impl Ymm4 {
    /// `v` as a register, splatted if an f64.
    ///
    /// # Safety
    /// The CPU has AVX2 and FMA.
    #[inline(always)]
    pub unsafe fn lane<V: YmmValue>(v: V) -> Ymm4 {
        unsafe { v.ymm() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[target_feature(enable = "avx2,fma")]
    fn both(q: &[[f64; 4]; 3]) -> ([[f64; 4]; 3], [[f64; 4]; 3], [[f64; 3]; 4], [[f64; 3]; 4]) {
        let (s, c) = Ymm4::sin_cos_joints(&unsafe { Ymm4::rows(q) });
        let per_lane = |l: usize| {
            crate::trig::sin_cos_joints_by::<crate::Fused, 3>(&[q[0][l], q[1][l], q[2][l]], 0)
        };
        let lanes: [([f64; 3], [f64; 3]); 4] = core::array::from_fn(per_lane);
        (
            s.map(Ymm4::to_array),
            c.map(Ymm4::to_array),
            lanes.map(|l| l.0),
            lanes.map(|l| l.1),
        )
    }

    /// Each lane is the scalar fused kernel's bits, in range and (a lane with 1e6) out of it.
    #[test]
    fn lanes_equal_the_scalar_kernel() {
        if !crate::has_avx2() {
            return;
        }
        let mut x = 0.37f64;
        let q: [[f64; 4]; 3] = core::array::from_fn(|_| {
            core::array::from_fn(|_| {
                x = (x * 7.31 + 0.123) % 20.0 - 10.0;
                x
            })
        });
        let mut far = q;
        far[1][2] = 1e6;
        for q in [q, far] {
            let (s, c, ss, cs) = unsafe { both(&q) };
            for j in 0..3 {
                for l in 0..4 {
                    assert_eq!(s[j][l].to_bits(), ss[l][j].to_bits(), "sin q[{j}][{l}]");
                    assert_eq!(c[j][l].to_bits(), cs[l][j].to_bits(), "cos q[{j}][{l}]");
                }
            }
        }
    }
}
