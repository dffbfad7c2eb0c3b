//! The `grid` output view ([`lamina_core::gi::OutputView::Grid`]): a heat map of the blocker
//! grid ([`super::grid`]) along each pixel's view ray, for seeing where the indirect shadow's
//! rays do their work (Gruen, GPU Pro 2, on tuning the grid resolution).
//!
//! A full-screen compute pass at the frame size: each pixel walks the grid with the same 3D
//! DDA the trace uses, from the eye to its G-buffer surface (through the whole grid on the
//! background), and sums the triangles listed in the cells it passes.
//!
//! # Colour scale
//!
//! Linear RGB, on a log scale `s = log2(1 + n) / log2(257)` of the count `n`: black (no
//! triangles), blue (1.5), cyan (5.4), green (15), yellow (39), red (101), white (256 or more),
//! blended linearly between these six equal steps of `s`. The alpha channel holds `n` itself
//! (exact up to 2048 in `Rgba16Float`).

use crate::gi::compute::compute_pipeline;
use crate::gi::compute::{compute_layout_entry, dispatch_pixels, light_texture};
use crate::gi::grid::BlockerGrid;
use crate::gi::resources::LIGHT_FORMAT;
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::{Error, Result};

/// `GridViewParams` in `grid_view.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct GridViewParams {
    inv_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    size: [u32; 4],
}

/// The heat map pass and its output at the frame size.
pub struct GridView {
    size: (u32, u32),
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in the WGSL).
    workgroup: u32,
    /// The heat map (`Rgba16Float`: rgb the colour scale, a the count).
    pub texture: wgpu::Texture,
    /// View of `texture`.
    pub view: wgpu::TextureView,
}

impl GridView {
    /// The pass for a `width × height` frame.
    pub fn new(ctx: &Context, width: u32, height: u32) -> Result<Self> {
        ctx.check_size(width, height)?;
        let device = &ctx.device;
        let layout = binding::layout(
            device,
            "gi.grid.view.layout",
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, wgpu::TextureViewDimension::D2),
                compute_layout_entry::storage_texture(2, LIGHT_FORMAT),
            ],
        );
        let program = crate::shaders::program("gi.grid.view", &[])?;
        let workgroup = program.constant("WORKGROUP")?;
        let pipeline = compute_pipeline(
            ctx,
            program,
            "cs_grid_view",
            &[
                Some(&layout),
                None,
                Some(&BlockerGrid::layout(ctx)),
                Some(&BlockerGrid::lists_layout(ctx)),
            ],
        )?;
        let params = crate::gi::compute::params_buffer(
            device,
            "gi.grid.view.params",
            std::mem::size_of::<GridViewParams>(),
        );
        let (texture, view) = light_texture(device, "gi.grid.view.heat", (width, height));
        Ok(Self {
            size: (width, height),
            params,
            layout,
            pipeline,
            workgroup,
            texture,
            view,
        })
    }

    /// Records the heat map (timestamp scope `gi.grid.view`) of `grid` as built earlier in the
    /// same submission, for a camera at `eye` with world → clip `view_proj`, over the
    /// full-resolution G-buffer positions. Fails when the grid was never built.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        grid: &BlockerGrid,
        gbuffer_position: &wgpu::TextureView,
        (eye, view_proj): ([f32; 3], glam::Mat4),
        timer: &PassTimer,
    ) -> Result<()> {
        let (grid_group, lists_group) = grid.read_groups().ok_or_else(|| {
            Error::invalid(
                crate::error::Setting::SceneUpload,
                "the grid view needs a built blocker grid",
            )
        })?;
        let params = GridViewParams {
            inv_view_proj: view_proj.inverse().to_cols_array_2d(),
            eye: [eye[0], eye[1], eye[2], 1.0],
            size: [self.size.0, self.size.1, 0, 0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let group = binding::group(
            &ctx.device,
            "gi.grid.view.bind_group",
            &self.layout,
            &[
                (0, self.params.as_entire_binding()),
                (1, wgpu::BindingResource::TextureView(gbuffer_position)),
                (2, wgpu::BindingResource::TextureView(&self.view)),
            ],
        );
        dispatch_pixels(
            encoder,
            timer,
            "gi.grid.view",
            &self.pipeline,
            &[(0, &group), (2, &grid_group), (3, &lists_group)],
            self.size,
            self.workgroup,
        );
        Ok(())
    }
}

/// The heat map's colour for `count` triangles (the scale in the [module docs](self); the
/// shader's `heat_colour`).
pub fn heat_colour(count: f32) -> [f32; 3] {
    const STOPS: [[f32; 3]; 7] = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 1.0],
    ];
    let s = ((1.0 + count.max(0.0)).log2() / 257f32.log2()).clamp(0.0, 1.0) * 6.0;
    let i = (s.floor() as usize).min(5);
    let f = s - i as f32;
    std::array::from_fn(|k| STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f)
}
