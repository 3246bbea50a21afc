//! One frame of the window: the kernel's picture, drawn by the renderer and kept on the GPU,
//! blitted onto a target texture (the window's surface, or an offscreen texture for
//! `--offscreen-frames`), with the panel drawn over it, all in one submission.

use sdf_runtime::gpu::{Drawn, Gpu, GpuError, Renderer};
use sdf_runtime::march::{Picture, View};

/// The panel's shapes for one frame, tessellated.
pub struct PanelPaint {
    pub jobs: Vec<egui::ClippedPrimitive>,
    pub textures: egui::TexturesDelta,
    pub pixels_per_point: f32,
}

/// What every frame reuses: the blit's pipeline and uniform, and the panel's renderer.
pub struct FrameLoop {
    gpu: &'static Gpu,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    /// The bind group of the last picture buffer, with that buffer.
    group: Option<(wgpu::Buffer, wgpu::BindGroup)>,
    srgb: bool,
    panel: egui_wgpu::Renderer,
}

impl FrameLoop {
    /// The blit and panel pipelines for targets of `format` (both logged: a test reads the
    /// log to see which frames created pipelines).
    pub fn new(gpu: &'static Gpu, format: wgpu::TextureFormat) -> FrameLoop {
        let device = gpu.device();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(include_str!("blit.wgsl").into()),
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let buffer = |ty| wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[
                entry(0, buffer(wgpu::BufferBindingType::Uniform)),
                entry(
                    1,
                    buffer(wgpu::BufferBindingType::Storage { read_only: true }),
                ),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vertex"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fragment"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            multiview_mask: None,
            cache: None,
        });
        eprintln!("sdf view: created a pipeline: the blit onto the {format:?} target");
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blit"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let panel = egui_wgpu::Renderer::new(device, format, Default::default());
        eprintln!("sdf view: created a pipeline: the panel's");
        FrameLoop {
            gpu,
            pipeline,
            layout,
            uniform,
            group: None,
            srgb: format.is_srgb(),
            panel,
        }
    }

    /// Draws `picture` of `view` with `renderer` onto `target` (of the view's size), the
    /// panel over it; one submission, nothing waited for. With `again`, the picture the
    /// renderer holds is shown without being drawn anew (the panel alone changed).
    pub fn draw(
        &mut self,
        renderer: &mut Renderer<'static>,
        (view, picture, again): (&View, Picture, bool),
        target: &wgpu::TextureView,
        panel: PanelPaint,
    ) -> Result<Drawn, GpuError> {
        let (device, queue) = (self.gpu.device(), self.gpu.queue());
        let mut textures = panel.textures;
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.panel.update_texture(device, queue, *id, delta);
            }
        }
        // Freed after this frame's painting (egui insists each delta is handled).
        let freed: Vec<egui::TextureId> = textures.free.iter().copied().collect();
        textures.clear();
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [view.width, view.height],
            pixels_per_point: panel.pixels_per_point,
        };
        let words = [view.width, view.height, self.srgb as u32, 0];
        queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&words));
        let blit = |encoder: &mut wgpu::CommandEncoder, buffer: &wgpu::Buffer| {
            if self.group.as_ref().is_none_or(|(b, _)| b != buffer) {
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("blit"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: self.uniform.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: buffer.as_entire_binding(),
                        },
                    ],
                });
                self.group = Some((buffer.clone(), group));
            }
            let uploads = self
                .panel
                .update_buffers(device, queue, encoder, &panel.jobs, &screen);
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("window"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: target,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    ..Default::default()
                })
                .forget_lifetime();
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.group.as_ref().expect("made above").1, &[]);
            pass.draw(0..3, 0..1);
            self.panel.render(&mut pass, &panel.jobs, &screen);
            uploads
        };
        let drawn = match again {
            true => renderer.draw_again(view, blit)?,
            false => renderer.draw(view, picture, blit)?,
        };
        for id in &freed {
            self.panel.free_texture(id);
        }
        Ok(drawn)
    }
}
