//! `symdyn::robot!(Arm, "robots/arm.urdf");`: derives a description's dynamics at compile time
//! and expands to `pub struct Arm;` implementing `symdyn::Robot<N, P>`.

#![warn(missing_docs)]

use std::path::PathBuf;

use proc_macro::TokenStream;
use quote::quote;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

/// `Type, "path"` then, comma-separated and in any order, `strict`, `floating`, `functions(..)`,
/// `variants(..)` and `frames(..)`.
struct Input {
    ty: Ident,
    path: LitStr,
    strict: bool,
    floating: bool,
    functions: Option<Vec<Ident>>,
    variants: Option<Vec<Ident>>,
    frames: Option<Vec<String>>,
}

const USAGE: &str = "expected `robot!(Type, \"path/to/description\")`, optionally followed by \
    `, strict`, `, floating`, `, functions(name, ..)`, `, variants(avx2 | avx512 | x8, ..)` and \
    `, frames(name, ..)`";

/// The names in `( a, b, .. )`.
fn names(input: ParseStream) -> syn::Result<Vec<Ident>> {
    let content;
    syn::parenthesized!(content in input);
    let list = content.parse_terminated(Ident::parse, Token![,])?;
    Ok(list.into_iter().collect())
}

/// The frame names in `( tool0, "link-2", .. )`: identifiers, or strings for names that are
/// not identifiers.
fn frame_names(input: ParseStream) -> syn::Result<Vec<String>> {
    let content;
    syn::parenthesized!(content in input);
    let mut names = Vec::new();
    while !content.is_empty() {
        if content.peek(LitStr) {
            names.push(content.parse::<LitStr>()?.value());
        } else {
            names.push(content.parse::<Ident>()?.to_string());
        }
        if content.parse::<Option<Token![,]>>()?.is_none() {
            break;
        }
    }
    if !content.is_empty() {
        return Err(content.error("expected frame names: `frames(tool0, \"link-2\")`"));
    }
    Ok(names)
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let ty: Ident = input.parse()?;
        input.parse::<Token![,]>()?;
        let path: LitStr = input.parse()?;
        let mut parsed = Input {
            ty,
            path,
            strict: false,
            floating: false,
            functions: None,
            variants: None,
            frames: None,
        };
        while input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let option: Ident = input.parse()?;
            match option.to_string().as_str() {
                "strict" => parsed.strict = true,
                "floating" => parsed.floating = true,
                "functions" => parsed.functions = Some(names(input)?),
                "variants" => parsed.variants = Some(names(input)?),
                "frames" => parsed.frames = Some(frame_names(input)?),
                _ => {
                    return Err(syn::Error::new(
                        option.span(),
                        format!("unknown option `{option}`: {USAGE}"),
                    ))
                }
            }
        }
        if !input.is_empty() {
            return Err(input.error(USAGE));
        }
        Ok(parsed)
    }
}

/// Generates a robot type from a description file (symdyn TOML, DH table or URDF). Its forms
/// (symdyn's crate documentation runs an example of the first as a doctest):
///
/// ```text
/// symdyn::robot!(Arm, "robots/arm.urdf");          // path relative to CARGO_MANIFEST_DIR
/// symdyn::robot!(Arm, "robots/arm.urdf", strict);  // triangle-inequality warnings are errors
/// symdyn::robot!(Arm, "robots/arm.urdf", functions(inverse_dynamics, mass_matrix, gravity));
/// symdyn::robot!(Arm, "robots/arm.urdf", functions(default, all_terms), variants(avx2, x8));
/// symdyn::robot!(Arm, "robots/arm.urdf", frames(tool0));  // frame_jacobian of tool0 only
/// symdyn::robot!(Quad, "robots/go1.urdf", floating);  // the root link floats free
/// ```
///
/// With `floating` (or `floating = true` in the TOML) the type implements
/// `FloatingRobot<NQ, NV, P>` instead: q = [x, y, z, qx, qy, qz, qw, joints], v = [v_base,
/// ω_base, q̇] in base axes, and the whole floating set of functions.
///
/// `functions(..)` picks what is generated (default: `default`, the set M, C, g, τ, Y, Y_sl,
/// forward dynamics and the poses; `all` is every function). Each function is a trait
/// (`MassMatrix`, ...; `use symdyn::prelude::*`), and one not generated is absent, so calling
/// it is a compile error. `variants(..)` picks the CPU variants (`avx2`, the default: AVX2 + FMA
/// chosen at run time; `avx512`) and the batched forms (`x8`); `variants()` compiles each
/// function once, for the compile target. `frames(..)` generates `frame_jacobian` (J, J q̇ and
/// J̇ q̇; the `FrameJacobian` trait) for the frames or links named; `functions(frame_jacobian)`
/// alone gives every frame of a robot up to 8 joints and the named frames of a larger one.
///
/// The type gets `Arm::WARNINGS` (and `Robot::warnings`): what the generator warned about.
/// Every file read is `include_bytes!`-ed, so editing one rebuilds the crate. A bad description
/// is a compile error with the generator's message (file, line, field).
#[proc_macro]
pub fn robot(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as Input);
    match expand(&input) {
        Ok(tokens) => tokens.into(),
        Err(message) => syn::Error::new(input.path.span(), message)
            .to_compile_error()
            .into(),
    }
}

fn expand(input: &Input) -> Result<proc_macro2::TokenStream, String> {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .ok_or("CARGO_MANIFEST_DIR is not set: robot! runs under cargo")?;
    let path = dir.join(input.path.value());
    let mut options = symdyn_derive::Options::default();
    if let Some(functions) = &input.functions {
        let names: Vec<String> = functions.iter().map(Ident::to_string).collect();
        options = options.with_functions(&names).map_err(|e| e.to_string())?;
    }
    if let Some(variants) = &input.variants {
        let names: Vec<String> = variants.iter().map(Ident::to_string).collect();
        options = options.with_variants(&names).map_err(|e| e.to_string())?;
    }
    if let Some(frames) = &input.frames {
        options = options.with_frames(frames);
    }
    let reading = symdyn_derive::Reading {
        strict: input.strict,
        floating: input.floating,
    };
    let model = symdyn_derive::load_as(&path, reading).map_err(|e| e.to_string())?;
    let items = symdyn_derive::generate_items(
        &model,
        &input.ty,
        symdyn_derive::DEFAULT_RUNTIME_PATH,
        &options,
    )
    .map_err(|e| e.to_string())?;
    let watched = model
        .sources
        .iter()
        .map(|p| p.to_string_lossy().into_owned());
    Ok(quote! {
        #items
        // Cargo sees the description through these, so editing it rebuilds the crate.
        const _: &[&[u8]] = &[#(include_bytes!(#watched)),*];
    })
}
