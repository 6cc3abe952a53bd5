//! Straight-line Rust from the expression graph: every node used more than once becomes one
//! `let`, in the graph's topological order; no loops, branches, allocation or panics.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derivation::Derivation;
use crate::expr::{Graph, Id, Node, Var};
use crate::model::{JointKind, Model};

/// The shape of a generated function's return value.
pub enum Out {
    Scalar(Id),
    Array(Vec<Out>),
    /// `<runtime>::Pose { rotation, translation }`.
    Pose([[Id; 3]; 3], [Id; 3]),
}

impl Out {
    fn ids(&self, acc: &mut Vec<Id>) {
        match self {
            Out::Scalar(id) => acc.push(*id),
            Out::Array(items) => items.iter().for_each(|o| o.ids(acc)),
            Out::Pose(r, t) => {
                acc.extend(r.iter().flatten());
                acc.extend(t);
            }
        }
    }

    pub fn vector(ids: &[Id]) -> Out {
        Out::Array(ids.iter().map(|&i| Out::Scalar(i)).collect())
    }

    pub fn matrix(rows: &[Vec<Id>]) -> Out {
        Out::Array(rows.iter().map(|r| Out::vector(r)).collect())
    }
}

const ADD: u8 = 1;
const MUL: u8 = 2;
const UNARY: u8 = 3;
const ATOM: u8 = 4;
/// Single-use subexpressions nested deeper than this get a `let` of their own, which keeps
/// the emitted expressions readable and rustc's recursion shallow.
const MAX_INLINE_DEPTH: u32 = 32;

struct Emitter<'g> {
    graph: &'g Graph,
    /// The path of the runtime crate that defines `Pose`.
    rt: &'g TokenStream,
    /// Name of each bound node.
    names: Vec<Option<proc_macro2::Ident>>,
}

fn strip_neg(graph: &Graph, id: Id) -> Id {
    match graph.node(id) {
        Node::Neg(x) => x,
        _ => id,
    }
}

