//! Other shading languages, by naga's own backends, from a module naga has validated.

use naga::back::{glsl, hlsl, msl, spv};
use naga::valid::{Capabilities, ValidationFlags, Validator};

use crate::CodegenError;

/// A target language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lang {
    Wgsl,
    /// GLSL 4.50 (desktop), one entry point per shader.
    Glsl,
    /// SPIR-V 1.3, binary.
    Spv,
    Msl,
    Hlsl,
}

impl Lang {
    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Lang::Wgsl => "wgsl",
            Lang::Glsl => "glsl",
            Lang::Spv => "spv",
            Lang::Msl => "metal",
            Lang::Hlsl => "hlsl",
        }
    }
}

/// The shader stage of an entry point to translate (GLSL writes one per shader).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EntryStage {
    Vertex,
    Fragment,
    Compute,
}

/// Translates validated WGSL to `lang`. GLSL needs the entry point to write (`entry`); the
/// other languages write every entry point of the module.
pub fn translate(
    wgsl: &str,
    lang: Lang,
    entry: Option<(&str, EntryStage)>,
) -> Result<Vec<u8>, CodegenError> {
    let module = naga::front::wgsl::parse_str(wgsl)
        .map_err(|e| CodegenError::Parse(e.emit_to_string(wgsl)))?;
    let info = Validator::new(ValidationFlags::all(), Capabilities::default())
        .validate(&module)
        .map_err(|e| CodegenError::Invalid(e.emit_to_string(wgsl)))?;
    let failed = |e: &dyn std::fmt::Display| CodegenError::Translate(lang, e.to_string());
    match lang {
        Lang::Wgsl => Ok(wgsl.as_bytes().to_vec()),
        Lang::Glsl => {
            let (name, stage) = entry.ok_or_else(|| {
                CodegenError::Translate(lang, "GLSL needs an entry point to write".into())
            })?;
            let options = glsl::Options {
                version: glsl::Version::Desktop(450),
                ..glsl::Options::default()
            };
            let pipeline = glsl::PipelineOptions {
                shader_stage: match stage {
                    EntryStage::Vertex => naga::ShaderStage::Vertex,
                    EntryStage::Fragment => naga::ShaderStage::Fragment,
                    EntryStage::Compute => naga::ShaderStage::Compute,
                },
                entry_point: name.to_string(),
                multiview: None,
            };
            let mut out = String::new();
            let mut writer = glsl::Writer::new(
                &mut out,
                &module,
                &info,
                &options,
                &pipeline,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .map_err(|e| failed(&e))?;
            writer.write().map_err(|e| failed(&e))?;
            Ok(out.into_bytes())
        }
        Lang::Spv => {
            let words = spv::write_vec(&module, &info, &spv::Options::default(), None)
                .map_err(|e| failed(&e))?;
            Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
        }
        Lang::Msl => {
            let (out, _) = msl::write_string(
                &module,
                &info,
                &msl::Options::default(),
                &msl::PipelineOptions::default(),
            )
            .map_err(|e| failed(&e))?;
            Ok(out.into_bytes())
        }
        Lang::Hlsl => {
            let mut out = String::new();
            let options = hlsl::Options::default();
            let pipeline = hlsl::PipelineOptions::default();
            let mut writer = hlsl::Writer::new(&mut out, &options, &pipeline);
            writer.write(&module, &info, None).map_err(|e| failed(&e))?;
            Ok(out.into_bytes())
        }
    }
}
