//! The numeric half of the grouping: the regressor's candidate columns stacked over random
//! states, and a rank-revealing Gram–Schmidt that finds what the rules could not.

use crate::derivation::Derivation;
use crate::expr::{Id, Var};

/// A column whose residual after projection onto the kept ones is below this fraction of its
/// own norm is a combination of them. The regressor's entries are O(1)–O(10) at the random
/// states, so exact dependencies leave residuals near 1e-15 and true ones stay far above 1e-8.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// A column below this fraction of the largest column's norm is zero (the parameter has no
/// effect on the dynamics).
pub const ZERO_TOLERANCE: f64 = 1e-10;

/// What the stacked columns show: which are kept, and each dropped one as a combination of
/// the kept ones (`None`: a zero column).
pub struct Grouping {
    pub kept: Vec<usize>,
    pub dependent: Vec<(usize, Option<Vec<f64>>)>,
}

/// Deterministic states in [−π, π] (q) and [−2, 2] (q̇, q̈): a xorshift generator, so that a
/// robot's grouping never changes between builds.
fn states(dof: usize, count: usize) -> Vec<Vec<f64>> {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..count)
        .map(|_| {
            (0..3 * dof)
                .map(|k| next() * if k < dof { std::f64::consts::PI } else { 2.0 })
                .collect()
        })
        .collect()
}

/// Columns `columns` of the regressor, stacked over enough states for three rows per column.
pub fn stacked(d: &Derivation, columns: &[usize]) -> Vec<Vec<f64>> {
    let n = d.dof;
    let count = (3 * columns.len()).div_ceil(n.max(1)) + 4;
    let roots: Vec<Id> = (0..n)
        .flat_map(|i| columns.iter().map(move |&c| d.regressor[i][c]))
        .collect();
    let mut cols = vec![Vec::with_capacity(count * n); columns.len()];
    for s in states(n, count) {
        let vals = d.graph.eval(&roots, |v| match v {
            Var::Q(i) => s[i as usize],
            Var::Qd(i) => s[n + i as usize],
            Var::Qdd(i) => s[2 * n + i as usize],
            _ => 0.0,
        });
        for i in 0..n {
            for (k, col) in cols.iter_mut().enumerate() {
                col.push(vals[i * columns.len() + k]);
            }
        }
    }
    cols
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Gram–Schmidt in column order with re-orthogonalisation: a column is kept when it adds a
/// direction, otherwise written through the kept columns by back substitution in R.
pub fn group(cols: &[Vec<f64>]) -> Grouping {
    let scale = cols.iter().map(|c| dot(c, c).sqrt()).fold(0.0, f64::max);
    let mut q: Vec<Vec<f64>> = Vec::new();
    let mut r: Vec<Vec<f64>> = Vec::new(); // r[t][u]: coefficient of q_u in kept column t
    let mut g = Grouping {
        kept: Vec::new(),
        dependent: Vec::new(),
    };
    for (j, col) in cols.iter().enumerate() {
        let norm = dot(col, col).sqrt();
        if norm <= ZERO_TOLERANCE * scale {
            g.dependent.push((j, None));
            continue;
        }
        let mut res = col.clone();
        let mut coeff = vec![0.0; q.len()];
        for _ in 0..2 {
            for (u, qu) in q.iter().enumerate() {
                let d = dot(qu, &res);
                res.iter_mut().zip(qu).for_each(|(x, y)| *x -= d * y);
                coeff[u] += d;
            }
        }
        let rn = dot(&res, &res).sqrt();
        if rn > RANK_TOLERANCE * norm {
            coeff.push(rn);
            r.push(coeff);
            q.push(res.iter().map(|x| x / rn).collect());
            g.kept.push(j);
        } else {
            // col = Σ_t c_t kept_t with Σ_t r[t][u] c_t = coeff[u]: upper-triangular solve.
            let mut c = vec![0.0; q.len()];
            for u in (0..q.len()).rev() {
                let s: f64 = (u + 1..q.len()).map(|t| r[t][u] * c[t]).sum();
                c[u] = (coeff[u] - s) / r[u][u];
            }
            g.dependent.push((j, Some(c)));
        }
    }
    g
}
