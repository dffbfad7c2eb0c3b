//! Compute helpers every GI pass uses: bind group layout entries, parameter buffers,
//! pipelines, the light output texture and the per-pixel dispatch.

use crate::gi::resources::LIGHT_FORMAT;
use crate::gpu::profiler::PassTimer;
use crate::gpu::Context;
use crate::Result;

/// Bind group layout entries of the GI compute passes.
pub mod compute_layout_entry {
    fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
        wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        }
    }

    /// A uniform buffer.
    pub fn uniform(binding: u32) -> wgpu::BindGroupLayoutEntry {
        crate::gpu::binding::uniform(binding, wgpu::ShaderStages::COMPUTE)
    }

    /// A pass's parameters: a read-only storage buffer, not a uniform buffer. Lavapipe (Mesa
    /// 22.3) specialises a large shader on the uniforms its loop bounds and branch conditions
    /// read at fixed offsets, rebuilds it whenever the bind group is set and never frees the
    /// old build (see [`super::rsm`](crate::gi::rsm)); storage buffers are never inlined. Pair with
    /// [`super::params_buffer`].
    pub fn params(binding: u32) -> wgpu::BindGroupLayoutEntry {
        storage(binding)
    }

    /// A read-only storage buffer.
    pub fn storage(binding: u32) -> wgpu::BindGroupLayoutEntry {
        crate::gpu::binding::buffer(
            binding,
            wgpu::ShaderStages::COMPUTE,
            wgpu::BufferBindingType::Storage { read_only: true },
        )
    }

    /// An unfilterable float texture read with `textureLoad`.
    pub fn texture(
        binding: u32,
        dimension: wgpu::TextureViewDimension,
    ) -> wgpu::BindGroupLayoutEntry {
        entry(
            binding,
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: dimension,
                multisampled: false,
            },
        )
    }

    /// A write-only 2D storage texture.
    pub fn storage_texture(
        binding: u32,
        format: wgpu::TextureFormat,
    ) -> wgpu::BindGroupLayoutEntry {
        storage_texture_of(binding, format, wgpu::TextureViewDimension::D2)
    }

    /// A write-only storage texture of `dimension`.
    pub fn storage_texture_of(
        binding: u32,
        format: wgpu::TextureFormat,
        dimension: wgpu::TextureViewDimension,
    ) -> wgpu::BindGroupLayoutEntry {
        entry(
            binding,
            wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format,
                view_dimension: dimension,
            },
        )
    }
}

/// The buffer of a pass's parameters, `size` bytes, written with `Queue::write_buffer` and bound
/// with [`compute_layout_entry::params`] (`var<storage, read>` in the WGSL).
pub fn params_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// The compute pipeline of `entry` in `program` over `layouts` (by group index; `None` for
/// groups it does not use), from `ctx`'s cache when built before. The cache key is the
/// program's label, unique per program variant, so two variants never share a pipeline.
pub fn compute_pipeline(
    ctx: &Context,
    program: &crate::shaders::Program,
    entry: &str,
    layouts: &[Option<&wgpu::BindGroupLayout>],
) -> Result<wgpu::ComputePipeline> {
    let module = program.module(ctx)?;
    ctx.scoped(&format!("creating the {} pipeline", program.label), || {
        ctx.compute_pipeline(format!("{}|{entry}", program.label), || {
            let layout = ctx
                .device
                .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(program.label),
                    bind_group_layouts: layouts,
                    immediate_size: 0,
                });
            ctx.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(program.label),
                    layout: Some(&layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
        })
    })
}

/// A GI compute pass's output: an [`LIGHT_FORMAT`] texture of `size` written as a storage
/// texture and read back as a texture (or copied, by the tests), and its view.
pub fn light_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
) -> (wgpu::Texture, wgpu::TextureView) {
    crate::gpu::binding::screen_texture(
        device,
        label,
        size,
        LIGHT_FORMAT,
        wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
    )
}

/// Records a compute pass `label` (timestamp scope `label`) running `pipeline` with `groups`
/// bound at their indices over `size` pixels, one invocation each in `workgroup × workgroup`
/// workgroups (the program's `WORKGROUP`).
pub fn dispatch_pixels(
    encoder: &mut wgpu::CommandEncoder,
    timer: &PassTimer,
    label: &'static str,
    pipeline: &wgpu::ComputePipeline,
    groups: &[(u32, &wgpu::BindGroup)],
    size: (u32, u32),
    workgroup: u32,
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: timer.compute_pass(label),
    });
    pass.set_pipeline(pipeline);
    for &(index, group) in groups {
        pass.set_bind_group(index, group, &[]);
    }
    pass.dispatch_workgroups(size.0.div_ceil(workgroup), size.1.div_ceil(workgroup), 1);
}
