//! sin and cos of all joint angles in one pass: the generated functions call this once instead
//! of one libm `sin_cos` per joint, which measured 60 ns of the Panda's 148 ns τ.
//!
//! The kernel is straight-line lane code (no branch per element), so the compiler vectorises it
//! over the joints, and the eight-lane forms run the same arithmetic, which makes batched and
//! scalar results equal to the bit. Reduction by π/2 in three parts (Cody–Waite) and fdlibm's
//! minimax polynomials on [−π/4, π/4]; measured within 1 ulp of libm on |x| ≤ 10 and 2 ulp on
//! |x| ≤ 1e5 (see the tests). Outside that range, and for non-finite input, every lane falls
//! back to libm.

// The coefficients are fdlibm's, to the digits it prints them with.
#![allow(clippy::excessive_precision)]

use crate::fused::{Arith, Split};

/// Largest |x| the three-part reduction serves: k = round(2x/π) < 2^17, so k·PIO2_1 (33 bits) is
/// exact and the reduced angle's absolute error stays below 1e-20.
pub(crate) const REDUCTION_LIMIT: f64 = 1e5;

/// 1.5 · 2^52: adding it rounds to an integer (ties to even) and puts k mod 2^51 in the low
/// mantissa bits.
pub(crate) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;
pub(crate) const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
// π/2 = PIO2_1 + PIO2_2 + PIO2_3 + ~8.5e-32 (fdlibm's pio2_1, pio2_2, pio2_3). Each has 33
// significant bits, so that k · PIO2_i is exact for k < 2^20.
pub(crate) const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
pub(crate) const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
pub(crate) const PIO2_3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);

// fdlibm __kernel_sin and __kernel_cos.
pub(crate) const S1: f64 = -1.666_666_666_666_663_243_48e-1;
pub(crate) const S2: f64 = 8.333_333_333_322_489_461_24e-3;
pub(crate) const S3: f64 = -1.984_126_982_985_794_931_34e-4;
pub(crate) const S4: f64 = 2.755_731_370_707_006_767_89e-6;
pub(crate) const S5: f64 = -2.505_076_025_340_686_341_95e-8;
pub(crate) const S6: f64 = 1.589_690_995_211_550_102_21e-10;
pub(crate) const C1: f64 = 4.166_666_666_666_660_190_37e-2;
pub(crate) const C2: f64 = -1.388_888_888_887_410_957_49e-3;
pub(crate) const C3: f64 = 2.480_158_728_947_672_941_78e-5;
pub(crate) const C4: f64 = -2.755_731_435_139_066_330_35e-7;
pub(crate) const C5: f64 = 2.087_572_321_298_174_827_90e-9;
pub(crate) const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// (sin x, cos x) for one lane with |x| ≤ [`REDUCTION_LIMIT`]; branch-free: [`block`] of one
/// element, which the scalar functions' blocks of eight (and a block of one row) call lane by
/// lane for the compiler to vectorise.
#[inline(always)]
pub(crate) fn lane<A: Arith>(x: f64) -> (f64, f64) {
    let ([[s]], [[c]]) = block::<A, 1, 1>(&[[x]]);
    (s, c)
}

/// `$e` for every element of M rows of L lanes: one step of [`block`] over all of them.
macro_rules! each {
    (|$m:ident, $l:ident| $e:expr) => {{
        let mut out = [[0.0f64; L]; M];
        for $m in 0..M {
            for $l in 0..L {
                out[$m][$l] = $e;
            }
        }
        out
    }};
}

