//! Base parameters: the combinations of the standard parameters that the dynamics can see,
//! β = K θ with τ = Y θ = Y_base β, and Y_base a selection of Y's columns.
//!
//! The grouping is symbolic first. For a revolute joint about a body axis e_a, the part of the
//! body that turning about e_a leaves unchanged (its mass, the first moment along e_a and an
//! inertia I_ee·(1 − e_a e_aᵀ)) moves as if fixed to the parent, so it is added to the parent
//! through the joint's constant transform and removed from the body (SYMORO's rules in body
//! axes). For a prismatic joint the body's whole rotational inertia turns with the parent. The
//! coefficients are polynomials in the joint origins, printed with the file's numbers. What the
//! rules leave over, zero columns and any further dependency (e.g. from parallel axes or a
//! tilted axis, where no rule applies), is found by the rank of the stacked regressor, and a
//! dependency found that way has numeric coefficients, printed with `≈`.

mod numeric;
mod poly;

use crate::derivation::Derivation;
use crate::model::{JointKind, Model, PARAMS_PER_BODY};
pub use numeric::{RANK_TOLERANCE, ZERO_TOLERANCE};
use poly::{add_scaled, number, Lin, Poly};

/// The base parameters of a robot.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// θ-indices of Y's columns that form Y_base, in θ order.
    pub columns: Vec<usize>,
    /// Name of each β: its column's parameter, with `R` appended when others are grouped in.
    pub names: Vec<String>,
    /// Each β as a readable combination, e.g. `link2.izz + 0.4318^2·link3.m`.
    pub formulas: Vec<String>,
    /// β_i = Σ c · θ_j over `map[i]`'s (j, c).
    pub map: Vec<Vec<(usize, f64)>>,
    /// How many standard parameters were grouped by the rank test rather than by a rule.
    pub numeric: usize,
}

impl BaseParameters {
    /// The number of base parameters.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether there are none (a robot whose dynamics see no parameter).
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// β for a full parameter vector θ.
    pub fn project(&self, theta: &[f64]) -> Vec<f64> {
        self.map
            .iter()
            .map(|row| row.iter().map(|&(j, c)| c * theta[j]).sum())
            .collect()
    }
}

/// Index of inertia entry (r, c) among a body's ten parameters.
fn inertia_index(r: usize, c: usize) -> usize {
    match (r.min(c), r.max(c)) {
        (0, 0) => 4,
        (0, 1) => 5,
        (1, 1) => 6,
        (0, 2) => 7,
        (1, 2) => 8,
        _ => 9,
    }
}

/// The coordinate axis a unit vector lies along, if it does.
fn aligned_axis(axis: [f64; 3]) -> Option<usize> {
    (0..3).find(|&a| (axis[a].abs() - 1.0).abs() < 1e-12)
}

/// A body's part to move to its parent: mass, first moment and inertia about the joint origin.
struct Moved {
    mass: Lin,
    moment: [Lin; 3],
    inertia: [[Lin; 3]; 3],
}

/// Applies the rule of body `j` to `lin`: takes the invariant part off the body and returns it.
fn take_invariant(model: &Model, j: usize, lin: &mut [Lin]) -> Option<Moved> {
    let body = &model.bodies[j];
    let a = aligned_axis(body.axis)?;
    let b = j * PARAMS_PER_BODY;
    let empty = || std::array::from_fn(|_| Lin::new());
    let mut moved = Moved {
        mass: Lin::new(),
        moment: empty(),
        inertia: std::array::from_fn(|_| empty()),
    };
    match body.kind {
        JointKind::Revolute => {
            let (k, e) = ((a + 1) % 3, (a + 2) % 3);
            let iee = std::mem::take(&mut lin[b + inertia_index(e, e)]);
            add_scaled(
                &mut lin[b + inertia_index(k, k)],
                &iee,
                &Poly::constant(-1.0),
            );
            moved.mass = std::mem::take(&mut lin[b]);
            moved.moment[a] = std::mem::take(&mut lin[b + 1 + a]);
            moved.inertia[k][k] = iee.clone();
            moved.inertia[e][e] = iee;
        }
        JointKind::Prismatic => {
            for r in 0..3 {
                for c in 0..3 {
                    moved.inertia[r][c] = lin[b + inertia_index(r, c)].clone();
                }
            }
            for r in 0..3 {
                for c in r..3 {
                    lin[b + inertia_index(r, c)].clear();
                }
            }
        }
    }
    Some(moved)
}

