//! A floating robot's items: the unit type implementing `FloatingRobot<NQ, NV, P>`, its data as
//! inherent constants, and every function of the floating set (the functions and frames of
//! the options are an arm's; a floating robot always has the whole set).

use super::*;
use crate::derivation::FloatingTerms;

/// The items of one floating robot (see [`robot_items`]).
pub(super) fn floating_items(
    model: &Model,
    d: &Derivation,
    f: &FloatingTerms,
    ty: &proc_macro2::Ident,
    rt: &TokenStream,
    options: &Options,
) -> TokenStream {
    let (nq, nv, p) = (
        Literal::usize_unsuffixed(f.nq),
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let source = source_name(model);
    let doc = format!(
        " `{}`: a floating base and {} joints (NQ = {}, NV = {}), {} inertial parameters, generated from `{source}`.",
        model.name,
        model.dof(),
        f.nq,
        d.dof,
        d.params
    );
    let dispatch = Dispatch {
        rt,
        dof: d.dof,
        nq: f.nq,
        params: d.params,
        avx2: options.variant(Variant::Avx2),
        avx512: false,
    };
    let consts = constants(model, &source, rt);
    let functions = functions(model, d, f, &dispatch);
    quote! {
        #[doc = #doc]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct #ty;

        #[allow(unused_variables, clippy::all)]
        impl #ty {
            #consts
            /// Entries of q: the base's 7, then the joints'.
            pub const NQ: usize = #nq;
            /// Entries of v: the base's 6, then the joints'.
            pub const NV: usize = #nv;
        }

        #[allow(unused_variables, unused_parens, clippy::all)]
        impl #rt::FloatingRobot<#nq, #nv, #p> for #ty {
            fn name(&self) -> &'static str { Self::NAME }
            fn joint_names(&self) -> &'static [&'static str] { &Self::JOINT_NAMES }
            fn param_names(&self) -> &'static [&'static str] { &Self::PARAM_NAMES }
            fn nominal_params(&self) -> [f64; #p] { Self::NOMINAL_PARAMS }
            fn gravity_vector(&self) -> [f64; 3] { Self::GRAVITY }
            fn bodies(&self) -> &'static [#rt::BodyInfo] { Self::BODIES }
            fn frames(&self) -> &'static [#rt::FrameInfo] { Self::FRAMES }
            #functions
        }
    }
}