/// (sin x, cos x) of every element of M rows of L lanes with |x| ≤ [`REDUCTION_LIMIT`],
/// branch-free. `A` fuses the multiply-adds or not: the reduction's products are exact either
/// way, so only the polynomials round differently, and fused they lose 4 of 8 cycles of latency
/// a step. The polynomials go by Estrin's scheme (three levels, not Horner's six) for the same
/// reason: they stand at the head of every generated function's dependency chain.
///
/// Each step runs on every element before the next, so that the rows' chains, independent,
/// overlap: the batched forms' joints (rows of eight lanes) taken one after another waited on
/// each one's latency (the UR5's five on eight lanes 107 → 83 ns alone, its g x8 0.84 of the
/// time; Zen 3).
#[inline(always)]
pub(crate) fn block<A: Arith, const L: usize, const M: usize>(
    x: &[[f64; L]; M],
) -> ([[f64; L]; M], [[f64; L]; M]) {
    if M == 1 && L > 1 {
        // One row goes lane by lane, a loop the compiler vectorises into whole registers: as
        // steps over a row it split eight lanes across registers of four and two (the 2R
        // arm's M x8, one joint, ran 1.26x slower).
        let (mut s, mut c) = ([[0.0; L]; M], [[0.0; L]; M]);
        for l in 0..L {
            (s[0][l], c[0][l]) = lane::<A>(x[0][l]);
        }
        return (s, c);
    }
    let y = each!(|m, l| A::mul_add(x[m][l], FRAC_2_PI, ROUND_MAGIC));
    let k = each!(|m, l| y[m][l] - ROUND_MAGIC);
    let r = each!(|m, l| A::mul_add(-k[m][l], PIO2_1, x[m][l]));
    let r = each!(|m, l| A::mul_add(-k[m][l], PIO2_2, r[m][l]));
    let r = each!(|m, l| A::mul_add(-k[m][l], PIO2_3, r[m][l]));
    let z = each!(|m, l| r[m][l] * r[m][l]);
    let z2 = each!(|m, l| z[m][l] * z[m][l]);
    // The steps in the order a lane's expressions evaluate in, which keeps the scalar bodies'
    // code as it was when the kernel was written lane by lane.
    let rz = each!(|m, l| r[m][l] * z[m][l]);
    let ps = estrin::<A, L, M>(&z, &z2, [S1, S2, S3, S4, S5, S6]);
    let sin_r = each!(|m, l| A::mul_add(rz[m][l], ps[m][l], r[m][l]));
    let hz = each!(|m, l| 0.5 * z[m][l]);
    let w = each!(|m, l| 1.0 - hz[m][l]);
    let pc = estrin::<A, L, M>(&z, &z2, [C1, C2, C3, C4, C5, C6]);
    let tail = each!(|m, l| (1.0 - w[m][l]) - hz[m][l]);
    let cos_r = each!(|m, l| w[m][l] + A::mul_add(z2[m][l], pc[m][l], tail[m][l]));
    let (mut s, mut c) = ([[0.0; L]; M], [[0.0; L]; M]);
    for m in 0..M {
        for l in 0..L {
            (s[m][l], c[m][l]) = quadrant(y[m][l].to_bits(), sin_r[m][l], cos_r[m][l]);
        }
    }
    (s, c)
}

/// c₀ + c₁z + … + c₅z⁵ for every element, by Estrin's scheme.
#[inline(always)]
fn estrin<A: Arith, const L: usize, const M: usize>(
    z: &[[f64; L]; M],
    z2: &[[f64; L]; M],
    c: [f64; 6],
) -> [[f64; L]; M] {
    let a = each!(|m, l| A::mul_add(z[m][l], c[1], c[0]));
    let b = each!(|m, l| A::mul_add(z[m][l], c[3], c[2]));
    let d = each!(|m, l| A::mul_add(z[m][l], c[5], c[4]));
    let e = each!(|m, l| A::mul_add(z2[m][l], d[m][l], b[m][l]));
    each!(|m, l| A::mul_add(z2[m][l], e[m][l], a[m][l]))
}

/// sin and cos of x from those of its reduced angle, by the quadrant k mod 4 in the low bits of
/// `quadrant`: odd swaps sin and cos; sin is negated in quadrants 2 and 3, cos in 1 and 2. Bit
/// selects and sign flips, so that the lanes stay branch-free.
#[inline(always)]
fn quadrant(quadrant: u64, sin_r: f64, cos_r: f64) -> (f64, f64) {
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
    let sin_bits = (sb & !swap) | (cb & swap);
    let cos_bits = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(sin_bits ^ sin_sign),
        f64::from_bits(cos_bits ^ cos_sign),
    )
}

