//! Formats of the frame's targets.

use crate::gpu::Context;

/// Linear HDR colour target.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth without stencil, at full `f32` precision: buffers a technique owns (depth peeling's
/// peel buffers). The frame's own depth buffer has a stencil aspect: see
/// [`depth_stencil_format`].
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The format of the frame's depth-stencil buffer on `ctx`'s device.
///
/// `Depth32FloatStencil8` when the device was opened with `DEPTH32FLOAT_STENCIL8` (requested
/// whenever the adapter has it): the same `f32` depth as [`DEPTH_FORMAT`], so depth precision
/// and every depth comparison are unchanged, plus 8 stencil bits. Otherwise
/// `Depth24PlusStencil8`, whose depth has at least 24 bits: fragments closer than about
/// `2⁻²⁴` in window depth to an opaque surface may then test differently than with `f32`.
pub fn depth_stencil_format(ctx: &Context) -> wgpu::TextureFormat {
    if ctx.has(wgpu::Features::DEPTH32FLOAT_STENCIL8) {
        wgpu::TextureFormat::Depth32FloatStencil8
    } else {
        wgpu::TextureFormat::Depth24PlusStencil8
    }
}
/// The output image: 8-bit, sRGB-encoded on store.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
