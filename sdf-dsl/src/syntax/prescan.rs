//! The iterative guard that runs before syn: nesting depth, measured with an explicit stack.

use proc_macro2::{TokenStream, TokenTree};

use super::error::{ParseError, span_of};

/// Fails at the first group that opens deeper than `limit`.
pub(crate) fn check_nesting(tokens: &TokenStream, limit: usize) -> Result<(), Vec<ParseError>> {
    let mut stack = vec![tokens.clone().into_iter()];
    while let Some(top) = stack.last_mut() {
        match top.next() {
            Some(TokenTree::Group(group)) => {
                if stack.len() > limit {
                    return Err(vec![ParseError::at(
                        span_of(group.span_open(), u32::MAX),
                        format!("nesting deeper than {limit} levels of brackets or calls"),
                    )]);
                }
                stack.push(group.stream().into_iter());
            }
            Some(_) => {}
            None => {
                stack.pop();
            }
        }
    }
    Ok(())
}
