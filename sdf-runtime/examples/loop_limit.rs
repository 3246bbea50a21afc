//! How many loop iterations the adapter lets an invocation run: one workgroup of 8 x 8
//! invocations, where invocation i runs `LOOPS` loops of 100 (i + 1) iterations each and
//! writes how many it ran. On llvmpipe every SIMD vector of invocations (8 lanes with AVX2)
//! stops all its loops once they have iterated 65,535 times in all, so the heavy lanes of a
//! vector stop near 65,535 and the light ones short of their due (docs/BENCHMARKS.md, "Big
//! scenes"); a GPU without such a limit runs them all. The kernels' `loops_cut` reports it.
//!
//! `cargo run --release -p sdf-runtime --example loop_limit [LOOPS]` (default 20).

use sdf_runtime::gpu::Gpu;
use sdf_runtime::wgpu;
use wgpu::util::DeviceExt;

const SHADER: &str = r#"
@group(0) @binding(0) var<storage, read_write> ran: array<u32, 64>;

@compute @workgroup_size(8, 8)
fn main(@builtin(local_invocation_index) lane: u32) {
    var n = 0u;
    for (var a = 0u; a < LOOPSu; a++) {
        for (var b = 0u; b < (lane + 1u) * 100u; b++) {
            n += 1u;
        }
    }
    ran[lane] = n;
}
"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let loops: u32 = match std::env::args().nth(1) {
        Some(n) => n.parse().map_err(|e| format!("LOOPS {n:?}: {e}"))?,
        None => 20,
    };
    let gpu = Gpu::new()?;
    let device = gpu.device();
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("loop limit"),
        source: wgpu::ShaderSource::Wgsl(SHADER.replace("LOOPS", &loops.to_string()).into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("loop limit"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let ran = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("ran"),
        contents: &[0; 256],
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ran readback"),
        size: 256,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: ran.as_entire_binding(),
        }],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(1, 1, 1);
    }
    encoder.copy_buffer_to_buffer(&ran, 0, &readback, 0, 256);
    gpu.queue().submit([encoder.finish()]);
    readback.slice(..).map_async(wgpu::MapMode::Read, |_| {});
    device.poll(wgpu::PollType::wait_indefinitely())?;
    let bytes = readback.slice(..).get_mapped_range()?;
    let ran: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
    println!(
        "{}: {loops} loops of 100 (lane + 1) iterations each; lane: iterations run of those asked",
        gpu.adapter()
    );
    for (lane, n) in ran.iter().enumerate() {
        let asked = loops as u64 * 100 * (lane as u64 + 1);
        let end = if lane % 4 == 3 { "\n" } else { "; " };
        print!("{lane}: {n} of {asked}{end}");
    }
    Ok(())
}
