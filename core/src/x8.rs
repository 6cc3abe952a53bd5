//! Lanes of f64, for the batched (`_x8`) forms of the generated functions in their AVX2 and
//! portable variants: a plain array whose element-wise arithmetic the compiler vectorises, mixed
//! freely with f64 (θ and constants stay scalars), and the shared sin/cos kernel. A batched
//! function takes eight states and runs its body on eight lanes at once, or for a large body on
//! two groups of four (measured: eight kept twice the values live and spilled the Panda's
//! forward dynamics). The AVX-512 variant runs on [`Zmm8`](crate::Zmm8) registers instead.
//! Also here: which variant the generated functions take ([`has_avx2`], [`has_avx512`]).

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::trig;

/// L states' values of one quantity, 32-byte aligned: the bodies keep many of them on the
/// stack, and at the eight bytes of a plain array an AVX2 access could straddle two cache
/// lines, so that a body's speed hung on its caller's stack (the UR5's M x8 29.1-33.4 ns per
/// state over four caller frames, 28.0 at every one aligned; Zen 3).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<const L: usize>([f64; L]);

/// Eight states' values of one quantity: the width of the batched functions' arguments.
pub type X8 = Lanes<8>;

impl<const L: usize> Lanes<L> {
    /// The lanes of `v`.
    #[inline(always)]
    pub fn new(v: [f64; L]) -> Self {
        Lanes(v)
    }

    #[inline(always)]
    /// The lanes as an array.
    pub fn to_array(self) -> [f64; L] {
        self.0
    }

    /// The unit vectors e_0 .. e_{N-1} (N ≤ L): the seeds of a derivative taken in N directions
    /// at once, lane j carrying ∂/∂x_j.
    #[inline(always)]
    pub fn units<const N: usize>() -> [Self; N] {
        core::array::from_fn(|j| Lanes(core::array::from_fn(|l| if l == j { 1.0 } else { 0.0 })))
    }

    /// Every row of a structure-of-arrays argument as lanes.
    #[inline(always)]
    pub fn rows<const N: usize>(v: &[[f64; L]; N]) -> [Self; N] {
        core::array::from_fn(|i| Lanes(v[i]))
    }

    /// sin and cos of every lane, by the kernel of [`sin_cos_joints`](crate::sin_cos_joints), so
    /// that each lane equals the scalar functions' value to the bit.
    #[inline(always)]
    pub fn sin_cos(self) -> (Self, Self) {
        crate::trig::KernelTrig::kernel_sin_cos::<crate::Split>(self)
    }

    #[inline(always)]
    /// sin of every lane (see [`sin_cos`](Self::sin_cos)).
    pub fn sin(self) -> Self {
        self.sin_cos().0
    }

    #[inline(always)]
    /// cos of every lane (see [`sin_cos`](Self::sin_cos)).
    pub fn cos(self) -> Self {
        self.sin_cos().1
    }

    /// sin and cos of all joints' lanes in one pass.
    #[inline(always)]
    pub fn sin_cos_joints<const N: usize>(q: &[Self; N]) -> ([Self; N], [Self; N]) {
        Self::sin_cos_joints_of::<N, N>(q, &core::array::from_fn(|j| j))
    }

    /// sin and cos of the joints `joints` alone (the others' entries are left 0): a body
    /// takes no sine of a joint it does not read (an arm's first, about gravity's axis, in
    /// M, g and τ). The range test still covers every joint, as the scalar functions' does.
    #[inline(always)]
    pub fn sin_cos_joints_of<const N: usize, const M: usize>(
        q: &[Self; N],
        joints: &[usize; M],
    ) -> ([Self; N], [Self; N]) {
        Self::sin_cos_joints_by::<crate::Split, N, M>(q, joints)
    }

    /// [`sin_cos_joints_of`](Self::sin_cos_joints_of) with `A`'s multiply-adds.
    #[inline(always)]
    pub(crate) fn sin_cos_joints_by<A: crate::Arith, const N: usize, const M: usize>(
        q: &[Self; N],
        joints: &[usize; M],
    ) -> ([Self; N], [Self; N]) {
        // The listed joints as the rows of one block, each of the kernel's steps taken for all
        // of them at once (see `trig::block`).
        let x: [[f64; L]; M] = core::array::from_fn(|m| q[joints[m]].0);
        let (bs, bc) = trig::block::<A, L, M>(&x);
        let mut s = [Lanes([0.0; L]); N];
        let mut c = [Lanes([0.0; L]); N];
        for (m, &j) in joints.iter().enumerate() {
            (s[j], c[j]) = (Lanes(bs[m]), Lanes(bc[m]));
        }
        // One flag per lane, or-ed without a branch, so that the range test compiles to a few
        // vector compares: tested element by element with `all`, it was a compare and a branch
        // per lane and joint (48 for the UR5's eight states).
        let mut outside = [0u64; L];
        for qj in q {
            for l in 0..L {
                outside[l] |= u64::from(!(qj.0[l].abs() <= trig::REDUCTION_LIMIT));
            }
        }
        if outside.iter().fold(0, |a, &b| a | b) != 0 {
            Self::libm_lanes(q, joints, &mut s, &mut c, &outside);
        }
        (s, c)
    }

