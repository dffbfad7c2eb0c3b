//! Lit glass: the indirect light that transparent surfaces receive. The opaque receivers take
//! their one bounce from the gather at their pixel, but a transparent fragment has no G-buffer
//! pixel, so the GI passes fill a lattice of probes over the transparent meshes' bounds
//! (`glass_light.wgsl`, [`GLASS_PROBES`]³ ambient cubes, McTaggart 2004) from the cell VPLs of
//! every light's reduced map ([`super::vpl_map`]), and every technique's shading reads them
//! (`shaders/common.wgsl`'s `shade`) in place of the ambient term, as the composite does for
//! opaque surfaces.
//!
//! # Implementation details
//!
//! - The probes are a read-only storage buffer at `@group(0) @binding(1)` of every scene
//!   pipeline (the frame group). Its header says whether they hold light: without GI, or in a
//!   scene without transparent meshes, it holds a header that says no, and the shading takes
//!   the ambient term exactly as before.
//! - The pass also writes the six faces into a 3D texture ([`ProbeResources::light`]: `P × P ×
//!   6P` texels of `Rgba16Float`, face `f`'s lattice in slab `f`), bound at bindings 2 and 3 of
//!   the frame group with a linear sampler: the shading takes the trilinear blend of the eight
//!   probes around a fragment as three filtered samples (one per axis, on the face toward the
//!   normal) instead of 24 storage reads. On lavapipe that cut `mecha`'s transparent shading by
//!   about 500 ms a frame at 640×400; the sum is the same, the faces rounded to half floats.
//! - No indirect shadow reaches the probes (every VPL is seen from every probe), and the light
//!   between probes is trilinear; both are measured against R2 in `tests/gpu/gi_lit_glass.rs`.

use crate::gi::compute::{compute_layout_entry, compute_pipeline, params_buffer};
use crate::gi::vpl_map::VplLevel;
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::raster::glass_probes::{probe_buffer_size, ProbeHeader, ProbeResources, LIGHT_FORMAT};
use crate::raster::scene::GpuScene;
use crate::Result;
use lamina_core::gi::GLASS_PROBES;

/// `GlassLightParams` in `glass_light.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct GlassLightParams {
    counts: [u32; 4],
    origin: [f32; 4],
    spacing: [f32; 4],
}

/// The lattice over `bounds`: its min corner and the spacing of [`GLASS_PROBES`] probes per
/// axis from corner to corner (a flat axis gets the others' largest spacing, or 1).
fn lattice(bounds: ([f32; 3], [f32; 3])) -> ([f32; 3], [f32; 3]) {
    let (lo, hi) = bounds;
    let steps = (GLASS_PROBES - 1).max(1) as f32;
    let spacing: [f32; 3] = std::array::from_fn(|k| (hi[k] - lo[k]).max(0.0) / steps);
    let widest = spacing.iter().fold(0.0f32, |m, &s| m.max(s));
    let fallback = if widest > 0.0 { widest } else { 1.0 };
    (lo, spacing.map(|s| if s > 0.0 { s } else { fallback }))
}

/// The probes and the pass that fills them.
pub struct GlassLight {
    params: wgpu::Buffer,
    /// The probes, bound in the frame group.
    pub probes: ProbeResources,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// True when this frame's scene has transparent meshes: the pass runs and the header
    /// says the probes hold light.
    active: bool,
}

