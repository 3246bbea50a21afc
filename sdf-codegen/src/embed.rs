//! The expansion of `sdf!{}`, as a library function so that it can be tested and timed
//! outside rustc (the `sdf-macros` crate only forwards to [`expand`]).
//!
//! The body is scene language, parsed by the same parser that reads `.sdf` files, with one
//! addition: a braced Rust expression (`{ self.radius }`) may stand for a number. It becomes a
//! runtime parameter named after its `let` binding, or `block_N` where it has none (N is its
//! position among all the scene's blocks, counting from 0); the expression is evaluated where
//! the macro is written, and its value (f32 or f64) fills the parameter struct. For the
//! compile-time argument checks such a parameter has the value 1.
//!
//! The expansion is an `EmbeddedScene<P>`: the scene, its WGSL (printed and validated by naga
//! during expansion), the parameter struct `P` and native distance functions in f32 and
//! f64, compiled by rustc from the Program by [`crate::rust`].

use proc_macro2::{Ident, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};
use sdf_dsl::Program;

use crate::{UniformLayout, WgslOptions, emit_scene};

/// Expands the tokens given to `sdf!` (optionally led by `@ path ;`, the path of `sdf_dsl` as
/// the caller sees it; `::sdf_dsl` otherwise). Every fault is a `syn::Error` at its tokens,
/// all of them combined.
pub fn expand(input: TokenStream) -> syn::Result<TokenStream> {
    let (krate, body) = split_crate_path(input)?;
    let parsed = sdf_dsl::syntax::parse_tokens(body.clone(), true).map_err(|failed| {
        combine(
            failed
                .errors
                .iter()
                .map(|e| error_at(e.span, &failed.spans, &e.message)),
        )
    })?;
    let program = sdf_dsl::lower(&parsed.scene.shape)
        .map_err(|e| error_at(e.span, &parsed.spans, &e.message))?;
    let scene_wgsl = emit_scene(&program, &WgslOptions::default())
        .map_err(|e| syn::Error::new(Span::call_site(), e.to_string()))?;
    let wgsl = &scene_wgsl.source;
    let source = body.to_string();
    let blocks: Vec<(String, TokenStream)> = parsed
        .rust_blocks
        .iter()
        .map(|b| (b.param.clone(), b.tokens.clone()))
        .collect();

    let native = crate::rust::distance_function(&program, &format_ident!("native"), &krate);
    let (params_type, params_items, params_value, values) = match &scene_wgsl.uniforms {
        None => (
            quote!(()),
            TokenStream::new(),
            quote!(()),
            all_values(&program, None),
        ),
        Some(u) => {
            let (items, value) = params_struct(&program, u, &blocks, &krate);
            (quote!(Params), items, value, all_values(&program, Some(u)))
        }
    };
    Ok(quote! {{
        #params_items
        #native
        #[allow(unused_variables)]
        fn native_f32(params: &#params_type, p: [f32; 3]) -> f32 {
            let values: &[f32] = &#values;
            native::<f32>(p, values.try_into().expect("one value per parameter"))
        }
        #[allow(unused_variables)]
        fn native_f64(params: &#params_type, p: [f64; 3]) -> f64 {
            let values: &[f32] = &#values;
            let values: ::std::vec::Vec<f64> = values.iter().map(|&v| v as f64).collect();
            native::<f64>(p, values.as_slice().try_into().expect("one value per parameter"))
        }
        static SCENE: ::std::sync::OnceLock<#krate::Scene> = ::std::sync::OnceLock::new();
        #krate::EmbeddedScene::<#params_type>::__new(
            SCENE
                .get_or_init(|| #krate::parse_embedded(#source).expect("the scene was checked when it was compiled"))
                .clone(),
            #wgsl,
            #params_value,
            native_f32,
            native_f64,
        )
    }})
}

/// The field name of a parameter in the struct.
fn field(name: &str) -> Ident {
    syn::parse_str::<Ident>(name).unwrap_or_else(|_| format_ident!("r#{}", name))
}

/// The parameter struct (one field per uniform field, in its order, then the padding), its
/// impls, and its value: the defaults, and each Rust block's expression.
fn params_struct(
    program: &Program,
    u: &UniformLayout,
    blocks: &[(String, TokenStream)],
    krate: &TokenStream,
) -> (TokenStream, TokenStream) {
    let names: Vec<Ident> = u.fields.iter().map(|f| field(&f.param)).collect();
    let pad = u.size as usize / 4 - u.fields.len();
    let pad_field = (pad > 0).then(|| quote!(#[doc(hidden)] pub _pad: [f32; #pad],));
    let pad_value = (pad > 0).then(|| quote!(_pad: [0.0; #pad],));
    let values: Vec<TokenStream> = u
        .fields
        .iter()
        .map(|f| match blocks.iter().find(|(name, _)| *name == f.param) {
            Some((_, tokens)) => quote!(#krate::__private::param_value({ #tokens })),
            None => crate::rust::f32_literal(f.default),
        })
        .collect();
    let setters: Vec<Ident> = u
        .fields
        .iter()
        .map(|f| format_ident!("set_{}", f.param))
        .collect();
    let docs: Vec<String> = u
        .fields
        .iter()
        .map(|f| {
            format!(
                "The scene's parameter `{}`, at byte {} of the WGSL uniform.",
                f.param, f.offset
            )
        })
        .collect();
    let size = u.size as usize;
    let all = all_values(program, Some(u));
    let items = quote! {
        /// The scene's parameters, laid out as its WGSL uniform struct.
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            #( #[doc = #docs] pub #names: f32, )*
            #pad_field
        }
        // One f32 after another, padded explicitly to the uniform's size: no implicit padding.
        const _: () = assert!(::std::mem::size_of::<Params>() == #size);
        unsafe impl #krate::__private::bytemuck::Zeroable for Params {}
        unsafe impl #krate::__private::bytemuck::Pod for Params {}
        impl #krate::ParamValues for Params {
            fn values(&self) -> ::std::vec::Vec<f32> {
                let params = self;
                #all.to_vec()
            }
        }
        #[allow(dead_code)]
        impl Params {
            #( pub fn #setters(&mut self, value: f32) -> &mut Self { self.#names = value; self } )*
        }
    };
    let value = quote!(Params { #( #names: #values, )* #pad_value });
    (items, value)
}

/// An array expression of every parameter's value in `Program::params` order: the struct's
/// field where the uniform has one (`params.NAME`), the default otherwise.
fn all_values(program: &Program, u: Option<&UniformLayout>) -> TokenStream {
    let values = program.params().iter().enumerate().map(|(i, p)| {
        match u.and_then(|u| u.fields.iter().find(|f| f.index as usize == i)) {
            Some(f) => {
                let name = field(&f.param);
                quote!(params.#name)
            }
            None => crate::rust::f32_literal(p.default),
        }
    });
    quote!([#(#values),*])
}

/// Splits off the `@ path ;` that `sdf_runtime::sdf!` puts in front of the scene.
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
