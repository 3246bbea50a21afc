//! naga validation: every WGSL string the project produces passes through here.

use naga::valid::{Capabilities, ValidationFlags, Validator};

use crate::CodegenError;

/// Parses and validates WGSL with naga, returning the module.
pub fn validate_wgsl(source: &str) -> Result<naga::Module, CodegenError> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| CodegenError::Parse(e.emit_to_string(source)))?;
    Validator::new(ValidationFlags::all(), Capabilities::default())
        .validate(&module)
        .map_err(|e| CodegenError::Invalid(e.emit_to_string(source)))?;
    Ok(module)
}
