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
//! - The pyramid gather's taps (cells, blocks and texels of every map) are walked by
//!   `pyramid_taps.wgsl`, which the importance-sampled indirect shadow shares
//!   ([`super::trace`]); both read the dither `N` from `KernelParams::guard.w`.
//! - The result leaves out the receiver's albedo: see [`crate::gi`].

use crate::gi::compute::compute_pipeline;
use crate::gi::kernel::KernelPass;
use crate::gi::resources::GiResources;
use crate::gpu::Context;
use crate::Result;
use lamina_core::gi::GiSettings;

/// The gather pass and its output at `frame / gather_divisor`.
pub struct Gather {
    /// The kernel pass; its output is the gathered light (`Rgba16Float`, rgb without the
    /// receiver's albedo).
    pub pass: KernelPass,
}

impl Gather {
    /// The pass for a `width × height` frame.
    pub fn new(ctx: &Context, settings: &GiSettings, width: u32, height: u32) -> Result<Self> {
        let program = crate::shaders::program("gi.gather", &[("GATHER", settings.gather.name())])?;
        let s = settings;
        let pass = KernelPass::new(
            ctx,
            program,
            "gi.gather.light",
            (width, height),
            [
                s.gather_divisor.at((width, height)),
                s.kernel,
                s.dither,
                s.rsm_size,
            ],
            [s.distance_guard, 0.0, 0.0, s.dither as f32],
            |layout| compute_pipeline(ctx, program, "cs_gather", &[Some(layout)]),
        )?;
        Ok(Self { pass })
    }

    /// The gather's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.pass.size()
    }

    /// Records the gather (timestamp scope `gi.gather`).
    pub fn encode(&self, ctx: &Context, encoder: &mut wgpu::CommandEncoder, res: &GiResources) {
        self.pass.record(ctx, encoder, res, &[]);
    }
}
