//! Dual depth peeling (Bavoil & Myers, "Order Independent Transparency with Dual Depth Peeling",
//! NVIDIA whitepaper, 2008): exact transparency without per-pixel storage, peeling the nearest
//! *and* the farthest remaining layer in every geometry pass, so `n` layers take `⌈n/2⌉ + 1`
//! geometry passes instead of classic depth peeling's `n`.
//!
//! Why it is here: it is the classic exact peer of the per-pixel linked list. It needs no storage
//! writes and a fixed amount of memory, but pays for that with many geometry passes and a CPU
//! round trip per pass to learn when to stop.
//!
//! 1. **Init**: the transparent meshes are drawn once into an `RG32Float` target with `MAX`
//!    blending, each fragment writing `(−z, z)`: the pixel's nearest and farthest depth.
//! 2. **Peel** (pass `k`): every fragment compares its depth with the range of pass `k − 1`.
//!    Outside it, the fragment was peeled before and is discarded; at the nearest depth it is
//!    blended "under" the front accumulator (front to back); at the farthest depth it is blended
//!    "under" the pass's back layer; strictly inside, it writes `(−z, z)` into the other depth
//!    target (ping-pong), forming the next range. A full-screen pass then puts the back layer
//!    over the back accumulator (back to front), as the paper's back-blending pass does.
//! 3. **Stop test**: a full-screen pass over the new range, inside occlusion queries, counts the
//!    pixels with layers left; the frame so far is submitted and the count read back. Peeling
//!    stops when no pixel has a layer left, or after [`Settings::max_layers`](crate::Settings::max_layers) layers.
//! 4. **Combine**: a full-screen pass puts `front + T_front · back` over the opaque image with the
//!    blend `dst = src.rgb + src.a · dst`, exactly as the linked-list resolve does.
//!
//! Fragments behind opaque geometry never count: the passes have no depth attachment (the colour
//! targets do the min/max), so every fragment loads the opaque depth and discards itself when
//! hidden.
//!
//! # Implementation details
//! - Targets: two `RG32Float` depth ranges (ping-pong) with `MAX` blend, and two `Rgba32Float`
//!   accumulators (premultiplied colour, transmittance). Float32 targets keep the image within
//!   rounding of the linked list's `f32` composite; their blending needs
//!   `wgpu::Features::FLOAT32_BLENDABLE`, and the three targets of a peel pass blend differently,
//!   which needs the `INDEPENDENT_BLEND` downlevel flag.
//! - Fixed-function blending instead of the paper's `MAX`-blended temporaries: only fragments at
//!   exactly the pass's nearest (farthest) depth reach the front target (back layer), so the
//!   blend only ever mixes fragments of one depth. Fragments at equal depth are all kept, and
//!   both ends composite them "under" in rasterization order, the first drawn in front, as
//!   [depth peeling](crate::oit::depth_peeling) orders them (the linked list orders such ties by
//!   their node contents instead). Blending the back end straight into its accumulator "over"
//!   would save the back-blending pass but put the *last* drawn of a tie in front.
//! - Memory: `2·8·W·H + 3·16·W·H = 64·W·H` bytes, plus 48 bytes of queries and staging.
//! - Passes per frame for `n` depth layers: a clear of the accumulators, 1 init +
//!   `P = min(⌈n/2⌉, ⌈max_layers/2⌉)` peel geometry passes, a full-screen back blend after
//!   each two-ended one, `P + 1` full-screen
//!   stop tests (`P` when an odd `max_layers` ends the peeling), 1 combine. Each stop test
//!   ends a submission that the CPU waits for and reads back (the round trip the original pays
//!   for its occlusion query too).
//! - Limits: layers beyond `max_layers` are dropped (the middle of the depth range is lost first,
//!   since layers are peeled from both ends); the pixels that lost layers are reported in
//!   `pixels_over_limit`. With an odd `max_layers` the last pass peels the front layer only.
//!   `max_layers` counts distinct depths: fragments at one depth are all composited, and
//!   count as one layer of the budget.
//! - Stats: `max_list_length` is the number of layers peeled in the deepest pixel;
//!   `fragments_*` are 0, since nothing is stored per fragment.