impl GlassLight {
    /// The probes and their pass.
    pub fn new(ctx: &Context) -> Result<Self> {
        let device = &ctx.device;
        let program = crate::shaders::program("gi.glass_light", &[])?;
        use wgpu::TextureViewDimension as D;
        let layout = binding::layout(
            device,
            "gi.glass_light.layout",
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2Array),
                compute_layout_entry::texture(2, D::D2Array),
                compute_layout_entry::texture(3, D::D2Array),
                binding::buffer(
                    4,
                    wgpu::ShaderStages::COMPUTE,
                    wgpu::BufferBindingType::Storage { read_only: false },
                ),
                wgpu::BindGroupLayoutEntry {
                    binding: 5,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: LIGHT_FORMAT,
                        view_dimension: D::D3,
                    },
                    count: None,
                },
            ],
        );
        let pipeline = compute_pipeline(ctx, program, "cs_fill", &[Some(&layout)])?;
        let params = params_buffer(
            device,
            "gi.glass_light.params",
            std::mem::size_of::<GlassLightParams>(),
        );
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gi.glass_light.probes"),
            size: probe_buffer_size(GLASS_PROBES),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let probes = ProbeResources::new(device, buffer, GLASS_PROBES);
        Ok(Self {
            params,
            probes,
            layout,
            pipeline,
            active: false,
        })
    }

    /// True when the last [`Self::prepare`] found transparent meshes to light.
    pub fn active(&self) -> bool {
        self.active
    }

    /// Fits the lattice to `scene`'s transparent meshes and writes the header and the pass's
    /// parameters for `layers` RSM layers of a reduced map of `cells²` cells with guard
    /// `r_min`; without transparent meshes, or unless `enabled`
    /// ([`lamina_core::gi::GiSettings::transparent_light`]), the header says the probes hold no
    /// light.
    pub fn prepare(
        &mut self,
        ctx: &Context,
        scene: &GpuScene,
        enabled: bool,
        layers: u32,
        cells: u32,
        r_min: f32,
    ) {
        let bounds = super::resources::transparent_bounds(scene).filter(|_| enabled);
        self.active = bounds.is_some();
        let (origin, spacing) = lattice(bounds.unwrap_or(([0.0; 3], [0.0; 3])));
        let header = ProbeHeader {
            origin: [
                origin[0],
                origin[1],
                origin[2],
                f32::from(u8::from(self.active)),
            ],
            spacing: [spacing[0], spacing[1], spacing[2], GLASS_PROBES as f32],
        };
        ctx.queue
            .write_buffer(&self.probes.buffer, 0, bytemuck::bytes_of(&header));
        let params = GlassLightParams {
            counts: [GLASS_PROBES, layers, cells, 0],
            origin: [origin[0], origin[1], origin[2], r_min],
            spacing: [spacing[0], spacing[1], spacing[2], 0.0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
    }

    /// Records the pass (timestamp scope `gi.glass_light`) over the reduced map's `cells`,
    /// filled earlier in the same submission; nothing when [`Self::active`] is false.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        cells: &VplLevel,
        timer: &PassTimer,
    ) {
        if !self.active {
            return;
        }
        use wgpu::BindingResource as R;
        let group = binding::group(
            &ctx.device,
            "gi.glass_light.bind_group",
            &self.layout,
            &[
                (0, self.params.as_entire_binding()),
                (1, R::TextureView(&cells.views[0])),
                (2, R::TextureView(&cells.views[1])),
                (3, R::TextureView(&cells.views[2])),
                (4, self.probes.buffer.as_entire_binding()),
                (5, R::TextureView(&self.probes.light_view)),
            ],
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gi.glass_light"),
            timestamp_writes: timer.compute_pass("gi.glass_light"),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(GLASS_PROBES.pow(3).div_ceil(64), 1, 1);
    }

    /// Bytes of GPU memory held.
    pub fn memory_bytes(&self) -> u64 {
        self.probes.memory_bytes() + self.params.size()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lattice_spans_the_bounds_corner_to_corner() {
        let (origin, spacing) = lattice(([-1.0, 0.0, 2.0], [1.0, 3.0, 2.0]));
        let steps = (GLASS_PROBES - 1) as f32;
        assert_eq!(origin, [-1.0, 0.0, 2.0]);
        assert_eq!(spacing[0] * steps, 2.0);
        assert!((spacing[1] * steps - 3.0).abs() < 1e-6);
        // The flat z axis gets the widest spacing, so the trilinear weights stay finite.
        assert_eq!(spacing[2], spacing[1]);
        assert_eq!(lattice(([0.0; 3], [0.0; 3])).1, [1.0; 3]);
    }
}
