//! One-bounce indirect illumination with indirect shadows (Yang & McKee, "Real-Time OIT and
//! Indirect Illumination using Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time
//! One-Bounce Indirect Illumination and Shadows using Ray Tracing", GPU Pro 2; Dachsbacher &
//! Stamminger, "Reflective Shadow Maps", I3D 2005).
//!
//! The passes, in frame order, each in its own module with `new`, `resize` and `encode`:
//!
//! 1. `gbuffer`: world position, eye-facing normal and albedo of the opaque surfaces;
//! 2. `rsm`: one reflective shadow map per light view (position, normal, flux, depth) — one
//!    for a directional or spot light, six cube faces for a point light — the depth doubling
//!    as the direct shadow map;
//! 3. `gather`: at `frame / gather_divisor`, each pixel sums the dithered 1-in-`N²` subset of
//!    its `K × K` RSM kernel (the VPL term of [`lamina_core::gi`]);
//! 4. `grid` and `trace` (indirect shadows): blocker triangles binned into a `G³` grid of
//!    per-cell linked lists, rays toward kernel texels, the light they find blocked and the
//!    unshadowed luminance of the same rays;
//! 5. `upsample`: a joint bilateral upsample over the `N × N` dither neighbourhood (of the
//!    gather, and of the trace's two sums alike; one pass for both where they share a size):
//!    the window averaged at low resolution here, brought to each pixel by the composite;
//! 6. `composite`: the opaque pass shades direct light with shadows from the RSM depth and adds
//!    the indirect light upsampled at its pixel less its blocked fraction, so MSAA and stencil
//!    keep working unchanged.
//!
//! # Conventions shared by the passes
//!
//! - Transparent meshes neither reflect, block nor receive; they filter the light from the
//!   lights: per RSM view a transmittance map multiplies each light's direct light and the
//!   RSM flux ([`transmittance`]). Unlit meshes reflect (albedo = base colour) and block but
//!   receive no light.
//! - The gather and the blocked light carry the VPL sum **without the receiver's albedo**:
//!   `(1/π) Σ Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)` (times `N²` for the dithered subset,
//!   each ray weighted by its stratum's texel count). The composite multiplies by the
//!   receiver's full-resolution albedo, so texture detail survives the low-resolution passes.
//! - The indirect shadow is a blocked *fraction*, not a subtraction: Gruen (GPU Pro 2) and Yang
//!   & McKee subtract the blocked light from the gathered light, clamped at zero, which with
//!   few rays over a large kernel throws away over-estimates and keeps the leak where the rays
//!   miss. We deviate, for variance: with `B` the upsampled blocked light of the rays and `A`
//!   the upsampled unshadowed luminance of the same rays, `f = clamp(Y(B) / A, 0, 1)` (0 where
//!   `A = 0`, `Y` the Rec. 709 luminance), the shadowed light is `albedo × indirect × (1 − f)`
//!   and the `blocked` view `albedo × indirect × f`; they add up to the unshadowed light
//!   exactly and neither is negative ([`composite`]).
//!
//! # Texture formats (fixed; every GI pass codes against them)
//!
//! - `gbuffer.position`: `Rgba32Float`, full frame size; xyz world position, w = 1 where an
//!   opaque surface covers the pixel centre, 0 on the background.
//! - `gbuffer.normal`: `Rgba16Float`; xyz unit normal flipped to face the eye (as `shade()`
//!   does), w unused.
//! - The RSM, one array layer per view (a light's map, or a face of a point light's cube
//!   map; [`rsm::rsm_views`]), `rsm_size²`: `rsm.position` `Rgba32Float` (w = 1
//!   where a surface was drawn), `rsm.normal` `Rgba16Float` (the surface normal flipped toward
//!   the light), `rsm.flux` `Rgba16Float` (rgb flux `Φ`), `rsm.depth` `Depth32Float`.
//! - `lights`: a storage buffer of [`lamina_core::layout::GpuRsmLight`], one per layer; view
//!   `i` of [`rsm::rsm_views`] is RSM layer `i`.
//! - `blocked` (written by the indirect shadow at `frame / shadow_divisor`): `Rgba16Float`, rgb
//!   the blocked VPL sum of the rays, a the luminance of the VPL sum of all the same rays, both
//!   without the receiver's albedo (see above), never negative; upsampled channel by channel.
//! - A low-resolution pass at `frame / divisor` has `ceil(width / divisor) × ceil(height /
//!   divisor)` pixels ([`lowres_size`]); its pixel `g` stands for the full-resolution pixel
//!   `min(g·divisor + divisor/2, size − 1)` (`lowres.wgsl`,), whose
//!   G-buffer texels are its receiver, and its dither position is `g`.

