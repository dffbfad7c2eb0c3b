//! Front-to-back depth peeling (Everitt, "Interactive Order-Independent Transparency", NVIDIA
//! 2001; after Mammen 1989), the classic multi-pass peer of the linked list.
//!
//! Each layer costs one geometry pass: the transparent meshes are drawn with a depth test on a
//! fresh depth buffer, and a fragment survives only if it lies behind the previous layer's depth
//! and in front of the opaque depth; the nearest survivor is that pixel's next layer. A
//! full-screen pass blends the layer *under* the accumulated ones. Peeling stops when an
//! occlusion query finds no fragment left, or after `max_layers` layers.
//!
//! # Implementation details
//! - Every layer waits for its occlusion query on the CPU before the next is recorded, as the
//!   original does; that round trip is part of the technique's cost.
//! - Exact for pixels with at most `max_layers` layers, fragments at *exactly* the same depth
//!   included: each fragment also carries a rank that grows with draw order (the mesh's first
//!   transparent triangle plus `@builtin(primitive_index)`), and layers peel in (depth, rank)
//!   order, so coincident faces (a leaf's two sides, a decal on glass) peel one at a time, the
//!   first drawn in front. A second, `R32Uint` target holds the layer's rank next to its depth.
//!   Adapters without `wgpu::Features::PRIMITIVE_INDEX` rank every fragment 0: there, fragments
//!   at equal depth collapse into one layer ([`DepthPeeling::peels_ties_apart`] says which).
//! - Memory: two `Depth32Float` peel buffers, two `R32Uint` rank targets, a layer and an
//!   accumulation target in `Rgba16Float`: `32·W·H` bytes.

use crate::gpu::requirements::Requirement;
use crate::gpu::{binding, readback, Context};
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::raster::blend;
use crate::raster::formats::{DEPTH_FORMAT, HDR_FORMAT};
use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pass_into, fullscreen_pipeline};
use crate::raster::pass::PassInputs;
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::shaders;
use crate::Result;

const LAYER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The peeled fragment's rank (see the module documentation).
const RANK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// What an adapter needs for depth peeling: nothing beyond the baseline.
pub const REQUIREMENTS: &[Requirement] = &[];

/// Depth peeling: see the module documentation.
pub struct DepthPeeling {
    max_layers: u32,
    peel_depth_views: [wgpu::TextureView; 2],
    /// `peel_rank_views[i]`: the rank of the fragment in `peel_depth_views[i]`.
    peel_rank_views: [wgpu::TextureView; 2],
    /// Whether fragments at equal depth peel one at a time (the device ranks them).
    peels_ties_apart: bool,
    layer_view: wgpu::TextureView,
    accumulation_view: wgpu::TextureView,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    peel_pipeline: MeshPipelines,
    /// `peel_bind_groups[i]` reads `peel_depth_views[1 - i]` as the previous layer.
    peel_bind_groups: [wgpu::BindGroup; 2],
    under_pipeline: wgpu::RenderPipeline,
    under_bind_group: wgpu::BindGroup,
    composite_pipeline: wgpu::RenderPipeline,
    composite_bind_group: wgpu::BindGroup,
    layer_queries: wgpu::QuerySet,
    query_resolve: wgpu::Buffer,
    layers_peeled: u32,
    /// A readback failure during the last frame, reported by `read_stats`.
    fault: Option<crate::Error>,
    memory_bytes: u64,
}

