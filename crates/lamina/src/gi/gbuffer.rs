//! The G-buffer pass: world position and eye-facing normal of the opaque surfaces at the full
//! frame size, single-sampled, for the gather, the indirect shadow and the bilateral
//! upsample (the deferred inputs of Yang & McKee's indirect illumination, SIGGRAPH 2010).
//!
//! # Implementation details
//!
//! The pass draws the same meshes in the same order as the frame's opaque pass (stencil
//! writers first, invisible ones into depth and stencil only), with its own depth-stencil
//! buffer, so stencil-tested opaque meshes land in the G-buffer exactly where they are drawn.
//! Transparent meshes are not in it. Formats: see [`crate::gi`].

use crate::gi::resources::{GBUFFER_NORMAL_FORMAT, GBUFFER_POSITION_FORMAT};
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::raster::formats::depth_stencil_format;
use crate::raster::scene::{GpuScene, SceneLayouts};
use crate::raster::scene_pipeline::{draw_opaque_meshes, MeshPipelines, SceneDepth, ScenePipeline};
use crate::Result;

/// The G-buffer textures of one frame size and the pipelines that fill them.
pub struct GBuffer {
    /// `gbuffer.position`.
    pub position: wgpu::Texture,
    /// View of `position`.
    pub position_view: wgpu::TextureView,
    /// `gbuffer.normal`.
    pub normal: wgpu::Texture,
    /// View of `normal`.
    pub normal_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    pipelines: MeshPipelines,
    mask_pipelines: MeshPipelines,
}

impl GBuffer {
    /// Textures of `width × height` and the pipelines (built once per device).
    pub fn new(ctx: &Context, layouts: &SceneLayouts, width: u32, height: u32) -> Result<Self> {
        let module = crate::shaders::program("gi.gbuffer", &[])?.module(ctx)?;
        let device = &ctx.device;
        let texture = |label: &str, format| {
            binding::screen_texture(
                device,
                label,
                (width, height),
                format,
                wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
            )
        };
        let (position, position_view) = texture("gi.gbuffer.position", GBUFFER_POSITION_FORMAT);
        let (normal, normal_view) = texture("gi.gbuffer.normal", GBUFFER_NORMAL_FORMAT);
        let (_, depth_view) = texture("gi.gbuffer.depth", depth_stencil_format(ctx));
        let targets = |writes: wgpu::ColorWrites| {
            [GBUFFER_POSITION_FORMAT, GBUFFER_NORMAL_FORMAT].map(|format| {
                Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: writes,
                })
            })
        };
        let pipelines = ScenePipeline {
            label: "gi.gbuffer.pipeline",
            module: &module,
            fragment_entry: "fs_gbuffer",
            extra_layouts: &[],
            targets: &targets(wgpu::ColorWrites::ALL),
            depth: Some(SceneDepth::TEST_AND_WRITE),
            samples: 1,
        }
        .variants(ctx, layouts);
        let mask_pipelines = ScenePipeline {
            label: "gi.gbuffer.stencil_mask.pipeline",
            module: &module,
            fragment_entry: "fs_gbuffer",
            extra_layouts: &[],
            targets: &targets(wgpu::ColorWrites::empty()),
            depth: Some(SceneDepth::TEST),
            samples: 1,
        }
        .lazy_variants(layouts);
        Ok(Self {
            position,
            position_view,
            normal,
            normal_view,
            depth_view,
            pipelines,
            mask_pipelines,
        })
    }

    /// Records the pass (timestamp scope `gi.gbuffer`): clears to background (w = 0), then
    /// draws the opaque meshes in the opaque pass's order.
    pub fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame_bind_group: &wgpu::BindGroup,
        timer: &PassTimer,
    ) {
        let clear = |view| {
            Some(binding::color_attachment(
                view,
                wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            ))
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gi.gbuffer"),
            timestamp_writes: timer.render_pass("gi.gbuffer"),
            color_attachments: &[clear(&self.position_view), clear(&self.normal_view)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Discard,
                }),
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, frame_bind_group, &[]);
        draw_opaque_meshes(
            ctx,
            &mut pass,
            scene,
            &mut self.pipelines,
            &mut self.mask_pipelines,
        );
    }
}
