//! Straight-line Rust from the expression graph: every node used more than once becomes one
//! `let`, in the graph's topological order; no loops, branches, allocation or panics. This
//! file lays out a robot's items; `schedule` binds nodes to `let`s, `emit` renders them.

mod batched;
mod dispatch;
mod emit;
mod floating;
mod lanes;
mod schedule;
mod solve;

use batched::batched_functions;
use dispatch::Dispatch;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derivation::{Derivation, FrameTerms};
use crate::expr::{Graph, Id, Node, Var};
use crate::model::{JointKind, Model};
use crate::options::{Function, Options, Variant};
pub use emit::Lanes;
pub use emit::Out;
use schedule::arith_body;
pub use schedule::function_body;

pub use crate::type_name;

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

/// The items of one robot: the unit type `ty` implementing `<rt>::Robot<N, P>` and one trait
/// per generated function, where `rt` is the absolute path of the runtime crate (`::symdyn` by
/// default). `options` picks the functions and variants.
pub fn robot_items(
    model: &Model,
    d: &Derivation,
    ty: &proc_macro2::Ident,
    rt: &TokenStream,
    options: &Options,
) -> TokenStream {
    if let Some(f) = &d.floating {
        return floating::floating_items(model, d, f, ty, rt, options);
    }
    let (n, p) = (
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let source = source_name(model);
    let names: Vec<&str> = options.functions().iter().map(|f| f.name()).collect();
    let doc = format!(
        " `{}`: {n} joints, {p} inertial parameters, generated from `{source}` with `{}`.",
        model.name,
        names.join("`, `")
    );
    let dispatch = Dispatch {
        rt,
        dof: d.dof,
        nq: d.dof,
        params: d.params,
        avx2: options.variant(Variant::Avx2),
        avx512: options.variant(Variant::Avx512),
    };
    let consts = constants(model, &source, rt);
    let robot = robot_impl(rt, &n, &p);
    let inherent = inherent_functions(model, d, &dispatch, options);
    let traits = trait_impls(model, d, &dispatch, options)
        .into_iter()
        .map(|(tr, items)| {
            let tr = format_ident!("{}", tr);
            quote! {
                #[allow(unused_variables, unused_parens, clippy::all)]
                impl #rt::#tr<#n, #p> for #ty { #items }
            }
        });
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #[allow(unused_variables, clippy::all)]
        impl #ty {
            #consts
            #inherent
        }

        impl #rt::Robot<#n, #p> for #ty {
            #robot
        }

        #(#traits)*
    }
}