impl DepthPeeling {
    /// Creates the peel buffers, targets and pipelines.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, settings) = inputs.parts();
        if settings.max_layers == 0 {
            return Err(crate::Error::invalid(
                crate::error::Setting::MaxLayers,
                "depth peeling needs max_layers ≥ 1",
            ));
        }
        let peels_ties_apart = ctx
            .device
            .features()
            .contains(wgpu::Features::PRIMITIVE_INDEX);
        let ties = if peels_ties_apart {
            "primitive"
        } else {
            "depth"
        };
        let peel_module =
            shaders::program("oit.depth_peeling.peel", &[("TIES", ties)])?.module(ctx)?;
        let under_module = shaders::program("oit.depth_peeling.under", &[])?.module(ctx)?;
        let composite_module = shaders::program("oit.depth_peeling.composite", &[])?.module(ctx)?;
        ctx.scoped("creating depth peeling", || {
            let device = &ctx.device;
            let size = targets.size();
            use wgpu::TextureUsages as U;
            let depth = |label| {
                binding::screen_texture(
                    device,
                    label,
                    size,
                    DEPTH_FORMAT,
                    U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                )
                .1
            };
            let peel_depth_views = [
                depth("oit.depth_peeling.depth.0"),
                depth("oit.depth_peeling.depth.1"),
            ];
            let color = |label, format| {
                binding::screen_texture(
                    device,
                    label,
                    size,
                    format,
                    U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
                )
                .1
            };
            let peel_rank_views = [
                color("oit.depth_peeling.rank.0", RANK_FORMAT),
                color("oit.depth_peeling.rank.1", RANK_FORMAT),
            ];
            let layer_view = color("oit.depth_peeling.layer", LAYER_FORMAT);
            let accumulation_view = color("oit.depth_peeling.accumulation", LAYER_FORMAT);

            let peel_layout = binding::layout(
                device,
                "oit.depth_peeling.peel.layout",
                &[
                    binding::depth_texture(0),
                    binding::depth_texture(1),
                    binding::texture(2, wgpu::TextureSampleType::Uint),
                ],
            );
            let peel_bind_groups = [1, 0].map(|previous| {
                binding::group(
                    device,
                    "oit.depth_peeling.peel.bind_group",
                    &peel_layout,
                    &[
                        (
                            0,
                            wgpu::BindingResource::TextureView(&targets.depth_sample_view),
                        ),
                        (
                            1,
                            wgpu::BindingResource::TextureView(&peel_depth_views[previous]),
                        ),
                        (
                            2,
                            wgpu::BindingResource::TextureView(&peel_rank_views[previous]),
                        ),
                    ],
                )
            });
            let peel_pipeline = ScenePipeline {
                label: "oit.depth_peeling.peel.pipeline",
                module: &peel_module,
                fragment_entry: "fs_peel",
                extra_layouts: &[&peel_layout],
                targets: &[Some(LAYER_FORMAT.into()), Some(RANK_FORMAT.into())],
                // The peel buffers, not the frame's depth-stencil buffer.
                depth: Some(SceneDepth {
                    format: Some(DEPTH_FORMAT),
                    ..SceneDepth::TEST_AND_WRITE
                }),
                samples: 1,
            }
            .variants(ctx, layouts);

            let texture_layout = binding::layout(
                device,
                "oit.depth_peeling.texture.layout",
                &[binding::color_texture(0)],
            );
            let texture_group = |label, view| {
                binding::group(
                    device,
                    label,
                    &texture_layout,
                    &[(0, wgpu::BindingResource::TextureView(view))],
                )
            };
            let under_bind_group = texture_group("oit.depth_peeling.under.bind_group", &layer_view);
            let composite_bind_group =
                texture_group("oit.depth_peeling.composite.bind_group", &accumulation_view);
            let target = |format, blend| wgpu::ColorTargetState {
                format,
                blend: Some(blend),
                write_mask: wgpu::ColorWrites::ALL,
            };
            let under_pipeline = fullscreen_pipeline(
                ctx,
                &under_module,
                "fs_under",
                &[Some(&texture_layout)],
                target(LAYER_FORMAT, blend::UNDER),
                "oit.depth_peeling.under.pipeline",
                1,
            );
            let composite_pipeline = fullscreen_pipeline(
                ctx,
                &composite_module,
                "fs_composite_accumulation",
                &[Some(&texture_layout)],
                target(HDR_FORMAT, blend::OVER_OPAQUE),
                "oit.depth_peeling.composite.pipeline",
                1,
            );
            let layer_queries = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("oit.depth_peeling.layers"),
                ty: wgpu::QueryType::Occlusion,
                count: settings.max_layers,
            });
            let query_resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("oit.depth_peeling.layers.resolve"),
                size: 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let memory_bytes = 2 * binding::texture_bytes(size, DEPTH_FORMAT)
                + 2 * binding::texture_bytes(size, RANK_FORMAT)
                + 2 * binding::texture_bytes(size, LAYER_FORMAT);
            Self {
                max_layers: settings.max_layers,
                peel_depth_views,
                peel_rank_views,
                peels_ties_apart,
                layer_view,
                accumulation_view,
                peel_pipeline,
                peel_bind_groups,
                under_pipeline,
                under_bind_group,
                composite_pipeline,
                composite_bind_group,
                layer_queries,
                query_resolve,
                layers_peeled: 0,
                fault: None,
                memory_bytes,
            }
        })
    }

    /// True when fragments at exactly equal depth peel one at a time (the device has
    /// `wgpu::Features::PRIMITIVE_INDEX`); false when they collapse into one layer.
    pub fn peels_ties_apart(&self) -> bool {
        self.peels_ties_apart
    }

    /// Layers peeled in the last frame (including the final, empty one that stopped the loop).
    pub fn layers_peeled(&self) -> u32 {
        self.layers_peeled
    }

    /// Records one peel pass into `encoder`; layer `i` writes depth buffer `i % 2`.
    fn peel(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        layer: u32,
    ) {
        let write = (layer % 2) as usize;
        let (query_set, query) = if layer == 0 {
            (inputs.occlusion, 0)
        } else {
            (&self.layer_queries, layer)
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.depth_peeling.peel"),
            timestamp_writes: inputs.timer.render_pass("oit.depth_peeling.peel"),
            color_attachments: &[
                Some(clear_attachment(&self.layer_view, wgpu::Color::TRANSPARENT)),
                Some(clear_attachment(
                    &self.peel_rank_views[write],
                    wgpu::Color::TRANSPARENT,
                )),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.peel_depth_views[write],
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            occlusion_query_set: Some(query_set),
            ..Default::default()
        });
        pass.set_bind_group(0, inputs.frame_bind_group, &[]);
        pass.set_bind_group(2, &self.peel_bind_groups[write], &[]);
        pass.begin_occlusion_query(query);
        self.peel_pipeline
            .draw(ctx, &mut pass, inputs.scene.transparent());
        pass.end_occlusion_query();
    }

    /// Submits what `encoder` holds, reads how many samples layer `layer` peeled, and leaves a
    /// fresh encoder in its place.
    fn samples_peeled(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        layer: u32,
    ) -> Result<u64> {
        let (query_set, query) = if layer == 0 {
            (inputs.occlusion, 0)
        } else {
            (&self.layer_queries, layer)
        };
        encoder.resolve_query_set(query_set, query..query + 1, &self.query_resolve, 0);
        let staging = readback::staging_buffer(&ctx.device, "oit.depth_peeling.layers.readback", 8);
        encoder.copy_buffer_to_buffer(&self.query_resolve, 0, &staging, 0, 8);
        let bytes = readback::submit_so_far_and_read(ctx, encoder, "frame", &staging)?;
        Ok(bytemuck::pod_read_unaligned::<u64>(&bytes[..8]))
    }
}

