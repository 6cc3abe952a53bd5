//! Straight-line linear algebra for the forward dynamics: an unrolled LDLᵀ factorisation of
//! the generated M and the solve M q̈ = τ − h, every entry a named `let`.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::emit::Lanes;
use super::emit::Out;
use super::schedule::{arith_body, zmm_body};
use crate::derivation::Derivation;

fn m(i: usize, j: usize) -> Ident {
    format_ident!("m_{}_{}", i, j)
}
fn l(i: usize, j: usize) -> Ident {
    format_ident!("l_{}_{}", i, j)
}
fn dinv(j: usize) -> Ident {
    format_ident!("dinv_{}", j)
}

/// `a − Σ terms`, or `a` when there are no terms.
fn minus_sum(a: TokenStream, terms: Vec<TokenStream>) -> TokenStream {
    if terms.is_empty() {
        a
    } else {
        quote!(#a - (#(#terms)+*))
    }
}

/// L (unit lower) and 1/D of M = L D Lᵀ, column by column. u_{i,k} = L_ik D_k is kept so that
/// each entry costs one product per term.
fn factorise(n: usize) -> TokenStream {
    let mut out = TokenStream::new();
    for j in 0..n {
        let mjj = m(j, j);
        let terms = (0..j).map(|k| {
            let (ljk, ujk) = (l(j, k), format_ident!("u_{}_{}", j, k));
            quote!(#ljk * #ujk)
        });
        let d = minus_sum(quote!(#mjj), terms.collect());
        let dj = dinv(j);
        out.extend(quote!(let #dj = 1.0 / (#d);));
        for i in j + 1..n {
            let mij = m(i, j);
            let terms = (0..j).map(|k| {
                let (lik, ujk) = (l(i, k), format_ident!("u_{}_{}", j, k));
                quote!(#lik * #ujk)
            });
            let num = minus_sum(quote!(#mij), terms.collect());
            let (uij, lij) = (format_ident!("u_{}_{}", i, j), l(i, j));
            out.extend(quote!(let #uij = #num; let #lij = #uij * #dj;));
        }
    }
    out
}

/// Forward and back substitution of L D Lᵀ x = r, r_i = τ_i − h_i, as `let x_i`.
fn substitute(n: usize) -> TokenStream {
    let mut out = TokenStream::new();
    for i in 0..n {
        let (yi, bi) = (format_ident!("y_{}", i), format_ident!("h_{}", i));
        let terms = (0..i).map(|k| {
            let (lik, yk) = (l(i, k), format_ident!("y_{}", k));
            quote!(#lik * #yk)
        });
        let r = minus_sum(quote!(tau[#i] - #bi), terms.collect());
        out.extend(quote!(let #yi = #r;));
    }
    for i in (0..n).rev() {
        let (xi, yi, di) = (format_ident!("x_{}", i), format_ident!("y_{}", i), dinv(i));
        let terms = (i + 1..n).map(|k| {
            let (lki, xk) = (l(k, i), format_ident!("x_{}", k));
            quote!(#lki * #xk)
        });
        let x = minus_sum(quote!(#yi * #di), terms.collect());
        out.extend(quote!(let #xi = #x;));
    }
    out
}

/// M's lower triangle and h from one graph pass, the LDLᵀ factors, and q̈ as `x_0 ..`.
fn factor_and_solve(d: &Derivation, rt: &TokenStream, form: Form) -> TokenStream {
    let n = d.dof;
    let mut ids = Vec::new();
    let mut names = Vec::new();
    for i in 0..n {
        for j in 0..=i {
            ids.push(d.mass[i][j]);
            names.push(m(i, j));
        }
    }
    ids.extend(&d.bias);
    names.extend((0..n).map(|i| format_ident!("h_{}", i)));
    let out = Out::vector(&ids);
    let values = match form {
        Form::Scalar => arith_body(&d.graph, &out, rt, Lanes::One),
        Form::Lanes => arith_body(&d.graph, &out, rt, Lanes::X8),
        Form::Zmm8 => zmm_body(&d.graph, &out, rt, Lanes::X8),
    };
    let (fact, solve) = (factorise(n), substitute(n));
    quote! {
        let [#(#names),*] = { #values };
        #fact
        #solve
    }
}

/// Which form of a function a body is written for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    Scalar,
    /// The batched forms on `Lanes<L>`.
    Lanes,
    /// The batched forms' AVX-512 variant, on `Zmm8` registers.
    Zmm8,
}

/// The body of `forward_dynamics` (or of `forward_dynamics_x8` on lanes): M's lower triangle
/// and h from one graph pass, then LDLᵀ.
pub fn forward_dynamics_body(d: &Derivation, rt: &TokenStream, form: Form) -> TokenStream {
    let statements = factor_and_solve(d, rt, form);
    let xs = (0..d.dof).map(|i| format_ident!("x_{}", i));
    let result = match form {
        Form::Scalar => quote!([#(#xs),*]),
        Form::Lanes | Form::Zmm8 => quote!([#(#xs.to_array()),*]),
    };
    quote! {
        #statements
        #result
    }
}

/// `L D Lᵀ x = b` for one group of right-hand sides held as tangents (four columns a value),
/// `b[i]` None where it is zero; the names of x, None where x is zero. Zero terms are skipped, so
/// that the identity's columns cost what their sparsity allows.
fn solve_group(tag: &str, b: &[Option<TokenStream>], out: &mut TokenStream) -> Vec<Option<Ident>> {
    let n = b.len();
    let mut y: Vec<Option<Ident>> = Vec::with_capacity(n);
    for (i, bi) in b.iter().enumerate() {
        let terms: Vec<TokenStream> = (0..i)
            .filter_map(|k| y[k].as_ref().map(|yk| (k, yk)))
            .map(|(k, yk)| {
                let lik = l(i, k);
                quote!(#yk * #lik)
            })
            .collect();
        let value = match (bi, terms.is_empty()) {
            (None, true) => None,
            (Some(b), true) => Some(quote!(#b)),
            (Some(b), false) => Some(quote!(#b - (#(#terms)+*))),
            (None, false) => Some(quote!(-(#(#terms)+*))),
        };
        y.push(value.map(|v| {
            let name = format_ident!("y{}_{}", tag, i);
            out.extend(quote!(let #name = #v;));
            name
        }));
    }
    let mut x: Vec<Option<Ident>> = vec![None; n];
    for i in (0..n).rev() {
        let terms: Vec<TokenStream> = (i + 1..n)
            .filter_map(|k| x[k].as_ref().map(|xk| (k, xk)))
            .map(|(k, xk)| {
                let lki = l(k, i);
                quote!(#xk * #lki)
            })
            .collect();
        let di = dinv(i);
        let value = match (&y[i], terms.is_empty()) {
            (None, true) => None,
            (Some(yi), true) => Some(quote!(#yi * #di)),
            (Some(yi), false) => Some(quote!(#yi * #di - (#(#terms)+*))),
            (None, false) => Some(quote!(-(#(#terms)+*))),
        };
        x[i] = value.map(|v| {
            let name = format_ident!("x{}_{}", tag, i);
            out.extend(quote!(let #name = #v;));
            name
        });
    }
    x
}

/// An `n × n` matrix, row-major, from solved groups: entry (i, j) is lane j mod 4 of group
/// j / 4's x_i, negated when `negate`.
fn group_matrix(
    groups: &[Vec<Option<Ident>>],
    n: usize,
    negate: bool,
    rt: &TokenStream,
) -> TokenStream {
    let lanes = crate::derivation::DIRECTIONS;
    let rows = (0..n).map(|i| {
        let names: Vec<Ident> = (0..groups.len()).map(|g| format_ident!("g{}", g)).collect();
        let values = groups.iter().map(|x| match &x[i] {
            Some(v) if negate => quote!(#rt::__private::Tangent::to_array(-#v)),
            Some(v) => quote!(#rt::__private::Tangent::to_array(#v)),
            None => quote!([0.0f64; 4]),
        });
        let cells = (0..n).map(|j| {
            let (g, k) = (&names[j / lanes], j % lanes);
            quote!(#g[#k])
        });
        quote!({ let (#(#names,)*) = (#(#values,)*); [#(#cells),*] })
    });
    quote!([#(#rows),*])
}

/// The body of `forward_dynamics_derivatives`, generic over the tangent type `T`: q̈ from M, h
/// and LDLᵀ; ∂τ/∂q and ∂τ/∂q̇ at that q̈ in all directions at once; then the same factors
/// solve M Z = −∂τ/∂x, four columns a vector operation, and M X = I for M⁻¹.
pub fn forward_dynamics_derivatives_body(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let n = d.dof;
    let statements = factor_and_solve(d, rt, Form::Scalar);
    let xs = (0..n).map(|i| format_ident!("x_{}", i));
    let tangents = arith_body(
        &d.graph,
        &Out::Tuple(vec![
            Out::matrix(&d.tau_dq_dir),
            Out::matrix(&d.tau_dqd_dir),
        ]),
        rt,
        Lanes::Tangent,
    );
    let lanes = crate::derivation::DIRECTIONS;
    let groups = n.div_ceil(lanes);
    let mut solves = TokenStream::new();
    let mut solved = |name: &str, rhs: &dyn Fn(usize, usize) -> Option<TokenStream>| {
        (0..groups)
            .map(|g| {
                let b: Vec<_> = (0..n).map(|i| rhs(i, g)).collect();
                solve_group(&format!("{name}{g}"), &b, &mut solves)
            })
            .collect::<Vec<_>>()
    };
    let dq = solved("q", &|i, g| Some(quote!(tau_dq[#i][#g])));
    let dqd = solved("v", &|i, g| Some(quote!(tau_dqd[#i][#g])));
    let inv = solved("m", &|i, g| {
        (i / lanes == g).then(|| {
            let k = i % lanes;
            quote!(e[#k])
        })
    });
    let (dq, dqd, inv) = (
        group_matrix(&dq, n, true, rt),
        group_matrix(&dqd, n, true, rt),
        group_matrix(&inv, n, false, rt),
    );
    quote! {
        #statements
        let qdd = [#(#xs),*];
        let (tau_dq, tau_dqd) = { #tangents };
        // The identity's columns, opaque to the optimiser as the derivative seeds are.
        let e = ::core::hint::black_box(unsafe { <T as #rt::__private::Tangent>::units() });
        #solves
        (#dq, #dqd, #inv)
    }
}

/// The body of a floating robot's `forward_dynamics`: M's lower triangle and h from one graph
/// pass, then M = Lᵀ D L factorised from the last coordinate to the first and the solve, both
/// skipping M's structural zeros. In the tree's order (parents first, the base's six first)
/// eliminating from the leaves creates no fill-in: row k couples only k's ancestors, which are
/// coupled among themselves (Featherstone's LTDL, RBDA §6.5). A humanoid's M is mostly zeros
/// between its limbs, and the dense LDLᵀ from the base down would fill them all.
pub fn sparse_forward_dynamics_body(
    d: &Derivation,
    rt: &TokenStream,
    seeds: &[Vec<crate::expr::Id>],
) -> TokenStream {
    let n = d.dof;
    let mut ids = Vec::new();
    let mut names = Vec::new();
    // h[i][j], j ≤ i: the current name of the working entry, None where it is zero.
    let mut h: Vec<Vec<Option<Ident>>> = vec![vec![None; n]; n];
    for i in 0..n {
        for j in 0..=i {
            if !d.graph.is_zero(d.mass[i][j]) {
                ids.push(d.mass[i][j]);
                names.push(m(i, j));
                h[i][j] = Some(m(i, j));
            }
        }
    }
    ids.extend(&d.bias);
    names.extend((0..n).map(|i| format_ident!("h_{}", i)));
    let values = super::schedule::lanes_body(&d.graph, &Out::vector(&ids), rt, seeds);
    let mut out = quote!(let [#(#names),*] = { #values };);
    // l[k][i] (i < k): L's entries, None where zero.
    let mut l: Vec<Vec<Option<Ident>>> = vec![vec![None; n]; n];
    for k in (0..n).rev() {
        let hkk = h[k][k].clone().expect("M's diagonal is not zero");
        let dk = dinv(k);
        out.extend(quote!(let #dk = 1.0 / #hkk;));
        let row: Vec<(usize, Ident)> = (0..k)
            .filter_map(|i| h[k][i].clone().map(|x| (i, x)))
            .collect();
        for &(i, ref hki) in &row {
            // H_ij −= H_ki H_kj / H_kk for j ≤ i: with a = H_ki / H_kk, H_ij −= a H_kj.
            let a = format_ident!("a_{}_{}", k, i);
            out.extend(quote!(let #a = #hki * #dk;));
            for (j, hkj) in row.iter().filter(|(j, _)| *j <= i) {
                let name = format_ident!("w_{}_{}_{}", k, i, j);
                let value = match &h[i][*j] {
                    Some(prev) => quote!(#prev - #a * #hkj),
                    None => quote!(-(#a * #hkj)),
                };
                out.extend(quote!(let #name = #value;));
                h[i][*j] = Some(name);
            }
            l[k][i] = Some(a);
        }
    }
    // Lᵀ y = τ − h from the last entry up, D z = y, L x = z from the first down.
    for i in (0..n).rev() {
        let (yi, bi) = (format_ident!("y_{}", i), format_ident!("h_{}", i));
        let terms: Vec<TokenStream> = (i + 1..n)
            .filter_map(|k| l[k][i].as_ref().map(|lki| (k, lki)))
            .map(|(k, lki)| {
                let yk = format_ident!("y_{}", k);
                quote!(#lki * #yk)
            })
            .collect();
        let r = minus_sum(quote!(tau[#i] - #bi), terms);
        out.extend(quote!(let #yi = #r;));
    }
    for i in 0..n {
        let (xi, yi, di) = (format_ident!("x_{}", i), format_ident!("y_{}", i), dinv(i));
        let terms: Vec<TokenStream> = (0..i)
            .filter_map(|j| l[i][j].as_ref().map(|lij| (j, lij)))
            .map(|(j, lij)| {
                let xj = format_ident!("x_{}", j);
                quote!(#lij * #xj)
            })
            .collect();
        let x = minus_sum(quote!(#yi * #di), terms);
        out.extend(quote!(let #xi = #x;));
    }
    let xs = (0..n).map(|i| format_ident!("x_{}", i));
    quote! {
        #out
        [#(#xs),*]
    }
}
