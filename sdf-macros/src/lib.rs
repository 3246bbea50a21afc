//! `sdf!{}`: scenes embedded in Rust, checked at compile time.
//!
//! The body is scene language (`shared/scene-language.md`), parsed by the same parser that
//! reads `.sdf` files. While rustc compiles, the macro parses the scene, lowers it to the
//! Program and prints its WGSL, which naga validates; every fault is a compile error at the
//! tokens that caused it, several at once where the parser finds several. The expansion is an
//! `sdf_dsl::EmbeddedScene`: the scene, and its WGSL as a `&'static str`, byte for byte what
//! `sdf_codegen::emit_scene` prints for it with default options.
//!
//! Use it through `sdf_runtime::sdf!`, which names the crates for the expansion. Used directly,
//! the expansion refers to `::sdf_dsl`.
//!
//! Not yet here (issue 4): braced Rust expressions as runtime parameters, the generated
//! parameter struct, and the native Rust function.

use proc_macro2::{Span, TokenStream, TokenTree};
use quote::quote;

/// Compiles a scene; see the crate documentation.
#[proc_macro]
pub fn sdf(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    expand(input.into())
        .unwrap_or_else(|errors| {
            // One `compile_error!` per fault, in a block that has every type (`loop {}` is
            // `!`), so the faults are all that rustc reports.
            let errors = errors.into_compile_error();
            quote! {{ #errors loop {} }}
        })
        .into()
}

fn expand(input: TokenStream) -> syn::Result<TokenStream> {
    let (path, body) = split_crate_path(input)?;
    let parsed = sdf_dsl::syntax::parse_tokens(body.clone(), true).map_err(|failed| {
        combine(
            failed
                .errors
                .iter()
                .map(|e| error_at(e.span, &failed.spans, &e.message)),
        )
    })?;
    if !parsed.rust_blocks.is_empty() {
        let errors = parsed.rust_blocks.iter().map(|block| {
            let span = block.tokens.clone().into_iter().next().map_or_else(Span::call_site, |t| t.span());
            syn::Error::new(span, "a Rust expression standing for a number is not supported yet in `sdf!{}`; use `param(..)`")
        });
        return Err(combine(errors));
    }
    let program = sdf_dsl::lower(&parsed.scene.shape)
        .map_err(|e| error_at(e.span, &parsed.spans, &e.message))?;
    let wgsl = sdf_codegen::emit_scene(&program, &Default::default())
        .map_err(|e| syn::Error::new(Span::call_site(), e.to_string()))?
        .source;
    let source = body.to_string();
    Ok(quote! {{
        static SCENE: ::std::sync::OnceLock<#path::Scene> = ::std::sync::OnceLock::new();
        #path::EmbeddedScene {
            scene: SCENE
                .get_or_init(|| #path::parse_scene(#source).expect("the scene was checked when it was compiled"))
                .clone(),
            wgsl: #wgsl,
        }
    }})
}

/// Splits off the `@ path ;` that `sdf_runtime::sdf!` puts in front of the scene, naming the
/// `sdf_dsl` crate as the user sees it.
fn split_crate_path(input: TokenStream) -> syn::Result<(TokenStream, TokenStream)> {
    let mut tokens = input.into_iter().peekable();
    match tokens.peek() {
        Some(TokenTree::Punct(p)) if p.as_char() == '@' => {
            tokens.next();
            let mut path = TokenStream::new();
            for t in tokens.by_ref() {
                match &t {
                    TokenTree::Punct(p) if p.as_char() == ';' => {
                        return Ok((path, tokens.collect()));
                    }
                    _ => path.extend([t]),
                }
            }
            Err(syn::Error::new(
                Span::call_site(),
                "expected `;` after the crate path",
            ))
        }
        _ => Ok((quote!(::sdf_dsl), tokens.collect())),
    }
}

/// A compile error at the tokens behind a scene span.
fn error_at(span: sdf_dsl::Span, spans: &[Span], message: &str) -> syn::Error {
    let at = match span.origin {
        sdf_dsl::span::Origin::Text { token } => spans.get(token as usize).copied(),
        _ => None,
    };
    syn::Error::new(at.unwrap_or_else(Span::call_site), message)
}

fn combine(errors: impl IntoIterator<Item = syn::Error>) -> syn::Error {
    let mut errors = errors.into_iter();
    let mut first = errors
        .next()
        .unwrap_or_else(|| syn::Error::new(Span::call_site(), "the scene has an error"));
    for e in errors {
        first.combine(e);
    }
    first
}