fn clear_attachment(
    view: &wgpu::TextureView,
    color: wgpu::Color,
) -> wgpu::RenderPassColorAttachment<'_> {
    binding::color_attachment(view, wgpu::LoadOp::Clear(color))
}

impl Transparency for DepthPeeling {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        // Start: nothing accumulated, and a "previous layer" at depth 0 and rank 0 so layer 0
        // keeps everything (ranks start at 1).
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.depth_peeling.clear"),
            color_attachments: &[
                Some(clear_attachment(
                    &self.accumulation_view,
                    wgpu::Color {
                        r: 0.0,
                        g: 0.0,
                        b: 0.0,
                        a: 1.0,
                    },
                )),
                Some(clear_attachment(
                    &self.peel_rank_views[1],
                    wgpu::Color::TRANSPARENT,
                )),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.peel_depth_views[1],
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        self.layers_peeled = 0;
        for layer in 0..self.max_layers {
            self.peel(ctx, encoder, inputs, layer);
            self.layers_peeled = layer + 1;
            match self.samples_peeled(ctx, encoder, inputs, layer) {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) => {
                    self.fault = Some(e);
                    break;
                }
            }
            fullscreen_pass_into(
                encoder,
                "oit.depth_peeling.under",
                inputs,
                binding::color_attachment(&self.accumulation_view, wgpu::LoadOp::Load),
                &self.under_pipeline,
                &self.under_bind_group,
            );
        }
        fullscreen_pass(
            encoder,
            "oit.depth_peeling.composite",
            inputs,
            &self.composite_pipeline,
            &self.composite_bind_group,
        );
    }

    fn decode_stats(&mut self, _counters: &[u8]) -> Result<TransparencyStats> {
        if let Some(e) = self.fault.take() {
            return Err(e);
        }
        Ok(TransparencyStats {
            max_list_length: self.layers_peeled,
            geometry_passes: self.layers_peeled,
            memory_bytes: self.memory_bytes,
            ..TransparencyStats::default()
        })
    }
}