/// (sin x_j, cos x_j) for every element, as two arrays. The generated functions call
/// [`Arith::sin_cos_joints`], which fuses the polynomials' multiply-adds in their AVX2 variants;
/// this is the portable form.
#[inline(always)]
pub fn sin_cos_joints<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    sin_cos_joints_by::<Split, N>(x, 0)
}

/// [`sin_cos_joints`] of the elements from `first` on; those before it are left 0 (a floating
/// robot's q starts with the base's position and quaternion, of which nothing takes a sine:
/// leaving them out saves Solo 12's bodies one of the kernel's three blocks of eight).
#[inline(always)]
pub fn sin_cos_joints_from<const N: usize>(x: &[f64; N], first: usize) -> ([f64; N], [f64; N]) {
    sin_cos_joints_by::<Split, N>(x, first)
}

#[inline(always)]
pub(crate) fn sin_cos_joints_by<A: Arith, const N: usize>(
    x: &[f64; N],
    first: usize,
) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    // Blocks of eight lanes, the tail padded with zeros (which the compiler folds away):
    // measured, 7 joints took 49 ns lane by lane, where the vectoriser left the odd one out of
    // its pairs, and 28 ns padded; 55 ns by libm.
    for base in (first..N).step_by(8) {
        let block: [f64; 8] =
            core::array::from_fn(|l| if base + l < N { x[base + l] } else { 0.0 });
        let (mut bs, mut bc) = ([0.0; 8], [0.0; 8]);
        for l in 0..8 {
            (bs[l], bc[l]) = lane::<A>(block[l]);
        }
        let len = 8.min(N - base);
        s[base..base + len].copy_from_slice(&bs[..len]);
        c[base..base + len].copy_from_slice(&bc[..len]);
    }
    if !in_range(&x[first..]) {
        for j in first..N {
            (s[j], c[j]) = libm_sin_cos(x[j]);
        }
    }
    (s, c)
}

/// Values the generated code takes sines and cosines of: f64, and the eight lanes of
/// [`X8`](crate::X8), both through the same kernel.
pub trait KernelTrig: Copy {
    /// sin and cos, with `A`'s multiply-adds.
    fn kernel_sin_cos<A: Arith>(self) -> (Self, Self);
}

impl KernelTrig for f64 {
    #[inline(always)]
    fn kernel_sin_cos<A: Arith>(self) -> (f64, f64) {
        let ([s], [c]) = sin_cos_joints_by::<A, 1>(&[self], 0);
        (s, c)
    }
}

/// sin x by the kernel of [`sin_cos_joints`], for angles that are not a joint coordinate
/// (a mimic joint's multiple of one): the same bits as the joint angles' would be.
#[inline(always)]
pub fn kernel_sin<T: KernelTrig>(x: T) -> T {
    x.kernel_sin_cos::<Split>().0
}

/// cos x by the kernel of [`sin_cos_joints`].
#[inline(always)]
pub fn kernel_cos<T: KernelTrig>(x: T) -> T {
    x.kernel_sin_cos::<Split>().1
}

/// Whether every element is within the kernel's range (false for NaN and ±∞).
#[inline(always)]
pub(crate) fn in_range(x: &[f64]) -> bool {
    x.iter().all(|v| v.abs() <= REDUCTION_LIMIT)
}