pub mod composite;
pub mod gather;
pub mod gbuffer;
pub mod glass_light;
pub mod grid;
pub mod grid_view;
pub mod reference;
pub mod rsm;
pub mod support;
pub mod trace;
pub mod transmittance;
pub mod upsample;
pub mod vpl_map;

pub mod compute;
pub mod kernel;
pub mod resources;

pub use compute::{
    compute_layout_entry, compute_pipeline, dispatch_pixels, light_texture, params_buffer,
};
pub use kernel::KernelPass;
pub use resources::*;

use crate::gpu::profiler::PassTimer;
use crate::gpu::Context;
use crate::raster::scene::{GpuScene, SceneLayouts};
use crate::{Error, Result};
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::scene::Camera;

/// Every GI pass of one frame size, in frame order, and the bind group of the GI opaque pass.
///
/// Mode `shadowed` (and the grid view) also build, every frame, the blocker grid over the
/// scene's blocker triangles ([`GpuScene::blockers`], uploaded by [`crate::Renderer::upload`])
/// with bounds fitted to them that frame, trace the indirect shadow through it and upsample
/// its sums like the gather; the composite takes their blocked fraction of the indirect light.
pub struct GiFrame {
    settings: GiSettings,
    view: OutputView,
    layouts: SceneLayouts,
    /// The G-buffer.
    pub gbuffer: gbuffer::GBuffer,
    /// The reflective shadow maps.
    pub rsm: rsm::Rsm,
    /// The reduced VPL maps of the pyramid gather (built with the RSM, filled only in that mode).
    pub vpl_map: vpl_map::VplMap,
    /// The gather at `frame / gather_divisor`.
    pub gather: gather::Gather,
    /// The glass probes: the indirect light transparent surfaces receive.
    pub glass_light: glass_light::GlassLight,
    /// The gather's window averages (window 0) and, in mode shadowed with the shadow at the
    /// gather's divisor, in the same pass with the same weights, the trace's sums' (window 1);
    /// the composite upsamples them to the frame.
    pub indirect: upsample::Upsample,
    /// The window averages of the trace's sums (blocked light, unshadowed luminance) in a
    /// pass of their own, where `indirect` does not average them (written in mode shadowed
    /// only).
    pub blocked: Option<upsample::Upsample>,
    /// The GI opaque pipelines.
    pub composite: composite::Composite,
    /// The blocker grid (mode shadowed or the grid view): built at the first frame, rebuilt
    /// larger when a scene brings more blockers than its pool was sized for, and grown after
    /// a frame that overflowed it ([`Self::grow_grid`]).
    pub grid: Option<grid::BlockerGrid>,
    /// The indirect shadow at `frame / shadow_divisor` (mode shadowed).
    pub shadow: Option<trace::IndirectShadow>,
    /// The grid heat map at the frame size and its copy into the frame (the grid view).
    pub grid_view: Option<(grid_view::GridView, composite::GridBlit)>,
    /// Blocker triangles the grid's first pool was sized for.
    grid_sized_for: u64,
    opaque_group: Option<wgpu::BindGroup>,
    eye: [f32; 3],
    view_proj: glam::Mat4,
}

