//! The indirect gather: each pixel of a `frame / gather_divisor` image sums the dithered
//! 1-in-`N²` subset of its `K × K` RSM kernel, over every light, scaled by `N²` (Yang & McKee,
//! SIGGRAPH 2010; the VPL term and the subset rule of [`lamina_core::gi`]).
//!
//! # Implementation details
//!
//! - Gather pixel `g` stands for the full-resolution pixel `min(g·divisor + divisor/2,
//!   size − 1)` (`lowres.wgsl`): its G-buffer position and normal are the receiver.
//! - The dither position is `g` itself, so neighbouring gather pixels visit disjoint subsets,
//!   which the bilateral upsample ([`super::upsample`]) averages back together.
//! - The result leaves out the receiver's albedo: see [`crate::gi`].

use super::{compute_layout_entry, compute_pipeline, lowres_size, GiResources, LIGHT_FORMAT};
use crate::gpu::{binding, Context};
use crate::shader::{Program, Requires};
use crate::Result;
use lamina_core::gi::GiSettings;

/// The low-resolution pixel rule shared by the low-resolution passes.
pub const LOWRES: &str = include_str!("lowres.wgsl");
/// The gather compute shader.
pub const GATHER: &str = include_str!("gather.wgsl");
/// The gather program.
pub const GATHER_PROGRAM: Program = Program {
    label: "gi.gather",
    parts: &[LOWRES, GATHER],
    requires: Requires::NONE,
};

/// `GatherParams` in `gather.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct GatherParams {
    size: [u32; 4],
    kernel: [u32; 4],
    counts: [u32; 4],
    guard: [f32; 4],
}

/// The gather pass and its output at `frame / gather_divisor`.
pub struct Gather {
    settings: GiSettings,
    size: (u32, u32),
    frame_size: (u32, u32),
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// The gathered light (`Rgba16Float`, rgb without the receiver's albedo).
    pub texture: wgpu::Texture,
    /// View of `texture`.
    pub view: wgpu::TextureView,
}

impl Gather {
    /// The pass for a `width × height` frame.
    pub fn new(ctx: &Context, settings: &GiSettings, width: u32, height: u32) -> Result<Self> {
        let module = GATHER_PROGRAM.module(ctx)?;
        let device = &ctx.device;
        let size = lowres_size(width, height, settings.gather_divisor);
        use wgpu::TextureViewDimension as D;
        let layout = binding::layout(
            device,
            "gi.gather.layout",
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2),
                compute_layout_entry::texture(2, D::D2),
                compute_layout_entry::texture(3, D::D2Array),
                compute_layout_entry::texture(4, D::D2Array),
                compute_layout_entry::texture(5, D::D2Array),
                compute_layout_entry::storage(6),
                compute_layout_entry::storage_texture(7, LIGHT_FORMAT),
            ],
        );
        let pipeline = compute_pipeline(ctx, &module, "cs_gather", &layout, "gi.gather.pipeline");
        let params = super::params_buffer(
            device,
            "gi.gather.params",
            std::mem::size_of::<GatherParams>(),
        );
        let (texture, view) = binding::screen_texture(
            device,
            "gi.gather.light",
            size,
            LIGHT_FORMAT,
            wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        Ok(Self {
            settings: *settings,
            size,
            frame_size: (width, height),
            params,
            layout,
            pipeline,
            texture,
            view,
        })
    }

    /// The gather's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Records the gather (timestamp scope `gi.gather`).
    pub fn encode(&self, ctx: &Context, encoder: &mut wgpu::CommandEncoder, res: &GiResources) {
        let s = &self.settings;
        let params = GatherParams {
            size: [
                self.size.0,
                self.size.1,
                self.frame_size.0,
                self.frame_size.1,
            ],
            kernel: [s.gather_divisor, s.kernel, s.dither, s.rsm_size],
            counts: [res.light_count, 0, 0, 0],
            guard: [s.distance_guard, 0.0, 0.0, 0.0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        use wgpu::BindingResource as R;
        let group = binding::group(
            &ctx.device,
            "gi.gather.bind_group",
            &self.layout,
            &[
                (0, self.params.as_entire_binding()),
                (1, R::TextureView(res.gbuffer_position)),
                (2, R::TextureView(res.gbuffer_normal)),
                (3, R::TextureView(res.rsm_position)),
                (4, R::TextureView(res.rsm_normal)),
                (5, R::TextureView(res.rsm_flux)),
                (6, res.lights.as_entire_binding()),
                (7, R::TextureView(&self.view)),
            ],
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gi.gather"),
            timestamp_writes: res.timer.compute_pass("gi.gather"),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(self.size.0.div_ceil(8), self.size.1.div_ceil(8), 1);
    }
}