use crate::gpu::requirements::{self, Requirement};
use crate::gpu::{binding, readback, Context};
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::raster::blend;
use crate::raster::formats::HDR_FORMAT;
use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pass_into, fullscreen_pipeline};
use crate::raster::pass::PassInputs;
use crate::raster::scene_pipeline::{MeshPipelines, ScenePipeline};
use crate::raster::targets::ScreenTarget;
use crate::shaders;
use crate::{Error, Result};

/// Format of the depth-range targets: (−nearest, farthest).
pub const DEPTH_RANGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
/// Format of the front and back accumulators: (premultiplied colour, transmittance).
pub const ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// What an adapter needs for dual depth peeling.
pub const REQUIREMENTS: &[Requirement] = &[
    requirements::FLOAT32_BLENDING,
    requirements::INDEPENDENT_BLENDING,
    Requirement::limit(
        "max_color_attachments",
        |l| l.max_color_attachments.into(),
        3,
        "a peel pass draws into 3 colour targets",
    ),
    Requirement::limit(
        "max_color_attachment_bytes_per_sample",
        |l| l.max_color_attachment_bytes_per_sample.into(),
        8 + 2 * 16,
        "a peel pass writes 8 + 2 × 16 bytes per sample",
    ),
];

/// What one stop test found: pixels with at least one, and with at least two distinct, layers left.
#[derive(Clone, Copy, Debug, Default)]
struct LayersLeft {
    pixels: u64,
    pixels_with_two: u64,
}

/// Dual depth peeling: see the module documentation.
pub struct DualDepthPeeling {
    max_layers: u32,
    depth: [ScreenTarget; 2],
    front: ScreenTarget,
    back: ScreenTarget,
    /// One peel pass's back layer, before [`Self::back_pipeline`] puts it over `back`.
    back_layer: ScreenTarget,
    back_pipeline: wgpu::RenderPipeline,
    back_bind_group: wgpu::BindGroup,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    init_pipeline: MeshPipelines,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    peel_pipeline: MeshPipelines,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    peel_front_only_pipeline: MeshPipelines,
    /// `peel_bind_groups[i]` reads depth range `i` (and the opaque depth).
    peel_bind_groups: [wgpu::BindGroup; 2],
    check_pipeline: wgpu::RenderPipeline,
    /// `check_bind_groups[i]` reads depth range `i`.
    check_bind_groups: [wgpu::BindGroup; 2],
    combine_pipeline: wgpu::RenderPipeline,
    combine_bind_group: wgpu::BindGroup,
    queries: wgpu::QuerySet,
    query_resolve: wgpu::Buffer,
    query_readback: wgpu::Buffer,
    stats: TransparencyStats,
    error: Option<Error>,
}

