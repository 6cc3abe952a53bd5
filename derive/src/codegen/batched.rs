//! The batched forms (variant `x8`): eight states a call, the bodies on lanes.

use super::schedule::Reg;
use super::*;

/// The batched forms of the functions generated (variant `x8`): the same bodies on lanes, the
/// state arguments rebound to lane rows.
pub(super) fn batched_functions(
    d: &Derivation,
    dispatch: &Dispatch,
    options: &Options,
) -> Vec<(&'static str, TokenStream)> {
    let rt = dispatch.rt;
    let (n, p) = (d.dof, d.params);
    let avx512 = dispatch.avx512;
    // Each body on `Lanes<L>` (the default variant), on `Zmm8` for AVX-512, and with `ymm` on
    // `Ymm4` for AVX2 (else the AVX2 variant runs the `Lanes<L>` body).
    let x8 = |out: &Out, ymm: bool| {
        (
            arith_body(&d.graph, out, rt, Lanes::Arrays),
            if avx512 {
                schedule::reg_body(&d.graph, out, rt, Lanes::Arrays, Reg::Zmm8)
            } else {
                TokenStream::new()
            },
            if ymm {
                schedule::reg_body(&d.graph, out, rt, Lanes::Arrays, Reg::Ymm4)
            } else {
                TokenStream::new()
            },
        )
    };
    let rows = |names: &[&str]| {
        let names: Vec<_> = names.iter().map(|s| format_ident!("{}", s)).collect();
        (
            quote!(let (#(#names,)*) = (#(#rt::__private::Lanes::rows(#names),)*);),
            // SAFETY (in the generated code): Zmm8 bodies run only in the AVX-512 variant.
            quote!(let (#(#names,)*) = (#(unsafe { #rt::__private::Zmm8::rows(#names) },)*);),
            // SAFETY (in the generated code): Ymm4 bodies run only in the AVX2 variant.
            quote!(let (#(#names,)*) = (#(unsafe { #rt::__private::Ymm4::rows(#names) },)*);),
        )
    };
    let (state, fd_state, q) = (
        rows(&["q", "qd", "qdd"]),
        rows(&["q", "qd", "tau"]),
        rows(&["q"]),
    );
    // An absent `Ymm4` body stays absent (the AVX2 variant then runs the `Lanes<L>` one).
    let with = |(rl, rz, ry): &Rows, (bl, bz, by): Bodies| {
        let ymm = (!by.is_empty()).then(|| quote!(#ry #by));
        (quote!(#rl #bl), quote!(#rz #bz), ymm.unwrap_or_default())
    };
    // M and g stay on `Lanes<8>` in the AVX2 variant: measured per state on Zen 3, on `Ymm4`
    // registers in two passes they ran slower (the UR5's M 38 -> 53 ns, g 25 -> 32; the
    // Panda's M 49 -> 67, g 29 -> 36), the passes' copies of the output weighing more than
    // the bodies' arithmetic, while the forward dynamics (UR5 167 -> 115, Panda 168 -> 133)
    // and the Panda's τ (104 -> 84) ran faster (docs/speed.md).
    // Lanes per pass, by size (additions and multiplications): measured, eight at once (two AVX2
    // registers a value) ran τ, M and g 1.3-1.4x faster than two passes of four, and the UR5's
    // forward dynamics 1.25x, but spilled the Panda's, which two passes of four ran 2.3x faster.
    // The bound lies between the shipped UR5's forward dynamics (848 nodes: eight at once 74
    // ns per state, four 99) and the UR5 of example-robot-data's URDF (956 nodes: eight 176,
    // four 118; best of alternating runs on Zen 3 with AVX2).
    let nodes = |ids: &[Id]| super::schedule::operations(&d.graph, &d.graph.reachable(ids));
    let f = |name: &str, args: &[&str], shape: &[usize], body: Bodies, nodes: usize| {
        let b = Batched {
            rt,
            dof: n,
            params: Some(p),
            group: if nodes > 900 { 4 } else { 8 },
            fallback: None,
            into: None,
            into_ymm: None,
            avx2: dispatch.avx2,
            avx512,
        };
        b.function(name, args, shape, body)
    };
    let mut impls = Vec::new();
    if options.has(Function::InverseDynamics) {
        let tau = with(
            &state,
            x8(&Out::vector(&d.tau), nodes(&d.tau) >= YMM_MIN_NODES),
        );
        let f = f("inverse_dynamics_x8", &["q", "qd", "qdd"], &[n], tau, 0);
        impls.push(("InverseDynamicsX8", f));
    }
    if options.has(Function::MassMatrix) {
        let mass = with(&q, x8(&Out::matrix(&d.mass), false));
        impls.push((
            "MassMatrixX8",
            f("mass_matrix_x8", &["q"], &[n, n], mass, 0),
        ));
    }
    if options.has(Function::Gravity) {
        let grav = with(&q, x8(&Out::vector(&d.gravity), false));
        impls.push(("GravityX8", f("gravity_x8", &["q"], &[n], grav, 0)));
    }
    if options.has(Function::ForwardDynamics) {
        let fd_ids: Vec<Id> = d.mass.iter().flatten().chain(&d.bias).copied().collect();
        let ymm = nodes(&fd_ids) >= YMM_MIN_NODES;
        let fd = with(&fd_state, forward_dynamics_bodies(d, rt, avx512, ymm));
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

/// Below this many operations (additions and multiplications) τ x8 and the forward dynamics
/// x8 keep `Lanes<8>` in the AVX2 variant: two passes of a small body on `Ymm4` cost more than
/// they save (the 2R arm's τ x8 7 -> 13 ns per state, its forward dynamics 9 -> 17).
const YMM_MIN_NODES: usize = 400;

/// The forward dynamics' body on `Lanes<L>`, with `ymm` on `Ymm4` and with `avx512` on `Zmm8`.
fn forward_dynamics_bodies(d: &Derivation, rt: &TokenStream, avx512: bool, ymm: bool) -> Bodies {
    let zmm = if avx512 {
        solve::forward_dynamics_body(d, rt, solve::Form::Zmm8)
    } else {
        TokenStream::new()
    };
    (
        solve::forward_dynamics_body(d, rt, solve::Form::Lanes),
        zmm,
        if ymm {
            solve::forward_dynamics_body(d, rt, solve::Form::Ymm4)
        } else {
            TokenStream::new()
        },
    )
}

/// A batched body's argument rows, or the body itself, for the default (`Lanes<L>`), AVX-512
/// (`Zmm8`) and AVX2 (`Ymm4`) variants.
type Rows = (TokenStream, TokenStream, TokenStream);
type Bodies = (TokenStream, TokenStream, TokenStream);

/// The batched regressor. Its output (N × P × 8 values, 31 KB for the Panda) bounds it by
/// stores, not arithmetic, so a large one writes it once, straight into the caller's return
/// slot: on `Zmm8` registers (AVX-512; UR5 40 against 291 ns per state by eight scalar calls,
/// Panda 61 against 481), and on `Ymm4` registers in two passes, each writing its half of every
/// entry (AVX2). Measured on Zen 3 per state, one bench binary: UR5 99 ns against 455 by eight
/// scalar calls copied into lanes, Panda 138 against 750, where the scalar Y took 210 and 260;
/// through a four-lane array copied out, or with the output built on the stack and copied
/// (a 23 KB `memcpy`), it was slower than the scalar Y. The default variant keeps the
/// scalar calls. Small regressors run on lanes everywhere: the 2R arm's took 10 ns per state
/// so, and 55 ns by eight scalar calls, whose copying then dominates.
pub(super) fn regressor_x8(
    d: &Derivation,
    dispatch: &Dispatch,
    state: &Rows,
    x8: &dyn Fn(&Out, bool) -> Bodies,
    nodes: &dyn Fn(&[Id]) -> usize,
) -> TokenStream {
    let rt = dispatch.rt;
    let (n, p) = (d.dof, d.params);
    let (nl, pl) = (Literal::usize_unsuffixed(n), Literal::usize_unsuffixed(p));
    let reg_ids: Vec<Id> = d.regressor.iter().flatten().copied().collect();
    let large = nodes(&reg_ids) >= 400;
    let per_state = quote! {
        #rt::__private::per_state(&[q, qd, qdd], |[q, qd, qdd]| <Self as #rt::Regressor<#nl, #pl>>::regressor(self, q, qd, qdd))
    };
    let (rows, rows_zmm, rows_ymm) = state;
    let reg = if large {
        Default::default()
    } else {
        // A small regressor keeps `Lanes<8>` in the AVX2 variant too.
        let (bl, bz, _) = x8(&Out::matrix(&d.regressor), false);
        (quote!(#rows #bl), quote!(#rows_zmm #bz), TokenStream::new())
    };
    Batched {
        rt,
        dof: n,
        params: None,
        group: 8,
        fallback: large.then_some(per_state),
        into: (large && dispatch.avx512).then(|| {
            let b = schedule::reg_body_into(&d.graph, &Out::matrix(&d.regressor), rt, Reg::Zmm8);
            quote!(#rows_zmm #b)
        }),
        into_ymm: (large && dispatch.avx2).then(|| {
            let b = schedule::reg_body_into(&d.graph, &Out::matrix(&d.regressor), rt, Reg::Ymm4);
            quote!(#rows_ymm #b)
        }),
        avx2: dispatch.avx2,
        avx512: dispatch.avx512,
    }
    .function("regressor_x8", &["q", "qd", "qdd"], &[n, p], reg)
}

/// One batched function: eight states in, its body run on groups of lanes.
pub(super) struct Batched<'a> {
    pub(super) rt: &'a TokenStream,
    pub(super) dof: usize,
    /// θ's length, when the function takes θ.
    pub(super) params: Option<usize>,
    /// Lanes per pass of the body (8 or 4), in the AVX2 variant and the default one alike.
    pub(super) group: usize,
    /// What the function runs instead of the body on lanes, if not that.
    pub(super) fallback: Option<TokenStream>,
    /// With a fallback, the AVX-512 body as statements writing through `out_ptr` (see
    /// `reg_body_into`), for an output that starts uninitialised.
    pub(super) into: Option<TokenStream>,
    /// With a fallback, the AVX2 body on `Ymm4` as such statements, one half of each leaf a
    /// pass.
    pub(super) into_ymm: Option<TokenStream>,
    /// Whether to compile an AVX2 + FMA variant, taken at run time where the CPU has them.
    pub(super) avx2: bool,
    /// Whether to compile an AVX-512 variant on `Zmm8`.
    pub(super) avx512: bool,
}

impl Batched<'_> {
    /// `[[f64; lanes]; a]` or `[[[f64; lanes]; b]; a]` for `shape` [a] or [a, b].
    pub(super) fn ty(shape: &[usize], lanes: TokenStream) -> TokenStream {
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
    pub(super) fn function(
        &self,
        name: &str,
        args: &[&str],
        shape: &[usize],
        (body, body_zmm, body_ymm): Bodies,
    ) -> TokenStream {
        let sig = self.signature(name, args, shape);
        let ymm = self
            .ymm_into(&sig)
            .unwrap_or_else(|| self.ymm_passes(&sig, shape, &body_ymm));
        match &self.fallback {
            Some(fallback) => self.fallback_function(&sig, fallback, &body_zmm, &ymm),
            None => self.lanes_function(&sig, shape, &body, &body_zmm, &ymm),
        }
    }

    /// With AVX2 and FMA, the body on `Ymm4` registers in two passes of four lanes, one
    /// non-inlined function called twice. On `Lanes<L>` arrays LLVM's SLP vectoriser left
    /// large bodies at 1.4-2.4x their scalar form per state (the regressor at half of it).
    fn ymm_passes(&self, sig: &Signature, shape: &[usize], body_ymm: &TokenStream) -> TokenStream {
        if !self.avx2 || body_ymm.is_empty() {
            return TokenStream::new();
        }
        let (rt, n) = (self.rt, Literal::usize_unsuffixed(self.dof));
        let (args, call, args4) = (&sig.args, &sig.call, &sig.args4);
        let (ret8, ret4) = (&sig.ret8, Self::ty(shape, quote!(4)));
        let zeros = Self::zeros(shape);
        let pass = self.register_fn(
            quote!(#[inline(never)] unsafe fn pass_ymm(#args4) -> #ret4),
            "avx2,fma",
            4,
            body_ymm,
        );
        quote! {
            #pass
            #[cfg(target_arch = "x86_64")]
            if #rt::has_avx2() {
                let mut out: #ret8 = #zeros;
                for offset in [0, 4] {
                    #(let #args = &#rt::__private::lane_group::<4, #n>(#args, offset);)*
                    // SAFETY: the CPU has AVX2 and FMA (checked just above).
                    let group = unsafe { pass_ymm(#call) };
                    #rt::__private::PutLanes::put_lanes(&mut out, &group, offset);
                }
                return out;
            }
        }
    }

    /// `[[0.0f64; 8]; a]` or `[[[0.0f64; 8]; b]; a]` for `shape` [a] or [a, b].
    fn zeros(shape: &[usize]) -> TokenStream {
        shape.iter().rev().fold(quote!([0.0f64; 8]), |inner, &k| {
            let k = Literal::usize_unsuffixed(k);
            quote!([#inner; #k])
        })
    }

    /// The function `head` (a signature) of a register body (`Zmm8` or `Ymm4`, `lanes` wide),
    /// compiled with `features`.
    fn register_fn(
        &self,
        head: TokenStream,
        features: &str,
        lanes: usize,
        body: &TokenStream,
    ) -> TokenStream {
        let (rt, lanes) = (self.rt, Literal::usize_unsuffixed(lanes));
        quote! {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = #features)]
            #head {
                // The lane count of the zeros an output starts as (not every body has them).
                #[allow(dead_code)]
                const L: usize = #lanes;
                type T = #rt::__private::Fused;
                use #rt::__private::Arith as _;
                #body
            }
        }
    }

    /// The pieces of the signature every form of the function shares.
    fn signature(&self, name: &str, args: &[&str], shape: &[usize]) -> Signature {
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
        let th = theta.iter();
        Signature {
            name: format_ident!("{}", name),
            call: quote!(#(#args),* #(, #th)*),
            args8: params(quote!(8)),
            args_l: params(quote!(L)),
            args_g: params({
                let group = Literal::usize_unsuffixed(self.group);
                quote!(#group)
            }),
            args4: params(quote!(4)),
            ret8: Self::ty(shape, quote!(8)),
            args,
            theta,
        }
    }

    /// A function that runs `fallback` (the scalar form per state), or on AVX-512 the body:
    /// on all eight lanes, or written through `out_ptr` where the body is given that way.
    fn fallback_function(
        &self,
        sig: &Signature,
        fallback: &TokenStream,
        body_zmm: &TokenStream,
        ymm: &TokenStream,
    ) -> TokenStream {
        let (rt, name, args8, ret8, call) = (self.rt, &sig.name, &sig.args8, &sig.ret8, &sig.call);
        let Some(into) = self.into.as_ref().filter(|_| self.avx512) else {
            let avx512 = self.all_avx512(sig, body_zmm);
            return quote! {
                fn #name(&self, #args8) -> #ret8 {
                    #avx512
                    #ymm
                    #fallback
                }
            };
        };
        // Zeroed first, the output took a memset of all of it before its stores (the Panda's
        // 31 KB). Left uninitialised, each element is written once; by a non-inlined function
        // taking `&mut MaybeUninit`, so that the compiler hands it the caller's return slot
        // (written inline, the array was built on the stack and copied out). Measured per
        // state: UR5 35.6 -> 29.5 ns, Panda 53.5 -> 45.8.
        let avx512 = quote! {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
            #[inline(never)]
            unsafe fn write_avx512(#args8, out: &mut ::core::mem::MaybeUninit<#ret8>) {
                #[allow(dead_code)]
                const L: usize = 8;
                type T = #rt::__private::Fused;
                use #rt::__private::Arith as _;
                let out8 = out.as_mut_ptr().cast::<[f64; 8]>();
                let out_ptr = out8;
                #into
            }
        };
        // SAFETY (in the generated code): the CPU has AVX-512; `write_avx512` writes every
        // element of `out`.
        let avx512 = Self::return_written(
            avx512,
            quote!(#rt::has_avx512()),
            quote!(write_avx512(#call, &mut out)),
            ret8,
        );
        quote! {
            fn #name(&self, #args8) -> #ret8 {
                #avx512
                #ymm
                #fallback
            }
        }
    }

    /// With AVX2 and a body written through `out_ptr` (`into_ymm`), that body on `Ymm4`
    /// registers in two passes of four lanes, each writing its half of every leaf of the
    /// caller's uninitialised output, the first the structural zeros too. The Y of an arm is
    /// such a body: its output (8 × N × P values) is what bounds it, and a pass into a
    /// four-lane array copied out after, or eight scalar calls copied into lanes, wrote it twice
    /// (measured per state against the scalar Y on Zen 3, see `regressor_x8`).
    fn ymm_into(&self, sig: &Signature) -> Option<TokenStream> {
        let into = self.into_ymm.as_ref().filter(|_| self.avx2)?;
        let (rt, n) = (self.rt, Literal::usize_unsuffixed(self.dof));
        let (args, args4, args8) = (&sig.args, &sig.args4, &sig.args8);
        let (ret8, call) = (&sig.ret8, &sig.call);
        let writers = quote! {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            #[inline(never)]
            unsafe fn write_ymm(#args4, out8: *mut [f64; 8], half: usize) {
                #[allow(dead_code)]
                const L: usize = 4;
                type T = #rt::__private::Fused;
                use #rt::__private::Arith as _;
                // SAFETY: `half` is 0 or 1, within the first leaf.
                let out_ptr = unsafe { out8.cast::<[f64; 4]>().add(half) };
                #into
            }
            // Not inlined and taking `&mut MaybeUninit`, so that the compiler hands it the
            // caller's return slot (inline, the output was built on the stack and copied out).
            #[cfg(target_arch = "x86_64")]
            #[inline(never)]
            unsafe fn write_ymm_passes(#args8, out: &mut ::core::mem::MaybeUninit<#ret8>) {
                let out8 = out.as_mut_ptr().cast::<[f64; 8]>();
                for half in [0, 1] {
                    #(let #args = &#rt::__private::lane_group::<4, #n>(#args, 4 * half);)*
                    // SAFETY: the caller's CPU has AVX2 and FMA.
                    unsafe { write_ymm(#call, out8, half) };
                }
            }
        };
        // SAFETY (in the generated code): the CPU has AVX2 and FMA. The first pass writes the
        // zeros and the first half of every other leaf, the second pass the second halves: all
        // of `out`.
        Some(Self::return_written(
            writers,
            quote!(#rt::has_avx2()),
            quote!(write_ymm_passes(#call, &mut out)),
            ret8,
        ))
    }

    /// `writers`, then where `check` holds: `write` (a call writing every element of `out`)
    /// into an uninitialised `out`, returned. Through a non-inlined writer taking
    /// `&mut MaybeUninit`, the compiler hands it the caller's return slot.
    fn return_written(
        writers: TokenStream,
        check: TokenStream,
        write: TokenStream,
        ret8: &TokenStream,
    ) -> TokenStream {
        quote! {
            #writers
            #[cfg(target_arch = "x86_64")]
            if #check {
                let mut out = ::core::mem::MaybeUninit::<#ret8>::uninit();
                unsafe {
                    #write;
                    return out.assume_init();
                }
            }
        }
    }

    /// With AVX-512 the body runs once on eight lanes, one register a value, whatever its
    /// size: measured, τ x8 1.2-1.5x, M x8 1.5-1.9x, g x8 2.1x faster than on AVX2, and the
    /// Panda's forward dynamics x8 2.3x (no spills with 32 registers).
    fn all_avx512(&self, sig: &Signature, body_zmm: &TokenStream) -> Option<TokenStream> {
        let (rt, args8, ret8, call) = (self.rt, &sig.args8, &sig.ret8, &sig.call);
        self.avx512.then(|| {
            let f = self.register_fn(
                quote!(unsafe fn all_avx512(#args8) -> #ret8),
                "avx2,fma,avx512f,avx512vl",
                8,
                body_zmm,
            );
            quote! {
                #f
                #[cfg(target_arch = "x86_64")]
                if #rt::has_avx512() {
                    // SAFETY: the CPU has AVX-512 (checked just above).
                    return unsafe { all_avx512(#call) };
                }
            }
        })
    }

    /// The function on lanes: the body for `L` lanes, run on all eight (AVX-512) or on groups
    /// of `self.group` in the AVX2 and default variants.
    fn lanes_function(
        &self,
        sig: &Signature,
        shape: &[usize],
        body: &TokenStream,
        body_zmm: &TokenStream,
        ymm: &TokenStream,
    ) -> TokenStream {
        let rt = self.rt;
        let group = Literal::usize_unsuffixed(self.group);
        let (name, args8, ret8, call, args_l) =
            (&sig.name, &sig.args8, &sig.ret8, &sig.call, &sig.args_l);
        let ret_l = Self::ty(shape, quote!(L));
        let zeros = Self::zeros(shape);
        let passes = self.passes(sig);
        let (pass, pass_avx2, pass_param, pass_fns) = self.pass_items(sig, shape);
        // The default variant is the compile target's own arithmetic: fused where the target
        // enables AVX2 and FMA, and the AVX2 variant is then not compiled.
        let default_arith = quote!(#rt::__private::NativeArith);
        let not_native = not_native();
        let avx512 = self.all_avx512(sig, body_zmm);
        let avx2 = (self.avx2 && ymm.is_empty()).then(|| {
            quote! {
                #not_native
                #[target_feature(enable = "avx2,fma")]
                unsafe fn groups_avx2(#args8) -> #ret8 {
                    // SAFETY (the pass): this variant runs only where the CPU has AVX2 and FMA.
                    groups::<#group, #rt::__private::Fused>(#call #pass_avx2)
                }
                #not_native
                if #rt::has_avx2() {
                    // SAFETY: the CPU has AVX2 (checked just above).
                    return unsafe { groups_avx2(#call) };
                }
            }
        });
        quote! {
            fn #name(&self, #args8) -> #ret8 {
                #[inline(always)]
                fn lanes<const L: usize, T: #rt::__private::Arith>(#args_l) -> #ret_l { #body }
                #avx512
                #pass_fns
                #[inline(always)]
                fn groups<const M: usize, T: #rt::__private::Arith>(#args8 #pass_param) -> #ret8 {
                    let mut out = #zeros;
                    #(#passes)*
                    out
                }
                #ymm
                #avx2
                groups::<#group, #default_arith>(#call #pass)
            }
        }
    }

    /// The passes over the eight lanes: one of eight, inlined; or two of four, each a call of
    /// one non-inlined body, so that the code of a large function is not there twice
    /// (measured, the Panda's forward dynamics x8 was 86 KB of AVX2 code unrolled).
    fn passes(&self, sig: &Signature) -> Vec<TokenStream> {
        let (rt, n) = (self.rt, Literal::usize_unsuffixed(self.dof));
        let theta = &sig.theta;
        (0..8)
            .step_by(self.group)
            .map(|offset| {
                let offset = Literal::usize_unsuffixed(offset);
                let group_args = sig
                    .args
                    .iter()
                    .map(|a| quote!(&#rt::__private::lane_group::<M, #n>(#a, #offset)));
                let pass = if self.group == 8 {
                    quote!(lanes::<M, T>)
                } else {
                    quote!(pass)
                };
                quote! {
                    let group = #pass(#(#group_args,)* #theta);
                    #rt::__private::PutLanes::put_lanes(&mut out, &group, #offset);
                }
            })
            .collect()
    }

    /// With passes of four: the pass argument of `groups` in the default and AVX2 variants, its
    /// parameter, and the non-inlined pass functions (none for one pass of eight).
    fn pass_items(
        &self,
        sig: &Signature,
        shape: &[usize],
    ) -> (TokenStream, TokenStream, TokenStream, Option<TokenStream>) {
        // One pass calls the body directly: through an `Fn` argument, the body of eight lanes
        // was compiled outside the AVX2 variant (measured: M x8 2x slower).
        if self.group == 8 {
            return (quote!(), quote!(), quote!(), None);
        }
        let rt = self.rt;
        let group = Literal::usize_unsuffixed(self.group);
        let (args, theta, call, args_g) = (&sig.args, &sig.theta, &sig.call, &sig.args_g);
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
        let ret_g = Self::ty(shape, quote!(#group));
        let default_arith = quote!(#rt::__private::NativeArith);
        let not_native = not_native();
        let pass_avx2_fn = self.avx2.then(|| {
            quote! {
                #not_native
                #[target_feature(enable = "avx2,fma")]
                #[inline(never)]
                unsafe fn pass_avx2(#args_g) -> #ret_g { lanes::<#group, #rt::__private::Fused>(#call) }
            }
        });
        let pass_fns = quote! {
            #[inline(never)]
            fn pass_default(#args_g) -> #ret_g { lanes::<#group, #default_arith>(#call) }
            #pass_avx2_fn
        };
        (
            quote!(, pass_default),
            quote!(, |#(#args,)* #theta| unsafe { pass_avx2(#call) }),
            quote!(, pass: impl Fn(#types_m) -> #ret_m),
            Some(pass_fns),
        )
    }
}

/// The signature of a batched function, in the forms its variants spell it.
struct Signature {
    name: proc_macro2::Ident,
    args: Vec<proc_macro2::Ident>,
    /// `theta`, if the function takes θ.
    theta: Option<TokenStream>,
    /// The arguments as a call passes them on.
    call: TokenStream,
    /// The parameters on 8, `L` and `group` lanes.
    args8: TokenStream,
    args_l: TokenStream,
    args_g: TokenStream,
    args4: TokenStream,
    ret8: TokenStream,
}
