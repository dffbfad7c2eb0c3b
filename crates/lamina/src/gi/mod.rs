//! One-bounce indirect illumination with indirect shadows (Yang & McKee, "Real-Time OIT and
//! Indirect Illumination using Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time
//! One-Bounce Indirect Illumination and Shadows using Ray Tracing", GPU Pro 2; Dachsbacher &
//! Stamminger, "Reflective Shadow Maps", I3D 2005).
//!
//! The passes, in frame order, each in its own module with `new`, `resize` and `encode`:
//!
//! 1. `gbuffer`: world position, eye-facing normal and albedo of the opaque surfaces;
//! 2. `rsm`: one reflective shadow map per light (position, normal, flux, depth), the depth
//!    doubling as the direct shadow map;
//! 3. `gather`: at `frame / gather_divisor`, each pixel sums the dithered 1-in-`N²` subset of
//!    its `K × K` RSM kernel (the VPL term of [`lamina_core::gi`]);
//! 4. `grid` and `trace` (indirect shadows): blocker triangles binned into a `G³` grid of
//!    per-cell linked lists, rays toward kernel texels, and the light they find blocked;
//! 5. `upsample`: a joint bilateral upsample over the `N × N` dither neighbourhood;
//! 6. `composite`: the opaque pass shades direct light with shadows from the RSM depth and adds
//!    the upsampled indirect light minus the blocked light at its pixel, so MSAA and stencil
//!    keep working unchanged.
//!
//! # Conventions shared by the passes
//!
//! - Transparent meshes are in none of the GI passes; unlit meshes reflect (albedo = base
//!   colour) and block but receive no light.
//! - The gather and the blocked light carry the VPL sum **without the receiver's albedo**:
//!   `(1/π) Σ Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)` (times `N²` for the dithered subset,
//!   times `kernel texels / rays` for the rays). The composite multiplies by the receiver's
//!   full-resolution albedo, so texture detail survives the low-resolution passes.
//!
//! # Texture formats (fixed; every GI pass codes against them)
//!
//! - `gbuffer.position`: `Rgba32Float`, full frame size; xyz world position, w = 1 where an
//!   opaque surface covers the pixel centre, 0 on the background.
//! - `gbuffer.normal`: `Rgba16Float`; xyz unit normal flipped to face the eye (as `shade()`
//!   does), w unused.
//! - `gbuffer.albedo`: `Rgba16Float`; rgb linear albedo, a = 1 for a lit receiver, 0 unlit.
//! - The RSM, one array layer per light, `rsm_size²`: `rsm.position` `Rgba32Float` (w = 1
//!   where a surface was drawn), `rsm.normal` `Rgba16Float` (the surface normal flipped toward
//!   the light), `rsm.flux` `Rgba16Float` (rgb flux `Φ`), `rsm.depth` `Depth32Float`.
//! - `lights`: a storage buffer of [`lamina_core::layout::GpuRsmLight`], one per light; light
//!   `i` is RSM layer `i`.
//! - `blocked` (written by the indirect shadow at `frame / shadow_divisor`): `Rgba16Float`, rgb
//!   the blocked VPL sum without the receiver's albedo (see above), never negative.

pub mod gbuffer;
pub mod rsm;

use lamina_core::gi::GiSettings;

use crate::gpu::profiler::PassTimer;
use crate::gpu_scene::GpuScene;

/// The G-buffer position format.
pub const GBUFFER_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The G-buffer normal format.
pub const GBUFFER_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The G-buffer albedo format.
pub const GBUFFER_ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM position format.
pub const RSM_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The RSM normal format.
pub const RSM_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM flux format.
pub const RSM_FLUX_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM depth (direct shadow map) format.
pub const RSM_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The gather, blocked and upsampled indirect light format.
pub const LIGHT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// What the GI passes of one frame read: the G-buffer, the RSMs and the light projections.
/// Views are `D2` (G-buffer) and `D2Array` (RSM, one layer per light).
pub struct GiResources<'a> {
    /// `gbuffer.position` (`Rgba32Float`, full frame size).
    pub gbuffer_position: &'a wgpu::TextureView,
    /// `gbuffer.normal` (`Rgba16Float`).
    pub gbuffer_normal: &'a wgpu::TextureView,
    /// `gbuffer.albedo` (`Rgba16Float`).
    pub gbuffer_albedo: &'a wgpu::TextureView,
    /// `rsm.position` (`Rgba32Float`, `D2Array`).
    pub rsm_position: &'a wgpu::TextureView,
    /// `rsm.normal` (`Rgba16Float`, `D2Array`).
    pub rsm_normal: &'a wgpu::TextureView,
    /// `rsm.flux` (`Rgba16Float`, `D2Array`).
    pub rsm_flux: &'a wgpu::TextureView,
    /// `rsm.depth` (`Depth32Float`, `D2Array`, depth aspect).
    pub rsm_depth: &'a wgpu::TextureView,
    /// `array<GpuRsmLight>`, one per light (storage, read-only).
    pub lights: &'a wgpu::Buffer,
    /// Lights in `lights` (and RSM layers in use).
    pub light_count: u32,
    /// The frame's GI settings.
    pub settings: &'a GiSettings,
    /// Full frame width in pixels.
    pub width: u32,
    /// Full frame height in pixels.
    pub height: u32,
    /// The frame's timestamp scopes.
    pub timer: &'a PassTimer,
}

/// The bounds `(min, max)` of the scene's opaque meshes (the RSM reflectors and the blockers),
/// which every light projection is fitted to; `None` without opaque meshes.
pub fn opaque_bounds(scene: &GpuScene) -> Option<([f32; 3], [f32; 3])> {
    scene
        .opaque()
        .map(|m| m.bounds)
        .reduce(|(a0, a1), (b0, b1)| {
            (
                std::array::from_fn(|k| a0[k].min(b0[k])),
                std::array::from_fn(|k| a1[k].max(b1[k])),
            )
        })
}
