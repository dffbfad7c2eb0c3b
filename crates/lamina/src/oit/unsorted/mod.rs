//! The unsorted baseline: transparent meshes alpha-blended straight into the HDR target, in draw
//! order, with `C = α·c + (1 − α)·C_behind`. Cheap and wrong wherever surfaces are drawn back to
//! front out of order; the tests use it to show what exact OIT fixes.

use crate::gpu::Context;
use crate::oit::technique::{TechniqueKind, Transparency, TransparencyStats};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::pass::PassInputs;
use crate::raster::scene::SceneLayouts;
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::raster::targets::Targets;
use crate::shaders;
use crate::Result;

/// Unsorted alpha blending.
pub struct Unsorted {
    pipelines: MeshPipelines,
}

impl Unsorted {
    /// Builds the blending pipeline.
    pub fn new(ctx: &Context, layouts: &SceneLayouts, targets: &Targets) -> Result<Self> {
        let module = shaders::program("oit.unsorted", &[])?.module(ctx)?;
        ctx.scoped("creating unsorted blending", || {
            let target = wgpu::ColorTargetState {
                format: HDR_FORMAT,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::COLOR,
            };
            let pipelines = ScenePipeline {
                label: "oit.unsorted.pipeline",
                module: &module,
                fragment_entry: "fs_blend",
                extra_layouts: &[],
                targets: &[Some(target)],
                depth: Some(SceneDepth::TEST),
                samples: targets.samples,
            }
            .variants(ctx, layouts);
            Self { pipelines }
        })
    }
}

impl Transparency for Unsorted {
    fn kind(&self) -> TechniqueKind {
        TechniqueKind::Unsorted
    }

    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.unsorted"),
            timestamp_writes: inputs.timer.render_pass("oit.unsorted"),
            color_attachments: &[Some(inputs.targets.scene_color_attachment())],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &inputs.targets.depth_view,
                depth_ops: None,
                stencil_ops: None,
            }),
            occlusion_query_set: Some(inputs.occlusion),
            ..Default::default()
        });
        pass.set_bind_group(0, inputs.frame_bind_group, &[]);
        pass.begin_occlusion_query(0);
        self.pipelines
            .draw(ctx, &mut pass, inputs.scene.transparent());
        pass.end_occlusion_query();
    }

    fn decode_stats(&mut self, _counters: &[u8]) -> Result<TransparencyStats> {
        Ok(TransparencyStats {
            geometry_passes: 1,
            ..TransparencyStats::default()
        })
    }
}