    /// The lanes flagged in `outside` by libm throughout (a state with an angle beyond the
    /// kernel's range), as the scalar functions compute them.
    #[cold]
    #[inline(never)]
    fn libm_lanes<const N: usize, const M: usize>(
        q: &[Self; N],
        joints: &[usize; M],
        s: &mut [Self; N],
        c: &mut [Self; N],
        outside: &[u64; L],
    ) {
        for l in (0..L).filter(|&l| outside[l] != 0) {
            for &j in joints {
                (s[j].0[l], c[j].0[l]) = trig::libm_sin_cos(q[j].0[l]);
            }
        }
    }

    /// a·b + c, each lane rounded once. Call it only where the CPU has FMA.
    #[inline(always)]
    pub(crate) fn fma(a: Self, b: Self, c: Self) -> Self {
        Lanes(core::array::from_fn(|i| {
            crate::fused::fma(a.0[i], b.0[i], c.0[i])
        }))
    }

    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Lanes(core::array::from_fn(|l| f(self.0[l], o.0[l])))
    }
}

impl<const L: usize> crate::trig::KernelTrig for Lanes<L> {
    #[inline(always)]
    fn kernel_sin_cos<A: crate::Arith>(self) -> (Self, Self) {
        let ([s], [c]) = Self::sin_cos_joints_by::<A, 1, 1>(&[self], &[0]);
        (s, c)
    }
}

impl<const L: usize> From<f64> for Lanes<L> {
    #[inline(always)]
    fn from(x: f64) -> Self {
        Lanes([x; L])
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.map2(o, |a, b| a.$f(b))
            }
        }
        impl<const L: usize> $tr<f64> for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: f64) -> Self {
                self.$f(Lanes::from(o))
            }
        }
        impl<const L: usize> $tr<Lanes<L>> for f64 {
            type Output = Lanes<L>;
            #[inline(always)]
            fn $f(self, o: Lanes<L>) -> Lanes<L> {
                Lanes::from(self).$f(o)
            }
        }
    };
}

binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);
binary!(Div, div);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Lanes(self.0.map(|x| -x))
    }
}

/// Lanes `offset..offset + M` of every row of an eight-lane argument.
#[inline(always)]
pub fn lane_group<const M: usize, const N: usize>(
    v: &[[f64; 8]; N],
    offset: usize,
) -> [[f64; M]; N] {
    core::array::from_fn(|i| core::array::from_fn(|l| v[i][offset + l]))
}

/// A batched function by its scalar form, one state (lane) at a time: `f` of the K state
/// arguments of lane l gives lane l of every entry of the result.
#[inline(always)]
pub fn per_state<const K: usize, const N: usize, const R: usize, const C: usize>(
    args: &[&[[f64; 8]; N]; K],
    f: impl Fn([&[f64; N]; K]) -> [[f64; C]; R],
) -> [[[f64; 8]; C]; R] {
    let mut out = [[[0.0; 8]; C]; R];
    for l in 0..8 {
        let state: [[f64; N]; K] =
            core::array::from_fn(|k| core::array::from_fn(|i| args[k][i][l]));
        let y = f(core::array::from_fn(|k| &state[k]));
        for (row, yr) in out.iter_mut().zip(&y) {
            for (cell, v) in row.iter_mut().zip(yr) {
                cell[l] = *v;
            }
        }
    }
    out
}

/// A batched result filled one group of lanes at a time.
pub trait PutLanes<Group> {
    /// Writes `group`'s lanes at `offset..offset + M` of every entry.
    fn put_lanes(&mut self, group: &Group, offset: usize);
}

impl<const M: usize, const N: usize> PutLanes<[[f64; M]; N]> for [[f64; 8]; N] {
    #[inline(always)]
    fn put_lanes(&mut self, group: &[[f64; M]; N], offset: usize) {
        for (row, g) in self.iter_mut().zip(group) {
            row[offset..offset + M].copy_from_slice(g);
        }
    }
}