impl GiFrame {
    /// The passes for `width × height` frames with `samples` MSAA samples. `settings` must
    /// have a mode other than [`GiMode::Off`].
    pub fn new(
        ctx: &Context,
        layouts: &SceneLayouts,
        settings: &GiSettings,
        view: OutputView,
        (width, height): (u32, u32),
        samples: u32,
    ) -> Result<Self> {
        settings
            .validate()
            .map_err(|reason| Error::invalid(crate::error::Setting::Gi, reason))?;
        if settings.mode == GiMode::Off {
            return Err(Error::invalid(
                crate::error::Setting::Gi,
                "the GI passes need a GI mode other than off",
            ));
        }
        support::check_support(&ctx.adapter, settings.mode)?;
        rsm::check_limits(&ctx.limits(), settings.rsm_size, 1)?;
        let layouts = SceneLayouts {
            frame: layouts.frame.clone(),
            draw: layouts.draw.clone(),
        };
        let shadow = match settings.mode {
            GiMode::Shadowed => Some(trace::IndirectShadow::new(ctx, settings, width, height)?),
            _ => None,
        };
        let grid_view = match view {
            OutputView::Grid => {
                let heat = grid_view::GridView::new(ctx, width, height)?;
                let blit = composite::GridBlit::new(ctx, &heat.view, samples)?;
                Some((heat, blit))
            }
            _ => None,
        };
        let gather_divisor = settings.gather_divisor.at((width, height));
        let shadow_divisor = settings.shadow_divisor.at((width, height));
        // One upsample pass for both where the gather and the shadow share a size (compared
        // at this frame size: `auto` and a number may give the same divisor).
        let fused = shadow.is_some() && gather_divisor == shadow_divisor;
        Ok(Self {
            gbuffer: gbuffer::GBuffer::new(ctx, &layouts, width, height)?,
            rsm: rsm::Rsm::new(ctx, &layouts, settings.rsm_size, 1)?,
            vpl_map: vpl_map::VplMap::new(ctx, settings.rsm_size, 1)?,
            gather: gather::Gather::new(ctx, settings, width, height)?,
            glass_light: glass_light::GlassLight::new(ctx)?,
            indirect: upsample::Upsample::new(
                ctx,
                if fused {
                    &["indirect", "blocked"]
                } else {
                    &["indirect"]
                },
                width,
                height,
                gather_divisor,
                settings.dither,
            )?,
            blocked: match fused {
                true => None,
                false => Some(upsample::Upsample::new(
                    ctx,
                    &["blocked"],
                    width,
                    height,
                    shadow_divisor,
                    settings.dither,
                )?),
            },
            composite: composite::Composite::new(ctx, &layouts, samples)?,
            grid: None,
            shadow,
            grid_view,
            grid_sized_for: 0,
            settings: *settings,
            view,
            layouts,
            opaque_group: None,
            eye: [0.0; 3],
            view_proj: glam::Mat4::IDENTITY,
        })
    }

    /// The settings the passes were built with.
    pub fn settings(&self) -> &GiSettings {
        &self.settings
    }

    /// True when the frame reads the scene's blocker triangles (mode shadowed or the grid
    /// view), which [`crate::Renderer::upload`] then uploads with the scene.
    pub fn needs_blockers(&self) -> bool {
        self.shadow.is_some() || self.grid_view.is_some()
    }

    /// What the passes hand the indirect shadow.
    pub fn resources<'a>(&'a self, timer: &'a PassTimer) -> GiResources<'a> {
        let [position, normal, flux, depth] = &self.rsm.array_views;
        let (width, height) = (
            self.gbuffer.position.width(),
            self.gbuffer.position.height(),
        );
        GiResources {
            gbuffer_position: &self.gbuffer.position_view,
            gbuffer_normal: &self.gbuffer.normal_view,
            rsm_position: position,
            rsm_normal: normal,
            rsm_flux: flux,
            rsm_depth: depth,
            vpl: self.vpl_map.cells.views.each_ref(),
            vpl_blocks: self.vpl_map.block_views().each_ref(),
            vpl_cells: (self.vpl_map.cells(), self.vpl_map.cell()),
            vpl_block: self.vpl_map.block(),
            lights: &self.rsm.lights,
            layers: self.rsm.views.len() as u32,
            settings: &self.settings,
            width,
            height,
            timer,
        }
    }

