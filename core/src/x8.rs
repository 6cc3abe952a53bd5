//! Eight f64 lanes, for the batched (`_x8`) forms of the generated functions: two `wide`
//! f64x4 vectors, with the arithmetic the generated code uses, mixed freely with f64 (θ and
//! constants stay scalars), and a vectorised sin/cos.

use core::ops::{Add, Div, Mul, Neg, Sub};

use wide::f64x4;

use crate::trig;

/// Eight states' values of one quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct X8(f64x4, f64x4);

impl X8 {
    /// The lanes of `v`.
    #[inline(always)]
    pub fn new(v: [f64; 8]) -> X8 {
        X8(
            f64x4::from([v[0], v[1], v[2], v[3]]),
            f64x4::from([v[4], v[5], v[6], v[7]]),
        )
    }

    #[inline(always)]
    pub fn to_array(self) -> [f64; 8] {
        let (a, b) = (self.0.to_array(), self.1.to_array());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }

    /// Every row of a structure-of-arrays argument as lanes.
    #[inline(always)]
    pub fn rows<const N: usize>(v: &[[f64; 8]; N]) -> [X8; N] {
        core::array::from_fn(|i| X8::new(v[i]))
    }

    /// sin and cos of every lane, by the kernel of [`sin_cos_joints`](crate::sin_cos_joints), so
    /// that each lane equals the scalar functions' value to the bit.
    #[inline(always)]
    pub fn sin_cos(self) -> (X8, X8) {
        let ([s], [c]) = X8::sin_cos_joints(&[self]);
        (s, c)
    }

    #[inline(always)]
    pub fn sin(self) -> X8 {
        self.sin_cos().0
    }

    #[inline(always)]
    pub fn cos(self) -> X8 {
        self.sin_cos().1
    }

    /// sin and cos of all joints' lanes in one pass.
    #[inline(always)]
    pub fn sin_cos_joints<const N: usize>(q: &[X8; N]) -> ([X8; N], [X8; N]) {
        let x: [[f64; 8]; N] = core::array::from_fn(|j| q[j].to_array());
        let mut s = [[0.0; 8]; N];
        let mut c = [[0.0; 8]; N];
        for j in 0..N {
            for l in 0..8 {
                (s[j][l], c[j][l]) = trig::lane(x[j][l]);
            }
        }
        // A lane (state) with an angle out of the kernel's range is libm's throughout, as the
        // scalar functions would compute it.
        for l in 0..8 {
            if !(0..N).all(|j| trig::in_range(&[x[j][l]])) {
                for j in 0..N {
                    (s[j][l], c[j][l]) = trig::libm_sin_cos(x[j][l]);
                }
            }
        }
        (
            core::array::from_fn(|j| X8::new(s[j])),
            core::array::from_fn(|j| X8::new(c[j])),
        )
    }
}

impl crate::trig::KernelTrig for X8 {
    #[inline(always)]
    fn kernel_sin_cos(self) -> (X8, X8) {
        self.sin_cos()
    }
}

impl From<f64> for X8 {
    #[inline(always)]
    fn from(x: f64) -> X8 {
        X8(f64x4::splat(x), f64x4::splat(x))
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident) => {
        impl $tr for X8 {
            type Output = X8;
            #[inline(always)]
            fn $f(self, o: X8) -> X8 {
                X8(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
        impl $tr<f64> for X8 {
            type Output = X8;
            #[inline(always)]
            fn $f(self, o: f64) -> X8 {
                self.$f(X8::from(o))
            }
        }
        impl $tr<X8> for f64 {
            type Output = X8;
            #[inline(always)]
            fn $f(self, o: X8) -> X8 {
                X8::from(self).$f(o)
            }
        }
    };
}

binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);
binary!(Div, div);

impl Neg for X8 {
    type Output = X8;
    #[inline(always)]
    fn neg(self) -> X8 {
        X8(-self.0, -self.1)
    }
}
