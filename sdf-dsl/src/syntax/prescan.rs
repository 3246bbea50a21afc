//! The iterative guard that runs before syn: nesting depth, measured with an explicit stack.

use proc_macro2::{Span, TokenStream, TokenTree};

/// Fails at the first group that opens deeper than `limit`, with its span and a message.
pub(crate) fn check_nesting(tokens: &TokenStream, limit: usize) -> Result<(), (Span, String)> {
    let mut stack = vec![tokens.clone().into_iter()];
    while let Some(top) = stack.last_mut() {
        match top.next() {
            Some(TokenTree::Group(group)) => {
                if stack.len() > limit {
                    return Err((
                        group.span_open(),
                        format!("nesting deeper than {limit} levels of brackets or calls"),
                    ));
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
