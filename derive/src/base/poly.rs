//! Polynomials in the geometry of the description, and linear combinations of parameters with
//! such coefficients: the exact arithmetic of the grouping rules.

use std::collections::BTreeMap;

/// Coefficients below this are rounding residue of rotation products (whose entries are at most
/// 1 in magnitude), not geometry.
const DROP: f64 = 1e-13;

/// A polynomial in the geometry symbols (joint-origin translation components): monomials as
/// sorted symbol lists, with float coefficients from the constant rotations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Poly(BTreeMap<Vec<u16>, f64>);

impl Poly {
    pub fn constant(c: f64) -> Poly {
        let mut p = Poly::default();
        p.add_term(Vec::new(), c);
        p
    }

    pub fn symbol(s: u16) -> Poly {
        let mut p = Poly::default();
        p.add_term(vec![s], 1.0);
        p
    }

    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    fn add_term(&mut self, monomial: Vec<u16>, c: f64) {
        let e = self.0.entry(monomial.clone()).or_insert(0.0);
        *e += c;
        if e.abs() < DROP {
            self.0.remove(&monomial);
        }
    }

    pub fn add(&self, other: &Poly) -> Poly {
        let mut p = self.clone();
        for (m, &c) in &other.0 {
            p.add_term(m.clone(), c);
        }
        p
    }

    pub fn scale(&self, k: f64) -> Poly {
        let mut p = Poly::default();
        for (m, &c) in &self.0 {
            p.add_term(m.clone(), c * k);
        }
        p
    }

    pub fn mul(&self, other: &Poly) -> Poly {
        let mut p = Poly::default();
        for (a, &ca) in &self.0 {
            for (b, &cb) in &other.0 {
                let mut m: Vec<u16> = a.iter().chain(b).copied().collect();
                m.sort_unstable();
                p.add_term(m, ca * cb);
            }
        }
        p
    }

    pub fn eval(&self, value: &dyn Fn(u16) -> f64) -> f64 {
        self.0
            .iter()
            .map(|(m, c)| c * m.iter().map(|&s| value(s)).product::<f64>())
            .sum()
    }

    /// Readable form with each symbol printed as `name(s)`, e.g. `0.4318^2` or
    /// `(0.15 + 2·0.4318·0.0203)`; the sign of a one-term polynomial is returned apart.
    pub fn render(&self, name: &dyn Fn(u16) -> String) -> (bool, String) {
        let term = |m: &[u16], c: f64| -> String {
            let mut factors: Vec<String> = Vec::new();
            if (c - 1.0).abs() > 1e-15 || m.is_empty() {
                factors.push(number(c));
            }
            let mut i = 0;
            while i < m.len() {
                let k = m[i..].iter().take_while(|&&s| s == m[i]).count();
                let base = name(m[i]);
                factors.push(if k == 1 { base } else { format!("{base}^{k}") });
                i += k;
            }
            factors.join("·")
        };
        if self.0.len() == 1 {
            let (m, &c) = self.0.iter().next().expect("one term");
            return (c < 0.0, term(m, c.abs()));
        }
        let mut s = String::new();
        for (k, (m, &c)) in self.0.iter().enumerate() {
            if k > 0 {
                s += if c < 0.0 { " − " } else { " + " };
            } else if c < 0.0 {
                s += "−";
            }
            s += &term(m, c.abs());
        }
        (false, format!("({s})"))
    }
}

/// A float as written: integers without a point, others in the shortest form that reads back.
pub fn number(x: f64) -> String {
    if x == x.round() && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

/// A linear combination of standard parameters θ_j with polynomial coefficients.
pub type Lin = BTreeMap<usize, Poly>;

/// `dst += k · src`.
pub fn add_scaled(dst: &mut Lin, src: &Lin, k: &Poly) {
    for (&j, c) in src {
        let sum = dst.get(&j).cloned().unwrap_or_default().add(&c.mul(k));
        if sum.is_zero() {
            dst.remove(&j);
        } else {
            dst.insert(j, sum);
        }
    }
}
