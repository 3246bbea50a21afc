//! Source locations, so that every error can point at the text that caused it.

use std::fmt;

/// Where a piece of a scene came from.
///
/// Scene text (files and `sdf!{}` bodies) records line and column (1-based line, 1-based
/// column, as editors show them) plus the index of the token in the parser's span table, which
/// the macro maps back to a compiler span. Shapes built with the Rust builder API record the
/// caller's location through `#[track_caller]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    pub line: u32,
    pub column: u32,
    pub end_line: u32,
    pub end_column: u32,
    pub origin: Origin,
}

/// What a [`Span`]'s line and column refer to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Origin {
    /// No location is known (values made by the compiler itself).
    #[default]
    Unknown,
    /// Scene text; `token` indexes the span table of the parse that produced it.
    Text { token: u32 },
    /// A call of the Rust builder API in this source file.
    Rust { file: &'static str },
}

impl Span {
    /// The location of the caller of a `#[track_caller]` function.
    #[track_caller]
    pub fn caller() -> Span {
        let loc = std::panic::Location::caller();
        Span {
            line: loc.line(),
            column: loc.column(),
            end_line: loc.line(),
            end_column: loc.column(),
            origin: Origin::Rust { file: loc.file() },
        }
    }

    pub fn is_known(&self) -> bool {
        !matches!(self.origin, Origin::Unknown)
    }

    /// The smallest span covering both (when both come from the same text).
    pub fn join(self, other: Span) -> Span {
        if !self.is_known() {
            return other;
        }
        if !other.is_known() || (other.line, other.column) < (self.line, self.column) {
            return self;
        }
        Span {
            end_line: other.end_line,
            end_column: other.end_column,
            ..self
        }
    }
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.origin {
            Origin::Unknown => write!(f, "<unknown>"),
            Origin::Text { .. } => write!(f, "{}:{}", self.line, self.column),
            Origin::Rust { file } => write!(f, "{file}:{}:{}", self.line, self.column),
        }
    }
}
