//! Vector and matrix algebra on the expression graph: what the derivation's passes are
//! written in. Constants are graph nodes, so structural zeros fold away as they are built.

use super::{M3, V3};
use crate::expr::{Graph, Id};

pub(super) struct Ctx<'g> {
    pub(super) g: &'g mut Graph,
}

impl Ctx<'_> {
    pub(super) fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }
    pub(super) fn vconst(&mut self, v: [f64; 3]) -> V3 {
        v.map(|x| self.c(x))
    }
    pub(super) fn mconst(&mut self, m: [[f64; 3]; 3]) -> M3 {
        m.map(|r| r.map(|x| self.c(x)))
    }
    pub(super) fn dot(&mut self, a: V3, b: V3) -> Id {
        let t = [0, 1, 2].map(|i| self.g.mul(a[i], b[i]));
        self.g.sum(t)
    }
    pub(super) fn vadd(&mut self, a: V3, b: V3) -> V3 {
        [0, 1, 2].map(|i| self.g.add(a[i], b[i]))
    }
    pub(super) fn scale(&mut self, a: V3, s: Id) -> V3 {
        a.map(|x| self.g.mul(x, s))
    }
    pub(super) fn cross(&mut self, a: V3, b: V3) -> V3 {
        let mut r = [a[0]; 3];
        for (i, (j, k)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let p = self.g.mul(a[j], b[k]);
            let q = self.g.mul(a[k], b[j]);
            r[i] = self.g.sub(p, q);
        }
        r
    }
    pub(super) fn mat_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|i| self.dot(m[i], v))
    }
    pub(super) fn mat_t_vec(&mut self, m: &M3, v: V3) -> V3 {
        [0, 1, 2].map(|i| {
            let col = [m[0][i], m[1][i], m[2][i]];
            self.dot(col, v)
        })
    }
    pub(super) fn mat_mul(&mut self, a: &M3, b: &M3) -> M3 {
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let col = [b[0][j], b[1][j], b[2][j]];
                self.dot(a[i], col)
            })
        })
    }
    /// The pose `child` expressed through `parent`: (R_p R_c, p_p + R_p p_c).
    pub(super) fn compose(&mut self, (rp, pp): (M3, V3), (rc, pc): (M3, V3)) -> (M3, V3) {
        let rot = self.mat_mul(&rp, &rc);
        let off = self.mat_vec(&rp, pc);
        (rot, self.vadd(pp, off))
    }
    /// Rotation by angle q about the constant unit axis k (Rodrigues), written as
    /// k kᵀ + (E − k kᵀ) cos q + [k]× sin q so that constant folding sees the zero coefficients.
    pub(super) fn axis_rotation(&mut self, k: [f64; 3], q: Id) -> M3 {
        let s = self.g.sin(q);
        let c = self.g.cos(q);
        let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let kk = k[i] * k[j];
                let delta = if i == j { 1.0 } else { 0.0 };
                let a = self.c(kk);
                let bc = self.c(delta - kk);
                let b = self.g.mul(bc, c);
                let sc = self.c(skew[i][j]);
                let d = self.g.mul(sc, s);
                let ab = self.g.add(a, b);
                self.g.add(ab, d)
            })
        })
    }
}

/// K = [ω̇]× + ω ωᵀ − |ω|² E, so that ω̇×x + ω×(ω×x) = K x, and the six products ω_i ω_j
/// (xx, yy, zz, xy, xz, yz) it is made of.
pub(super) fn velocity_matrix(g: &mut Graph, [wx, wy, wz]: V3, [dx, dy, dz]: V3) -> (M3, [Id; 6]) {
    let (xx, yy, zz) = (g.mul(wx, wx), g.mul(wy, wy), g.mul(wz, wz));
    let (xy, xz, yz) = (g.mul(wx, wy), g.mul(wx, wz), g.mul(wy, wz));
    let yy_zz = g.add(yy, zz);
    let xx_zz = g.add(xx, zz);
    let xx_yy = g.add(xx, yy);
    let k = [
        [g.neg(yy_zz), g.sub(xy, dz), g.add(xz, dy)],
        [g.add(xy, dz), g.neg(xx_zz), g.sub(yz, dx)],
        [g.sub(xz, dy), g.add(yz, dx), g.neg(xx_yy)],
    ];
    (k, [xx, yy, zz, xy, xz, yz])
}
