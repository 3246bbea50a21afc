//! The scene's bind group of every kernel: its parameter uniform at binding 0 and its table
//! (the members and bounds of its groups, read by the pruned evaluation) at binding 1, each
//! where the scene has one.

use sdf_codegen::{SceneTable, UniformLayout};
use wgpu::util::DeviceExt;

use super::{Gpu, GpuError, UNIFORM, param_bytes};

/// The scene's bind group and the buffers behind it.
pub(super) struct SceneGroup {
    pub(super) group: u32,
    /// The parameter uniform, written before each frame.
    pub(super) params: Option<wgpu::Buffer>,
    pub(super) bind: wgpu::BindGroup,
}

/// What a scene binds: its parameters and its table.
#[derive(Clone, Copy)]
pub(super) struct SceneBindings<'a> {
    pub(super) uniforms: Option<&'a UniformLayout>,
    pub(super) table: Option<&'a SceneTable>,
}

impl SceneBindings<'_> {
    /// The group the scene binds, if it binds anything.
    pub(super) fn group(&self) -> Option<u32> {
        let table = self.table.and_then(|t| t.binding).map(|(group, _)| group);
        self.uniforms.map(|u| u.group).or(table)
    }

    fn table(&self) -> Option<(&SceneTable, u32)> {
        self.table
            .and_then(|t| t.binding.map(|(_, binding)| (t, binding)))
    }
}

impl Gpu {
    /// The explicit layout of the scene's group.
    pub(super) fn scene_layout(
        &self,
        scene: SceneBindings<'_>,
    ) -> Result<wgpu::BindGroupLayout, GpuError> {
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let mut entries = Vec::new();
        if let Some(u) = scene.uniforms {
            entries.push(entry(u.binding, UNIFORM));
        }
        if let Some((_, binding)) = scene.table() {
            let storage = wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            };
            entries.push(entry(binding, storage));
        }
        self.checked(GpuError::Runtime, || {
            self.device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("scene"),
                    entries: &entries,
                })
        })
    }

    /// The scene's group for `layout`, its parameters set to `values` (missing ones at their
    /// defaults); `None` where the scene binds nothing.
    pub(super) fn scene_group(
        &self,
        layout: &wgpu::BindGroupLayout,
        scene: SceneBindings<'_>,
        values: &[f32],
    ) -> Result<Option<SceneGroup>, GpuError> {
        let Some(group) = scene.group() else {
            return Ok(None);
        };
        self.checked(GpuError::Runtime, || {
            let params = scene.uniforms.map(|u| {
                self.device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("parameters"),
                        contents: &param_bytes(u, values),
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    })
            });
            let table = scene.table().map(|(t, binding)| {
                let buffer = self
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("scene table"),
                        contents: bytemuck::cast_slice(&t.data),
                        usage: wgpu::BufferUsages::STORAGE,
                    });
                (buffer, binding)
            });
            let mut entries = Vec::new();
            if let (Some(u), Some(buffer)) = (scene.uniforms, &params) {
                entries.push(wgpu::BindGroupEntry {
                    binding: u.binding,
                    resource: buffer.as_entire_binding(),
                });
            }
            if let Some((buffer, binding)) = &table {
                entries.push(wgpu::BindGroupEntry {
                    binding: *binding,
                    resource: buffer.as_entire_binding(),
                });
            }
            let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scene"),
                layout,
                entries: &entries,
            });
            Some(SceneGroup {
                group,
                params,
                bind,
            })
        })
    }
}
