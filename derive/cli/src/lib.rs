//! What the `symdyn-derive` command adds to the generator: generated code formatted as a person
//! reads it, and operation counts taken from that code.

#![warn(missing_docs)]

pub mod stats;

/// A generated file formatted by prettyplease, its `@generated` header kept (a comment, which
/// syn does not carry). The generator itself emits the same code unformatted: the compiler
/// reads it just as well, and build scripts and the macro are spared syn's full grammar.
pub fn format_code(code: &str) -> Result<String, syn::Error> {
    let (header, body) = match code.split_once('\n') {
        Some((h, b)) if h.starts_with("//") => (format!("{h}\n"), b),
        _ => (String::new(), code),
    };
    Ok(header + &prettyplease::unparse(&syn::parse_file(body)?))
}