impl DualDepthPeeling {
    /// Allocates the targets for `targets`' size and builds the pipelines.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, settings) = inputs.parts();
        let size = targets.size();
        let peel_module = shaders::program("oit.dual_depth_peeling.peel", &[])?.module(ctx)?;
        let check_module = shaders::program("oit.dual_depth_peeling.check", &[])?.module(ctx)?;
        let combine_module =
            shaders::program("oit.dual_depth_peeling.combine", &[])?.module(ctx)?;
        let back_module = shaders::program("oit.dual_depth_peeling.back", &[])?.module(ctx)?;
        ctx.scoped("creating dual depth peeling", || {
            let device = &ctx.device;
            let depth = [
                ScreenTarget::new(
                    device,
                    "oit.dual_depth_peeling.depth0",
                    size,
                    DEPTH_RANGE_FORMAT,
                ),
                ScreenTarget::new(
                    device,
                    "oit.dual_depth_peeling.depth1",
                    size,
                    DEPTH_RANGE_FORMAT,
                ),
            ];
            let front =
                ScreenTarget::new(device, "oit.dual_depth_peeling.front", size, ACCUM_FORMAT);
            let back = ScreenTarget::new(device, "oit.dual_depth_peeling.back", size, ACCUM_FORMAT);
            let back_layer = ScreenTarget::new(
                device,
                "oit.dual_depth_peeling.back_layer",
                size,
                ACCUM_FORMAT,
            );

            let peel_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.dual_depth_peeling.peel.layout"),
                entries: &[binding::color_texture(0), binding::depth_texture(1)],
            });
            let peel_bind_groups = [0, 1].map(|i| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("oit.dual_depth_peeling.peel.bind_group"),
                    layout: &peel_layout,
                    entries: &[
                        binding::view(0, &depth[i].view),
                        binding::view(1, &targets.depth_sample_view),
                    ],
                })
            });
            let depth_target = wgpu::ColorTargetState {
                format: DEPTH_RANGE_FORMAT,
                blend: Some(wgpu::BlendState {
                    color: blend::MAX,
                    alpha: blend::MAX,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            };
            let init_pipeline = ScenePipeline {
                label: "oit.dual_depth_peeling.init.pipeline",
                module: &peel_module,
                fragment_entry: "fs_init",
                extra_layouts: &[&peel_layout],
                targets: &[Some(depth_target.clone())],
                depth: None,
                samples: 1,
            }
            .variants(ctx, layouts);
            let peel_targets = |back_writes| {
                [
                    Some(depth_target.clone()),
                    Some(wgpu::ColorTargetState {
                        format: ACCUM_FORMAT,
                        blend: Some(blend::UNDER),
                        write_mask: wgpu::ColorWrites::ALL,
                    }),
                    Some(wgpu::ColorTargetState {
                        format: ACCUM_FORMAT,
                        blend: Some(blend::UNDER),
                        write_mask: back_writes,
                    }),
                ]
            };
            let peel_pipeline = ScenePipeline {
                label: "oit.dual_depth_peeling.peel.pipeline",
                module: &peel_module,
                fragment_entry: "fs_peel",
                extra_layouts: &[&peel_layout],
                targets: &peel_targets(wgpu::ColorWrites::ALL),
                depth: None,
                samples: 1,
            }
            .variants(ctx, layouts);
            // The last pass of an odd `max_layers` peels the front layer only.
            let peel_front_only_pipeline = ScenePipeline {
                label: "oit.dual_depth_peeling.peel_front.pipeline",
                module: &peel_module,
                fragment_entry: "fs_peel",
                extra_layouts: &[&peel_layout],
                targets: &peel_targets(wgpu::ColorWrites::empty()),
                depth: None,
                samples: 1,
            }
            .variants(ctx, layouts);

            let check_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.dual_depth_peeling.check.layout"),
                entries: &[binding::color_texture(0)],
            });
            let check_bind_groups = [0, 1].map(|i| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("oit.dual_depth_peeling.check.bind_group"),
                    layout: &check_layout,
                    entries: &[binding::view(0, &depth[i].view)],
                })
            });
            let check_pipeline = ctx.render_pipeline("oit.dual_depth_peeling.check".into(), || {
                check_pipeline(device, &check_module, &check_layout)
            });

            let combine_layout =
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("oit.dual_depth_peeling.combine.layout"),
                    entries: &[binding::color_texture(0), binding::color_texture(1)],
                });
            let combine_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.dual_depth_peeling.combine.bind_group"),
                layout: &combine_layout,
                entries: &[binding::view(0, &front.view), binding::view(1, &back.view)],
            });
            let combine_pipeline = fullscreen_pipeline(
                ctx,
                &combine_module,
                "fs_combine",
                &[Some(&combine_layout)],
                wgpu::ColorTargetState {
                    format: HDR_FORMAT,
                    blend: Some(blend::OVER_OPAQUE),
                    write_mask: wgpu::ColorWrites::ALL,
                },
                "oit.dual_depth_peeling.combine.pipeline",
                1,
            );

            let back_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.dual_depth_peeling.back.layout"),
                entries: &[binding::color_texture(0)],
            });
            let back_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.dual_depth_peeling.back.bind_group"),
                layout: &back_layout,
                entries: &[binding::view(0, &back_layer.view)],
            });
            let back_pipeline = fullscreen_pipeline(
                ctx,
                &back_module,
                "fs_back",
                &[Some(&back_layout)],
                wgpu::ColorTargetState {
                    format: ACCUM_FORMAT,
                    blend: Some(blend::OVER_ACCUMULATION),
                    write_mask: wgpu::ColorWrites::ALL,
                },
                "oit.dual_depth_peeling.back.pipeline",
                1,
            );

            let queries = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("oit.dual_depth_peeling.layers_left"),
                ty: wgpu::QueryType::Occlusion,
                count: 2,
            });
            let query_resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("oit.dual_depth_peeling.layers_left.resolve"),
                size: 16,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let query_readback =
                readback::staging_buffer(device, "oit.dual_depth_peeling.layers_left.readback", 16);
            let pixels = u64::from(size.0) * u64::from(size.1);
            let stats = TransparencyStats {
                memory_bytes: pixels * (2 * 8 + 3 * 16) + 16 + 16 + 16,
                ..Default::default()
            };
            Self {
                max_layers: settings.max_layers,
                depth,
                front,
                back,
                back_layer,
                back_pipeline,
                back_bind_group,
                init_pipeline,
                peel_pipeline,
                peel_front_only_pipeline,
                peel_bind_groups,
                check_pipeline,
                check_bind_groups,
                combine_pipeline,
                combine_bind_group,
                queries,
                query_resolve,
                query_readback,
                stats,
                error: None,
            }
        })
    }

    /// Records the stop test over depth range `index`, submits everything recorded so far and
    /// reads the counts back.
    fn layers_left(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        index: usize,
    ) -> Result<LayersLeft> {
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("oit.dual_depth_peeling.check"),
                timestamp_writes: inputs.timer.render_pass("oit.dual_depth_peeling.check"),
                color_attachments: &[Some(binding::color_attachment(
                    &inputs.targets.hdr_view,
                    wgpu::LoadOp::Load,
                ))],
                occlusion_query_set: Some(&self.queries),
                ..Default::default()
            });
            pass.set_pipeline(&self.check_pipeline);
            pass.set_bind_group(0, &self.check_bind_groups[index], &[]);
            for which in 0..2 {
                pass.begin_occlusion_query(which);
                pass.draw(0..3, which..which + 1);
                pass.end_occlusion_query();
            }
        }
        encoder.resolve_query_set(&self.queries, 0..2, &self.query_resolve, 0);
        encoder.copy_buffer_to_buffer(&self.query_resolve, 0, &self.query_readback, 0, 16);
        let bytes = readback::submit_so_far_and_read(
            ctx,
            encoder,
            "frame (after a dual depth peeling pass)",
            &self.query_readback,
        )?;
        let count =
            |i: usize| u64::from_le_bytes(bytes[8 * i..8 * i + 8].try_into().unwrap_or([0; 8]));
        Ok(LayersLeft {
            pixels: count(0),
            pixels_with_two: count(1),
        })
    }

    /// Records the init pass, then peels until nothing is left or the layer budget is spent.
    /// Returns (layers peeled in the deepest pixel, pixels that kept unpeeled layers).
    fn peel(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) -> Result<(u32, u64, u32)> {
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("oit.dual_depth_peeling.init"),
                timestamp_writes: inputs.timer.render_pass("oit.dual_depth_peeling.init"),
                color_attachments: &[Some(binding::color_attachment(
                    &self.depth[0].view,
                    clear_depth(),
                ))],
                occlusion_query_set: Some(inputs.occlusion),
                ..Default::default()
            });
            pass.set_bind_group(0, inputs.frame_bind_group, &[]);
            // Bind group 1 reads range 1, which this pass does not write.
            pass.set_bind_group(2, &self.peel_bind_groups[1], &[]);
            pass.begin_occlusion_query(0);
            self.init_pipeline
                .draw(ctx, &mut pass, inputs.scene.transparent());
            pass.end_occlusion_query();
        }
        // The accumulators start empty: the peel passes blend the front layers into one, the
        // back-blending passes the back layers into the other.
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.dual_depth_peeling.clear"),
            color_attachments: &[
                Some(binding::color_attachment(
                    &self.front.view,
                    clear_accumulator(),
                )),
                Some(binding::color_attachment(
                    &self.back.view,
                    clear_accumulator(),
                )),
            ],
            ..Default::default()
        });
        let mut left = self.layers_left(ctx, encoder, inputs, 0)?;
        let mut peeled = 0u32;
        let mut deepest = 0u32;
        let mut read = 0usize;
        let mut peel_passes = 0u32;
        let over_limit = loop {
            let budget = self.max_layers - peeled;
            if left.pixels == 0 || budget == 0 {
                break left.pixels;
            }
            let both_ends = budget >= 2;
            let write = 1 - read;
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("oit.dual_depth_peeling.peel"),
                    timestamp_writes: inputs.timer.render_pass("oit.dual_depth_peeling.peel"),
                    color_attachments: &[
                        Some(binding::color_attachment(
                            &self.depth[write].view,
                            clear_depth(),
                        )),
                        Some(binding::color_attachment(
                            &self.front.view,
                            wgpu::LoadOp::Load,
                        )),
                        Some(binding::color_attachment(
                            &self.back_layer.view,
                            clear_accumulator(),
                        )),
                    ],
                    ..Default::default()
                });
                let pipelines = if both_ends {
                    &mut self.peel_pipeline
                } else {
                    &mut self.peel_front_only_pipeline
                };
                pass.set_bind_group(0, inputs.frame_bind_group, &[]);
                pass.set_bind_group(2, &self.peel_bind_groups[read], &[]);
                pipelines.draw(ctx, &mut pass, inputs.scene.transparent());
            }
            if both_ends {
                fullscreen_pass_into(
                    encoder,
                    "oit.dual_depth_peeling.back",
                    inputs,
                    binding::color_attachment(&self.back.view, wgpu::LoadOp::Load),
                    &self.back_pipeline,
                    &self.back_bind_group,
                );
            }
            peel_passes += 1;
            deepest += if left.pixels_with_two > 0 && both_ends {
                2
            } else {
                1
            };
            if !both_ends {
                // The front was the last layer allowed: every pixel with a distinct back layer
                // (and so any layer in between) kept it unpeeled.
                break left.pixels_with_two;
            }
            peeled += 2;
            read = write;
            left = self.layers_left(ctx, encoder, inputs, read)?;
        };
        Ok((deepest, over_limit, peel_passes))
    }
}