impl<const M: usize, const K: usize, const N: usize> PutLanes<[[[f64; M]; K]; N]>
    for [[[f64; 8]; K]; N]
{
    #[inline(always)]
    fn put_lanes(&mut self, group: &[[[f64; M]; K]; N], offset: usize) {
        for (rows, g) in self.iter_mut().zip(group) {
            rows.put_lanes(g, offset);
        }
    }
}

/// Whether the generated functions take their AVX2 variants (four lanes an instruction instead
/// of two, and a·b + c fused): the CPU runs AVX2 and FMA with the OS saving its registers,
/// detected once, unless [`allow_avx2`]`(false)` said otherwise. core has no
/// `is_x86_feature_detected!`, so this reads CPUID and XCR0 itself.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2() -> bool {
    AVX2.get(detect_avx2)
}

/// Lets the generated functions take their AVX2 variants where the CPU has AVX2 (the default),
/// or keeps them to the portable ones. The two differ only in the rounding of fused
/// multiply-adds (within a few ulp of the result); turning AVX2 off is for testing and timing
/// the portable variants.
pub fn allow_avx2(allowed: bool) {
    #[cfg(target_arch = "x86_64")]
    AVX2.set(allowed, detect_avx2);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = allowed;
}

/// Whether the generated functions take their AVX-512 variants: the CPU has AVX2 and FMA (see
/// [`has_avx2`]) and AVX-512 F and VL with the OS saving their registers. They compute what the
/// AVX2 variants do, to the bit; the twice as many registers spill less, and the batched forms
/// run eight lanes an instruction.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx512() -> bool {
    has_avx2() && AVX512.get(detect_avx512)
}

/// Never off x86_64.
#[cfg(not(target_arch = "x86_64"))]
#[inline]
pub fn has_avx512() -> bool {
    false
}

/// Whether the AVX-512 variants of the matrix-valued functions and the derivatives run (their
/// AVX2 code with 32 registers, the generator's `wide_avx2_function`): where [`has_avx512`], on
/// an AMD core. The compiler joins some of their stores into 512-bit ones; an AMD core runs
/// those beside its 256-bit operations at full rate, while on an Intel core a 512-bit operation
/// in flight closes a vector port, and a Sapphire Rapids Xeon ran Y and C slower with them.
#[doc(hidden)]
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx512_amd() -> bool {
    has_avx512() && AMD.get(detect_amd)
}

/// Never off x86_64.
#[doc(hidden)]
#[cfg(not(target_arch = "x86_64"))]
#[inline]
pub fn has_avx512_amd() -> bool {
    false
}

/// Lets the generated functions take their AVX-512 variants where the CPU has AVX-512 (the
/// default), or keeps them to the AVX2 ones (which compute the same bits), for testing and
/// timing.
pub fn allow_avx512(allowed: bool) {
    #[cfg(target_arch = "x86_64")]
    AVX512.set(allowed, detect_avx512);
    #[cfg(not(target_arch = "x86_64"))]
    let _ = allowed;
}

/// Whether the generated functions may take one kind of variant: 0 not yet known, 1 no, 2 yes.
#[cfg(target_arch = "x86_64")]
struct Switch(core::sync::atomic::AtomicU8);

#[cfg(target_arch = "x86_64")]
static AVX2: Switch = Switch(core::sync::atomic::AtomicU8::new(0));
#[cfg(target_arch = "x86_64")]
static AVX512: Switch = Switch(core::sync::atomic::AtomicU8::new(0));
#[cfg(target_arch = "x86_64")]
static AMD: Switch = Switch(core::sync::atomic::AtomicU8::new(0));

#[cfg(target_arch = "x86_64")]
impl Switch {
    /// The switch, detected on first use.
    #[inline]
    fn get(&self, detect: fn() -> bool) -> bool {
        match self.0.load(core::sync::atomic::Ordering::Relaxed) {
            0 => {
                self.set(true, detect);
                self.0.load(core::sync::atomic::Ordering::Relaxed) == 2
            }
            v => v == 2,
        }
    }

    /// On where the CPU allows and `allowed` says so, else off.
    fn set(&self, allowed: bool, detect: fn() -> bool) {
        let on = allowed && detect();
        self.0.store(
            if on { 2 } else { 1 },
            core::sync::atomic::Ordering::Relaxed,
        );
    }
}

