//! Straight-line linear algebra for the forward dynamics: an unrolled LDLᵀ factorisation of
//! the generated M and the solve M q̈ = τ − h, every entry a named `let`.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::emit::Lanes;
use super::emit::Out;
use super::schedule::lanes_body;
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

/// Forward and back substitution of L D Lᵀ x = r, r_i = τ_i − h_i; returns `[x_0, ...]`, as
/// lane arrays when `x8`.
fn substitute(n: usize, x8: bool) -> TokenStream {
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
    let xs = (0..n).map(|i| format_ident!("x_{}", i));
    out.extend(if x8 {
        quote!([#(#xs.to_array()),*])
    } else {
        quote!([#(#xs),*])
    });
    out
}

/// The body of `forward_dynamics` (or, with `x8`, of `forward_dynamics_x8` on lanes): M's lower
/// triangle and h from one graph pass, then LDLᵀ.
pub fn forward_dynamics_body(d: &Derivation, rt: &TokenStream, x8: bool) -> TokenStream {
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
    let lanes = if x8 { Lanes::X8 } else { Lanes::One };
    let values = lanes_body(&d.graph, &Out::vector(&ids), rt, lanes);
    let (fact, solve) = (factorise(n), substitute(n, x8));
    quote! {
        let [#(#names),*] = { #values };
        #fact
        #solve
    }
}
