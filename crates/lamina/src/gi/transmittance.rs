//! Light through transparent surfaces: per RSM view, a transmittance map, and the view's flux
//! filtered by it.
//!
//! A transparent layer passes, per channel, the fraction of the light behind it that the
//! camera sees through it — the slope of its blend mode
//! ([`lamina_core::scene::BlendMode::transmittance`]: over `1 − α`, multiply `1 − α + α·c`,
//! additive 1; `docs/linked-list-oit.md`). Light from a light to the first opaque surface it
//! meets keeps the product over every transparent layer in front of that surface. A product
//! commutes, so a multiplicative blend is exact in any draw order: after each view's RSM pass
//! ([`super::rsm`]), this pass draws the scene's filtering meshes from the same view,
//! depth-tested (`Less`) against the RSM depth without writing it, into
//!
//! - `gi.rsm.transmittance` (`Rgba16Float`, one layer per view, cleared to 1), which the
//!   composite multiplies into each light's direct light at the receiver's shadow-map texel
//!   ([`super::composite`]), and
//! - the view's `rsm.flux`, so that light through red glass bounces red for every pass that
//!   reads the flux (the reduced VPL map, both gathers, the indirect shadow),
//!
//! both with the blend `dst · src` and the fragment's transmittance as `src`. Nothing else in
//! the frame changes: a scene without filtering meshes draws nothing here, its flux is loaded
//! and stored untouched and its transmittance is exactly 1.
//!
//! # Implementation details
//!
//! - Filtering meshes: the transparent meshes, less the additive ones (they pass all the
//!   light). Both faces are drawn, as the RSM draws opaque meshes: a closed transparent mesh
//!   filters twice, as the camera sees it twice.
//! - A filtering mesh over its share of the blocker budget is drawn as its blocker proxy
//!   ([`crate::raster::scene::GpuMesh::light_proxy`]: the same vertices, the simplified index
//!   list the indirect shadow's rays test), so the light's first leg through it sees the
//!   shape its second leg does. On `mecha` (322K transparent triangles into seven RSM layers)
//!   this pass went from 332 to 61 ms at the same RMSE against R2
//!   (`docs/indirect-illumination.md`).
//! - A layer coplanar with the opaque surface behind it fails the `Less` test (it is not in
//!   front of it).
//! - The fragment shader selects rather than branches on the draw's blend mode (lavapipe's
//!   per-draw recompiles, see [`super::rsm`]).

use crate::gi::resources::{RSM_DEPTH_FORMAT, RSM_FLUX_FORMAT, RSM_TRANSMITTANCE_FORMAT};
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::raster::blend::MULTIPLY;
use crate::raster::scene::{outside_view_sides, GpuScene, SceneLayouts};
use crate::raster::scene_pipeline::{SceneDepth, ScenePipeline};
use crate::Result;

/// The transmittance maps (`layers` layers of `size²`) and the pipeline that fills them.
pub struct TransmittanceMap {
    /// `gi.rsm.transmittance`.
    pub texture: wgpu::Texture,
    /// Its `D2Array` view.
    pub array_view: wgpu::TextureView,
    /// Per layer, its `D2` attachment view.
    layer_views: Vec<wgpu::TextureView>,
    pipeline: wgpu::RenderPipeline,
}

/// What one view's filter pass draws into and with: the RSM layer's flux and depth attachment
/// views and its frame uniforms (the view's `view_proj`).
pub struct FilterLayer<'a> {
    /// The layer: the transmittance map's layer of the same index.
    pub layer: usize,
    /// `rsm.flux` of the layer (`D2`).
    pub flux: &'a wgpu::TextureView,
    /// `rsm.depth` of the layer (`D2`).
    pub depth: &'a wgpu::TextureView,
    /// `@group(0)` with the view's frame uniforms.
    pub frame_group: &'a wgpu::BindGroup,
}

impl TransmittanceMap {
    /// Maps of `size²` with `layers` layers (the RSM's, whose limits it has checked).
    pub fn new(ctx: &Context, layouts: &SceneLayouts, size: u32, layers: u32) -> Result<Self> {
        let module = crate::shaders::program("gi.rsm.filter", &[])?.module(ctx)?;
        let target = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState {
                    color: MULTIPLY,
                    alpha: MULTIPLY,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let pipeline = ScenePipeline {
            label: "gi.rsm.filter.pipeline",
            module: &module,
            fragment_entry: "fs_rsm_filter",
            extra_layouts: &[],
            targets: &[target(RSM_TRANSMITTANCE_FORMAT), target(RSM_FLUX_FORMAT)],
            depth: Some(SceneDepth {
                format: Some(RSM_DEPTH_FORMAT),
                ..SceneDepth::TEST
            }),
            samples: 1,
        }
        .build(ctx, layouts);
        let texture = crate::gi::resources::layered_target(
            &ctx.device,
            "gi.rsm.transmittance",
            size,
            layers,
            RSM_TRANSMITTANCE_FORMAT,
        );
        let array_view = crate::gi::resources::array_view(&texture);
        let layer_views = (0..layers)
            .map(|layer| {
                crate::gi::resources::layer_view(&texture, "gi.rsm.transmittance.layer", layer)
            })
            .collect();
        Ok(Self {
            texture,
            array_view,
            layer_views,
            pipeline,
        })
    }

    /// Records one view's pass (timestamp scope `gi.rsm.filter`): clears its transmittance
    /// layer to 1 and, when the view has a projection (`view_proj`), multiplies the
    /// transmittances of the filtering meshes it can see ([`outside_view_sides`]) into it and
    /// into the layer's flux.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        target: FilterLayer<'_>,
        view_proj: Option<&glam::Mat4>,
        timer: &PassTimer,
    ) {
        let Some(view) = self.layer_views.get(target.layer) else {
            return;
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gi.rsm.filter"),
            timestamp_writes: timer.render_pass("gi.rsm.filter"),
            color_attachments: &[
                Some(binding::color_attachment(
                    view,
                    wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                )),
                Some(binding::color_attachment(target.flux, wgpu::LoadOp::Load)),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        let Some(view_proj) = view_proj else {
            return;
        };
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, target.frame_group, &[]);
        for mesh in scene
            .light_filters()
            .filter(|m| !outside_view_sides(m.bounds, view_proj))
        {
            mesh.draw_light_proxy(&mut pass);
        }
    }
}
