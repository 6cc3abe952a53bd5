//! Straight-line linear algebra for the forward dynamics: an unrolled LDLᵀ factorisation of
//! the generated M (by blocks of three coordinates for q̈, by entries where the derivatives
//! reuse its factors) and the solve M q̈ = τ − h, every entry a named `let`.

use std::ops::Range;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::emit::Lanes;
use super::emit::{lane_cells, plain_cells, Out};
use super::schedule::{arith_body, arith_body_given_trig, joint_trig, reg_body, Reg};
use crate::derivation::Derivation;
use crate::expr::{Id, Var};

fn m(i: usize, j: usize) -> Ident {
    format_ident!("m_{}_{}", i, j)
}
fn l(i: usize, j: usize) -> Ident {
    format_ident!("l_{}_{}", i, j)
}
fn dinv(j: usize) -> Ident {
    format_ident!("dinv_{}", j)
}
fn u(i: usize, j: usize) -> Ident {
    format_ident!("u_{}_{}", i, j)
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
            let (ljk, ujk) = (l(j, k), u(j, k));
            quote!(#ljk * #ujk)
        });
        let d = minus_sum(quote!(#mjj), terms.collect());
        let dj = dinv(j);
        out.extend(quote!(let #dj = 1.0 / (#d);));
        for i in j + 1..n {
            let mij = m(i, j);
            let terms = (0..j).map(|k| {
                let (lik, ujk) = (l(i, k), u(j, k));
                quote!(#lik * #ujk)
            });
            let num = minus_sum(quote!(#mij), terms.collect());
            let (uij, lij) = (u(i, j), l(i, j));
            out.extend(quote!(let #uij = #num; let #lij = #uij * #dj;));
        }
    }
    out
}

/// `let y_i = τ_i − h_i − Σ_k l_ik y_k;`, k over the earlier coordinates L couples to i.
fn forward_row(i: usize, earlier: Range<usize>) -> TokenStream {
    let (yi, hi) = (format_ident!("y_{}", i), format_ident!("h_{}", i));
    let terms = earlier.map(|k| {
        let (lik, yk) = (l(i, k), format_ident!("y_{}", k));
        quote!(#lik * #yk)
    });
    let r = minus_sum(quote!(tau[#i] - #hi), terms.collect());
    quote!(let #yi = #r;)
}

/// `let x_i = first − Σ_k l_ki x_k;`, k over the later coordinates L couples to i.
fn back_row(i: usize, first: TokenStream, later: Range<usize>) -> TokenStream {
    let terms = later.map(|k| {
        let (lki, xk) = (l(k, i), format_ident!("x_{}", k));
        quote!(#lki * #xk)
    });
    let (xi, x) = (format_ident!("x_{}", i), minus_sum(first, terms.collect()));
    quote!(let #xi = #x;)
}

/// Forward and back substitution of L D Lᵀ x = r, r_i = τ_i − h_i, as `let x_i`.
fn substitute(n: usize) -> TokenStream {
    let mut out = TokenStream::new();
    for i in 0..n {
        out.extend(forward_row(i, 0..i));
    }
    for i in (0..n).rev() {
        let (yi, di) = (format_ident!("y_{}", i), dinv(i));
        out.extend(back_row(i, quote!(#yi * #di), i + 1..n));
    }
    out
}

/// The blocks of [`factorise_blocks`]: consecutive coordinates, three at a time.
fn blocks(n: usize) -> Vec<Range<usize>> {
    (0..n).step_by(BLOCK).map(|a| a..n.min(a + BLOCK)).collect()
}

/// The size of [`factorise_blocks`]'s diagonal blocks.
const BLOCK: usize = 3;

/// `name_a_b` of a symmetric block's lower triangle, for either order of a and b.
fn sym(name: &str, a: usize, b: usize) -> Ident {
    format_ident!("{}_{}_{}", name, a.max(b), a.min(b))
}

/// Block L D Lᵀ of M with D's blocks of [`BLOCK`] coordinates, each inverted by its cofactors:
/// one division a block, where [`factorise`] takes one a coordinate, each waiting on the one
/// before through the whole elimination (the chain that bounds a short forward dynamics). For
/// block k: S = M_kk − Σ_j L_kj U_kjᵀ, `di` = S⁻¹; for each later row r, U_rk = M_rk − Σ_j L_rj
/// U_kjᵀ and L_rk = U_rk S⁻¹ (U = L D, so that each term costs one product).
fn factorise_blocks(n: usize) -> TokenStream {
    let blocks = blocks(n);
    let mut out = TokenStream::new();
    for (k, bk) in blocks.iter().enumerate() {
        let before = 0..bk.start;
        // S's lower triangle.
        for a in bk.clone() {
            for b in bk.start..=a {
                let terms = before.clone().map(|c| {
                    let (lac, ubc) = (l(a, c), u(b, c));
                    quote!(#lac * #ubc)
                });
                let (sab, mab) = (format_ident!("s_{}_{}", a, b), m(a, b));
                let v = minus_sum(quote!(#mab), terms.collect());
                out.extend(quote!(let #sab = #v;));
            }
        }
        out.extend(inverse(bk.clone()));
        for r in blocks[k + 1..].iter().flat_map(|b| b.clone()) {
            for a in bk.clone() {
                let terms = before.clone().map(|c| {
                    let (lrc, uac) = (l(r, c), u(a, c));
                    quote!(#lrc * #uac)
                });
                let (ura, mra) = (u(r, a), m(r, a));
                let v = minus_sum(quote!(#mra), terms.collect());
                out.extend(quote!(let #ura = #v;));
            }
            for a in bk.clone() {
                let terms = bk.clone().map(|b| {
                    let (urb, dba) = (u(r, b), sym("di", b, a));
                    quote!(#urb * #dba)
                });
                let lra = l(r, a);
                out.extend(quote!(let #lra = #(#terms)+*;));
            }
        }
    }
    out
}

/// `di` = S⁻¹ of one symmetric block of one to three coordinates (`s`'s lower triangle), by
/// its cofactors over its determinant.
fn inverse(b: Range<usize>) -> TokenStream {
    let i: Vec<usize> = b.collect();
    let s = |a: usize, b: usize| sym("s", i[a], i[b]);
    let di = |a: usize, b: usize| sym("di", i[a], i[b]);
    let det = format_ident!("idet_{}", i[0]);
    match i.len() {
        1 => {
            let (d, s) = (di(0, 0), s(0, 0));
            quote!(let #d = 1.0 / (#s);)
        }
        2 => {
            let (s00, s10, s11) = (s(0, 0), s(1, 0), s(1, 1));
            let (d00, d10, d11) = (di(0, 0), di(1, 0), di(1, 1));
            quote! {
                let #det = 1.0 / (#s00 * #s11 - #s10 * #s10);
                let #d00 = #s11 * #det;
                let #d10 = -(#s10 * #det);
                let #d11 = #s00 * #det;
            }
        }
        _ => {
            let (a, b, c) = (s(0, 0), s(1, 0), s(2, 0));
            let (d, e, f) = (s(1, 1), s(2, 1), s(2, 2));
            let cof = |r: usize, q: usize| format_ident!("cof_{}_{}", i[r], i[q]);
            let (c00, c10, c20, c11, c21, c22) = (
                cof(0, 0),
                cof(1, 0),
                cof(2, 0),
                cof(1, 1),
                cof(2, 1),
                cof(2, 2),
            );
            let (d00, d10, d20, d11, d21, d22) =
                (di(0, 0), di(1, 0), di(2, 0), di(1, 1), di(2, 1), di(2, 2));
            quote! {
                let #c00 = #d * #f - #e * #e;
                let #c10 = #c * #e - #b * #f;
                let #c20 = #b * #e - #c * #d;
                let #c11 = #a * #f - #c * #c;
                let #c21 = #b * #c - #a * #e;
                let #c22 = #a * #d - #b * #b;
                let #det = 1.0 / (#a * #c00 + #b * #c10 + #c * #c20);
                let #d00 = #c00 * #det;
                let #d10 = #c10 * #det;
                let #d20 = #c20 * #det;
                let #d11 = #c11 * #det;
                let #d21 = #c21 * #det;
                let #d22 = #c22 * #det;
            }
        }
    }
}

/// Forward and back substitution of [`factorise_blocks`]' L D Lᵀ x = r, r_i = τ_i − h_i:
/// y = L⁻¹ r, z = D⁻¹ y a block at a time, x = L⁻ᵀ z, as `let x_i`.
fn substitute_blocks(n: usize) -> TokenStream {
    let blocks = blocks(n);
    let mut out = TokenStream::new();
    for b in &blocks {
        for a in b.clone() {
            out.extend(forward_row(a, 0..b.start));
        }
    }
    for b in blocks.iter().rev() {
        for a in b.clone() {
            let z = b.clone().map(|c| {
                let (dac, yc) = (sym("di", a, c), format_ident!("y_{}", c));
                quote!(#dac * #yc)
            });
            out.extend(back_row(a, quote!(#(#z)+*), b.end..n));
        }
    }
    out
}

/// How the forward dynamics solves M q̈ = τ − h once M and h are named.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Solve {
    /// [`factorise`] and [`substitute`]: the factors `l` and `dinv` that the derivatives' solves
    /// reuse.
    Ldlt,
    /// [`factorise_blocks`] and [`substitute_blocks`]: q̈ alone, by a shorter chain.
    Blocks,
}

/// M's lower triangle and h from one graph pass, the LDLᵀ factors, and q̈ as `x_0 ..`, with
/// `sin_q` and `cos_q` bound by the caller.
fn factor_and_solve_given_trig(d: &Derivation, rt: &TokenStream) -> TokenStream {
    factor_and_solve_with(d, &d.mass, &d.bias, rt, Form::Scalar, Solve::Ldlt, false)
}

/// [`factor_and_solve_given_trig`] with the given M and h (the θ-argument ones, or the nominal)
/// and solve, the body binding `sin_q` and `cos_q` itself where `trig`.
fn factor_and_solve_with(
    d: &Derivation,
    mass: &[Vec<Id>],
    bias: &[Id],
    rt: &TokenStream,
    form: Form,
    how: Solve,
    trig: bool,
) -> TokenStream {
    let n = d.dof;
    let mut ids = Vec::new();
    let mut names = Vec::new();
    for i in 0..n {
        for j in 0..=i {
            ids.push(mass[i][j]);
            names.push(m(i, j));
        }
    }
    ids.extend(bias);
    names.extend((0..n).map(|i| format_ident!("h_{}", i)));
    let out = Out::vector(&ids);
    let values = match form {
        Form::Scalar if trig => arith_body(&d.graph, &out, rt, Lanes::One),
        Form::Scalar => arith_body_given_trig(&d.graph, &out, rt, Lanes::One),
        Form::Lanes => arith_body(&d.graph, &out, rt, Lanes::X8),
        Form::Zmm8 => reg_body(&d.graph, &out, rt, Lanes::X8, Reg::Zmm8),
        Form::Ymm4 => reg_body(&d.graph, &out, rt, Lanes::X8, Reg::Ymm4),
    };
    let (fact, solve) = match how {
        Solve::Ldlt => (factorise(n), substitute(n)),
        Solve::Blocks => (factorise_blocks(n), substitute_blocks(n)),
    };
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
    /// The batched forms' AVX2 variant, on `Ymm4` registers.
    Ymm4,
}

/// The body of `forward_dynamics` (or of `forward_dynamics_x8` on lanes): M's lower triangle
/// and h from one graph pass, then the block LDLᵀ.
pub fn forward_dynamics_body(d: &Derivation, rt: &TokenStream, form: Form) -> TokenStream {
    let statements = factor_and_solve_with(d, &d.mass, &d.bias, rt, form, Solve::Blocks, true);
    let xs = (0..d.dof).map(|i| format_ident!("x_{}", i));
    let result = match form {
        Form::Scalar => quote!([#(#xs),*]),
        Form::Lanes | Form::Zmm8 | Form::Ymm4 => quote!([#(#xs.to_array()),*]),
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

/// An `n × n` matrix, row-major, from solved groups: entry (i, j) is the lane `cells[j]` of
/// the groups `used` (as [`lane_cells`] or [`plain_cells`] give them) of x_i, negated when
/// `negate`.
fn group_matrix(
    groups: &[Vec<Option<Ident>>],
    (used, cells): &(Vec<usize>, Vec<(usize, usize)>),
    n: usize,
    negate: bool,
    rt: &TokenStream,
) -> TokenStream {
    let rows = (0..n).map(|i| {
        let names: Vec<Ident> = (0..used.len()).map(|g| format_ident!("g{}", g)).collect();
        let values = used.iter().map(|&g| match &groups[g][i] {
            Some(v) if negate => quote!(#rt::__private::Tangent::to_array(-#v)),
            Some(v) => quote!(#rt::__private::Tangent::to_array(#v)),
            None => quote!([0.0f64; 4]),
        });
        let cells = cells.iter().map(|&(g, k)| {
            let g = &names[g];
            quote!(#g[#k])
        });
        quote!({ let (#(#names,)*) = (#(#values,)*); [#(#cells),*] })
    });
    quote!([#(#rows),*])
}

/// The body of `forward_dynamics_nominal`: [`forward_dynamics_body`]'s, from M and h with the
/// nominal θ folded in.
pub fn forward_dynamics_nominal_body(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let statements = factor_and_solve_with(
        d,
        &d.nominal_mass,
        &d.nominal_bias,
        rt,
        Form::Scalar,
        Solve::Blocks,
        true,
    );
    let xs = (0..d.dof).map(|i| format_ident!("x_{}", i));
    quote! {
        #statements
        [#(#xs),*]
    }
}

/// The body of `forward_dynamics_derivatives`, generic over the tangent type `T`: q̈ from M, h
/// and LDLᵀ; ∂τ/∂q and ∂τ/∂q̇ at that q̈ in all directions at once; then the same factors
/// solve M Z = −∂τ/∂x, four columns a vector operation, and M X = I for M⁻¹. Both passes take
/// their sines from one run of the kernel: measured on a Zen 5, a second run cost the Panda's
/// body 3 KB of code (of 43) and 8 % of its time.
pub fn forward_dynamics_derivatives_body(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let n = d.dof;
    let mut mass_bias: Vec<Id> = (0..n).flat_map(|i| d.mass[i][..=i].to_vec()).collect();
    mass_bias.extend(&d.bias);
    let derivatives = Out::matrix(&d.tau_dx_dir);
    let trig = joint_trig(&d.graph, &[&Out::vector(&mass_bias), &derivatives], rt);
    let statements = factor_and_solve_given_trig(d, rt);
    let xs = (0..n).map(|i| format_ident!("x_{}", i));
    let tangents = arith_body_given_trig(&d.graph, &derivatives, rt, Lanes::Tangent);
    let lanes = crate::derivation::DIRECTIONS;
    let mut solves = TokenStream::new();
    let mut solved =
        |name: &str, groups: usize, rhs: &dyn Fn(usize, usize) -> Option<TokenStream>| {
            (0..groups)
                .map(|g| {
                    let b: Vec<_> = (0..n).map(|i| rhs(i, g)).collect();
                    solve_group(&format!("{name}{g}"), &b, &mut solves)
                })
                .collect::<Vec<_>>()
        };
    let dx = solved("x", d.dx_groups.len(), &|i, g| Some(quote!(tau_dx[#i][#g])));
    let inv = solved("m", n.div_ceil(lanes), &|i, g| {
        (i / lanes == g).then(|| {
            let k = i % lanes;
            quote!(e[#k])
        })
    });
    let cells = |var| lane_cells(&d.dx_groups, n, var);
    let (dq, dqd, inv) = (
        group_matrix(&dx, &cells(Var::Q), n, true, rt),
        group_matrix(&dx, &cells(Var::Qd), n, true, rt),
        group_matrix(&inv, &plain_cells(n, lanes), n, false, rt),
    );
    quote! {
        #trig
        #statements
        let qdd = [#(#xs),*];
        let tau_dx = { #tangents };
        // The identity's columns, opaque to the optimiser as the derivative seeds are.
        let e = ::core::hint::black_box(unsafe { <T as #rt::__private::Tangent>::units() });
        #solves
        (#dq, #dqd, #inv)
    }
}

/// The body of a floating robot's `forward_dynamics`: M's lower triangle and h from one graph
/// pass, then M = Lᵀ D L factorised from the last coordinate to the first and the solve
/// ([`packed_ltdl`]). In the tree's order (parents first, the base's six first) eliminating
/// from the leaves creates no fill-in: row k couples only k's ancestors, which are coupled
/// among themselves (Featherstone's LTDL, RBDA §6.5). A humanoid's M is mostly zeros between
/// its limbs, and the dense LDLᵀ from the base down would fill them all.
pub fn sparse_forward_dynamics_body(
    d: &Derivation,
    rt: &TokenStream,
    seeds: &[Vec<crate::expr::Id>],
) -> TokenStream {
    let n = d.dof;
    let mut ids = Vec::new();
    let mut names = Vec::new();
    // h[i][j], j ≤ i: the name of M's entry, None where it is zero.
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
    out.extend(packed_ltdl(&PackedRows::of(&h), &h, rt));
    out
}

/// The rows of M's lower triangle packed for [`packed_ltdl`]: row k holds M_kj for k's
/// ancestors j (parents first), then M_kk, then zeros to a multiple of four entries.
struct PackedRows {
    /// Each coordinate's ancestors, ascending: the chain of its parents.
    ancestors: Vec<Vec<usize>>,
    /// Where each row starts.
    offset: Vec<usize>,
    /// All rows' entries.
    len: usize,
}

impl PackedRows {
    /// The rows by M's elimination tree: eliminating from the last coordinate, k's parent is
    /// the last entry left of its diagonal, counting the fill-in of the coordinates after it
    /// (for a robot's tree, the parent joint; the base's six coordinates fill into a chain).
    /// Each row's entries then lie on its chain of parents, the only entries its elimination
    /// updates (RBDA §6.5); the chain's entries that M has as zeros are packed as zeros.
    fn of(h: &[Vec<Option<Ident>>]) -> PackedRows {
        let n = h.len();
        let mut pattern: Vec<Vec<bool>> = (0..n)
            .map(|k| (0..k).map(|j| h[k][j].is_some()).collect())
            .collect();
        let mut parent = vec![None; n];
        for k in (0..n).rev() {
            if let Some(p) = (0..k).rev().find(|&j| pattern[k][j]) {
                parent[k] = Some(p);
                for j in 0..p {
                    if pattern[k][j] {
                        pattern[p][j] = true;
                    }
                }
            }
        }
        let mut ancestors: Vec<Vec<usize>> = Vec::with_capacity(n);
        for p in &parent {
            let chain = p.map_or_else(Vec::new, |p| {
                let mut c = ancestors[p].clone();
                c.push(p);
                c
            });
            ancestors.push(chain);
        }
        let mut offset = Vec::with_capacity(n);
        let mut len = 0;
        for a in &ancestors {
            offset.push(len);
            len += Self::padded(a.len());
        }
        PackedRows {
            ancestors,
            offset,
            len,
        }
    }

    /// The entries of a row of `depth` ancestors: its `depth + 1` rounded up to four.
    fn padded(depth: usize) -> usize {
        (depth + 1).div_ceil(4) * 4
    }
}

/// Featherstone's LTDL (RBDA §6.5) on packed rows, then the solve. Eliminating coordinate k
/// updates each ancestor i's row by a multiple of the start of k's: i's ancestors are the first
/// of k's, so the update is one contiguous span, a few vector operations of `T`. The spans run
/// to the end of i's chunk, past its diagonal, into its padding, which no step reads as an
/// entry. Against the scalar elimination it replaced (one `let` per updated entry), the G1's
/// AVX2 forward dynamics went from 15 805 to 12 589 instructions, 104 to 85 KB of code and
/// 2627 to 2183 ns (Zen 3): a body this large runs at the speed its code is fetched.
fn packed_ltdl(rows: &PackedRows, h: &[Vec<Option<Ident>>], rt: &TokenStream) -> TokenStream {
    let len = rows.len;
    let cells = packed_cells(rows, h);
    let elimination = eliminate(rows, rt);
    let solve = substitute_packed(rows);
    quote! {
        let mut r: [f64; #len] = [#(#cells),*];
        let mut l = [0.0f64; #len];
        #elimination
        #solve
    }
}

/// The packed rows' entries: M's names, and zeros where M has none or for padding.
fn packed_cells(rows: &PackedRows, h: &[Vec<Option<Ident>>]) -> Vec<TokenStream> {
    let mut cells = vec![quote!(0.0); rows.len];
    for (k, anc) in rows.ancestors.iter().enumerate() {
        let o = rows.offset[k];
        for (p, &j) in anc.iter().enumerate() {
            if let Some(m) = &h[k][j] {
                cells[o + p] = quote!(#m);
            }
        }
        let diag = h[k][k].as_ref().expect("M's diagonal is not zero");
        cells[o + anc.len()] = quote!(#diag);
    }
    cells
}

/// From the last coordinate to the first: 1/D_k, row k of L (`l`), and each ancestor's row
/// updated by its span of row k.
fn eliminate(rows: &PackedRows, rt: &TokenStream) -> TokenStream {
    let len = rows.len;
    let mut out = TokenStream::new();
    for (k, anc) in rows.ancestors.iter().enumerate().rev() {
        let o = rows.offset[k];
        let dk = dinv(k);
        let (diag, chunks) = (o + anc.len(), anc.len().div_ceil(4));
        out.extend(quote! {
            let #dk = 1.0 / r[#diag];
            // SAFETY (here and below): the body runs only where the CPU runs `T`'s instructions.
            unsafe { #rt::__private::ltdl_scale::<T, #len>(&r, &mut l, #o, #chunks, #dk) };
        });
        for (p, &i) in anc.iter().enumerate().rev() {
            let (at, dst, chunks) = (o + p, rows.offset[i], PackedRows::padded(p) / 4);
            out.extend(quote! {
                unsafe { #rt::__private::ltdl_update::<T, #len>(&mut r, #dst, #o, #chunks, l[#at]) };
            });
        }
    }
    out
}

/// Lᵀ y = τ − h from the last entry up, D z = y, L x = z from the first down; then x.
fn substitute_packed(rows: &PackedRows) -> TokenStream {
    let n = rows.ancestors.len();
    let mut out = TokenStream::new();
    // Where each coordinate is an ancestor: (descendant, entry of L).
    let mut below: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (k, anc) in rows.ancestors.iter().enumerate() {
        for (p, &i) in anc.iter().enumerate() {
            below[i].push((k, rows.offset[k] + p));
        }
    }
    for i in (0..n).rev() {
        let (yi, bi) = (format_ident!("y_{}", i), format_ident!("h_{}", i));
        let terms = below[i].iter().map(|&(k, at)| {
            let yk = format_ident!("y_{}", k);
            quote!(l[#at] * #yk)
        });
        let value = minus_sum(quote!(tau[#i] - #bi), terms.collect());
        out.extend(quote!(let #yi = #value;));
    }
    for (i, anc) in rows.ancestors.iter().enumerate() {
        let (xi, yi, di) = (format_ident!("x_{}", i), format_ident!("y_{}", i), dinv(i));
        let o = rows.offset[i];
        let terms = anc.iter().enumerate().map(|(p, &j)| {
            let (at, xj) = (o + p, format_ident!("x_{}", j));
            quote!(l[#at] * #xj)
        });
        let x = minus_sum(quote!(#yi * #di), terms.collect());
        out.extend(quote!(let #xi = #x;));
    }
    let xs = (0..n).map(|i| format_ident!("x_{}", i));
    out.extend(quote!([#(#xs),*]));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `h` with an entry where `nonzero(i, j)`, j ≤ i.
    fn pattern(n: usize, nonzero: impl Fn(usize, usize) -> bool) -> Vec<Vec<Option<Ident>>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (j <= i && nonzero(i, j)).then(|| m(i, j)))
                    .collect()
            })
            .collect()
    }

    /// A floating base's block has the zeros of m·E and [c]× (linear first); two limbs of one
    /// joint each hang from the base. Their elimination fills the base block, whose six
    /// coordinates become a chain, and neither limb is the other's ancestor.
    #[test]
    fn rows_follow_the_elimination_tree() {
        let base = |i: usize, j: usize| match (i, j) {
            (i, j) if i == j => true,
            (0..=2, 0..=2) => false,
            (3..=5, 0..=2) => i - 3 != j,
            _ => true,
        };
        let h = pattern(8, |i, j| if i < 6 { base(i, j) } else { j < 6 || j == i });
        let rows = PackedRows::of(&h);
        for k in 0..6 {
            assert_eq!(
                rows.ancestors[k],
                (0..k).collect::<Vec<_>>(),
                "base coordinate {k}"
            );
        }
        assert_eq!(rows.ancestors[6], (0..6).collect::<Vec<_>>());
        assert_eq!(rows.ancestors[7], (0..6).collect::<Vec<_>>());
        assert_eq!(rows.offset, [0, 4, 8, 12, 16, 24, 32, 40]);
        assert_eq!(rows.len, 48);
    }

    /// Two branches below a common joint: each row's nonzeros lie on its chain of parents,
    /// and a parent's chain is the start of its child's (what makes each update one span).
    #[test]
    fn chains_hold_every_entry_and_nest() {
        // 0 is the root; 1, 2 a branch on 0; 3, 4 another on 0; M[4][0] is a zero.
        let parent = [None, Some(0), Some(1), Some(0), Some(3)];
        let ancestor = |i: usize, j: usize| {
            let mut a = parent[i];
            while let Some(p) = a {
                if p == j {
                    return true;
                }
                a = parent[p];
            }
            false
        };
        let h = pattern(5, |i, j| i == j || (ancestor(i, j) && (i, j) != (4, 0)));
        let rows = PackedRows::of(&h);
        assert_eq!(
            rows.ancestors,
            [vec![], vec![0], vec![0, 1], vec![0], vec![0, 3]]
        );
        for (k, chain) in rows.ancestors.iter().enumerate() {
            for (p, &i) in chain.iter().enumerate() {
                assert_eq!(rows.ancestors[i], chain[..p], "the chain of {i} in {k}'s");
            }
        }
    }
}
