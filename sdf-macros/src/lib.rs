//! `sdf!{}`: scenes embedded in Rust, checked at compile time.
//!
//! The body is scene language (`shared/scene-language.md`), parsed by the same parser that
//! reads `.sdf` files; a braced Rust expression may also stand for a number (a runtime
//! parameter). While rustc compiles, the macro parses the scene, lowers it to the Program,
//! prints its WGSL (which naga validates) and its native distance functions; every fault is a
//! compile error at the tokens that caused it, several at once where the parser finds several.
//! The expansion is an `sdf_dsl::EmbeddedScene`; `sdf_codegen::embed` documents it.
//!
//! Use it through `sdf_runtime::sdf!`, which names the crates for the expansion. Used directly,
//! the expansion refers to `::sdf_dsl`.

use quote::quote;

/// Compiles a scene; see the crate documentation.
#[proc_macro]
pub fn sdf(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    sdf_codegen::embed::expand(input.into())
        .unwrap_or_else(|errors| {
            // One `compile_error!` per fault, in a block that has every type (`loop {}` is
            // `!`), so the faults are all that rustc reports.
            let errors = errors.into_compile_error();
            quote! {{ #errors loop {} }}
        })
        .into()
}
