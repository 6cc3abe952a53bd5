//! The register lane types of the batched forms, [`Zmm8`](crate::Zmm8) (AVX-512) and
//! [`Ymm4`](crate::Ymm4) (AVX2), from one definition: [`register_lanes!`] writes the type over a
//! module of primitives (`prim`: loads, stores, arithmetic, the integer operations of the sin/cos
//! kernel and its range test), which is all that differs between the two.
//!
//! Every operation is the one the scalar AVX2 variant runs, lane by lane: fused multiply-adds
//! where it fuses, and the sin/cos kernel of [`trig`](crate::trig) step for step, so each lane
//! is the scalar result's bits.

/// The lane type `$ty` (and its output-leaf trait `$value`, method `$conv`) over the
/// primitives of module `$prim`, for a CPU with `$features` (checked by `$has`; `$cpu` names
/// them in the docs).
macro_rules! register_lanes {
    (
        $(#[$doc:meta])*
        $ty:ident, $value:ident, $conv:ident, $prim:ident,
        cpu: $cpu:literal, features: $features:literal, has: $has:path
    ) => {
        use core::ops::{Add, Div, Mul, Neg, Sub};

        use crate::fused::MulAdd;
        use crate::trig::{self, FRAC_2_PI, PIO2_1, PIO2_2, PIO2_3, REDUCTION_LIMIT, ROUND_MAGIC};
        use crate::trig::{C1, C2, C3, C4, C5, C6, S1, S2, S3, S4, S5, S6};
        use $prim::LANES;

        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        #[repr(transparent)]
        pub struct $ty($prim::V);

        // SAFETY (every `unsafe` block below): a value of the type exists only on a CPU with
        // its instructions (see the type's doc), and the operations take or return one.
        impl $ty {
            /// Every row of a structure-of-arrays argument as a register.
            ///
            /// # Safety
            #[doc = concat!("The CPU has ", $cpu, ".")]
            #[inline(always)]
            pub unsafe fn rows<const N: usize>(v: &[[f64; LANES]; N]) -> [Self; N] {
                // No closures here: a closure is compiled without the caller's target
                // features, so the intrinsics in it stay calls (measured: g x8 ten times
                // slower on AVX-512).
                let mut out = [unsafe { $ty($prim::set1(0.0)) }; N];
                for i in 0..N {
                    out[i] = unsafe { $ty($prim::load(v[i].as_ptr())) };
                }
                out
            }

            /// `x` in every lane.
            ///
            /// # Safety
            #[doc = concat!("The CPU has ", $cpu, ".")]
            #[inline(always)]
            pub unsafe fn splat(x: f64) -> Self {
                unsafe { $ty($prim::set1(x)) }
            }

            #[inline(always)]
            fn with(self, x: f64) -> Self {
                unsafe { $ty::splat(x) }
            }

            /// The lanes as an array.
            #[inline(always)]
            pub fn to_array(self) -> [f64; LANES] {
                let mut out = [0.0; LANES];
                unsafe { $prim::store(out.as_mut_ptr(), self.0) };
                out
            }

            #[inline(always)]
            fn fma(self, b: Self, c: Self) -> Self {
                unsafe { $ty($prim::fmadd(self.0, b.0, c.0)) }
            }

            #[inline(always)]
            fn bits(self) -> $prim::I {
                unsafe { $prim::to_bits(self.0) }
            }

            #[inline(always)]
            fn from_bits(b: $prim::I) -> Self {
                unsafe { $ty($prim::from_bits(b)) }
            }

            /// sin and cos of every lane: [`trig`]'s kernel with fused multiply-adds, as the
            /// AVX2 variants run it per angle.
            #[inline(always)]
            fn kernel(x: Self) -> (Self, Self) {
                use $prim::{add_i, and_i, andnot_i, or_i, set1_i, shift62, sub_i, xor_i};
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
                    let (one, two) = (set1_i(1), set1_i(2));
                    let swap = sub_i(set1_i(0), and_i(quadrant, one));
                    let (sb, cb) = (sin_r.bits(), cos_r.bits());
                    let sin_bits = or_i(andnot_i(swap, sb), and_i(cb, swap));
                    let cos_bits = or_i(andnot_i(swap, cb), and_i(sb, swap));
                    let sin_sign = shift62(and_i(quadrant, two));
                    let cos_sign = shift62(and_i(add_i(quadrant, one), two));
                    (
                        $ty::from_bits(xor_i(sin_bits, sin_sign)),
                        $ty::from_bits(xor_i(cos_bits, cos_sign)),
                    )
                }
            }

            /// sin and cos of all joints' lanes in one pass; a lane (state) with an angle out of
            /// the kernel's range is libm's throughout, as the scalar functions compute it.
            #[inline(always)]
            pub fn sin_cos_joints<const N: usize>(q: &[Self; N]) -> ([Self; N], [Self; N]) {
                $ty::sin_cos_joints_of::<N, N>(q, &core::array::from_fn(|j| j))
            }

            /// The same of the joints `joints` alone, the others' entries left as q's (see
            /// [`Lanes::sin_cos_joints_of`](crate::Lanes::sin_cos_joints_of)); the range test
            /// covers every joint.
            #[inline(always)]
            pub fn sin_cos_joints_of<const N: usize, const M: usize>(
                q: &[Self; N],
                joints: &[usize; M],
            ) -> ([Self; N], [Self; N]) {
                let mut s = *q;
                let mut c = *q;
                let all = (1u32 << LANES) - 1;
                let mut inside = all;
                for &j in joints {
                    (s[j], c[j]) = $ty::kernel(q[j]);
                }
                for qj in q {
                    inside &= unsafe { $prim::within(qj.0, REDUCTION_LIMIT) };
                }
                if inside != all {
                    $ty::libm_lanes(q, joints, &mut s, &mut c, inside);
                }
                (s, c)
            }

            /// The lanes whose bit in `inside` is clear, by libm (beyond the kernel's range).
            #[cold]
            #[inline(never)]
            fn libm_lanes<const N: usize, const M: usize>(
                q: &[Self; N],
                joints: &[usize; M],
                s: &mut [Self; N],
                c: &mut [Self; N],
                inside: u32,
            ) {
                for &j in joints {
                    let (qa, mut sa, mut ca) = (q[j].to_array(), s[j].to_array(), c[j].to_array());
                    for l in 0..LANES {
                        if inside >> l & 1 == 0 {
                            (sa[l], ca[l]) = trig::libm_sin_cos(qa[l]);
                        }
                    }
                    unsafe {
                        s[j] = $ty($prim::load(sa.as_ptr()));
                        c[j] = $ty($prim::load(ca.as_ptr()));
                    }
                }
            }

            /// `v` as a register, splatted if an f64.
            ///
            /// # Safety
            #[doc = concat!("The CPU has ", $cpu, ".")]
            #[inline(always)]
            pub unsafe fn lane<V: $value>(v: V) -> $ty {
                unsafe { v.$conv() }
            }
        }

        /// c0 + c1 z + ... + c5 z⁵ by Estrin's scheme, as [`trig`]'s kernel evaluates it.
        #[inline(always)]
        fn estrin(z: $ty, z2: $ty, c: [f64; 6]) -> $ty {
            let (a, b, d) = (
                z.fma(z.with(c[1]), z.with(c[0])),
                z.fma(z.with(c[3]), z.with(c[2])),
                z.fma(z.with(c[5]), z.with(c[4])),
            );
            z2.fma(z2.fma(d, b), a)
        }

        macro_rules! binary {
            ($tr:ident, $f:ident) => {
                impl $tr for $ty {
                    type Output = $ty;
                    #[inline(always)]
                    fn $f(self, o: $ty) -> $ty {
                        unsafe { $ty($prim::$f(self.0, o.0)) }
                    }
                }
                impl $tr<f64> for $ty {
                    type Output = $ty;
                    #[inline(always)]
                    fn $f(self, o: f64) -> $ty {
                        self.$f(self.with(o))
                    }
                }
                impl $tr<$ty> for f64 {
                    type Output = $ty;
                    #[inline(always)]
                    fn $f(self, o: $ty) -> $ty {
                        o.with(self).$f(o)
                    }
                }
            };
        }

        binary!(Add, add);
        binary!(Sub, sub);
        binary!(Mul, mul);
        binary!(Div, div);

        impl Neg for $ty {
            type Output = $ty;
            /// The sign bit flipped, as f64's negation.
            #[inline(always)]
            fn neg(self) -> $ty {
                unsafe { $ty::from_bits($prim::xor_i(self.bits(), $prim::set1_i(i64::MIN))) }
            }
        }

        /// a·b + c with at least one register operand; the f64 ones are splatted.
        trait Operand: Copy {
            fn on(self, like: $ty) -> $ty;
        }

        impl Operand for $ty {
            #[inline(always)]
            fn on(self, _: $ty) -> $ty {
                self
            }
        }

        impl Operand for f64 {
            #[inline(always)]
            fn on(self, like: $ty) -> $ty {
                like.with(self)
            }
        }

        macro_rules! mul_add {
            ($a:ty, $b:ty, $c:ty, $like:ident) => {
                impl MulAdd<$b, $c> for $a {
                    type Output = $ty;
                    #[inline(always)]
                    fn fused(self, b: $b, c: $c) -> $ty {
                        let like = mul_add!(@pick self, b, c, $like);
                        self.on(like).fma(b.on(like), c.on(like))
                    }
                    #[inline(always)]
                    fn split(self, b: $b, c: $c) -> $ty {
                        self * b + c
                    }
                }
            };
            (@pick $x:ident, $y:ident, $z:ident, a) => { $x };
            (@pick $x:ident, $y:ident, $z:ident, b) => { $y };
            (@pick $x:ident, $y:ident, $z:ident, c) => { $z };
        }

        mul_add!($ty, $ty, $ty, a);
        mul_add!($ty, $ty, f64, a);
        mul_add!($ty, f64, $ty, a);
        mul_add!($ty, f64, f64, a);
        mul_add!(f64, $ty, $ty, b);
        mul_add!(f64, $ty, f64, b);
        mul_add!(f64, f64, $ty, c);

        impl crate::trig::KernelTrig for $ty {
            /// The fused kernel whatever `A` is: the type exists only in variants that fuse.
            #[inline(always)]
            fn kernel_sin_cos<A: crate::Arith>(self) -> (Self, Self) {
                let ([s], [c]) = $ty::sin_cos_joints(&[self]);
                (s, c)
            }
        }

        /// What a batched body's output leaf is: a register, or an f64 (a θ-only or constant
        /// entry).
        pub trait $value: Copy {
            /// # Safety
            #[doc = concat!("The CPU has ", $cpu, ".")]
            unsafe fn $conv(self) -> $ty;
        }

        impl $value for $ty {
            #[inline(always)]
            unsafe fn $conv(self) -> $ty {
                self
            }
        }

        impl $value for f64 {
            #[inline(always)]
            unsafe fn $conv(self) -> $ty {
                unsafe { $ty::splat(self) }
            }
        }

        #[cfg(test)]
        mod tests {
            use super::*;

            #[allow(clippy::type_complexity)]
            #[target_feature(enable = $features)]
            fn both(
                q: &[[f64; LANES]; 3],
            ) -> ([[f64; LANES]; 3], [[f64; LANES]; 3], [[f64; 3]; LANES], [[f64; 3]; LANES]) {
                let (s, c) = $ty::sin_cos_joints(&unsafe { $ty::rows(q) });
                let per_lane = |l: usize| {
                    crate::trig::sin_cos_joints_by::<crate::Fused, 3>(&[q[0][l], q[1][l], q[2][l]], 0)
                };
                let lanes: [([f64; 3], [f64; 3]); LANES] = core::array::from_fn(per_lane);
                (
                    s.map($ty::to_array),
                    c.map($ty::to_array),
                    lanes.map(|l| l.0),
                    lanes.map(|l| l.1),
                )
            }

            /// Each lane is the scalar fused kernel's bits, in range and (a lane with 1e6) out
            /// of it.
            #[test]
            fn lanes_equal_the_scalar_kernel() {
                if !$has() {
                    return;
                }
                let mut x = 0.37f64;
                let q: [[f64; LANES]; 3] = core::array::from_fn(|_| {
                    core::array::from_fn(|_| {
                        x = (x * 7.31 + 0.123) % 20.0 - 10.0;
                        x
                    })
                });
                let mut far = q;
                far[1][LANES * 5 / 8] = 1e6;
                for q in [q, far] {
                    let (s, c, ss, cs) = unsafe { both(&q) };
                    for j in 0..3 {
                        for l in 0..LANES {
                            assert_eq!(s[j][l].to_bits(), ss[l][j].to_bits(), "sin q[{j}][{l}]");
                            assert_eq!(c[j][l].to_bits(), cs[l][j].to_bits(), "cos q[{j}][{l}]");
                        }
                    }
                }
            }
        }
    };
}

pub(crate) use register_lanes;