/// Adds `m` (in the joint frame of body `j`) to the parent's parameters through the joint's
/// constant transform (R, p): m' = m, h' = R h + m p,
/// I' = R I Rᵀ + m (|p|² 1 − p pᵀ) + 2 (p·c) 1 − p cᵀ − c pᵀ with c = R h.
fn add_to_parent(model: &Model, j: usize, m: &Moved, lin: &mut [Lin]) {
    let Some(parent) = model.bodies[j].parent else {
        return; // fixed to the base: it never moves, so it has no effect
    };
    let (rot, tr) = (
        model.bodies[j].origin.rotation,
        model.bodies[j].origin.translation,
    );
    let p: [Poly; 3] = std::array::from_fn(|i| {
        if tr[i] == 0.0 {
            Poly::default()
        } else if tr[i].abs() == 1.0 {
            Poly::constant(tr[i])
        } else {
            Poly::symbol((3 * j + i) as u16)
        }
    });
    let r = |i: usize, l: usize| Poly::constant(rot[i][l]);
    let pb = parent * PARAMS_PER_BODY;
    let mut c: [Lin; 3] = std::array::from_fn(|_| Lin::new());
    for (i, ci) in c.iter_mut().enumerate() {
        for (l, h) in m.moment.iter().enumerate() {
            add_scaled(ci, h, &r(i, l));
        }
    }
    let one = Poly::constant(1.0);
    add_scaled(&mut lin[pb], &m.mass, &one);
    for i in 0..3 {
        add_scaled(&mut lin[pb + 1 + i], &c[i], &one);
        add_scaled(&mut lin[pb + 1 + i], &m.mass, &p[i]);
    }
    let pp = p.iter().fold(Poly::default(), |s, x| s.add(&x.mul(x)));
    let mut pc = Lin::new(); // p·c
    for i in 0..3 {
        add_scaled(&mut pc, &c[i], &p[i]);
    }
    for i in 0..3 {
        for l in i..3 {
            let slot = &mut lin[pb + inertia_index(i, l)];
            for s in 0..3 {
                for t in 0..3 {
                    add_scaled(slot, &m.inertia[s][t], &r(i, s).mul(&r(l, t)));
                }
            }
            let delta = if i == l { pp.clone() } else { Poly::default() };
            add_scaled(slot, &m.mass, &delta.add(&p[i].mul(&p[l]).scale(-1.0)));
            if i == l {
                add_scaled(slot, &pc, &Poly::constant(2.0));
            }
            add_scaled(slot, &c[l], &p[i].scale(-1.0));
            add_scaled(slot, &c[i], &p[l].scale(-1.0));
        }
    }
}

/// The base parameters of `model` from its derivation: the rules from the leaves to the root,
/// then the rank test on the columns they leave. For a fixed base: the rules assume a root
/// that does not move (the `symdyn-derive base` command refuses a floating robot).
pub fn base_parameters(model: &Model, d: &Derivation) -> BaseParameters {
    let p = model.param_count();
    let mut lin: Vec<Lin> = (0..p)
        .map(|k| Lin::from([(k, Poly::constant(1.0))]))
        .collect();
    for j in (0..model.bodies.len()).rev() {
        if let Some(moved) = take_invariant(model, j, &mut lin) {
            add_to_parent(model, j, &moved, &mut lin);
        }
    }
    let candidates: Vec<usize> = (0..p).filter(|&k| !lin[k].is_empty()).collect();
    let grouping = numeric::group(&numeric::stacked(d, &candidates));
    let mut beta: Vec<Lin> = grouping
        .kept
        .iter()
        .map(|&t| lin[candidates[t]].clone())
        .collect();
    let mut numeric_terms: Vec<Vec<(usize, f64)>> = vec![Vec::new(); beta.len()];
    for (t, c) in &grouping.dependent {
        for (u, &cu) in c.iter().flatten().enumerate() {
            if cu.abs() > 1e-12 {
                add_scaled(&mut beta[u], &lin[candidates[*t]], &Poly::constant(cu));
                numeric_terms[u].push((candidates[*t], cu));
            }
        }
    }
    let numeric = grouping
        .dependent
        .iter()
        .filter(|(_, c)| c.is_some())
        .count();
    let columns: Vec<usize> = grouping.kept.iter().map(|&t| candidates[t]).collect();
    let value = |s: u16| model.bodies[s as usize / 3].origin.translation[s as usize % 3];
    let names = model.param_names();
    let symbol = |s: u16| {
        let v = value(s);
        if v < 0.0 {
            format!("({})", number(v))
        } else {
            number(v)
        }
    };
    let formulas = columns
        .iter()
        .zip(&lin_of(&columns, &lin))
        .zip(&numeric_terms)
        .map(|((&k, own), extra)| formula(k, own, extra, &lin, &names, &symbol))
        .collect();
    BaseParameters {
        names: columns
            .iter()
            .zip(&beta)
            .map(|(&k, b)| {
                let grouped = b.len() > 1 || b.get(&k) != Some(&Poly::constant(1.0));
                format!("{}{}", names[k], if grouped { "R" } else { "" })
            })
            .collect(),
        formulas,
        map: beta
            .iter()
            .map(|b| b.iter().map(|(&j, c)| (j, c.eval(&value))).collect())
            .collect(),
        columns,
        numeric,
    }
}

fn lin_of(columns: &[usize], lin: &[Lin]) -> Vec<Lin> {
    columns.iter().map(|&k| lin[k].clone()).collect()
}

/// `name + coeff·name + ...`, the rule terms exact and the rank-test terms as `≈c·(...)`.
fn formula(
    k: usize,
    own: &Lin,
    extra: &[(usize, f64)],
    lin: &[Lin],
    names: &[String],
    symbol: &dyn Fn(u16) -> String,
) -> String {
    let mut s = names[k].clone();
    for (&j, c) in own.iter().filter(|(&j, _)| j != k) {
        let (negative, text) = c.render(symbol);
        let sign = if negative { " − " } else { " + " };
        s += &if text == "1" {
            format!("{sign}{}", names[j])
        } else {
            format!("{sign}{text}·{}", names[j])
        };
    }
    for &(d, c) in extra {
        let sign = if c < 0.0 { " − " } else { " + " };
        let inner = formula(d, &lin[d], &[], lin, names, symbol);
        let inner = if lin[d].len() > 1 {
            format!("({inner})")
        } else {
            inner
        };
        s += &format!("{sign}≈{}·{inner}", crate::sig4(c.abs()));
    }
    s
}
