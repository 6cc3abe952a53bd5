//! Straight-line Rust from the expression graph: every node used more than once becomes one
//! `let`, in the graph's topological order; no loops, branches, allocation or panics. This
//! file lays out a robot's items; `schedule` binds nodes to `let`s, `emit` renders them.

mod emit;
mod schedule;
mod solve;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::derivation::Derivation;
use crate::expr::{Id, Node};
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
    let (n, p) = (
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let source = model
        .source
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let names: Vec<&str> = options.functions().iter().map(|f| f.name()).collect();
    let doc = format!(
        " `{}`: {n} joints, {p} inertial parameters, generated from `{source}` with `{}`.",
        model.name,
        names.join("`, `")
    );
    let dispatch = Dispatch {
        rt,
        dof: d.dof,
        params: d.params,
        avx2: options.variant(Variant::Avx2),
        avx512: options.variant(Variant::Avx512),
    };
    let consts = constants(model, &source, rt);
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
        impl #ty { #inherent }

        impl #rt::Robot<#n, #p> for #ty {
            #consts
        }

        #(#traits)*
    }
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
            pub fn body_pose_array(q: &[f64; #n]) -> [#rt::Pose; #nb] { #bposes }
            /// World pose of every named frame, in `FRAMES` order.
            pub fn frame_poses(q: &[f64; #n]) -> [#rt::Pose; #nf] { #fposes }
        });
    }
    // The θ-baked forms: (function, arguments, result, outputs, doc).
    let (vn, mn) = (quote!([f64; #n]), quote!([[f64; #n]; #n]));
    let nominal: [(Function, &[&str], TokenStream, Out, &str); 3] = [
        (
            Function::InverseDynamicsNominal,
            &["q", "qd", "qdd"],
            vn.clone(),
            Out::vector(&d.nominal_tau),
            " τ with θ = `NOMINAL_PARAMS` baked in as constants (the model never changes).",
        ),
        (
            Function::MassMatrixNominal,
            &["q"],
            mn,
            Out::matrix(&d.nominal_mass),
            " M with θ = `NOMINAL_PARAMS` baked in.",
        ),
        (
            Function::GravityNominal,
            &["q"],
            vn,
            Out::vector(&d.nominal_gravity),
            " g with θ = `NOMINAL_PARAMS` baked in.",
        ),
    ];
    for (f, args, ret, out, doc) in nominal {
        if options.has(f) {
            let body = arith_body(&d.graph, &out, rt, Lanes::One);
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
                fn body_pose(q: &[f64; #n], body: usize) -> Option<#rt::Pose> {
                    Self::body_pose_array(q).get(body).copied()
                }
                fn frame_pose(q: &[f64; #n], frame: usize) -> Option<#rt::Pose> {
                    match frame.checked_sub(#nf) {
                        None => Self::frame_poses(q).get(frame).copied(),
                        Some(body) => Self::body_pose_array(q).get(body).copied(),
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

/// The task-space functions: for each `frame` index a straight-line arm (a frame not picked
/// panics with the fix, like an index out of range, since the signature has no error).
fn frame_functions(d: &Derivation, rt: &TokenStream) -> TokenStream {
    let n = Literal::usize_unsuffixed(d.dof);
    let count = d.frames.len();
    let dispatch = |out: &dyn Fn(&crate::FrameTerms) -> Out| {
        let arms = d.frames.iter().enumerate().map(|(i, (name, terms))| {
            let i = Literal::usize_unsuffixed(i);
            match terms {
                Some(t) => {
                    let body = function_body(&d.graph, &out(t), rt);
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
    };
    let jac = dispatch(&|t| Out::matrix(&t.jacobian));
    let vel = dispatch(&|t| Out::vector(&t.velocity));
    let bias = dispatch(&|t| Out::vector(&t.bias));
    quote! {
        fn frame_jacobian(frame: usize, q: &[f64; #n]) -> [[f64; #n]; 6] { #jac }
        fn frame_velocity(frame: usize, q: &[f64; #n], qd: &[f64; #n]) -> [f64; 6] { #vel }
        fn frame_acceleration_bias(frame: usize, q: &[f64; #n], qd: &[f64; #n]) -> [f64; 6] { #bias }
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
        const NAME: &'static str = #name;
        const SOURCE: &'static str = #source;
        const JOINT_NAMES: [&'static str; #n] = [#(#joint_names),*];
        const PARAM_NAMES: [&'static str; #p] = [#(#param_names),*];
        const NOMINAL_PARAMS: [f64; #p] = [#(#nominal),*];
        const GRAVITY: [f64; 3] = #gravity;
        const BODIES: &'static [#rt::BodyInfo] = &[#(#bodies),*];
        const FRAMES: &'static [#rt::FrameInfo] = &[#(#frames),*];
        const WARNINGS: &'static [&'static str] = &[#(#warnings),*];
        const LIMITS: [#rt::JointLimits; #n] = [#(#limits),*];
        const FRICTION_PARAM_NAMES: &'static [&'static str] = &[#(#friction_names),*];
        const NOMINAL_FRICTION: &'static [f64] = &[#(#friction),*];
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
                fn friction_regressor(qd: &[f64; #n], qdd: &[f64; #n]) -> [[f64; #nf]; #n] { [#(#friction_rows),*] }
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
            const BASE_PARAM_NAMES: &'static [&'static str] = &[#(#base_names),*];
            const BASE_PARAM_FORMULAS: &'static [&'static str] = &[#(#formulas),*];
            fn base_regressor(q: &[f64; #n], qd: &[f64; #n], qdd: &[f64; #n]) -> [[f64; #b]; #n] { #yb }
            fn base_params(theta: &[f64; #p]) -> [f64; #b] { [#(#beta),*] }
        },
    ));
    if options.has(Function::BaseRegressorSl) {
        let yb_sl = body(&Out::matrix(&columns(&d.regressor_sl)));
        impls.push((
            "BaseRegressorSl",
            quote! {
                fn base_regressor_sl(q: &[f64; #n], qd: &[f64; #n], v: &[f64; #n], a: &[f64; #n]) -> [[f64; #b]; #n] { #yb_sl }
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
        dispatch.function(
            "mass_matrix",
            &["q", "theta"],
            matrix.clone(),
            body(&Out::matrix(&d.mass)),
        )
    });
    add(Function::CoriolisMatrix, "CoriolisMatrix", &|| {
        let cor = body(&coriolis_out(d));
        dispatch.function(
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
        let reg = if regressor_on_lanes(d) {
            body(&Out::lane_columns(&d.regressor_dir, lanes, d.dof))
        } else {
            body(&Out::matrix(&d.regressor))
        };
        dispatch.function(
            "regressor",
            &["q", "qd", "qdd"],
            quote!([[f64; #p]; #n]),
            reg,
        )
    });
    add(Function::RegressorSl, "RegressorSl", &|| {
        let reg_sl = function_body(&d.graph, &Out::matrix(&d.regressor_sl), rt);
        quote! {
            fn regressor_sl(q: &[f64; #n], qd: &[f64; #n], v: &[f64; #n], a: &[f64; #n]) -> [[f64; #p]; #n] { #reg_sl }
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
    add(
        Function::InverseDynamicsDerivatives,
        "InverseDynamicsDerivatives",
        &|| {
            let id_derivs = body(&Out::Tuple(vec![
                Out::lane_rows(&d.tau_dq_dir, lanes),
                Out::lane_rows(&d.tau_dqd_dir, lanes),
            ]));
            dispatch.function(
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
            dispatch.function(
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
        dispatch.function(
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

/// How a function's body is compiled. The body is generic over the tangent type `T` of the
/// derivatives it takes in all directions at once, which is also its `Arith` (whether each
/// a·b + c is one fused operation, see `fusable_products`).
///
/// With no variant it is compiled once, for the compile target: `NativeTangent` is `Avx4` where
/// the target enables AVX2 and FMA (`-C target-cpu=native` on such a CPU), else the portable
/// type (SSE2 on x86_64). With `avx2` it is compiled twice, AVX2 + FMA taken at run time where
/// the CPU has them, and the portable type else; `avx512` adds a third compilation of τ (see
/// [`Dispatch::wide_function`]). The variants agree to rounding; the same variant always gives
/// the same bits.
struct Dispatch<'a> {
    rt: &'a TokenStream,
    dof: usize,
    params: usize,
    avx2: bool,
    avx512: bool,
}

impl Dispatch<'_> {
    /// `fn name(args) -> ret`: each argument `&[f64; N]`, `theta` `&[f64; P]`.
    fn function(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        self.variants(name, args, ret, body, false)
    }

    /// [`Self::function`] with a third variant where the CPU has AVX-512 (variant `avx512`):
    /// the same AVX2 code, which the compiler then gives 32 vector registers instead of 16, so
    /// that it spills less (the UR5's τ: 197 stack accesses instead of 370, 69.0 → 67.1 ns on
    /// a Xeon). Only τ has it: on matrices the compiler's SLP vectoriser joins stores into
    /// 512-bit registers, and the core's 512-bit mode then cost more than the spills saved
    /// (Panda Y 187 → 231 ns, the UR5's C 104 → 153).
    fn wide_function(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
    ) -> TokenStream {
        self.variants(name, args, ret, body, self.avx512)
    }

    fn variants(
        &self,
        name: &str,
        args: &[&str],
        ret: TokenStream,
        body: TokenStream,
        wide: bool,
    ) -> TokenStream {
        let rt = self.rt;
        let (n, p) = (
            Literal::usize_unsuffixed(self.dof),
            Literal::usize_unsuffixed(self.params),
        );
        let name = format_ident!("{}", name);
        let names: Vec<_> = args.iter().map(|a| format_ident!("{}", a)).collect();
        let params = names.iter().map(|a| match a.to_string().as_str() {
            "theta" => quote!(#a: &[f64; #p]),
            _ => quote!(#a: &[f64; #n]),
        });
        let params = quote!(#(#params),*);
        let args = quote!(#(#names),*);
        // The wide variant's `Wide` is an `Arith` but no tangent: its functions take none.
        let bound = if wide {
            quote!(#rt::Arith)
        } else {
            quote!(#rt::Tangent)
        };
        let generic = quote! {
            /// # Safety
            /// The CPU runs `T`'s instructions.
            #[inline(always)]
            unsafe fn body<T: #bound>(#params) -> #ret {
                #body
            }
        };
        if !self.avx2 {
            return quote! {
                fn #name(#params) -> #ret {
                    #generic
                    // SAFETY: the native type's instructions are those the target enables.
                    unsafe { body::<#rt::NativeTangent>(#args) }
                }
            };
        }
        let not_native = not_native();
        let wide = wide.then(|| {
            quote! {
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
                unsafe fn body_avx512(#params) -> #ret {
                    // SAFETY: this variant runs only where the CPU has AVX-512.
                    unsafe { body::<#rt::Wide>(#args) }
                }
                #[cfg(target_arch = "x86_64")]
                if #rt::has_avx512() {
                    // SAFETY: the CPU has AVX-512 (checked just above).
                    return unsafe { body_avx512(#args) };
                }
            }
        });
        quote! {
            fn #name(#params) -> #ret {
                #generic
                #not_native
                #[target_feature(enable = "avx2,fma")]
                unsafe fn body_avx2(#params) -> #ret {
                    // SAFETY: this variant runs only where the CPU has AVX2.
                    unsafe { body::<#rt::Avx4>(#args) }
                }
                #wide
                #not_native
                if #rt::has_avx2() {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    return unsafe { body_avx2(#args) };
                }
                // SAFETY: the native type runs on any CPU of the target: the portable one, or
                // AVX2 where the target enables it (and the variant above is not compiled).
                unsafe { body::<#rt::NativeTangent>(#args) }
            }
        }
    }
}

/// The batched forms of the functions generated (variant `x8`): the same bodies on lanes, the
/// state arguments rebound to lane rows.
fn batched_functions(
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let rt = dispatch.rt;
    let (n, p) = (d.dof, d.params);
    let avx512 = dispatch.avx512;
    // Each body on `Lanes<L>` (AVX2 and default variants), and on `Zmm8` for AVX-512.
    let x8 = |out: &Out| {
        (
            arith_body(&d.graph, out, rt, Lanes::Arrays),
            if avx512 {
                schedule::zmm_body(&d.graph, out, rt, Lanes::Arrays)
            } else {
                TokenStream::new()
            },
        )
    };
    let rows = |names: &[&str]| {
        let names: Vec<_> = names.iter().map(|s| format_ident!("{}", s)).collect();
        (
            quote!(let (#(#names,)*) = (#(#rt::Lanes::rows(#names),)*);),
            // SAFETY (in the generated code): Zmm8 bodies run only in the AVX-512 variant.
            quote!(let (#(#names,)*) = (#(unsafe { #rt::Zmm8::rows(#names) },)*);),
        )
    };
    let (state, fd_state, q) = (
        rows(&["q", "qd", "qdd"]),
        rows(&["q", "qd", "tau"]),
        rows(&["q"]),
    );
    let with = |(rl, rz): &(TokenStream, TokenStream), (bl, bz): (TokenStream, TokenStream)| {
        (quote!(#rl #bl), quote!(#rz #bz))
    };
    // Lanes per pass, by size (additions and multiplications): measured, eight at once (two AVX2
    // registers a value) ran τ, M and g 1.3-1.4x faster than two passes of four, and the UR5's
    // forward dynamics 1.25x, but spilled the Panda's, which two passes of four ran 2.3x faster.
    let nodes = |ids: &[Id]| {
        let ops = d.graph.reachable(ids).into_iter();
        ops.filter(|&id| matches!(d.graph.node(id), Node::Add(..) | Node::Mul(..)))
            .count()
    };
    let f = |name: &str,
             args: &[&str],
             shape: &[usize],
             body: (TokenStream, TokenStream),
             nodes: usize| {
        let b = Batched {
            rt,
            dof: n,
            params: Some(p),
            group: if nodes > 1000 { 4 } else { 8 },
            fallback: None,
            into: None,
            avx2: dispatch.avx2,
            avx512,
        };
        b.function(name, args, shape, body)
    };
    let mut impls = Vec::new();
    if options.has(Function::InverseDynamics) {
        let tau = with(&state, x8(&Out::vector(&d.tau)));
        let f = f("inverse_dynamics_x8", &["q", "qd", "qdd"], &[n], tau, 0);
        impls.push(("InverseDynamicsX8", f));
    }
    if options.has(Function::MassMatrix) {
        let mass = with(&q, x8(&Out::matrix(&d.mass)));
        impls.push((
            "MassMatrixX8",
            f("mass_matrix_x8", &["q"], &[n, n], mass, 0),
        ));
    }
    if options.has(Function::Gravity) {
        let grav = with(&q, x8(&Out::vector(&d.gravity)));
        impls.push(("GravityX8", f("gravity_x8", &["q"], &[n], grav, 0)));
    }
    if options.has(Function::ForwardDynamics) {
        let fd_ids: Vec<Id> = d.mass.iter().flatten().chain(&d.bias).copied().collect();
        let fd = with(
            &fd_state,
            (
                solve::forward_dynamics_body(d, rt, solve::Form::Lanes),
                if avx512 {
                    solve::forward_dynamics_body(d, rt, solve::Form::Zmm8)
                } else {
                    TokenStream::new()
                },
            ),
        );
        let args = ["q", "qd", "tau"];
        let f = f("forward_dynamics_x8", &args, &[n], fd, nodes(&fd_ids));
        impls.push(("ForwardDynamicsX8", f));
    }
    if options.has(Function::Regressor) {
        impls.push((
            "RegressorX8",
            regressor_x8(d, dispatch, &state, &x8, &nodes),
        ));
    }
    impls
}

/// The batched regressor. Its output (N × P × 8 values, 31 KB for the Panda) bounds it by
/// stores, not arithmetic: measured per state, its body on AVX2 lanes ran at 0.5-0.6x the
/// scalar regressor's throughput, and eight scalar calls 1.15x faster than that on the UR5 and
/// the Panda, with half the Panda's machine code; that stays the AVX2 and default variants'
/// form. On `Zmm8` registers (AVX-512) the lane body is what it should be: UR5 40 against 291
/// ns per state, Panda 61 against 481. Small regressors run on lanes everywhere: the 2R arm's
/// took 10 ns per state so, and 55 ns by eight scalar calls, whose copying then dominates.
fn regressor_x8(
    d: &Derivation,
    dispatch: &Dispatch,
    state: &(TokenStream, TokenStream),
    x8: &dyn Fn(&Out) -> (TokenStream, TokenStream),
    nodes: &dyn Fn(&[Id]) -> usize,
) -> TokenStream {
    let rt = dispatch.rt;
    let (n, p) = (d.dof, d.params);
    let (nl, pl) = (Literal::usize_unsuffixed(n), Literal::usize_unsuffixed(p));
    let reg_ids: Vec<Id> = d.regressor.iter().flatten().copied().collect();
    let large = nodes(&reg_ids) >= 400;
    let per_state = quote! {
        #rt::per_state(&[q, qd, qdd], |[q, qd, qdd]| <Self as #rt::Regressor<#nl, #pl>>::regressor(q, qd, qdd))
    };
    let (rows, rows_zmm) = state;
    let reg = if large {
        Default::default()
    } else {
        let (bl, bz) = x8(&Out::matrix(&d.regressor));
        (quote!(#rows #bl), quote!(#rows_zmm #bz))
    };
    Batched {
        rt,
        dof: n,
        params: None,
        group: 8,
        fallback: large.then_some(per_state),
        into: (large && dispatch.avx512).then(|| {
            let b = schedule::zmm_body_into(&d.graph, &Out::matrix(&d.regressor), rt);
            quote!(#rows_zmm #b)
        }),
        avx2: dispatch.avx2,
        avx512: dispatch.avx512,
    }
    .function("regressor_x8", &["q", "qd", "qdd"], &[n, p], reg)
}

/// One batched function: eight states in, its body run on groups of lanes.
struct Batched<'a> {
    rt: &'a TokenStream,
    dof: usize,
    /// θ's length, when the function takes θ.
    params: Option<usize>,
    /// Lanes per pass of the body (8 or 4), in the AVX2 variant and the default one alike.
    group: usize,
    /// What the function runs instead of the body on lanes, if not that.
    fallback: Option<TokenStream>,
    /// With a fallback, the AVX-512 body as statements writing through `out_ptr` (see
    /// `zmm_body_into`), for an output that starts uninitialised.
    into: Option<TokenStream>,
    /// Whether to compile an AVX2 + FMA variant, taken at run time where the CPU has them.
    avx2: bool,
    /// Whether to compile an AVX-512 variant on `Zmm8`.
    avx512: bool,
}

impl Batched<'_> {
    /// `[[f64; lanes]; a]` or `[[[f64; lanes]; b]; a]` for `shape` [a] or [a, b].
    fn ty(shape: &[usize], lanes: TokenStream) -> TokenStream {
        shape.iter().rev().fold(quote!([f64; #lanes]), |inner, &k| {
            let k = Literal::usize_unsuffixed(k);
            quote!([#inner; #k])
        })
    }

    /// The function `name(args, theta) -> shape` whose body is written for `L` lanes: on all
    /// eight at once in a variant compiled with AVX-512 when the CPU has it, else on groups of
    /// `self.group` lanes in one compiled with AVX2 and FMA, or in the default (SSE2) one. The
    /// body is generic over `T: Arith`, the same choice of fused multiply-adds as the scalar
    /// function's variant, so that each lane equals the scalar result to the bit.
    fn function(
        &self,
        name: &str,
        args: &[&str],
        shape: &[usize],
        (body, body_zmm): (TokenStream, TokenStream),
    ) -> TokenStream {
        let (rt, n) = (self.rt, Literal::usize_unsuffixed(self.dof));
        let group = Literal::usize_unsuffixed(self.group);
        let name = format_ident!("{}", name);
        let args: Vec<_> = args.iter().map(|a| format_ident!("{}", a)).collect();
        let theta_arg = self.params.map(|p| {
            let p = Literal::usize_unsuffixed(p);
            quote!(theta: &[f64; #p])
        });
        let theta = self.params.map(|_| quote!(theta));
        let params = |lanes: TokenStream| {
            let ty = Self::ty(&[self.dof], lanes);
            let lane_args = args.iter().map(|a| quote!(#a: &#ty));
            let t = theta_arg.iter();
            quote!(#(#lane_args),* #(, #t)*)
        };
        let (args8, args_l) = (params(quote!(8)), params(quote!(L)));
        let (ret8, ret_l) = (Self::ty(shape, quote!(8)), Self::ty(shape, quote!(L)));
        // One pass of eight lanes, inlined; or two of four, each a call of one non-inlined body,
        // so that the code of a large function is not there twice (measured, the Panda's forward
        // dynamics x8 was 86 KB of AVX2 code unrolled).
        let one_pass = self.group == 8;
        let passes: Vec<TokenStream> = (0..8)
            .step_by(self.group)
            .map(|offset| {
                let offset = Literal::usize_unsuffixed(offset);
                let group_args = args
                    .iter()
                    .map(|a| quote!(&#rt::lane_group::<M, #n>(#a, #offset)));
                let pass = if one_pass {
                    quote!(lanes::<M, T>)
                } else {
                    quote!(pass)
                };
                quote! {
                    let group = #pass(#(#group_args,)* #theta);
                    #rt::PutLanes::put_lanes(&mut out, &group, #offset);
                }
            })
            .collect();
        let th = theta.iter();
        let call = quote!(#(#args),* #(, #th)*);
        let zeros = shape.iter().rev().fold(quote!([0.0f64; 8]), |inner, &k| {
            let k = Literal::usize_unsuffixed(k);
            quote!([#inner; #k])
        });
        // The argument types alone, for the pass's `Fn` bound.
        let types_m = {
            let ty = Self::ty(&[self.dof], quote!(M));
            let lane_types = args.iter().map(|_| quote!(&#ty));
            let theta_ty = self.params.map(|p| {
                let p = Literal::usize_unsuffixed(p);
                quote!(&[f64; #p])
            });
            quote!(#(#lane_types,)* #theta_ty)
        };
        let ret_m = Self::ty(shape, quote!(M));
        let (args_g, ret_g) = (params(quote!(#group)), Self::ty(shape, quote!(#group)));
        // One pass calls the body directly: through an `Fn` argument, the body of eight lanes
        // was compiled outside the AVX2 variant (measured: M x8 2x slower).
        let (pass, pass_avx2, pass_param) = if one_pass {
            (quote!(), quote!(), quote!())
        } else {
            (
                quote!(, pass_default),
                quote!(, |#(#args,)* #theta| unsafe { pass_avx2(#call) }),
                quote!(, pass: impl Fn(#types_m) -> #ret_m),
            )
        };
        // The default variant is the compile target's own arithmetic: fused where the target
        // enables AVX2 and FMA, and the AVX2 variant is then not compiled.
        let default_arith = quote!(#rt::NativeArith);
        let not_native = not_native();
        let pass_avx2_fn = self.avx2.then(|| {
            quote! {
                #not_native
                #[target_feature(enable = "avx2,fma")]
                #[inline(never)]
                unsafe fn pass_avx2(#args_g) -> #ret_g { lanes::<#group, #rt::Fused>(#call) }
            }
        });
        let pass_fns = (!one_pass).then(|| {
            quote! {
                #[inline(never)]
                fn pass_default(#args_g) -> #ret_g { lanes::<#group, #default_arith>(#call) }
                #pass_avx2_fn
            }
        });
        // With AVX-512 the body runs once on eight lanes, one register a value, whatever its
        // size: measured, τ x8 1.2-1.5x, M x8 1.5-1.9x, g x8 2.1x faster than on AVX2, and the
        // Panda's forward dynamics x8 2.3x (no spills with 32 registers).
        let avx512 = self.avx512.then(|| {
            quote! {
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
                unsafe fn all_avx512(#args8) -> #ret8 {
                    // The lane count of the zeros an output starts as (not every body has them).
                    #[allow(dead_code)]
                    const L: usize = 8;
                    type T = #rt::Fused;
                    use #rt::Arith as _;
                    #body_zmm
                }
                #[cfg(target_arch = "x86_64")]
                if #rt::has_avx512() {
                    // SAFETY: the CPU has AVX-512 (checked just above).
                    return unsafe { all_avx512(#call) };
                }
            }
        });
        let avx2 = self.avx2.then(|| {
            quote! {
                #not_native
                #[target_feature(enable = "avx2,fma")]
                unsafe fn groups_avx2(#args8) -> #ret8 {
                    // SAFETY (the pass): this variant runs only where the CPU has AVX2 and FMA.
                    groups::<#group, #rt::Fused>(#call #pass_avx2)
                }
                #not_native
                if #rt::has_avx2() {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    return unsafe { groups_avx2(#call) };
                }
            }
        });
        if let Some(fallback) = &self.fallback {
            if let Some(into) = self.into.as_ref().filter(|_| self.avx512) {
                // Zeroed first, the output took a memset of all of it before its stores (the
                // Panda's 31 KB). Left uninitialised, each element is written once; by a
                // non-inlined function taking `&mut MaybeUninit`, so that the compiler hands it
                // the caller's return slot (written inline, the array was built on the stack and
                // copied out). Measured per state: UR5 35.6 -> 29.5 ns, Panda 53.5 -> 45.8.
                let avx512 = quote! {
                    #[cfg(target_arch = "x86_64")]
                    #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
                    #[inline(never)]
                    unsafe fn write_avx512(#args8, out: &mut ::core::mem::MaybeUninit<#ret8>) {
                        #[allow(dead_code)]
                        const L: usize = 8;
                        type T = #rt::Fused;
                        use #rt::Arith as _;
                        let out_ptr = out.as_mut_ptr().cast::<[f64; 8]>();
                        #into
                    }
                    #[cfg(target_arch = "x86_64")]
                    if #rt::has_avx512() {
                        let mut out = ::core::mem::MaybeUninit::<#ret8>::uninit();
                        // SAFETY: the CPU has AVX-512 (checked just above); `write_avx512`
                        // writes every element of `out`.
                        unsafe {
                            write_avx512(#call, &mut out);
                            return out.assume_init();
                        }
                    }
                };
                return quote! {
                    fn #name(#args8) -> #ret8 {
                        #avx512
                        #fallback
                    }
                };
            }
            return quote! {
                fn #name(#args8) -> #ret8 {
                    #avx512
                    #fallback
                }
            };
        }
        quote! {
            fn #name(#args8) -> #ret8 {
                #[inline(always)]
                fn lanes<const L: usize, T: #rt::Arith>(#args_l) -> #ret_l { #body }
                #avx512
                #pass_fns
                #[inline(always)]
                fn groups<const M: usize, T: #rt::Arith>(#args8 #pass_param) -> #ret8 {
                    let mut out = #zeros;
                    #(#passes)*
                    out
                }
                #avx2
                groups::<#group, #default_arith>(#call #pass)
            }
        }
    }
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
/// 193 -> 162 ns; the UR5's (0.82) 1.13x slower, the 2R arm's (1.36) 1.16x slower.
fn regressor_on_lanes(d: &Derivation) -> bool {
    if !lanes_compile_fast(d) {
        return false;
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
    lanes * 5 <= scalar * 3
}
