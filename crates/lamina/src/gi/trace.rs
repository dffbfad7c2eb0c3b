//! The indirect shadow (Yang & McKee, "Real-Time OIT and Indirect Illumination using
//! Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time One-Bounce Indirect
//! Illumination and Shadows using Ray Tracing", GPU Pro 2): at `frame / shadow_divisor`, each
//! pixel traces [`GiSettings::rays`] segments per light from its receiver toward texels of its
//! `K × K` RSM kernel through the blocker grid ([`super::grid`]) and sums the VPL term of those
//! a blocker triangle crosses: the light the gather counted but should not have.
//!
//! # Implementation details
//!
//! - Pixel `s` of the pass stands for the full-resolution pixel `min(s·divisor + divisor/2,
//!   size − 1)` (`lowres.wgsl`, as the gather), whose G-buffer position and normal are the
//!   receiver. Receivers outside a light's RSM get nothing from it, as in the gather.
//! - The kernel is the gather's, clipped to the map: `kw × kh` texels. Its rays are
//!   `min(rays, kw·kh)`; [`ray_texels`] defines which texels they go to (stratified over the
//!   kernel, dithered by the pixel position) and the shader implements the same rule. Each
//!   blocked ray adds its VPL's term scaled by `kw·kh / rays`; rays to empty texels or with a
//!   zero term add nothing.
//! - A ray is the open segment from the receiver to the VPL, both moved along their normals by
//!   [`NORMAL_OFFSET`] of the grid's diagonal so neither surface blocks its own ray. It walks
//!   the grid with `grid_walk.wgsl` (3D DDA, Möller–Trumbore, a mailbox of recent triangles).
//! - `blocked` holds `(kernel texels / rays / π) Σ_blocked Φ sat(N_p·D) sat(N_L·−D) /
//!   max(d², r_min²)` summed over the lights, without the receiver's albedo (see
//!   [`crate::gi`]); never negative.

use super::grid::{grid_pipeline, BlockerGrid, GRID_TYPES, GRID_WALK};
use super::{compute_layout_entry, lowres_size, GiResources, LIGHT_FORMAT};
use crate::gpu::{binding, Context};
use crate::ppll::lists::{READ_WGSL, TYPES_WGSL};
use crate::shader::{Program, Requires};
use crate::{Error, Result};
use lamina_core::gi::GiSettings;

/// The trace compute shader.
pub const TRACE: &str = include_str!("trace.wgsl");
/// The indirect shadow program: `cs_trace`.
pub const TRACE_PROGRAM: Program = Program {
    label: "gi.shadow",
    parts: &[
        super::gather::LOWRES,
        GRID_TYPES,
        TYPES_WGSL,
        READ_WGSL,
        GRID_WALK,
        TRACE,
    ],
    requires: Requires::NONE,
};

/// How far a ray's ends move off their surfaces along the normals, as a fraction of the
/// blocker grid's diagonal.
pub const NORMAL_OFFSET: f32 = 1e-3;

/// `TraceParams` in `trace.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct TraceParams {
    size: [u32; 4],
    kernel: [u32; 4],
    counts: [u32; 4],
    guard: [f32; 4],
}

/// Strata columns and rows for `rays` rays (at most `kw·kh`) over a `kw × kh` kernel: the most
/// columns with `cols²·kh ≤ rays·kw` (square strata in texels), at most `kw`, then enough rows,
/// at most `kh` (with more columns when the rows run out). `strata` in `trace.wgsl`.
pub fn strata(kw: u32, kh: u32, rays: u32) -> (u32, u32) {
    let most = kw.min(rays);
    let mut cols = 1;
    while cols < most && (cols + 1) * (cols + 1) * kh <= rays * kw {
        cols += 1;
    }
    let mut rows = rays.div_ceil(cols);
    if rows > kh {
        rows = kh;
        cols = rays.div_ceil(kh);
    }
    (cols, rows)
}

/// The texels the rays of one pixel go to, for a kernel clipped to the map whose first texel
/// is `first` and whose size is `extent` (`kw × kh`), `rays` asked for, at dither position
/// `pixel` (the pass's pixel): ray `j` takes stratum `(j mod cols, j / cols)` of
/// [`strata`]`(kw, kh, min(rays, kw·kh))` and, within it, the texel at `pixel` modulo the
/// stratum's size. Each ray stands for `kw·kh / len` texels.
pub fn ray_texels(first: [u32; 2], extent: [u32; 2], rays: u32, pixel: [u32; 2]) -> Vec<[u32; 2]> {
    let [kw, kh] = extent;
    if kw == 0 || kh == 0 {
        return Vec::new();
    }
    let rays = rays.min(kw * kh);
    let (cols, rows) = strata(kw, kh, rays);
    let texel = |s: u32, count: u32, extent: u32, dither: u32| {
        let start = s * extent / count;
        let end = (s + 1) * extent / count;
        start + dither % (end - start)
    };
    (0..rays)
        .map(|j| {
            [
                first[0] + texel(j % cols, cols, kw, pixel[0]),
                first[1] + texel(j / cols, rows, kh, pixel[1]),
            ]
        })
        .collect()
}

