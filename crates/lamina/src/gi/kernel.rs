//! The pass shape that the gather and the indirect shadow share: a kernel over every light's
//! RSM around each receiver's projection.

use crate::gi::compute::{compute_layout_entry, dispatch_pixels, light_texture, params_buffer};
use crate::gi::resources::{lowres_size, GiResources, LIGHT_FORMAT};
use crate::gpu::Context;
use crate::Result;

/// `KernelParams` in `rsm_kernel.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct KernelParams {
    /// This pass's size, then the frame's size.
    size: [u32; 4],
    /// The divisor, the kernel `K`, the dither `N` (gather) or the rays (trace), the RSM size.
    kernel: [u32; 4],
    /// The RSM layer count, then the reduced VPL map's cells per side, texels per cell and
    /// texels per block (1: no block level).
    counts: [u32; 4],
    /// `r_min`, then (the trace) the rays' normal offset as a fraction of the grid's diagonal
    /// and the roulette's bar, then the gather's dither `N` (the pyramid's taps).
    guard: [f32; 4],
}

/// What a pass over the receivers' RSM kernels (`rsm_kernel.wgsl`) holds:
/// its size, its parameters, its group 0 (the parameters, the G-buffer, the RSMs, the lights
/// and, at binding 7, the pass's [`LIGHT_FORMAT`] output; at 8 to 10 the reduced VPL map's
/// cells, at 11 to 13 its blocks) and
/// its pipeline.
pub struct KernelPass {
    label: &'static str,
    size: (u32, u32),
    params: KernelParams,
    buffer: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in the pass's WGSL).
    workgroup: u32,
    /// The pass's output ([`LIGHT_FORMAT`], the pass's size).
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl KernelPass {
    /// The pass of `program` (its name is the pass's label; its `WORKGROUP` the workgroup side)
    /// over a `frame_size` frame at `frame / kernel[0]`, writing its output texture
    /// `output_label` ([`light_texture`]), with `kernel` and
    /// `guard` its `KernelParams::kernel` and `KernelParams::guard`; `pipeline`
    /// builds the pipeline from group 0's layout.
    pub fn new(
        ctx: &Context,
        program: &crate::shaders::Program,
        output_label: &str,
        frame_size: (u32, u32),
        kernel: [u32; 4],
        guard: [f32; 4],
        pipeline: impl FnOnce(&wgpu::BindGroupLayout) -> Result<wgpu::ComputePipeline>,
    ) -> Result<Self> {
        let device = &ctx.device;
        let label = program.name;
        let workgroup = program.constant("WORKGROUP")?;
        let size = lowres_size(frame_size.0, frame_size.1, kernel[0]);
        use wgpu::TextureViewDimension as D;
        let layout = crate::gpu::binding::layout(
            device,
            &format!("{label}.layout"),
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2),
                compute_layout_entry::texture(2, D::D2),
                compute_layout_entry::texture(3, D::D2Array),
                compute_layout_entry::texture(4, D::D2Array),
                compute_layout_entry::texture(5, D::D2Array),
                compute_layout_entry::storage(6),
                compute_layout_entry::storage_texture(7, LIGHT_FORMAT),
                compute_layout_entry::texture(8, D::D2Array),
                compute_layout_entry::texture(9, D::D2Array),
                compute_layout_entry::texture(10, D::D2Array),
                compute_layout_entry::texture(11, D::D2Array),
                compute_layout_entry::texture(12, D::D2Array),
                compute_layout_entry::texture(13, D::D2Array),
            ],
        );
        let pipeline = pipeline(&layout)?;
        let buffer = params_buffer(
            device,
            &format!("{label}.params"),
            std::mem::size_of::<KernelParams>(),
        );
        let params = KernelParams {
            size: [size.0, size.1, frame_size.0, frame_size.1],
            kernel,
            counts: [0; 4],
            guard,
        };
        let (texture, view) = light_texture(device, output_label, size);
        Ok(Self {
            label,
            size,
            params,
            buffer,
            layout,
            pipeline,
            workgroup,
            texture,
            view,
        })
    }

    /// The pass's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The output texture.
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// View of [`Self::texture`].
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Bytes of the output texture and the parameters buffer.
    pub fn memory_bytes(&self) -> u64 {
        crate::gpu::binding::texture_bytes(self.size, LIGHT_FORMAT) + self.buffer.size()
    }

    /// Writes the parameters for `res`'s lights and records the pass (timestamp scope the
    /// pass's label) into its output with `res`'s G-buffer, RSMs and lights at group 0 and
    /// `groups` at their indices.
    pub fn record(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        groups: &[(u32, &wgpu::BindGroup)],
    ) {
        let params = KernelParams {
            counts: [res.layers, res.vpl_cells.0, res.vpl_cells.1, res.vpl_block],
            ..self.params
        };
        ctx.queue
            .write_buffer(&self.buffer, 0, bytemuck::bytes_of(&params));
        use wgpu::BindingResource as R;
        let group = crate::gpu::binding::group(
            &ctx.device,
            &format!("{}.bind_group", self.label),
            &self.layout,
            &[
                (0, self.buffer.as_entire_binding()),
                (1, R::TextureView(res.gbuffer_position)),
                (2, R::TextureView(res.gbuffer_normal)),
                (3, R::TextureView(res.rsm_position)),
                (4, R::TextureView(res.rsm_normal)),
                (5, R::TextureView(res.rsm_flux)),
                (6, res.lights.as_entire_binding()),
                (7, R::TextureView(&self.view)),
                (8, R::TextureView(res.vpl[0])),
                (9, R::TextureView(res.vpl[1])),
                (10, R::TextureView(res.vpl[2])),
                (11, R::TextureView(res.vpl_blocks[0])),
                (12, R::TextureView(res.vpl_blocks[1])),
                (13, R::TextureView(res.vpl_blocks[2])),
            ],
        );
        let groups: Vec<_> = [(0, &group)]
            .into_iter()
            .chain(groups.iter().copied())
            .collect();
        dispatch_pixels(
            encoder,
            res.timer,
            self.label,
            &self.pipeline,
            &groups,
            self.size,
            self.workgroup,
        );
    }
}
