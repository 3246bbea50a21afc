//! `sdf!{}`: scenes embedded in Rust, checked at compile time.
//!
//! The body is scene language (`docs/LANGUAGE.md`), parsed by the same parser that
//! reads `.sdf` files; a braced Rust expression may also stand for a number (a runtime
//! parameter). While rustc compiles, the macro parses the scene, lowers it to the Program,
//! prints its WGSL (which naga validates) and its native distance functions; every fault is a
//! compile error at the tokens that caused it, several at once where the parser finds several.
//! The expansion is an `sdf_dsl::EmbeddedScene`, or, where the scene has braced Rust
//! expressions (whose values are known only at run time, and checked then against their
//! parameters' ranges), a `Result<EmbeddedScene<_>, sdf_dsl::ParamError>`;
//! `sdf_codegen::embed` documents it.
//!
//! Use it through `sdf_runtime::sdf!`, which names the crates for the expansion. Used directly,
//! the expansion refers to `::sdf_dsl`.

use quote::quote;

/// Compiles a scene; see the crate documentation.
#[proc_macro]
pub fn sdf(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    sdf_codegen::embed::expand(input.into())
        .unwrap_or_else(|errors| {
            // One `compile_error!` per fault, in a block whose value has every type, so the
            // faults are all that rustc reports. The value comes from a generic function
            // rather than `loop {}`: a block of type `!` would make rustc warn that the
            // caller's statements after the macro are unreachable.
            let errors = errors.into_compile_error();
            quote! {{
                #errors
                fn failed<T>() -> T {
                    loop {}
                }
                failed()
            }}
        })
        .into()
}