/// No layers yet: no colour, transmittance 1.
fn clear_accumulator() -> wgpu::LoadOp<wgpu::Color> {
    wgpu::LoadOp::Clear(wgpu::Color {
        r: 0.0,
        g: 0.0,
        b: 0.0,
        a: 1.0,
    })
}

/// An empty depth range: nearest 1 > farthest −1.
fn clear_depth() -> wgpu::LoadOp<wgpu::Color> {
    wgpu::LoadOp::Clear(wgpu::Color {
        r: -1.0,
        g: -1.0,
        b: -1.0,
        a: -1.0,
    })
}

fn check_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::RenderPipeline {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("oit.dual_depth_peeling.check.pipeline"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("oit.dual_depth_peeling.check.pipeline"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_check"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_check"),
            compilation_options: Default::default(),
            // The HDR target is attached only because a pass needs one; nothing is written.
            targets: &[Some(wgpu::ColorTargetState {
                format: HDR_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::empty(),
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Transparency for DualDepthPeeling {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        match self.peel(ctx, encoder, inputs) {
            Ok((deepest, over_limit, peel_passes)) => {
                self.stats.max_list_length = deepest;
                // The min/max initialisation pass plus one pass per pair of layers.
                self.stats.geometry_passes = 1 + peel_passes;
                self.stats.pixels_over_limit = u32::try_from(over_limit).unwrap_or(u32::MAX);
            }
            Err(e) => {
                self.error = Some(e);
                return;
            }
        }
        fullscreen_pass(
            encoder,
            "oit.dual_depth_peeling.combine",
            inputs,
            &self.combine_pipeline,
            &self.combine_bind_group,
        );
    }

    fn decode_stats(&mut self, _counters: &[u8]) -> Result<TransparencyStats> {
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(self.stats),
        }
    }
}
