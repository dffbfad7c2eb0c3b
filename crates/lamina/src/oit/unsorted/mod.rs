//! The unsorted baseline: transparent meshes alpha-blended straight into the HDR target, in draw
//! order, with `C = α·c + (1 − α)·C_behind`. Cheap and wrong wherever surfaces are drawn back to
//! front out of order; the tests use it to show what exact OIT fixes.

use crate::gpu::Context;
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::pass::{PassInputs, TransparentPass};
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::shaders;
use crate::Result;

/// Unsorted alpha blending.
pub struct Unsorted {
    pipelines: MeshPipelines,
}

impl Unsorted {
    /// Builds the blending pipeline.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, _) = inputs.parts();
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
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        inputs.transparent_pass(
            ctx,
            encoder,
            TransparentPass {
                label: "oit.unsorted",
                color_attachments: &[Some(inputs.targets.scene_color_attachment())],
                groups: &[],
                pipelines: &mut self.pipelines,
                counted: true,
                scissored: false,
            },
        );
    }

    fn decode_stats(&mut self, _counters: &[u8]) -> Result<TransparencyStats> {
        Ok(TransparencyStats {
            geometry_passes: 1,
            ..TransparencyStats::default()
        })
    }
}