fn render_var(v: Var) -> TokenStream {
    {
        let (name, i) = match v {
            Var::Q(i) => ("q", i),
            Var::Qd(i) => ("qd", i),
            Var::Qdd(i) => ("qdd", i),
            Var::V(i) => ("v", i),
            Var::A(i) => ("a", i),
            Var::Theta(i) => ("theta", i),
        };
        let name = format_ident!("{}", name);
        let i = Literal::usize_unsuffixed(i as usize);
        quote!(#name[#i])
    }
}

impl Emitter<'_> {
    fn operand(&self, id: Id, min: u8) -> TokenStream {
        let (ts, prec) = self.render(id);
        if prec < min {
            quote!((#ts))
        } else {
            ts
        }
    }

    fn render(&self, id: Id) -> (TokenStream, u8) {
        if let Some(name) = &self.names[id.index()] {
            return (quote!(#name), ATOM);
        }
        let g = self.graph;
        match g.node(id) {
            Node::Const(bits) => {
                let x = f64::from_bits(bits);
                let lit = Literal::f64_unsuffixed(x.abs());
                if x < 0.0 {
                    (quote!(-#lit), UNARY)
                } else {
                    (quote!(#lit), ATOM)
                }
            }
            Node::Var(v) => (render_var(v), ATOM),
            Node::Sin(x) => {
                let x = self.operand(x, ATOM);
                (quote!(#x.sin()), ATOM)
            }
            Node::Cos(x) => {
                let x = self.operand(x, ATOM);
                (quote!(#x.cos()), ATOM)
            }
            Node::Neg(x) => {
                let x = self.operand(x, ATOM);
                (quote!(-#x), UNARY)
            }
            Node::Add(a, b) => {
                let (na, nb) = (g.node(a), g.node(b));
                match (na, nb) {
                    (_, Node::Neg(y)) if !matches!(na, Node::Neg(_)) => {
                        let l = self.operand(a, ADD);
                        let r = self.operand(y, ADD + 1);
                        (quote!(#l - #r), ADD)
                    }
                    (Node::Neg(x), _) => {
                        let l = self.operand(b, ADD);
                        let r = self.operand(x, ADD + 1);
                        (quote!(#l - #r), ADD)
                    }
                    _ => {
                        let l = self.operand(a, ADD);
                        let r = self.operand(b, ADD + 1);
                        (quote!(#l + #r), ADD)
                    }
                }
            }
            Node::Mul(a, b) => {
                let l = self.operand(a, MUL);
                let r = self.operand(b, MUL + 1);
                (quote!(#l * #r), MUL)
            }
        }
    }

    fn out(&self, out: &Out) -> TokenStream {
        match out {
            Out::Scalar(id) => self.render(*id).0,
            Out::Array(items) => {
                let items = items.iter().map(|o| self.out(o));
                quote!([#(#items),*])
            }
            Out::Pose(r, t) => {
                let rows = r.iter().map(|row| {
                    let row = row.iter().map(|&x| self.render(x).0);
                    quote!([#(#row),*])
                });
                let t = t.iter().map(|&x| self.render(x).0);
                let rt = self.rt;
                quote!(#rt::Pose { rotation: [#(#rows),*], translation: [#(#t),*] })
            }
        }
    }
}

/// The body of one function: `let`s for shared nodes, then the return expression.
pub fn function_body(graph: &Graph, out: &Out, rt: &TokenStream) -> TokenStream {
    let mut roots = Vec::new();
    out.ids(&mut roots);
    let order = graph.reachable(&roots);
    let mut uses = vec![0u32; graph.len()];
    // A negation is rendered in place, so a use of −x is a use of x.
    for &id in &order {
        if matches!(graph.node(id), Node::Neg(_)) {
            continue;
        }
        for o in graph.operands(id) {
            uses[strip_neg(graph, o).index()] += 1;
        }
    }
    for &r in &roots {
        uses[strip_neg(graph, r).index()] += 1;
    }
    let mut names: Vec<Option<proc_macro2::Ident>> = vec![None; graph.len()];
    let mut depth = vec![0u32; graph.len()];
    let mut lets = Vec::new();
    let mut counter = 0usize;
    let mut emitted_trig: Vec<Id> = Vec::new();
    for &id in &order {
        let node = graph.node(id);
        let d = graph
            .operands(id)
            .map(|o| {
                if names[o.index()].is_some() {
                    0
                } else {
                    depth[o.index()]
                }
            })
            .max()
            .map_or(0, |m| m + 1);
        depth[id.index()] = d;
        let bind = match node {
            Node::Const(_) | Node::Var(_) | Node::Neg(_) => false,
            Node::Sin(_) | Node::Cos(_) => true,
            _ => uses[id.index()] > 1 || d > MAX_INLINE_DEPTH,
        };
        if !bind {
            continue;
        }
        let trig_joint = match node {
            Node::Sin(x) | Node::Cos(x) => match graph.node(x) {
                Node::Var(Var::Q(j)) => Some((x, j)),
                _ => None,
            },
            _ => None,
        };
        if let Some((x, j)) = trig_joint {
            if emitted_trig.contains(&id) {
                continue;
            }
            // sin and cos of one angle come from one sin_cos call.
            let s_name = format_ident!("s{}", j as usize);
            let c_name = format_ident!("c{}", j as usize);
            let arg = render_var(Var::Q(j));
            let sin_id = find(graph, &order, Node::Sin(x));
            let cos_id = find(graph, &order, Node::Cos(x));
            match (sin_id, cos_id) {
                (Some(s), Some(c)) => {
                    lets.push(quote!(let (#s_name, #c_name) = #arg.sin_cos();));
                    names[s.index()] = Some(s_name);
                    names[c.index()] = Some(c_name);
                    emitted_trig.extend([s, c]);
                }
                (Some(s), None) => {
                    lets.push(quote!(let #s_name = #arg.sin();));
                    names[s.index()] = Some(s_name);
                }
                (None, Some(c)) => {
                    lets.push(quote!(let #c_name = #arg.cos();));
                    names[c.index()] = Some(c_name);
                }
                (None, None) => unreachable!(),
            }
            continue;
        }
        let name = format_ident!("t{}", counter);
        counter += 1;
        let expr = Emitter {
            graph,
            rt,
            names: std::mem::take(&mut names),
        };
        let value = expr.render(id).0;
        names = expr.names;
        lets.push(quote!(let #name = #value;));
        names[id.index()] = Some(name);
    }
    let result = Emitter { graph, rt, names }.out(out);
    quote! {
        #(#lets)*
        #result
    }
}

fn find(graph: &Graph, order: &[Id], node: Node) -> Option<Id> {
    order.iter().copied().find(|&id| graph.node(id) == node)
}

/// CamelCase type name of a robot: `planar_2r` → `Planar2r`.
pub fn type_name(robot: &str) -> String {
    robot
        .split(['_', '-'])
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

fn f64_lit(x: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(x.abs());
    if x < 0.0 {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

fn vec3(v: [f64; 3]) -> TokenStream {
    let v = v.map(f64_lit);
    quote!([#(#v),*])
}

fn mat3(m: [[f64; 3]; 3]) -> TokenStream {
    let rows = m.map(vec3);
    quote!([#(#rows),*])
}

/// The items of one robot: the unit type `ty` implementing `<rt>::Robot<N, P>`, where `rt`
/// is the absolute path of the runtime crate (`::symdyn` by default).
pub fn robot_items(
    model: &Model,
    d: &Derivation,
    ty: &proc_macro2::Ident,
    rt: &TokenStream,
) -> TokenStream {
    let n = Literal::usize_unsuffixed(d.dof);
    let p = Literal::usize_unsuffixed(d.params);
    let name = &model.name;
    let source = model
        .source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let doc = format!(" `{name}`: {n} joints, {p} inertial parameters, generated from `{source}`.");
    let joint_names = model.joint_names();
    let param_names = model.param_names();
    let nominal = model.nominal_params().into_iter().map(f64_lit);
    let gravity = vec3(model.gravity);
    let warnings = &model.warnings;
    let bodies = model.bodies.iter().map(|b| body_info(b, rt));
    let frames = model.frames.iter().map(|f| {
        let fname = &f.name;
        let body = option_index(f.body);
        let rot = mat3(f.transform.rotation);
        let tr = vec3(f.transform.translation);
        quote!(#rt::FrameInfo { name: #fname, body: #body, offset: #rt::Pose { rotation: #rot, translation: #tr } })
    });
    let nb = Literal::usize_unsuffixed(model.bodies.len());
    let nf = Literal::usize_unsuffixed(model.frames.len());
    let g = &d.graph;
    let body = |out: &Out| function_body(g, out, rt);
    let tau = body(&Out::vector(&d.tau));
    let mass = body(&Out::matrix(&d.mass));
    let cor = body(&Out::matrix(&d.coriolis));
    let grav = body(&Out::vector(&d.gravity));
    let reg = body(&Out::matrix(&d.regressor));
    let reg_sl = body(&Out::matrix(&d.regressor_sl));
    let poses = |ps: &[([[Id; 3]; 3], [Id; 3])]| {
        Out::Array(ps.iter().map(|(r, t)| Out::Pose(*r, *t)).collect())
    };
    let bposes = body(&poses(&d.body_poses));
    let fposes = body(&poses(&d.frame_poses));
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #[allow(unused_variables, clippy::all)]
        impl #ty {
            /// World pose of every body frame, in `BODIES` order.
            pub fn body_pose_array(q: &[f64; #n]) -> [#rt::Pose; #nb] { #bposes }
            /// World pose of every named frame, in `FRAMES` order.
            pub fn frame_poses(q: &[f64; #n]) -> [#rt::Pose; #nf] { #fposes }
        }

        #[allow(unused_variables, clippy::all)]
        impl #rt::Robot<#n, #p> for #ty {
            const NAME: &'static str = #name;
            const SOURCE: &'static str = #source;
            const JOINT_NAMES: [&'static str; #n] = [#(#joint_names),*];
            const PARAM_NAMES: [&'static str; #p] = [#(#param_names),*];
            const NOMINAL_PARAMS: [f64; #p] = [#(#nominal),*];
            const GRAVITY: [f64; 3] = #gravity;
            const BODIES: &'static [#rt::BodyInfo] = &[#(#bodies),*];
            const FRAMES: &'static [#rt::FrameInfo] = &[#(#frames),*];
            const WARNINGS: &'static [&'static str] = &[#(#warnings),*];

            fn inverse_dynamics(q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n], theta: &[f64; #p]) -> [f64; #n] { #tau }
            fn mass_matrix(q: &[f64; #n], theta: &[f64; #p]) -> [[f64; #n]; #n] { #mass }
            fn coriolis_matrix(q: &[f64; #n], qd: &[f64; #n], theta: &[f64; #p]) -> [[f64; #n]; #n] { #cor }
            fn gravity(q: &[f64; #n], theta: &[f64; #p]) -> [f64; #n] { #grav }
            fn regressor(q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n]) -> [[f64; #p]; #n] { #reg }
            fn regressor_sl(q: &[f64; #n], qd: &[f64; #n], v: &[f64; #n], a: &[f64; #n]) -> [[f64; #p]; #n] { #reg_sl }
            fn body_pose(q: &[f64; #n], body: usize) -> Option<#rt::Pose> {
                Self::body_pose_array(q).get(body).copied()
            }
            fn frame_pose(q: &[f64; #n], frame: usize) -> Option<#rt::Pose> {
                Self::frame_poses(q).get(frame).copied()
            }
        }
    }
}

fn option_index(i: Option<usize>) -> TokenStream {
    match i.map(Literal::usize_unsuffixed) {
        Some(i) => quote!(::core::option::Option::Some(#i)),
        None => quote!(::core::option::Option::None),
    }
}

fn body_info(b: &crate::model::Body, rt: &TokenStream) -> TokenStream {
    let (link, joint) = (&b.link, &b.joint);
    let parent = option_index(b.parent);
    let kind = match b.kind {
        JointKind::Revolute => quote!(#rt::JointKind::Revolute),
        JointKind::Prismatic => quote!(#rt::JointKind::Prismatic),
    };
    let axis = vec3(b.axis);
    let rot = mat3(b.origin.rotation);
    let tr = vec3(b.origin.translation);
    let coordinate = Literal::usize_unsuffixed(b.coordinate);
    let (mult, off) = (f64_lit(b.multiplier), f64_lit(b.offset));
    quote!(#rt::BodyInfo { link: #link, joint: #joint, parent: #parent, kind: #kind, axis: #axis,
        origin: #rt::Pose { rotation: #rot, translation: #tr },
        coordinate: #coordinate, multiplier: #mult, offset: #off })
}

/// The module of one robot, `pub mod <name> { pub struct <Type>; ... }`, and a re-export.
pub fn robot_module(model: &Model, d: &Derivation, rt: &TokenStream) -> TokenStream {
    let module = format_ident!("{}", model.name);
    let ty = format_ident!("{}", type_name(&model.name));
    let doc = format!(" The generated dynamics of `{}`.", model.name);
    let items = robot_items(model, d, &ty, rt);
    quote! {
        #[doc = #doc]
        pub mod #module {
            #items
        }
        pub use #module::#ty;
    }
}

const HEADER: &str =
    "// @generated by symdyn-derive. Do not edit: edit the description and rebuild.\n";

/// Formats a token stream as a Rust file with the `@generated` header.
pub fn format_file(tokens: TokenStream) -> String {
    let file = syn::parse2::<syn::File>(tokens).expect("generated code parses as a Rust file");
    format!("{HEADER}{}", prettyplease::unparse(&file))
}