    /// Projects `scene`'s lights (growing the RSM array when the scene's lights have more
    /// views than it has layers: six per point light; an [`Error::InvalidSetting`] before any
    /// GPU work when they do not fit the adapter, [`rsm::check_limits`]), writes the passes' uniforms for `camera`, makes sure the blocker grid
    /// can hold the scene's blockers, and prepares the GI opaque pass's bind group
    /// ([`Self::opaque_bind_group`]). Fails when the frame needs blocker triangles and
    /// `scene` was uploaded without them.
    pub fn prepare(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<()> {
        let layers = rsm::layers_for(&scene.light_sources);
        if layers > self.rsm.layers() {
            self.rsm = rsm::Rsm::new(ctx, &self.layouts, self.settings.rsm_size, layers)?;
            self.vpl_map = vpl_map::VplMap::new(ctx, self.settings.rsm_size, layers)?;
        }
        self.rsm.prepare(ctx, scene);
        self.glass_light.prepare(
            ctx,
            scene,
            self.settings.transparent_light,
            self.rsm.views.len() as u32,
            self.vpl_map.cells(),
            self.settings.distance_guard,
        );
        if self.needs_blockers() {
            let blockers = scene.blockers.as_ref().ok_or_else(|| {
                Error::invalid(
                    crate::error::Setting::SceneUpload,
                    format!(
                    "GI mode {} with the {} view traces the scene's blocker triangles, but this \
                     scene was uploaded without them: upload it with this renderer's \
                     Renderer::upload",
                    self.settings.mode, self.view
                ),
                )
            })?;
            let triangles = u64::from(blockers.count);
            if self.grid.is_none() || triangles > self.grid_sized_for {
                let capacity = grid::nodes_estimate(triangles, self.settings.grid)
                    .max(self.grid.as_ref().map_or(0, |g| g.capacity()));
                self.grid = Some(grid::BlockerGrid::with_capacity(
                    ctx,
                    &self.settings,
                    capacity,
                )?);
                self.grid_sized_for = triangles;
            }
        }
        self.eye = camera.eye;
        let (width, height) = (
            self.gbuffer.position.width(),
            self.gbuffer.position.height(),
        );
        self.view_proj = camera.view_projection(width as f32 / height as f32);
        let shade = composite::GiShade::new(
            &self.rsm.views,
            self.view,
            self.settings.mode == GiMode::Shadowed,
            self.settings.shadow_filter,
            scene.light_filters().next().is_some(),
        );
        let (blocked, shadow_divisor) = self.blocked_windows();
        let inputs = composite::CompositeInputs {
            indirect: &self.indirect.windows[0].view,
            blocked,
            divisors: [self.indirect.divisor(), shadow_divisor],
            rsm: &self.rsm.array_views,
            transmittance: &self.rsm.transmittance.array_view,
            gbuffer_position: &self.gbuffer.position_view,
            gbuffer_normal: &self.gbuffer.normal_view,
        };
        self.opaque_group = Some(self.composite.bind_group(ctx, &shade, &inputs));
        Ok(())
    }

    /// Records the G-buffer, the RSMs, the gather and its upsample and, where the frame needs
    /// them, the blocker grid (`gi.grid`), the indirect shadow (`gi.shadow`) and its upsample,
    /// and the grid heat map, for one frame of `scene` after [`Self::prepare`] (the frame
    /// uniforms in `frame_bind_group` must hold the camera).
    pub fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame_bind_group: &wgpu::BindGroup,
        timer: &PassTimer,
    ) -> Result<()> {
        self.gbuffer
            .encode(ctx, encoder, scene, frame_bind_group, timer);
        self.rsm.encode(encoder, scene, timer);
        let pyramid = self.settings.gather == GatherMode::Pyramid;
        if pyramid || self.glass_light.active() {
            let [position, normal, flux, _] = &self.rsm.array_views;
            self.vpl_map
                .encode(ctx, encoder, [position, normal, flux], pyramid, timer);
        }
        self.glass_light
            .encode(ctx, encoder, &self.vpl_map.cells, timer);
        let res = self.resources(timer);
        self.gather.encode(ctx, encoder, &res);
        let gathered = self.gather.pass.view();
        if self.indirect.windows.len() == 1 {
            self.indirect
                .encode(ctx, encoder, &res, &[gathered], self.eye);
        }
        let (Some(grid), Some(blockers)) = (&self.grid, &scene.blockers) else {
            return Ok(());
        };
        // Without blocker triangles there is nothing to bin: an empty grid over a unit box.
        let bounds = blockers.grid_bounds.unwrap_or(([0.0; 3], [1.0; 3]));
        grid.encode(ctx, encoder, blockers, bounds, timer);
        if let Some(shadow) = &self.shadow {
            shadow.encode(ctx, encoder, &res, grid)?;
            let sums = shadow.blocked_view();
            match &self.blocked {
                Some(blocked) => blocked.encode(ctx, encoder, &res, &[sums], self.eye),
                None => self
                    .indirect
                    .encode(ctx, encoder, &res, &[gathered, sums], self.eye),
            }
        }
        if let Some((heat, _)) = &self.grid_view {
            heat.encode(
                ctx,
                encoder,
                grid,
                &self.gbuffer.position_view,
                (self.eye, self.view_proj),
                timer,
            )?;
        }
        Ok(())
    }

