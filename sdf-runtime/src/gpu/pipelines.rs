//! The raymarch pipelines a device has made, kept by their kernel's text: a renderer of a
//! kernel made before (a window's save that changed the text but not the scene, or only a
//! parameter's default, which the kernel reads from its uniform; a method switched back)
//! gets its pipeline instead of compiling the kernel again, which on lavapipe costs more
//! than a frame.

use std::collections::VecDeque;

use super::scene::SceneBindings;
use super::{Gpu, GpuError};

/// The pipelines kept, newest last; the oldest goes when another is made.
const KEPT: usize = 8;

/// A raymarch kernel's pipelines, from one module: its pixels' (entry point `main`) and,
/// where the method has it, its cone pre-pass's (`prepass`), an entry point of its own so
/// that the pixels' code does not carry the pre-pass's.
#[derive(Clone)]
pub(super) struct Passes {
    pub(super) main: wgpu::ComputePipeline,
    pub(super) prepass: Option<wgpu::ComputePipeline>,
}

/// A raymarch kernel's pipelines and the layouts its bind groups are made with.
#[derive(Clone)]
pub(super) struct KernelPipeline {
    pub(super) passes: Passes,
    pub(super) frame_layout: wgpu::BindGroupLayout,
    /// The scene's group and its layout, where the scene binds anything.
    pub(super) scene_layout: Option<(u32, wgpu::BindGroupLayout)>,
}

/// The latest pipelines by kernel text.
#[derive(Default)]
pub(super) struct Pipelines(VecDeque<(String, KernelPipeline)>);

impl Gpu {
    /// The pipeline of the kernel whose text is `text` (`source`, the same kernel as wgpu
    /// takes it, is compiled only where none is kept), and whether it was made now. The text
    /// decides the bindings too, so `scene` is what it binds.
    pub(super) fn kernel_pipeline(
        &self,
        text: &str,
        source: wgpu::ShaderSource<'_>,
        scene: SceneBindings<'_>,
    ) -> Result<(KernelPipeline, bool), GpuError> {
        let code = code_of(text);
        if let Some(kept) = self.kept_pipeline(&code) {
            return Ok((kept, false));
        }
        let frame_layout = self.frame_layout()?;
        let scene_layout = match scene.group() {
            Some(group) => Some((group, self.scene_layout(scene)?)),
            None => None,
        };
        let mut layouts: Vec<Option<&wgpu::BindGroupLayout>> = vec![Some(&frame_layout)];
        if let Some((group, layout)) = &scene_layout {
            layouts.resize(*group as usize + 1, None);
            layouts[*group as usize] = Some(layout);
        }
        let entry_points: &[&str] = if has_prepass(text) {
            &["main", "prepass"]
        } else {
            &["main"]
        };
        let mut made = self
            .pipelines_of("raymarch", source, Some(&layouts), entry_points)?
            .into_iter();
        let made = KernelPipeline {
            passes: Passes {
                main: made.next().expect("a pipeline of `main`"),
                prepass: made.next(),
            },
            frame_layout,
            scene_layout,
        };
        if let Ok(mut kept) = self.pipelines.lock() {
            if kept.0.len() == KEPT {
                kept.0.pop_front();
            }
            kept.0.push_back((code, made.clone()));
        }
        Ok((made, true))
    }

    fn kept_pipeline(&self, code: &str) -> Option<KernelPipeline> {
        let mut kept = self.pipelines.lock().ok()?;
        let at = kept.0.iter().position(|(c, _)| c == code)?;
        let entry = kept.0.remove(at)?;
        let pipeline = entry.1.clone();
        kept.0.push_back(entry);
        Some(pipeline)
    }
}

/// Whether the kernel `text` declares the cone pre-pass's entry point (`prepass.wgsl`).
fn has_prepass(text: &str) -> bool {
    text.lines().any(|line| line.starts_with("fn prepass("))
}

/// What decides a kernel: its text without the lines that are comments alone (they name,
/// among other things, the parameters' defaults and ranges, which the kernel reads from its
/// uniform).
fn code_of(text: &str) -> String {
    let code = text.lines().filter(|l| !l.trim_start().starts_with("//"));
    code.collect::<Vec<_>>().join("\n")
}
