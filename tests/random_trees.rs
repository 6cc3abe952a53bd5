//! Property tests over random kinematic trees: up to 10 moving bodies with random revolute and
//! prismatic axes, offsets, fixed joints (merged), branches and random physical inertias,
//! written as symdyn TOML and derived. The derivation (interpreted graph) must agree with the
//! numeric Newton–Euler and composite-rigid-body reference to 1e-9, M must be positive
//! definite, Ṁ − 2C skew and Y θ = τ. `SYMDYN_TREE_CASES` trees (default 12; the documented long
//! run is `SYMDYN_TREE_CASES=1000 cargo test --release --test lib random_trees`).

use std::fmt::Write;
use std::path::Path;

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use symdyn::dynamics::reference;
use symdyn_derive::__private::{derive, eval};

fn cases() -> u64 {
    std::env::var("SYMDYN_TREE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12)
}

fn v3(r: &mut SmallRng, s: f64) -> [f64; 3] {
    std::array::from_fn(|_| r.gen_range(-s..s))
}

fn unit(r: &mut SmallRng) -> [f64; 3] {
    // A coordinate axis half of the time (URDFs are mostly aligned), else a random direction.
    if r.gen_bool(0.5) {
        let mut a = [0.0; 3];
        a[r.gen_range(0..3)] = if r.gen_bool(0.5) { 1.0 } else { -1.0 };
        return a;
    }
    let a = v3(r, 1.0);
    let n = a.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-3);
    a.map(|x| x / n)
}

/// A random tree as symdyn TOML: link i hangs from a random earlier link.
fn random_tree(seed: u64) -> String {
    let mut r = SmallRng::seed_from_u64(seed);
    let links = r.gen_range(2..=13);
    let mut t = String::from(
        "name = \"random\"\ngravity = [0.0, 0.0, -9.81]\n\n[[links]]\nname = \"l0\"\n",
    );
    let mut moving = 0;
    for i in 1..links {
        let m = r.gen_range(0.1..3.0);
        let [a, b, c]: [f64; 3] = std::array::from_fn(|_| r.gen_range(0.02..0.4));
        let com = v3(&mut r, 0.2);
        // Principal moments of a solid box, rotated by a random rotation (about the COM).
        let d = [
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ];
        let (ax, ang) = (unit(&mut r), r.gen_range(-3.0..3.0));
        let rot = rodrigues(ax, ang);
        let i_c = |p: usize, q: usize| (0..3).map(|k| rot[p][k] * d[k] * rot[q][k]).sum::<f64>();
        let _ = write!(
            t,
            "\n[[links]]\nname = \"l{i}\"\ninertial = {{ mass = {m}, com = {com:?}, inertia = {{ ixx = {}, iyy = {}, izz = {}, ixy = {}, ixz = {}, iyz = {} }} }}\n",
            i_c(0, 0), i_c(1, 1), i_c(2, 2), i_c(0, 1), i_c(0, 2), i_c(1, 2)
        );
        let parent = r.gen_range(0..i);
        let remaining = links - 1 - i;
        let kind = if moving >= 10 || (moving > 0 && r.gen_bool(0.15)) {
            "fixed"
        } else if r.gen_bool(0.3) {
            "prismatic"
        } else {
            "revolute"
        };
        let kind = if kind == "fixed" && moving == 0 && remaining == 0 {
            "revolute"
        } else {
            kind
        };
        if kind != "fixed" {
            moving += 1;
        }
        let (xyz, rpy) = (v3(&mut r, 0.5), v3(&mut r, 3.0));
        let _ = write!(
            t,
            "\n[[joints]]\nname = \"j{i}\"\ntype = \"{kind}\"\nparent = \"l{parent}\"\nchild = \"l{i}\"\norigin = {{ xyz = {xyz:?}, rpy = {rpy:?} }}\n"
        );
        if kind != "fixed" {
            let _ = writeln!(t, "axis = {:?}", unit(&mut r));
        }
    }
    t
}

fn rodrigues(k: [f64; 3], a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    let v = 1.0 - c;
    [
        [
            c + k[0] * k[0] * v,
            k[0] * k[1] * v - k[2] * s,
            k[0] * k[2] * v + k[1] * s,
        ],
        [
            k[1] * k[0] * v + k[2] * s,
            c + k[1] * k[1] * v,
            k[1] * k[2] * v - k[0] * s,
        ],
        [
            k[2] * k[0] * v - k[1] * s,
            k[2] * k[1] * v + k[0] * s,
            c + k[2] * k[2] * v,
        ],
    ]
}

#[track_caller]
fn close(what: &str, a: &[f64], b: &[f64], tol: f64, seed: u64) {
    let scale = a.iter().chain(b).fold(1.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "tree {seed}: {what}[{i}] {x} vs {y} (scale {scale})"
        );
    }
}

#[test]
fn random_trees_agree_with_the_numeric_reference() {
    for seed in 0..cases() {
        let text = random_tree(seed);
        let model = symdyn_derive::parse(Path::new("random.toml"), &text)
            .unwrap_or_else(|e| panic!("tree {seed} refused: {e}\n{text}"));
        let d = derive(&model);
        let (n, p) = (model.dof(), model.param_count());
        let infos = symdyn::dynamics::tree(&model).0;
        let mut r = SmallRng::seed_from_u64(1000 + seed);
        let mut vec_n = |s: f64| -> Vec<f64> { (0..n).map(|_| r.gen_range(-s..s)).collect() };
        let (q, qd, qdd) = (vec_n(2.0), vec_n(1.5), vec_n(3.0));
        let theta = model.nominal_params();
        let at = |q: &[f64]| {
            eval::evaluate(
                &model,
                &d,
                &eval::State {
                    q,
                    qd: &qd,
                    qdd: &qdd,
                    va: None,
                    theta: &theta,
                },
            )
        };
        let e = at(&q);
        // RNEA and CRBA in world coordinates, sharing none of the derivation's code. Sums of
        // O(10) products of O(1) terms: 1e-9 of the largest entry is rounding with room.
        let tau_ref = reference::rnea(infos, model.gravity, &q, &qd, &qdd, &theta);
        close("τ vs RNEA", &e.tau, &tau_ref, 1e-9, seed);
        let m_ref: Vec<f64> = reference::crba(infos, &q, &theta).concat();
        close("M vs CRBA", &e.m.concat(), &m_ref, 1e-9, seed);
        let y_theta: Vec<f64> =
            e.y.iter()
                .map(|row| row.iter().zip(&theta).map(|(a, b)| a * b).sum())
                .collect();
        close("Y θ vs τ", &y_theta, &e.tau, 1e-9, seed);
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| e.m[i][j]);
        assert!(
            m.clone().cholesky().is_some(),
            "tree {seed}: M is not positive definite"
        );
        // Ṁ along q̇ by central differences (h = 1e-5: truncation ~h² ≈ 1e-10 of M's scale).
        let h = 1e-5;
        let shifted =
            |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + s * h * b).collect() };
        let (mp, mm) = (at(&shifted(1.0)).m, at(&shifted(-1.0)).m);
        let mut skew = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let md = |a: usize, b: usize| (mp[a][b] - mm[a][b]) / (2.0 * h);
                let s_ij = md(i, j) - 2.0 * e.c[i][j];
                let s_ji = md(j, i) - 2.0 * e.c[j][i];
                skew.push(s_ij + s_ji);
            }
        }
        close("Ṁ − 2C + (Ṁ − 2C)ᵀ", &skew, &vec![0.0; n * n], 1e-6, seed);
        assert_eq!(p, 10 * n, "tree {seed}: one body per moving joint");
    }
}
