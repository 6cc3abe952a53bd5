//! `symdyn::robot!(Arm, "robots/arm.urdf");`: derives a description's dynamics at compile time
//! and expands to `pub struct Arm;` implementing `symdyn::Robot<N, P>`.

use std::path::PathBuf;

use proc_macro::TokenStream;
use quote::quote;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

/// `Type, "path"` with an optional `, strict`.
struct Input {
    ty: Ident,
    path: LitStr,
    strict: bool,
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let ty: Ident = input.parse()?;
        input.parse::<Token![,]>()?;
        let path: LitStr = input.parse()?;
        let mut strict = false;
        if input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let flag: Ident = input.parse()?;
            if flag != "strict" {
                return Err(syn::Error::new(
                    flag.span(),
                    "expected `strict` or nothing after the path",
                ));
            }
            strict = true;
            input.parse::<Option<Token![,]>>()?;
        }
        if !input.is_empty() {
            return Err(input.error("expected `robot!(Type, \"path/to/description\")` or `robot!(Type, \"path\", strict)`"));
        }
        Ok(Input { ty, path, strict })
    }
}

/// Generates a robot type from a description file (symdyn TOML, DH table or URDF).
///
/// ```ignore
/// symdyn::robot!(Arm, "robots/arm.urdf");          // path relative to CARGO_MANIFEST_DIR
/// symdyn::robot!(Arm, "robots/arm.urdf", strict);  // triangle-inequality warnings are errors
/// ```
///
/// The type gets `Arm::WARNINGS` (through `Robot::WARNINGS`): what the generator warned about.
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
    let model = symdyn_derive::load_with(&path, input.strict).map_err(|e| e.to_string())?;
    let items =
        symdyn_derive::generate_items(&model, &input.ty, symdyn_derive::DEFAULT_RUNTIME_PATH)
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
