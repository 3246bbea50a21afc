//! The text form of the scene language: one parser for `.sdf` files and `sdf!{}` bodies.
//!
//! Text is tokenized by proc-macro2 (iteratively), checked by an iterative pre-scan that
//! rejects nesting deeper than [`MAX_NESTING`] before syn sees it (syn's token buffer and any
//! recursive-descent parser recurse on nesting), and then parsed with syn's `ParseStream` by
//! a precedence-climbing parser that loops over flat chains: `a | b | c | ...` with 100,000
//! terms parses without recursion and builds one flat union.

mod error;
mod parser;
mod prescan;

use proc_macro2::TokenStream;

pub use error::{ParseError, render_error};
pub use parser::{CONSTANTS, Parsed, RUST_BLOCK_DEFAULT, RustBlock, builtin_signatures};

use crate::scene::Scene;
use crate::span::Span;

/// The deepest nesting of brackets, braces and parentheses a scene may use.
pub const MAX_NESTING: usize = 256;

/// Parses scene text (the contents of a `.sdf` file).
pub fn parse_scene(source: &str) -> Result<Scene, ParseError> {
    parse_text(source).map_err(|mut errors| errors.remove(0))
}

/// Parses scene text, returning every error found (at least one on failure).
pub fn parse_text(source: &str) -> Result<Scene, Vec<ParseError>> {
    let tokens: TokenStream = source.parse().map_err(|e: proc_macro2::LexError| {
        vec![ParseError::at(
            error::span_of(e.span(), 0),
            format!("cannot read this text as tokens: {e}"),
        )]
    })?;
    parse_tokens(tokens, false)
        .map(|p| p.scene)
        .map_err(|f| f.errors)
}

/// Parses the text of an `sdf!{}` body again at run time (braced Rust expressions allowed,
/// standing for their parameters): how an embedded scene gets its `Scene` value.
pub fn parse_embedded(source: &str) -> Result<Scene, ParseError> {
    let tokens: TokenStream = source
        .parse()
        .map_err(|e: proc_macro2::LexError| ParseError::at(Span::default(), e.to_string()))?;
    parse_tokens(tokens, true)
        .map(|p| p.scene)
        .map_err(|mut f| f.errors.remove(0))
}

/// Parses a token stream (the body of `sdf!{}`). With `rust_blocks`, a braced Rust expression
/// may stand for a number; it becomes a runtime parameter (see [`Parsed::rust_blocks`]).
pub fn parse_tokens(tokens: TokenStream, rust_blocks: bool) -> Result<Parsed, Failed> {
    if let Err((span, message)) = prescan::check_nesting(&tokens, MAX_NESTING) {
        return Err(Failed {
            errors: vec![ParseError::at(error::span_of(span, 0), message)],
            spans: vec![span],
        });
    }
    parser::parse(tokens, rust_blocks)
}

/// The faults of a token parse, with the span table their [`Span`]s index.
#[derive(Debug)]
pub struct Failed {
    pub errors: Vec<ParseError>,
    pub spans: Vec<proc_macro2::Span>,
}