/// The bodies of the floating set's functions.
fn functions(model: &Model, d: &Derivation, f: &FloatingTerms, dispatch: &Dispatch) -> TokenStream {
    let rt = dispatch.rt;
    let (nv, p) = (
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    // The isomorphic limbs (legs, arms) four lanes at a time where the functions' cost is.
    let first = crate::derivation::BASE_NV;
    let families = lanes::limb_families(model, first);
    let pushed = |k: usize| lanes::pushed_seeds(model, first, &families, &f.pushed[k]);
    let in_lanes = |out: &Out, seeds: Vec<Vec<Id>>| schedule::lanes_body(&d.graph, out, rt, &seeds);

    let mut mass_seeds = lanes::matrix_seeds(&families, &d.mass);
    mass_seeds.extend(lanes::pushed_seeds(model, first, &families, &f.added));
    let mass_seeds_for_centroidal = mass_seeds.clone();
    let mut fd_seeds = mass_seeds.clone();
    fd_seeds.extend(lanes::vector_seeds(&families, &d.bias));
    fd_seeds.extend(pushed(1));
    let mut tau_seeds = lanes::vector_seeds(&families, &d.tau);
    tau_seeds.extend(pushed(0));
    let vector = quote!([f64; #nv]);
    let matrix = quote!([[f64; #nv]; #nv]);
    let mut items = TokenStream::new();
    let fns = [
        (
            "inverse_dynamics",
            &["q", "qd", "qdd", "theta"][..],
            vector.clone(),
            in_lanes(&Out::vector(&d.tau), tau_seeds),
        ),
        (
            "mass_matrix",
            &["q", "theta"][..],
            matrix.clone(),
            in_lanes(&Out::matrix(&d.mass), mass_seeds),
        ),
        (
            "coriolis_matrix",
            &["q", "qd", "theta"][..],
            matrix,
            in_lanes(
                &Out::matrix(&d.coriolis),
                lanes::matrix_seeds(&families, &d.coriolis),
            ),
        ),
        (
            "gravity",
            &["q", "theta"][..],
            vector.clone(),
            in_lanes(
                &Out::vector(&d.gravity),
                lanes::vector_seeds(&families, &d.gravity),
            ),
        ),
        (
            "regressor",
            &["q", "qd", "qdd"][..],
            quote!([[f64; #p]; #nv]),
            in_lanes(
                &Out::matrix(&d.regressor),
                lanes::regressor_seeds(model, first, &families, &d.regressor),
            ),
        ),
        (
            "regressor_sl",
            &["q", "qd", "v", "a"][..],
            quote!([[f64; #p]; #nv]),
            in_lanes(
                &Out::matrix(&d.regressor_sl),
                lanes::regressor_seeds(model, first, &families, &d.regressor_sl),
            ),
        ),
        (
            "forward_dynamics",
            &["q", "qd", "tau", "theta"][..],
            vector,
            solve::sparse_forward_dynamics_body(d, rt, &fd_seeds),
        ),
    ];
    for (name, args, ret, b) in fns {
        items.extend(dispatch.function(name, args, ret, b));
    }
    items.extend(dispatch.function(
        "centroidal_momentum_matrix",
        &["q", "theta"],
        quote!([[f64; #nv]; 6]),
        centroidal(d, f, &families, mass_seeds_for_centroidal, rt),
    ));
    items.extend(kinematics(d, f, dispatch));
    items
}

/// A_G = [R M_lin; R M_ang − R [h]× M_lin / m] from M's base rows (see [`FloatingTerms`]), the
/// limbs' columns in lanes with the base rows of M they come from.
fn centroidal(
    d: &Derivation,
    f: &FloatingTerms,
    families: &[lanes::Family],
    mut seeds: Vec<Vec<Id>>,
    rt: &TokenStream,
) -> TokenStream {
    let [lin, ang, corr] = &f.centroidal;
    for part in [lin, ang, corr] {
        for row in part {
            seeds.extend(lanes::vector_seeds(families, row));
        }
    }
    let parts = Out::Tuple(vec![
        Out::matrix(lin),
        Out::matrix(ang),
        Out::matrix(corr),
        Out::Scalar(f.total_mass),
    ]);
    let body = schedule::lanes_body(&d.graph, &parts, rt, &seeds);
    let nv = Literal::usize_unsuffixed(d.dof);
    quote! {
        let (lin, ang, corr, m) = { #body };
        let inv = 1.0 / m;
        let angular = |i: usize| -> [f64; #nv] {
            ::core::array::from_fn(|j| ang[i][j] - corr[i][j] * inv)
        };
        [lin[0], lin[1], lin[2], angular(0), angular(1), angular(2)]
    }
}

/// The frame Jacobians, poses and centre of mass.
fn kinematics(d: &Derivation, f: &FloatingTerms, dispatch: &Dispatch) -> TokenStream {
    let rt = dispatch.rt;
    let (nq, nv, p) = (
        Literal::usize_unsuffixed(f.nq),
        Literal::usize_unsuffixed(d.dof),
        Literal::usize_unsuffixed(d.params),
    );
    let frame = |part: &dyn Fn(&crate::derivation::FrameTerms) -> Out| {
        super::frame_match(&d.graph, &f.jacobians, part, rt)
    };
    let jacobian = frame(&|t| Out::matrix(&t.jacobian));
    let velocity = frame(&|t| Out::vector(&t.velocity));
    let bias = frame(&|t| Out::vector(&t.bias));
    let poses = Out::Array(
        f.body_poses
            .iter()
            .map(|(r, t)| Out::Pose(*r, *t))
            .collect(),
    );
    let poses = function_body(&d.graph, &poses, rt);
    let mut com = f.mass_moment.to_vec();
    com.push(f.total_mass);
    let com = function_body(&d.graph, &Out::vector(&com), rt);
    quote! {
        fn frame_jacobian(&self, frame: usize, q: &[f64; #nq]) -> [[f64; #nv]; 6] { #jacobian }
        fn frame_velocity(&self, frame: usize, q: &[f64; #nq], qd: &[f64; #nv]) -> [f64; 6] { #velocity }
        fn frame_acceleration_bias(&self, frame: usize, q: &[f64; #nq], qd: &[f64; #nv]) -> [f64; 6] { #bias }
        fn body_poses(&self, q: &[f64; #nq]) -> #rt::__private::Vec<#rt::Pose> {
            let poses = { #poses };
            poses.into_iter().collect()
        }
        fn center_of_mass(&self, q: &[f64; #nq], theta: &[f64; #p]) -> [f64; 3] {
            let [x, y, z, m] = { #com };
            [x / m, y / m, z / m]
        }
    }
}