/// The platform's sin and cos, for angles beyond the reduction's range (core has no libm; the
/// compiler's intrinsics lower to it).
#[inline(never)]
pub(crate) fn libm_sin_cos(x: f64) -> (f64, f64) {
    extern "C" {
        fn sin(x: f64) -> f64;
        fn cos(x: f64) -> f64;
    }
    // SAFETY: the C library's sin and cos are pure functions of a double.
    unsafe { (sin(x), cos(x)) }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    /// Distance in units of the last place of `want`, with an absolute floor: near a zero of
    /// sin or cos the reduced angle carries an absolute error of ~1e-26 (the part of π/2 beyond
    /// the three constants, times k), which is far below anything dynamics can see.
    fn ulps(got: f64, want: f64) -> f64 {
        let ulp = f64::from_bits(want.abs().to_bits() + 1) - want.abs();
        ((got - want).abs() - 1e-24).max(0.0) / ulp
    }

    /// The kernel as the AVX2 variants run it: fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fused(x: &[f64; 8]) -> ([f64; 8], [f64; 8]) {
        sin_cos_joints_by::<crate::Fused, 8>(x, 0)
    }

    /// The worst error over `xs`, of the portable kernel and (where the CPU has FMA) the fused.
    fn worst(xs: impl Iterator<Item = f64>) -> f64 {
        let xs: Vec<f64> = xs.collect();
        let portable = worst_of(&xs, sin_cos_joints);
        #[cfg(target_arch = "x86_64")]
        if crate::has_avx2() {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return portable.max(worst_of(&xs, |x| unsafe { fused(x) }));
        }
        portable
    }

    fn worst_of(xs: &[f64], kernel: impl Fn(&[f64; 8]) -> ([f64; 8], [f64; 8])) -> f64 {
        let mut worst = 0.0f64;
        for chunk in xs.chunks(8) {
            let mut lanes = [0.0; 8];
            lanes[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = kernel(&lanes);
            for (j, &x) in chunk.iter().enumerate() {
                worst = worst.max(ulps(s[j], x.sin())).max(ulps(c[j], x.cos()));
            }
        }
        worst
    }

    /// A small LCG, uniform in [lo, hi).
    fn uniform(n: usize, lo: f64, hi: f64, seed: u64) -> impl Iterator<Item = f64> {
        let mut s = seed;
        (0..n).map(move |_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
    }

    /// Against the platform's libm (itself within 1 ulp): within 2 ulp everywhere the kernel
    /// serves, including the doubles nearest to multiples of π/2, where cancellation is worst.
    #[test]
    fn within_two_ulp_of_libm() {
        assert!(worst(uniform(200_000, -0.8, 0.8, 1)) <= 1.0);
        assert!(worst(uniform(200_000, -10.0, 10.0, 2)) <= 1.0);
        assert!(worst(uniform(200_000, -1e5, 1e5, 3)) <= 2.0);
        let near = (-60_000i64..60_000).step_by(7).flat_map(|k| {
            let x = k as f64 * core::f64::consts::FRAC_PI_2;
            [
                x,
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            ]
        });
        assert!(worst(near) <= 2.0);
        assert!(worst([0.0, -0.0, 1e-300, -1e-300, 1e5, -1e5].into_iter()) <= 2.0);
    }

    /// Past the reduction's range, and for non-finite input, every lane is libm's.
    #[test]
    fn falls_back_beyond_the_range() {
        let x = [0.5, 1e6, -3e10];
        let (s, c) = sin_cos_joints(&x);
        for j in 0..3 {
            assert_eq!((s[j], c[j]), (x[j].sin(), x[j].cos()));
        }
        let (s, c) = sin_cos_joints(&[f64::NAN, 1.0]);
        assert!(s[0].is_nan() && c[0].is_nan() && s[1] == 1f64.sin());
        let (s, _) = sin_cos_joints(&[f64::INFINITY]);
        assert!(s[0].is_nan());
    }

    /// From `first` on, the same bits as the whole kernel's; before it, zeros, whatever those
    /// elements are (a base 1e6 m away does not send the joints to libm).
    #[test]
    fn from_first_leaves_the_others_out() {
        let mut x: [f64; 19] = core::array::from_fn(|i| 0.37 * i as f64 - 2.0);
        let (s, c) = sin_cos_joints(&x);
        x[0] = 1e6;
        let (s7, c7) = sin_cos_joints_from(&x, 7);
        assert!(s7[..7].iter().chain(&c7[..7]).all(|&v| v == 0.0));
        for j in 7..19 {
            assert_eq!(
                (s7[j].to_bits(), c7[j].to_bits()),
                (s[j].to_bits(), c[j].to_bits())
            );
        }
    }
}
