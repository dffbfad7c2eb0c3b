//! Weighted blended order-independent transparency (McGuire & Bavoil, "Weighted Blended
//! Order-Independent Transparency", JCGT 2(2), 2013).
//!
//! One geometry pass, no sorting, no per-pixel storage: each fragment adds its premultiplied
//! colour times a depth weight `w(z, α)` to an accumulation target, and multiplies a revealage
//! target by `1 − α`. A full-screen pass divides out the weights and composites the weighted
//! average over the opaque image with coverage `1 − Π(1 − α)`.
//!
//! # Implementation details
//! - Weight: the paper's equation (10), `α · clamp(10 / (1e-5 + (z/5)² + (z/200)⁶), 1e-2, 3e3)`,
//!   with the eye distance as `z`.
//! - Targets: accumulation `Rgba16Float` (blend One, One) and revealage `R16Float`
//!   (blend Zero, OneMinusSrc); memory `12·W·H` bytes.
//! - Exact where at most one transparent layer covers a pixel and for equal colours; elsewhere an
//!   approximation whose error the bench and the tests measure.

use crate::gpu::binding;
use crate::gpu::requirements::{self, Requirement};
use crate::gpu::Context;
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::fullscreen::fullscreen_pipeline;
use crate::raster::pass::{PassInputs, TransparentPass};
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::shaders;
use crate::Result;

const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
const REVEALAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// What an adapter needs for weighted blended OIT.
pub const REQUIREMENTS: &[Requirement] = &[requirements::INDEPENDENT_BLENDING];

/// Weighted blended OIT: see the module documentation.
pub struct WeightedBlended {
    accum_view: wgpu::TextureView,
    revealage_view: wgpu::TextureView,
    accumulate_pipelines: MeshPipelines,
    composite_pipeline: wgpu::RenderPipeline,
    composite_bind_group: wgpu::BindGroup,
    memory_bytes: u64,
}

impl WeightedBlended {
    /// Creates the two accumulation targets and the pipelines.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, _settings) = inputs.parts();
        let accumulate_module =
            shaders::program("oit.weighted_blended.accumulate", &[])?.module(ctx)?;
        let composite_module =
            shaders::program("oit.weighted_blended.composite", &[])?.module(ctx)?;
        ctx.scoped("creating weighted blended OIT", || {
            let device = &ctx.device;
            let size = targets.size();
            let usage =
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            let (_, accum_view) = binding::screen_texture(
                device,
                "oit.weighted_blended.accum",
                size,
                ACCUM_FORMAT,
                usage,
            );
            let (_, revealage_view) = binding::screen_texture(
                device,
                "oit.weighted_blended.revealage",
                size,
                REVEALAGE_FORMAT,
                usage,
            );
            let accumulate_pipelines = ScenePipeline {
                label: "oit.weighted_blended.accumulate.pipeline",
                module: &accumulate_module,
                fragment_entry: "fs_accumulate",
                extra_layouts: &[],
                targets: &crate::raster::blend::weighted_accumulation_targets(
                    ACCUM_FORMAT,
                    REVEALAGE_FORMAT,
                ),
                depth: Some(SceneDepth::TEST),
                samples: 1,
            }
            .variants(ctx, layouts);
            let composite_layout = binding::layout(
                device,
                "oit.weighted_blended.composite.layout",
                &[binding::color_texture(0), binding::color_texture(1)],
            );
            let composite_bind_group = binding::group(
                device,
                "oit.weighted_blended.composite.bind_group",
                &composite_layout,
                &[
                    (0, wgpu::BindingResource::TextureView(&accum_view)),
                    (1, wgpu::BindingResource::TextureView(&revealage_view)),
                ],
            );
            let composite_pipeline = fullscreen_pipeline(
                ctx,
                &composite_module,
                "fs_composite",
                &[Some(&composite_layout)],
                composite_target(HDR_FORMAT),
                "oit.weighted_blended.composite.pipeline",
                1,
            );
            Self {
                accum_view,
                revealage_view,
                accumulate_pipelines,
                composite_pipeline,
                composite_bind_group,
                memory_bytes: binding::texture_bytes(size, ACCUM_FORMAT)
                    + binding::texture_bytes(size, REVEALAGE_FORMAT),
            }
        })
    }
}

impl Transparency for WeightedBlended {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        {
            let clear = |view, value: f64| {
                let color = wgpu::Color {
                    r: value,
                    g: value,
                    b: value,
                    a: value,
                };
                Some(binding::color_attachment(view, wgpu::LoadOp::Clear(color)))
            };
            inputs.transparent_pass(
                ctx,
                encoder,
                TransparentPass {
                    label: "oit.weighted_blended.accumulate",
                    color_attachments: &[
                        clear(&self.accum_view, 0.0),
                        clear(&self.revealage_view, 1.0),
                    ],
                    groups: &[],
                    pipelines: &mut self.accumulate_pipelines,
                    counted: true,
                    scissored: false,
                },
            );
        }
        crate::raster::fullscreen::fullscreen_pass(
            encoder,
            "oit.weighted_blended.composite",
            inputs,
            &self.composite_pipeline,
            &self.composite_bind_group,
        );
    }

    fn decode_stats(&mut self, _counters: &[u8]) -> Result<TransparencyStats> {
        Ok(TransparencyStats {
            memory_bytes: self.memory_bytes,
            geometry_passes: 1,
            ..TransparencyStats::default()
        })
    }
}

/// The composite's target: `dst = avg · (1 − revealage) + revealage · dst` (blend SrcAlpha,
/// OneMinusSrcAlpha, the composite's alpha being `1 − revealage`), on a target of `format` (the
/// HDR target, or an app's, [`crate::oit::embed::WeightedOit`]).
pub(crate) fn composite_target(format: wgpu::TextureFormat) -> wgpu::ColorTargetState {
    wgpu::ColorTargetState {
        format,
        blend: Some(wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::SrcAlpha,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::Zero,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            },
        }),
        write_mask: wgpu::ColorWrites::ALL,
    }
}
