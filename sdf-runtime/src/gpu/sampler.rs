//! The point sampler: the scene's `sdf` evaluated on the GPU at given points, so that the
//! conformance suite of the CPU evaluators also runs against the WGSL backend.

use glam::Vec3;
use sdf_codegen::kernel::{SAMPLE_ROW, SAMPLE_WORKGROUP, emit_sampler};
use sdf_dsl::Program;
use wgpu::util::DeviceExt;

use super::{Gpu, GpuError, naga_source};

/// Points per dispatch: 16 MiB of `vec4<f32>`, well inside the default 128 MiB storage
/// binding, and a dispatch short enough for any driver's watchdog.
const CHUNK: usize = 1 << 20;

impl Gpu {
    /// Distances of `program` at `points`, with its parameters at their defaults, computed by
    /// the scene's WGSL on this GPU (the kernel of `sdf_codegen::kernel::emit_sampler`).
    pub fn sample(&self, program: &Program, points: &[Vec3]) -> Result<Vec<f32>, GpuError> {
        let kernel = emit_sampler(program)?;
        let pipeline = self.pipeline("point sampler", naga_source(kernel.module), None)?;
        let params = self.scene_group_of(&pipeline, &kernel.scene, &[])?;
        let mut out = Vec::with_capacity(points.len());
        for chunk in points.chunks(CHUNK) {
            out.extend(self.sample_chunk(&pipeline, params.as_ref(), chunk)?);
        }
        Ok(out)
    }

    fn sample_chunk(
        &self,
        pipeline: &wgpu::ComputePipeline,
        params: Option<&super::scene::SceneGroup>,
        points: &[Vec3],
    ) -> Result<Vec<f32>, GpuError> {
        let n = points.len();
        if n == 0 {
            return Ok(Vec::new());
        }
        let padded: Vec<[f32; 4]> = points.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
        let size = (n * 4) as u64;
        let input = self.checked(GpuError::Runtime, || {
            self.device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("points"),
                    contents: bytemuck::cast_slice(&padded),
                    usage: wgpu::BufferUsages::STORAGE,
                })
        })?;
        let output = self.buffer(
            "distances",
            size,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        )?;
        let groups = self.bind_groups(
            pipeline,
            &[input.as_entire_binding(), output.as_entire_binding()],
            params,
        )?;
        let workgroups = (n as u32).div_ceil(SAMPLE_WORKGROUP);
        self.dispatch(
            pipeline,
            &groups,
            [workgroups.min(SAMPLE_ROW), workgroups.div_ceil(SAMPLE_ROW)],
        )?;
        let bytes = self.read(&output, size)?;
        drop(input);
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}
