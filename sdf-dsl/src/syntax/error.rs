//! Parse errors, with the line and column of their cause.

use crate::span::{Origin, Span};

/// A fault in scene text.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{span}: {message}")]
pub struct ParseError {
    pub message: String,
    pub span: Span,
}

impl ParseError {
    pub fn at(span: Span, message: impl Into<String>) -> ParseError {
        ParseError {
            message: message.into(),
            span,
        }
    }
}

/// Converts a proc-macro2 span (1-based line, 0-based column) to a [`Span`] (both 1-based),
/// remembering `token`, the index of the span in the parser's span table.
pub(crate) fn span_of(span: proc_macro2::Span, token: u32) -> Span {
    let (start, end) = (span.start(), span.end());
    Span {
        line: start.line as u32,
        column: start.column as u32 + 1,
        end_line: end.line as u32,
        end_column: end.column as u32 + 1,
        origin: Origin::Text { token },
    }
}

/// Renders an error at `span` in the style of rustc: the location, the line, and a caret
/// under the fault.
pub fn render_error(path: &str, source: &str, span: Span, message: &str) -> String {
    let mut out = format!("error: {message}\n");
    if span.line == 0 {
        out.push_str(&format!("  --> {path}\n"));
        return out;
    }
    out.push_str(&format!("  --> {path}:{}:{}\n", span.line, span.column));
    if let Some(line) = source.lines().nth(span.line as usize - 1) {
        let width = if span.end_line == span.line && span.end_column > span.column {
            (span.end_column - span.column) as usize
        } else {
            1
        };
        let pad: String = line
            .chars()
            .take(span.column as usize - 1)
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        let gutter = " ".repeat(span.line.to_string().len());
        out.push_str(&format!(
            "{gutter} |\n{} | {line}\n{gutter} | {pad}{}\n",
            span.line,
            "^".repeat(width)
        ));
    }
    out
}