#[cfg(target_arch = "x86_64")]
fn detect_avx512() -> bool {
    use core::arch::x86_64::__cpuid_count;
    if !detect_avx2() {
        return false;
    }
    // SAFETY: CPUID leaf 7 exists (detect_avx2 checked), and XGETBV is enabled (OSXSAVE).
    unsafe {
        let ebx = __cpuid_count(7, 0).ebx;
        let (f, vl) = (ebx >> 16 & 1 == 1, ebx >> 31 & 1 == 1);
        // The OS saves the opmask (bit 5) and both halves of the 32 ZMM registers (6, 7).
        f && vl && xgetbv0() & 0b1110_0110 == 0b1110_0110
    }
}

/// Whether CPUID names the vendor AMD.
#[cfg(target_arch = "x86_64")]
fn detect_amd() -> bool {
    let v = core::arch::x86_64::__cpuid(0);
    // "AuthenticAMD", in EBX, EDX, ECX.
    (v.ebx, v.edx, v.ecx) == (0x6874_7541, 0x6974_6e65, 0x444d_4163)
}

#[cfg(target_arch = "x86_64")]
fn detect_avx2() -> bool {
    use core::arch::x86_64::{__cpuid, __cpuid_count};
    // SAFETY: CPUID exists on every x86_64 CPU; XGETBV is executed only when CPUID says the
    // OS has enabled it (OSXSAVE).
    unsafe {
        let leaf1 = __cpuid(1);
        let (osxsave, avx) = (leaf1.ecx >> 27 & 1 == 1, leaf1.ecx >> 28 & 1 == 1);
        // The AVX2 variants fuse a·b + c (every AVX2 CPU made so far has FMA; checked anyway).
        let fma = leaf1.ecx >> 12 & 1 == 1;
        if !(osxsave && avx && fma) || __cpuid(0).eax < 7 {
            return false;
        }
        // The OS saves the SSE (bit 1) and AVX (bit 2) register state.
        let xcr0 = xgetbv0();
        let avx2 = __cpuid_count(7, 0).ebx >> 5 & 1 == 1;
        xcr0 & 0b110 == 0b110 && avx2
    }
}

/// XCR0, read with the `xgetbv` instruction.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "xsave")]
unsafe fn xgetbv0() -> u64 {
    core::arch::x86_64::_xgetbv(0)
}

/// Never AVX2 off x86_64: the batched forms run their default variant.
#[cfg(not(target_arch = "x86_64"))]
#[inline]
pub fn has_avx2() -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane is the scalar kernel's bits, in range and out of it: a state with one angle
    /// beyond the reduction's range (or NaN) takes libm for all its joints, as the scalar
    /// functions do, and leaves the other lanes on the kernel. With some joints listed alone,
    /// those are the same bits, and an unlisted joint out of range still sends its lane to libm.
    #[test]
    fn lanes_equal_the_scalar_kernel() {
        let mut x = 0.37f64;
        let q: [[f64; 8]; 3] = core::array::from_fn(|_| {
            core::array::from_fn(|_| {
                x = (x * 7.31 + 0.123) % 20.0 - 10.0;
                x
            })
        });
        let mut far = q;
        far[1][5] = 1e6;
        far[2][2] = f64::NAN;
        for q in [q, far] {
            let all = Lanes::<8>::sin_cos_joints(&Lanes::rows(&q));
            let some = Lanes::<8>::sin_cos_joints_of(&Lanes::rows(&q), &[0, 2]);
            // One listed joint takes the block's own path for one row (lane by lane).
            let one = Lanes::<8>::sin_cos_joints_of(&Lanes::rows(&q), &[1]);
            for l in 0..8 {
                let (ss, cs) = trig::sin_cos_joints(&[q[0][l], q[1][l], q[2][l]]);
                let lane = |v: Lanes<8>| v.0[l].to_bits();
                for j in 0..3 {
                    assert_eq!(lane(all.0[j]), ss[j].to_bits(), "sin q[{j}][{l}]");
                    assert_eq!(lane(all.1[j]), cs[j].to_bits(), "cos q[{j}][{l}]");
                }
                for j in [0, 2] {
                    assert_eq!(lane(some.0[j]), ss[j].to_bits(), "listed sin q[{j}][{l}]");
                    assert_eq!(lane(some.1[j]), cs[j].to_bits(), "listed cos q[{j}][{l}]");
                }
                assert_eq!(lane(one.0[1]), ss[1].to_bits(), "one listed sin q[1][{l}]");
                assert_eq!(lane(one.1[1]), cs[1].to_bits(), "one listed cos q[1][{l}]");
            }
        }
    }
}
