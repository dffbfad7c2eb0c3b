//! What the GI passes share: texture formats, the frame's G-buffer and RSM views, sizes and
//! bounds.

use crate::gpu::profiler::PassTimer;
use crate::raster::scene::GpuScene;
use lamina_core::gi::GiSettings;

/// The G-buffer position format.
pub const GBUFFER_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The G-buffer normal format.
pub const GBUFFER_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM position format.
pub const RSM_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The RSM normal format.
pub const RSM_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM flux format.
pub const RSM_FLUX_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM transmittance format ([`crate::gi::transmittance`]): the product of the
/// transparent layers' transmittances in front of each texel's surface.
pub const RSM_TRANSMITTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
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
    /// `rsm.position` (`Rgba32Float`, `D2Array`, one layer per view).
    pub rsm_position: &'a wgpu::TextureView,
    /// `rsm.normal` (`Rgba16Float`, `D2Array`).
    pub rsm_normal: &'a wgpu::TextureView,
    /// `rsm.flux` (`Rgba16Float`, `D2Array`).
    pub rsm_flux: &'a wgpu::TextureView,
    /// `rsm.depth` (`Depth32Float`, `D2Array`, depth aspect).
    pub rsm_depth: &'a wgpu::TextureView,
    /// The reduced VPL map's position, normal and flux (`D2Array`, [`crate::gi::vpl_map`]).
    pub vpl: [&'a wgpu::TextureView; 3],
    /// The reduced map's cells per side and RSM texels per cell side.
    pub vpl_cells: (u32, u32),
    /// The block level's position, normal and flux ([`crate::gi::vpl_map::VplMap::block_views`]).
    pub vpl_blocks: [&'a wgpu::TextureView; 3],
    /// RSM texels per block side; 1 where the gather has no block level.
    pub vpl_block: u32,
    /// `array<GpuRsmLight>`, one per RSM layer (storage, read-only).
    pub lights: &'a wgpu::Buffer,
    /// RSM layers in use (views in `lights`: one per directional or spot light, six per
    /// point light).
    pub layers: u32,
    /// The frame's GI settings.
    pub settings: &'a GiSettings,
    /// Full frame width in pixels.
    pub width: u32,
    /// Full frame height in pixels.
    pub height: u32,
    /// The frame's timestamp scopes.
    pub timer: &'a PassTimer,
}

/// The bounds `(min, max)` of the scene's opaque meshes (the RSM reflectors and the blockers);
/// `None` without opaque meshes.
pub fn opaque_bounds(scene: &GpuScene) -> Option<([f32; 3], [f32; 3])> {
    union_bounds(scene.opaque().map(|m| m.bounds))
}

/// The bounds `(min, max)` of the scene's transparent meshes (the glass probes' lattice);
/// `None` without transparent meshes.
pub fn transparent_bounds(scene: &GpuScene) -> Option<([f32; 3], [f32; 3])> {
    union_bounds(scene.transparent().map(|m| m.bounds))
}

/// The bounds every light projection is fitted to: the opaque meshes' ([`opaque_bounds`])
/// and, when there are opaque meshes, those of the transparent meshes that filter light
/// ([`GpuMesh::filters_light`](crate::raster::scene::GpuMesh::filters_light)), so that a pane nearer a light than every
/// opaque surface is inside the light's depth range and filters its light instead of being
/// clipped by the near plane. Without filtering meshes this is [`opaque_bounds`] exactly.
pub fn light_bounds(scene: &GpuScene) -> Option<([f32; 3], [f32; 3])> {
    let opaque = opaque_bounds(scene)?;
    let filters = scene.light_filters().map(|m| m.bounds);
    union_bounds(std::iter::once(opaque).chain(filters))
}

fn union_bounds(
    bounds: impl Iterator<Item = ([f32; 3], [f32; 3])>,
) -> Option<([f32; 3], [f32; 3])> {
    bounds.reduce(|(a0, a1), (b0, b1)| {
        (
            std::array::from_fn(|k| a0[k].min(b0[k])),
            std::array::from_fn(|k| a1[k].max(b1[k])),
        )
    })
}

/// The size of a pass run at `width × height` divided by `divisor` (rounded up).
pub fn lowres_size(width: u32, height: u32, divisor: u32) -> (u32, u32) {
    let d = divisor.max(1);
    (width.div_ceil(d), height.div_ceil(d))
}

/// True when `mesh` is a surface the G-buffer and the RSM see: drawn by the opaque pass into
/// colour and depth (invisible stencil writers are masks, not surfaces; they still block).
pub fn is_surface(mesh: &crate::raster::scene::GpuMesh) -> bool {
    !mesh.transparent
        && !matches!(
            mesh.stencil,
            Some(lamina_core::scene::Stencil::Write {
                invisible: true,
                ..
            })
        )
}

/// A `size² × layers` array texture of `format` that a pass renders into layer by layer and a
/// later pass reads (and tests copy back): the RSM's targets and its transmittance map.
pub fn layered_target(
    device: &wgpu::Device,
    label: &str,
    size: u32,
    layers: u32,
    format: wgpu::TextureFormat,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// `texture` seen as a 2D array, for the passes that read every layer.
pub fn array_view(texture: &wgpu::Texture) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    })
}

/// Layer `layer` of `texture` as a 2D view, for the pass that renders into it.
pub fn layer_view(texture: &wgpu::Texture, label: &str, layer: u32) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: layer,
        array_layer_count: Some(1),
        ..Default::default()
    })
}