    /// After the opaque pass: in the grid view, draws the heat map over the whole frame into
    /// `attachment` (the scene colour target, resolved under MSAA) and returns true; in every
    /// other view records nothing and returns false.
    pub fn encode_overlay(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        attachment: wgpu::RenderPassColorAttachment<'_>,
        timer: &PassTimer,
    ) -> bool {
        match &self.grid_view {
            Some((_, blit)) => {
                blit.encode(encoder, attachment, timer);
                true
            }
            None => false,
        }
    }

    /// After a frame was submitted: reads how many cell overlaps the blocker grid asked for
    /// and, when they did not fit, grows its pool for the next frame (the OIT pools' policy;
    /// that frame's grid missed the overlaps that did not fit). Returns the new capacity.
    /// Waits for the GPU.
    pub fn grow_grid(&mut self, ctx: &Context) -> Result<Option<u64>> {
        let Some(grid) = &self.grid else {
            return Ok(None);
        };
        let counter = crate::gpu::readback::copy_and_read_buffer(ctx, grid.counter_buffer())?;
        self.grow_grid_from(ctx, &counter)
    }

    /// [`Self::grow_grid`] from the bytes of the grid's counter of an earlier frame, brought
    /// back asynchronously ([`grid::BlockerGrid::counter_buffer`]); does not wait.
    pub fn grow_grid_from(&mut self, ctx: &Context, counter: &[u8]) -> Result<Option<u64>> {
        match &mut self.grid {
            Some(grid) => {
                let stats = grid.decode_stats(counter);
                grid.grow(ctx, &stats)
            }
            None => Ok(None),
        }
    }

    /// The window averages of the indirect shadow's ray sums (zero outside mode shadowed)
    /// and their divisor.
    fn blocked_windows(&self) -> (&wgpu::TextureView, u32) {
        match &self.blocked {
            Some(blocked) => (&blocked.windows[0].view, blocked.divisor()),
            None => (&self.indirect.windows[1].view, self.indirect.divisor()),
        }
    }

    /// The GI opaque pass's `@group(2)`, once [`Self::prepare`] has run.
    pub fn opaque_bind_group(&self) -> Option<&wgpu::BindGroup> {
        self.opaque_group.as_ref()
    }
}
