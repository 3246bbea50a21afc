//! The errors of code generation.

/// Why WGSL could not be produced.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CodegenError {
    /// naga's WGSL front end rejected the text; the message is naga's, rendered with the source.
    #[error("generated WGSL does not parse:\n{0}")]
    Parse(String),
    /// naga's validator rejected the module; the message is naga's, rendered with the source.
    #[error("generated WGSL does not validate:\n{0}")]
    Invalid(String),
    /// The requested name prefix is not usable in WGSL.
    #[error(
        "the prefix `{0}` is not a WGSL identifier prefix (letters, digits, `_`, not starting with a digit or `__`)"
    )]
    BadPrefix(String),
    /// naga's backend could not write the module in another language.
    #[error("naga cannot translate the module to {0:?}: {1}")]
    Translate(crate::translate::Lang, String),
}
