//! One ray's march on the GPU, every sample recorded: the trace stage of the kernel.

use sdf_codegen::kernel::{
    self, Frame, KernelOptions, TRACE_HEADER_SIZE, Tile, TraceRay, TraceSample,
};
use sdf_dsl::Program;
use sdf_march::constants::REFINE_STEPS;
use sdf_march::{Marching, Trace, View};

use super::{Gpu, GpuError, naga_source};

impl Gpu {
    /// One ray's march on this GPU, every sample recorded: pixel (x, y) of `view`, or an
    /// explicit ray, with the view's settings. It prunes every group of `program`
    /// ([`Gpu::kernel_program`] chooses them).
    pub fn trace(
        &self,
        program: &Program,
        view: &View,
        ray: TraceRay,
    ) -> Result<Trace<f32>, GpuError> {
        view.validate_for(program)?;
        let origin = match ray {
            TraceRay::Pixel(x, y) => {
                view.check_pixel(x, y)?;
                [x, y]
            }
            TraceRay::Ray { .. } => [0, 0],
        };
        let kernel = kernel::emit_kernel(
            program,
            &KernelOptions {
                lighting: view.lighting,
                method: view.settings.method,
                stage: kernel::Stage::Trace,
                counts: true,
            },
        )?;
        let pipeline = self.pipeline("trace", naga_source(kernel.module), None)?;
        let samples = view.settings.max_steps + REFINE_STEPS;
        let size = (TRACE_HEADER_SIZE + size_of::<TraceSample>() * samples as usize) as u64;
        let tile = Tile {
            origin,
            size: [1, 1],
        };
        let output = self.buffer(
            "trace",
            size,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        )?;
        let marching = Marching::new(program, view);
        let frame = Frame::new(view, &marching, tile);
        let frame = self.uniform("frame", bytemuck::bytes_of(&frame))?;
        let ray = kernel::TraceRayUniform::new(ray);
        let ray_buffer = self.uniform("ray", bytemuck::bytes_of(&ray))?;
        let groups = self.bind_groups(
            &pipeline,
            &[
                frame.as_entire_binding(),
                output.as_entire_binding(),
                ray_buffer.as_entire_binding(),
            ],
            self.scene_group_of(&pipeline, &kernel.scene, &view.params)?
                .as_ref(),
        )?;
        self.dispatch(&pipeline, &groups, [1, 1])?;
        let bytes = self.read(&output, size)?;
        kernel::decode_trace(&bytes).map_err(|e| GpuError::Runtime(e.to_string()))
    }
}