/// The description's file name, for `SOURCE` and the type's doc.
fn source_name(model: &Model) -> String {
    model
        .source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The functions of the type itself: the pose arrays and the nominal forms.
fn inherent_functions(
    model: &Model,
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> TokenStream {
    let rt = dispatch.rt;
    let n = Literal::usize_unsuffixed(d.dof);
    let (nb, nf) = (
        Literal::usize_unsuffixed(model.bodies.len()),
        Literal::usize_unsuffixed(model.frames.len()),
    );
    let mut items = TokenStream::new();
    if options.has(Function::Poses) {
        let poses = |ps: &[([[Id; 3]; 3], [Id; 3])]| {
            function_body(
                &d.graph,
                &Out::Array(ps.iter().map(|(r, t)| Out::Pose(*r, *t)).collect()),
                rt,
            )
        };
        let (bposes, fposes) = (poses(&d.body_poses), poses(&d.frame_poses));
        items.extend(quote! {
            /// World pose of every body frame, in `BODIES` order.
            pub fn body_pose_array(&self, q: &[f64; #n]) -> [#rt::Pose; #nb] { #bposes }
            /// World pose of every named frame, in `FRAMES` order.
            pub fn frame_poses(&self, q: &[f64; #n]) -> [#rt::Pose; #nf] { #fposes }
        });
    }
    // The θ-baked forms: (function, arguments, result, outputs, doc); the forward dynamics has
    // no outputs of its own, it solves with the nominal M and h.
    let (vn, mn) = (quote!([f64; #n]), quote!([[f64; #n]; #n]));
    let nominal: [(Function, &[&str], TokenStream, Option<Out>, &str); 4] = [
        (
            Function::InverseDynamicsNominal,
            &["q", "qd", "qdd"],
            vn.clone(),
            Some(Out::vector(&d.nominal_tau)),
            " τ with θ = `NOMINAL_PARAMS` baked in as constants (the model never changes).",
        ),
        (
            Function::MassMatrixNominal,
            &["q"],
            mn,
            Some(Out::matrix(&d.nominal_mass)),
            " M with θ = `NOMINAL_PARAMS` baked in.",
        ),
        (
            Function::GravityNominal,
            &["q"],
            vn.clone(),
            Some(Out::vector(&d.nominal_gravity)),
            " g with θ = `NOMINAL_PARAMS` baked in.",
        ),
        (
            Function::ForwardDynamicsNominal,
            &["q", "qd", "tau"],
            vn,
            None,
            " q̈ = M⁻¹ (τ − h) with θ = `NOMINAL_PARAMS` baked in (solved as `forward_dynamics` solves).",
        ),
    ];
    for (f, args, ret, out, doc) in nominal {
        if options.has(f) {
            let body = match out {
                Some(out) => arith_body(&d.graph, &out, rt, Lanes::One),
                None => solve::forward_dynamics_nominal_body(d, rt),
            };
            let f = dispatch.function(f.name(), args, ret, body);
            items.extend(quote! {
                #[doc = #doc]
                pub #f
            });
        }
    }
    items
}

/// `(trait, items)` for each trait the options give the robot, in emission order.
fn trait_impls(
    model: &Model,
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let rt = dispatch.rt;
    let n = Literal::usize_unsuffixed(d.dof);
    let nf = Literal::usize_unsuffixed(model.frames.len());
    let mut impls = scalar_functions(d, dispatch, options);
    if options.has(Function::Poses) {
        impls.push((
            "Kinematics",
            quote! {
                fn body_pose(&self, q: &[f64; #n], body: usize) -> Option<#rt::Pose> {
                    self.body_pose_array(q).get(body).copied()
                }
                fn frame_pose(&self, q: &[f64; #n], frame: usize) -> Option<#rt::Pose> {
                    match frame.checked_sub(#nf) {
                        None => self.frame_poses(q).get(frame).copied(),
                        Some(body) => self.body_pose_array(q).get(body).copied(),
                    }
                }
            },
        ));
    }
    if options.has(Function::FrameJacobian) {
        impls.push(("FrameJacobian", frame_functions(d, rt)));
    }
    impls.extend(identification_items(model, d, rt, options));
    if options.variant(Variant::X8) {
        impls.extend(batched_functions(d, dispatch, options));
    }
    impls
}

/// The task-space functions: for each `frame` index a straight-line arm (see [`frame_match`]).
fn frame_functions(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let n = Literal::usize_unsuffixed(d.dof);
    let frame = |part: &dyn Fn(&FrameTerms) -> Out| frame_match(&d.graph, &d.frames, part, rt);
    let jac = frame(&|t| Out::matrix(&t.jacobian));
    let vel = frame(&|t| Out::vector(&t.velocity));
    let bias = frame(&|t| Out::vector(&t.bias));
    quote! {
        fn frame_jacobian(&self, frame: usize, q: &[f64; #n]) -> [[f64; #n]; 6] { #jac }
        fn frame_velocity(&self, frame: usize, q: &[f64; #n], qd: &[f64; #n]) -> [f64; 6] { #vel }
        fn frame_acceleration_bias(&self, frame: usize, q: &[f64; #n], qd: &[f64; #n]) -> [f64; 6] { #bias }
    }
}

/// `match frame { .. }` over `frames`, each arm the straight-line code of `part` of that
/// frame's terms; a frame not picked panics with the fix, like an index out of range, since the
/// signatures have no error (arms' and floating robots' task-space functions alike).
pub(super) fn frame_match(
    graph: &Graph,
    frames: &[(String, Option<FrameTerms>)],
    part: &dyn Fn(&FrameTerms) -> Out,
    rt: &TokenStream,
) -> TokenStream {
    let count = frames.len();
    let arms = frames.iter().enumerate().map(|(i, (name, terms))| {
        let i = Literal::usize_unsuffixed(i);
        match terms {
            Some(t) => {
                let body = function_body(graph, &part(t), rt);
                quote!(#i => { #body })
            }
            None => {
                let msg = format!(
                    "frame `{name}` has no generated task-space functions: name it in `frames(..)`"
                );
                quote!(#i => panic!(#msg))
            }
        }
    });
    quote! {
        match frame {
            #(#arms,)*
            _ => panic!("frame index {} out of range: the robot has {} frames", frame, #count),
        }
    }
}

/// The robot's data: names, nominal θ, gravity, tree, frames and warnings.
fn constants(model: &Model, source: &str, rt: &TokenStream) -> TokenStream {
    let (n, p) = (
        Literal::usize_unsuffixed(model.dof()),
        Literal::usize_unsuffixed(model.param_count()),
    );
    let name = &model.name;
    let joint_names = model.joint_names();
    let param_names = model.param_names();
    let nominal = model.nominal_params().into_iter().map(f64_lit);
    let gravity = vec3(model.gravity);
    let warnings = &model.warnings;
    let limits = model.limits.iter().map(|l| limits_lit(l, rt));
    let friction_names = model.friction_param_names();
    let friction = model.nominal_friction().into_iter().map(f64_lit);
    let bodies = model.bodies.iter().map(|b| body_info(b, rt));
    let frames = model.frames.iter().map(|f| {
        let fname = &f.name;
        let body = option_index(f.body);
        let (rot, tr) = (mat3(f.transform.rotation), vec3(f.transform.translation));
        quote!(#rt::FrameInfo { name: #fname, body: #body, offset: #rt::Pose { rotation: #rot, translation: #tr } })
    });
    quote! {
        /// The robot's name.
        pub const NAME: &'static str = #name;
        /// File name of the description.
        pub const SOURCE: &'static str = #source;
        /// The joint of each coordinate, in q order.
        pub const JOINT_NAMES: [&'static str; #n] = [#(#joint_names),*];
        /// The name of each entry of θ.
        pub const PARAM_NAMES: [&'static str; #p] = [#(#param_names),*];
        /// θ of the description.
        pub const NOMINAL_PARAMS: [f64; #p] = [#(#nominal),*];
        /// Gravity acceleration in the root frame.
        pub const GRAVITY: [f64; 3] = #gravity;
        /// Every moving body, parents first.
        pub const BODIES: &'static [#rt::BodyInfo] = &[#(#bodies),*];
        /// The named frames.
        pub const FRAMES: &'static [#rt::FrameInfo] = &[#(#frames),*];
        /// What the generator warned about.
        pub const WARNINGS: &'static [&'static str] = &[#(#warnings),*];
        /// Joint limits, in q order.
        pub const LIMITS: [#rt::JointLimits; #n] = [#(#limits),*];
        /// The names of the friction parameters φ.
        pub const FRICTION_PARAM_NAMES: &'static [&'static str] = &[#(#friction_names),*];
        /// φ of the description.
        pub const NOMINAL_FRICTION: &'static [f64] = &[#(#friction),*];
    }
}

/// The `Robot` impl: the inherent constants of [`constants`] through `&self`.
fn robot_impl(rt: &TokenStream, n: &Literal, p: &Literal) -> TokenStream {
    quote! {
        fn name(&self) -> &'static str { Self::NAME }
        fn source(&self) -> &'static str { Self::SOURCE }
        fn joint_names(&self) -> &'static [&'static str] { &Self::JOINT_NAMES }
        fn param_names(&self) -> &'static [&'static str] { &Self::PARAM_NAMES }
        fn nominal_params(&self) -> [f64; #p] { Self::NOMINAL_PARAMS }
        fn gravity_vector(&self) -> [f64; 3] { Self::GRAVITY }
        fn bodies(&self) -> &'static [#rt::BodyInfo] { Self::BODIES }
        fn frames(&self) -> &'static [#rt::FrameInfo] { Self::FRAMES }
        fn warnings(&self) -> &'static [&'static str] { Self::WARNINGS }
        fn limits(&self) -> [#rt::JointLimits; #n] { Self::LIMITS }
        fn friction_param_names(&self) -> &'static [&'static str] { Self::FRICTION_PARAM_NAMES }
        fn nominal_friction(&self) -> &'static [f64] { Self::NOMINAL_FRICTION }
    }
}

/// Bounds of a joint as literals (`f64::INFINITY` where the description gives none).
fn limits_lit(l: &crate::model::JointLimits, rt: &TokenStream) -> TokenStream {
    let lit = |x: f64| {
        if x == f64::INFINITY {
            quote!(f64::INFINITY)
        } else if x == f64::NEG_INFINITY {
            quote!(f64::NEG_INFINITY)
        } else {
            f64_lit(x)
        }
    };
    let (lo, hi, v, a, e) = (
        lit(l.lower),
        lit(l.upper),
        lit(l.velocity),
        lit(l.acceleration),
        lit(l.effort),
    );
    quote!(#rt::JointLimits { lower: #lo, upper: #hi, velocity: #v, acceleration: #a, effort: #e })
}

/// The friction regressor, the base parameters and their regressors: what identification
/// needs, each where the options ask for it.
fn identification_items(
    model: &Model,
    d: &Derivation,
    rt: &TokenStream,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let (n, p) = (
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let mut impls = Vec::new();
    if options.has(Function::FrictionRegressor) {
        let nf = Literal::usize_unsuffixed(4 * d.dof);
        let friction_rows = (0..d.dof).map(|i| {
            let il = Literal::usize_unsuffixed(i);
            let cells = (0..4 * d.dof).map(|k| match (k / 4 == i).then_some(k % 4) {
                Some(0) => quote!(qd[#il]),
                Some(1) => quote!(#rt::coulomb_sign(qd[#il])),
                Some(2) => quote!(1.0),
                Some(3) => quote!(qdd[#il]),
                _ => quote!(0.0),
            });
            quote!([#(#cells),*])
        });
        impls.push((
            "Friction",
            quote! {
                type FrictionRow = [f64; #nf];
                fn friction_regressor(&self, qd: &[f64; #n], qdd: &[f64; #n]) -> [[f64; #nf]; #n] { [#(#friction_rows),*] }
            },
        ));
    }
    if !options.has(Function::BaseRegressor) {
        return impls;
    }
    let base = crate::base::base_parameters(model, d);
    let b = Literal::usize_unsuffixed(base.len());
    let columns = |rows: &[Vec<Id>]| -> Vec<Vec<Id>> {
        rows.iter()
            .map(|r| base.columns.iter().map(|&c| r[c]).collect())
            .collect()
    };
    let body = |out: &Out| function_body(&d.graph, out, rt);
    let yb = body(&Out::matrix(&columns(&d.regressor)));
    let beta = base.map.iter().map(|row| {
        let terms = row.iter().map(|&(j, c)| {
            let j = Literal::usize_unsuffixed(j);
            if c == 1.0 {
                quote!(theta[#j])
            } else {
                let c = f64_lit(c);
                quote!(#c * theta[#j])
            }
        });
        quote!(#(#terms)+*)
    });
    let (base_names, formulas) = (&base.names, &base.formulas);
    impls.push((
        "BaseRegressor",
        quote! {
            type BaseRow = [f64; #b];
            fn base_param_names(&self) -> &'static [&'static str] { &[#(#base_names),*] }
            fn base_param_formulas(&self) -> &'static [&'static str] { &[#(#formulas),*] }
            fn base_regressor(&self, q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n]) -> [[f64; #b]; #n] { #yb }
            fn base_params(&self, theta: &[f64; #p]) -> [f64; #b] { [#(#beta),*] }
        },
    ));
    if options.has(Function::BaseRegressorSl) {
        let yb_sl = body(&Out::matrix(&columns(&d.regressor_sl)));
        impls.push((
            "BaseRegressorSl",
            quote! {
                fn base_regressor_sl(&self, q: &[f64; #n], qd: &[f64; #n], v: &[f64; #n], a: &[f64; #n]) -> [[f64; #b]; #n] { #yb_sl }
            },
        ));
    }
    impls
}

/// The dynamics of one state: `(trait, items)` for each function the options give.
fn scalar_functions(
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let rt = dispatch.rt;
    let (n, p) = (
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let body = |out: &Out| arith_body(&d.graph, out, rt, Lanes::One);
    // Jacobian-shaped outputs take every direction at once, on lanes (one per column).
    let lanes = crate::derivation::DIRECTIONS;
    let matrix = quote!([[f64; #n]; #n]);
    let vector = quote!([f64; #n]);
    let state = ["q", "qd", "qdd", "theta"];
    let mut impls = Vec::new();
    let mut add = |f: Function, tr: &'static str, make: &dyn Fn() -> TokenStream| {
        if options.has(f) {
            impls.push((tr, make()));
        }
    };
    add(Function::InverseDynamics, "InverseDynamics", &|| {
        dispatch.wide_function(
            "inverse_dynamics",
            &state,
            vector.clone(),
            body(&Out::vector(&d.tau)),
        )
    });
    add(Function::MassMatrix, "MassMatrix", &|| {
        dispatch.wide_avx2_function(
            "mass_matrix",
            &["q", "theta"],
            matrix.clone(),
            body(&Out::matrix(&d.mass)),
        )
    });
    add(Function::CoriolisMatrix, "CoriolisMatrix", &|| {
        let cor = body(&coriolis_out(d));
        dispatch.wide_avx2_function(
            "coriolis_matrix",
            &["q", "qd", "theta"],
            matrix.clone(),
            cor,
        )
    });
    add(Function::Gravity, "Gravity", &|| {
        dispatch.function(
            "gravity",
            &["q", "theta"],
            vector.clone(),
            body(&Out::vector(&d.gravity)),
        )
    });
    add(Function::Regressor, "Regressor", &|| {
        let form = |on_lanes: bool| match on_lanes {
            true => body(&Out::lane_columns(&d.regressor_dir, lanes, d.dof)),
            false => body(&Out::matrix(&d.regressor)),
        };
        let (avx2, wide) = regressor_on_lanes(d);
        dispatch.wide_avx2_function_with(
            "regressor",
            &["q", "qd", "qdd"],
            quote!([[f64; #p]; #n]),
            form(avx2),
            // Built only where the AVX-512 variant is compiled.
            (dispatch.avx512 && wide != avx2).then(|| form(wide)),
        )
    });
    add(Function::RegressorSl, "RegressorSl", &|| {
        let reg_sl = function_body(&d.graph, &Out::matrix(&d.regressor_sl), rt);
        quote! {
            fn regressor_sl(&self, q: &[f64; #n], qd: &[f64; #n], v: &[f64; #n], a: &[f64; #n]) -> [[f64; #p]; #n] { #reg_sl }
        }
    });
    add(Function::ForwardDynamics, "ForwardDynamics", &|| {
        let fd = solve::forward_dynamics_body(d, rt, solve::Form::Scalar);
        dispatch.function(
            "forward_dynamics",
            &["q", "qd", "tau", "theta"],
            vector.clone(),
            fd,
        )
    });
    impls.extend(combined_functions(d, dispatch, options));
    impls
}

/// The opt-in functions of one state that take several outputs at once: τ's derivatives, the
/// forward dynamics' derivatives and `all_terms`.
fn combined_functions(
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let rt = dispatch.rt;
    let n = Literal::usize_unsuffixed(d.dof);
    let body = |out: &Out| arith_body(&d.graph, out, rt, Lanes::One);
    let matrix = quote!([[f64; #n]; #n]);
    let state = ["q", "qd", "qdd", "theta"];
    let mut impls = Vec::new();
    let mut add = |f: Function, tr: &'static str, make: &dyn Fn() -> TokenStream| {
        if options.has(f) {
            impls.push((tr, make()));
        }
    };
    add(
        Function::InverseDynamicsDerivatives,
        "InverseDynamicsDerivatives",
        &|| {
            let id_derivs = body(&Out::Tuple(vec![
                Out::jacobian_rows(&d.tau_dx_dir, &d.dx_groups, Var::Q),
                Out::jacobian_rows(&d.tau_dx_dir, &d.dx_groups, Var::Qd),
            ]));
            dispatch.wide_avx2_function(
                "inverse_dynamics_derivatives",
                &state,
                quote!((#matrix, #matrix)),
                id_derivs,
            )
        },
    );
    add(
        Function::ForwardDynamicsDerivatives,
        "ForwardDynamicsDerivatives",
        &|| {
            dispatch.wide_avx2_function(
                "forward_dynamics_derivatives",
                &["q", "qd", "tau", "theta"],
                quote!((#matrix, #matrix, #matrix)),
                solve::forward_dynamics_derivatives_body(d, rt),
            )
        },
    );
    add(Function::AllTerms, "CombinedTerms", &|| {
        let all = body(&Out::Tuple(vec![
            Out::matrix(&d.mass),
            coriolis_out(d),
            Out::vector(&d.gravity),
            Out::vector(&d.tau),
        ]));
        dispatch.wide_avx2_function(
            "all_terms",
            &state,
            quote!(#rt::AllTerms<#n>),
            quote! {
                let (mass, coriolis, gravity, tau) = { #all };
                #rt::AllTerms { mass, coriolis, gravity, tau }
            },
        )
    });
    impls
}

/// `#[cfg(..)]` of the AVX2 variants: x86_64 targets that do not enable AVX2 and FMA themselves
/// (where they do, the compile target's own code is that variant, compiled once).
fn not_native() -> TokenStream {
    quote!(#[cfg(all(target_arch = "x86_64", not(all(target_feature = "avx2", target_feature = "fma"))))])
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
pub fn robot_module(
    model: &Model,
    d: &Derivation,
    rt: &TokenStream,
    options: &Options,
) -> TokenStream {
    let module = format_ident!("{}", model.name);
    let ty = format_ident!("{}", type_name(&model.name));
    let doc = format!(" The generated dynamics of `{}`.", model.name);
    let items = robot_items(model, d, &ty, rt, options);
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

/// A token stream as a Rust file with the `@generated` header, as the tokens print: valid Rust
/// on few lines, which the compiler reads as well as formatted code (`symdyn-derive emit`
/// formats it for people).
pub fn format_file(tokens: TokenStream) -> String {
    format!("{HEADER}{tokens}\n")
}

/// Whether the Jacobian-shaped outputs of a robot this size may take their columns on lanes.
/// The lane forms run faster (the Panda's C: 170 ns on lanes, 640 ns scalar, AVX2), but LLVM's
/// time on them grows much faster than their size: TALOS's (32 joints, 8 groups) lane C took
/// 259 s of LLVM passes, its scalar C 0.4 s, against 1.35 s and 0.08 s for the Panda's
/// (2 groups). So the lane forms stop at two groups of columns.
fn lanes_compile_fast(d: &Derivation) -> bool {
    d.dof <= 2 * crate::derivation::DIRECTIONS
}

/// C as the scalar functions return it: on lanes where [`lanes_compile_fast`], else the
/// Christoffel entries one by one.
fn coriolis_out(d: &Derivation) -> Out {
    if lanes_compile_fast(d) {
        Out::lane_rows(&d.coriolis_dir, crate::derivation::DIRECTIONS)
    } else {
        Out::matrix(&d.coriolis)
    }
}

/// Whether the scalar `regressor` takes its rows on lanes, four joints a vector operation. That
/// form needs fewer operations, but its scalar coefficients are broadcast and its entries taken
/// out of the lanes one by one, which only pays where it saves enough. Measured, with the lane
/// form's share of the graph's products and sums: the Panda's Y (0.52) ran 1.19x faster,
/// 193 -> 162 ns; the UR5's (0.82) 1.13x slower, the 2R arm's (1.36) 1.16x slower. With 32
/// registers (the AVX-512 variant on AMD, Zen 5) the lane form spills less: the UR5's ran 0.88
/// of the scalar one's time, the Panda's 0.73. So: (the AVX2 variants' form, the AVX-512 one's).
fn regressor_on_lanes(d: &Derivation) -> (bool, bool) {
    if !lanes_compile_fast(d) {
        return (false, false);
    }
    let ops = |rows: &[Vec<Id>]| {
        let roots: Vec<Id> = rows.iter().flatten().copied().collect();
        d.graph
            .reachable(&roots)
            .into_iter()
            .filter(|&id| matches!(d.graph.node(id), Node::Mul(..) | Node::Add(..)))
            .count()
    };
    let (lanes, scalar) = (ops(&d.regressor_dir), ops(&d.regressor));
    (lanes * 5 <= scalar * 3, lanes <= scalar)
}