/// The indirect shadow pass and its `blocked` output at `frame / shadow_divisor`.
pub struct IndirectShadow {
    settings: GiSettings,
    size: (u32, u32),
    frame_size: (u32, u32),
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// The blocked light (`Rgba16Float`, rgb without the receiver's albedo).
    pub texture: wgpu::Texture,
    /// View of `texture`.
    pub view: wgpu::TextureView,
}

impl IndirectShadow {
    /// The pass for a `width × height` frame; its grid bind groups come from a
    /// [`BlockerGrid`] (any, since their layouts are the same).
    pub fn new(ctx: &Context, settings: &GiSettings, width: u32, height: u32) -> Result<Self> {
        settings.validate().map_err(Error::InvalidSetting)?;
        ctx.check_size(width, height)?;
        let device = &ctx.device;
        let size = lowres_size(width, height, settings.shadow_divisor);
        use wgpu::TextureViewDimension as D;
        let layout = binding::layout(
            device,
            "gi.shadow.layout",
            &[
                compute_layout_entry::uniform(0),
                compute_layout_entry::texture(1, D::D2),
                compute_layout_entry::texture(2, D::D2),
                compute_layout_entry::texture(3, D::D2Array),
                compute_layout_entry::texture(4, D::D2Array),
                compute_layout_entry::texture(5, D::D2Array),
                compute_layout_entry::storage(6),
                compute_layout_entry::storage_texture(7, LIGHT_FORMAT),
            ],
        );
        let grid_layout = BlockerGrid::layout(ctx);
        let lists_layout = BlockerGrid::lists_layout(ctx);
        let pipeline = grid_pipeline(
            ctx,
            &TRACE_PROGRAM,
            "cs_trace",
            &[Some(&layout), None, Some(&grid_layout), Some(&lists_layout)],
        )?;
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gi.shadow.params"),
            size: std::mem::size_of::<TraceParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (texture, view) = binding::screen_texture(
            device,
            "gi.shadow.blocked",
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

    /// The pass's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The blocked light.
    pub fn blocked_view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Bytes of the output texture and the uniforms.
    pub fn memory_bytes(&self) -> u64 {
        binding::texture_bytes(self.size, LIGHT_FORMAT) + self.params.size()
    }

    /// Records the trace (timestamp scope `gi.shadow`) against `grid` as built earlier in the
    /// same submission. Fails when the grid was never built.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        grid: &BlockerGrid,
    ) -> Result<()> {
        let (grid_group, lists_group) = grid.read_groups().ok_or_else(|| {
            Error::InvalidSetting("the indirect shadow needs a built blocker grid".into())
        })?;
        let s = &self.settings;
        let params = TraceParams {
            size: [
                self.size.0,
                self.size.1,
                self.frame_size.0,
                self.frame_size.1,
            ],
            kernel: [s.shadow_divisor, s.kernel, s.rays, s.rsm_size],
            counts: [res.light_count, 0, 0, 0],
            guard: [s.distance_guard, NORMAL_OFFSET, 0.0, 0.0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        use wgpu::BindingResource as R;
        let group = binding::group(
            &ctx.device,
            "gi.shadow.bind_group",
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
            label: Some("gi.shadow"),
            timestamp_writes: res.timer.compute_pass("gi.shadow"),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.set_bind_group(2, &grid_group, &[]);
        pass.set_bind_group(3, &lists_group, &[]);
        pass.dispatch_workgroups(self.size.0.div_ceil(8), self.size.1.div_ceil(8), 1);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_are_about_square_and_cover_the_rays() {
        assert_eq!(strata(80, 80, 9), (3, 3));
        assert_eq!(strata(80, 80, 16), (4, 4));
        assert_eq!(strata(80, 80, 8), (2, 4));
        assert_eq!(strata(80, 20, 8), (5, 2));
        assert_eq!(strata(100, 1, 9), (9, 1));
        assert_eq!(strata(1, 9, 9), (1, 9));
        for kw in 1..12 {
            for kh in 1..12 {
                for rays in 1..=kw * kh {
                    let (c, r) = strata(kw, kh, rays);
                    assert!(c >= 1 && c <= kw && r >= 1 && r <= kh, "{kw} {kh} {rays}");
                    assert!(c * r >= rays, "{kw} {kh} {rays}");
                }
            }
        }
    }

    #[test]
    fn ray_texels_are_distinct_and_inside_the_kernel() {
        for (extent, rays) in [([80, 80], 9), ([7, 3], 30), ([5, 80], 9), ([40, 33], 16)] {
            for pixel in [[0, 0], [3, 7], [101, 55]] {
                let texels = ray_texels([10, 20], extent, rays, pixel);
                assert_eq!(texels.len() as u32, rays.min(extent[0] * extent[1]));
                let mut unique = texels.clone();
                unique.sort_unstable();
                unique.dedup();
                assert_eq!(unique.len(), texels.len(), "{extent:?} {rays} {pixel:?}");
                for t in texels {
                    assert!(t[0] >= 10 && t[0] < 10 + extent[0]);
                    assert!(t[1] >= 20 && t[1] < 20 + extent[1]);
                }
            }
        }
    }
}
