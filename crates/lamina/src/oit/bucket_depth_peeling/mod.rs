//! Bucket depth peeling (Liu, Huang, Liu and Wu, "Efficient Depth Peeling via Bucket Sort",
//! HPG 2009): a bucket sort done by the rasterizer in two geometry passes, with multiple render
//! targets as the buckets.
//!
//! Why it is here: it is the single-pass-ish, fixed-memory peer of the per-pixel linked list. It
//! needs no storage writes in its geometry passes and no CPU round trip, but it is approximate:
//! two fragments that fall into one bucket collide and cannot both be kept.
//!
//! 1. **Min/max**: the transparent meshes are drawn into an `RG32Float` target with `MAX`
//!    blending, each fragment writing `(−z, z)`: the pixel's nearest and farthest depth.
//! 2. **Buckets**: the meshes are drawn again into `B` (up to 8) `Rgba32Float` render targets at
//!    once. The pixel's depth range is split into `B` uniform buckets, one per target; a fragment
//!    writes itself into its bucket's target and zero into the others. The targets blend colour
//!    with `MAX` and alpha with `ADD`: a bucket keeps `(rgb, Σ (1 + α/16))`, so one fragment comes
//!    back exactly (its colour, and `α = 16·(a − 1)`), and `⌊a⌋` counts the fragments that fell in.
//! 3. **Resolve**: a full-screen pass composites the buckets front to back and blends the result
//!    over the opaque image with `dst = src.rgb + src.a · dst`, as the linked-list resolve does.
//!
//! # Implementation details
//! - Representation: one whole `Rgba32Float` target per bucket rather than the paper's packing of
//!   a depth and a colour into channel pairs. The bucket index already gives the order, so no
//!   depth is needed; the colour stays full `f32` (HDR, no 8-bit packing), and the alpha channel
//!   doubles as a per-bucket fragment count, so collisions are counted exactly by the resolve
//!   (up to 15 fragments per bucket). Blending 32-bit floats needs
//!   `wgpu::Features::FLOAT32_BLENDABLE`; integer targets cannot blend, and storage atomics would
//!   defeat the point of the technique (MRT instead of read-modify-write storage). The fragment
//!   shader writes all 8 locations, so `max_color_attachments` must be at least 8.
//! - Bucket count: `B = min(8, max_layers, max_color_attachment_bytes_per_sample / 16)`.
//! - Collisions: a bucket with `n ≥ 2` fragments keeps their channel-wise max colour and the sum
//!   of their alphas; it is composited as `n` layers of that colour with their mean alpha (right
//!   coverage, wrong colour mix). `fragments_dropped` counts the lost fragments (`n − 1` per
//!   bucket), `pixels_over_limit` the pixels with at least one collision; `fragments_requested` is
//!   every visible transparent fragment, `fragments_stored` the occupied buckets (each keeps one
//!   fragment, a merged one where fragments collided), and
//!   `max_list_length` the most fragments in one pixel. The resolve gathers these with a few
//!   atomics on a 32-byte storage buffer, which needs `FRAGMENT_WRITABLE_STORAGE`.
//! - Uniform buckets in window depth: layers closer than `(far − near)/B` of the pixel's range
//!   collide even when there are fewer than `B` of them; the paper's adaptive variant, which
//!   needs a third pass, is not implemented.
//! - Memory: `8·W·H + 16·B·W·H` bytes (136·W·H with 8 buckets), plus 48 bytes of uniforms and
//!   statistics.
//! - Passes per frame: 2 geometry passes and 1 full-screen resolve; one submission, no waits.
//! - Fragments behind opaque geometry never count: the passes have no depth attachment, so each
//!   fragment loads the opaque depth and discards itself when hidden.

use crate::gpu::requirements::{self, Requirement};
use crate::gpu::{binding, Context};
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::ppll::storage_entry;
use crate::raster::blend;
use crate::raster::formats::HDR_FORMAT;
use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pipeline};
use crate::raster::pass::PassInputs;
use crate::raster::scene_pipeline::{MeshPipelines, ScenePipeline};
use crate::raster::targets::ScreenTarget;
use crate::shaders;
use crate::{Error, Result};
use wgpu::util::DeviceExt;

/// The most buckets: one per colour target, and the shaders write eight locations.
pub const MAX_BUCKETS: u32 = 8;
/// Format of the min/max depth target: (−nearest, farthest).
pub const DEPTH_RANGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg32Float;
/// Format of a bucket: (max colour, Σ (1 + α/16)).
pub const BUCKET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Bytes of the resolve's statistics buffer (`BucketStats` in `resolve.wgsl`).
const STATS_BYTES: u64 = 32;

/// How many buckets the device's limits allow, before `max_layers` narrows it.
fn bucket_limit(limits: &wgpu::Limits) -> u32 {
    let per_sample = BUCKET_FORMAT.target_pixel_byte_cost().unwrap_or(16).max(1);
    MAX_BUCKETS.min(limits.max_color_attachment_bytes_per_sample / per_sample)
}

/// What an adapter needs for bucket depth peeling.
pub const REQUIREMENTS: &[Requirement] = &[
    requirements::FLOAT32_BLENDING,
    requirements::FRAGMENT_STORAGE,
    Requirement::limit(
        "max_color_attachments",
        |l| l.max_color_attachments.into(),
        MAX_BUCKETS as u64,
        "the bucket pass draws into one target per bucket",
    ),
    Requirement::limit(
        "max_color_attachment_bytes_per_sample",
        |l| l.max_color_attachment_bytes_per_sample.into(),
        32,
        "two buckets of 16 bytes per sample at least",
    ),
    Requirement::limit(
        "max_sampled_textures_per_shader_stage",
        |l| l.max_sampled_textures_per_shader_stage.into(),
        MAX_BUCKETS as u64,
        "the resolve reads every bucket",
    ),
];

/// Bucket depth peeling: see the module documentation.
pub struct BucketDepthPeeling {
    buckets: u32,
    depth_range: ScreenTarget,
    /// One view per bucket layer of the bucket array texture, for the bucket pass's targets.
    bucket_targets: Vec<wgpu::TextureView>,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    minmax_pipeline: MeshPipelines,
    minmax_bind_group: wgpu::BindGroup,
    /// In the variants each mesh needs (single-sided meshes cull back faces).
    bucket_pipeline: MeshPipelines,
    bucket_bind_group: wgpu::BindGroup,
    resolve_pipeline: wgpu::RenderPipeline,
    resolve_bind_group: wgpu::BindGroup,
    stats: wgpu::Buffer,
    memory_bytes: u64,
}

/// `BucketParams` in `params.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct BucketParams {
    count: u32,
    pad: [u32; 3],
}

impl BucketDepthPeeling {
    /// Allocates the buckets for `targets`' size and builds the pipelines.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, settings) = inputs.parts();
        let buckets = bucket_limit(&ctx.limits()).min(settings.max_layers.max(1));
        let size = targets.size();
        let minmax_module =
            shaders::program("oit.bucket_depth_peeling.minmax", &[])?.module(ctx)?;
        let bucket_module =
            shaders::program("oit.bucket_depth_peeling.buckets", &[])?.module(ctx)?;
        let resolve_module =
            shaders::program("oit.bucket_depth_peeling.resolve", &[])?.module(ctx)?;
        ctx.scoped("creating bucket depth peeling", || {
            let device = &ctx.device;
            let depth_range = ScreenTarget::new(
                device,
                "oit.bucket_depth_peeling.depth_range",
                size,
                DEPTH_RANGE_FORMAT,
            );
            // One array texture, a layer per bucket: each layer is a render target of the bucket
            // pass, and the resolve reads them all through one binding.
            let bucket_texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("oit.bucket_depth_peeling.buckets"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: buckets,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: BUCKET_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let bucket_targets: Vec<wgpu::TextureView> = (0..buckets)
                .map(|layer| {
                    bucket_texture.create_view(&wgpu::TextureViewDescriptor {
                        label: Some("oit.bucket_depth_peeling.bucket"),
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: layer,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect();
            let buckets_view = bucket_texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("oit.bucket_depth_peeling.buckets.array"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            });
            let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("oit.bucket_depth_peeling.params"),
                contents: bytemuck::bytes_of(&BucketParams {
                    count: buckets,
                    pad: [0; 3],
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let stats = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("oit.bucket_depth_peeling.stats"),
                size: STATS_BYTES,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });

            let minmax_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.bucket_depth_peeling.minmax.layout"),
                entries: &[binding::depth_texture(0)],
            });
            let minmax_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.bucket_depth_peeling.minmax.bind_group"),
                layout: &minmax_layout,
                entries: &[binding::view(0, &targets.depth_sample_view)],
            });
            let minmax_pipeline = ScenePipeline {
                label: "oit.bucket_depth_peeling.minmax.pipeline",
                module: &minmax_module,
                fragment_entry: "fs_minmax",
                extra_layouts: &[&minmax_layout],
                targets: &[Some(wgpu::ColorTargetState {
                    format: DEPTH_RANGE_FORMAT,
                    blend: Some(wgpu::BlendState {
                        color: blend::MAX,
                        alpha: blend::MAX,
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
                depth: None,
                samples: 1,
            }
            .variants(ctx, layouts);

            let bucket_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.bucket_depth_peeling.buckets.layout"),
                entries: &[
                    binding::color_texture(0),
                    binding::depth_texture(1),
                    uniform_entry(2),
                ],
            });
            let bucket_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.bucket_depth_peeling.buckets.bind_group"),
                layout: &bucket_layout,
                entries: &[
                    binding::view(0, &depth_range.view),
                    binding::view(1, &targets.depth_sample_view),
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: params.as_entire_binding(),
                    },
                ],
            });
            // rgb: MAX keeps a lone fragment's colour exactly (the others write 0); alpha: ADD
            // counts the fragments and sums their alphas.
            let bucket_blend = wgpu::BlendState {
                color: blend::MAX,
                alpha: blend::ADD,
            };
            let bucket_color_targets: Vec<Option<wgpu::ColorTargetState>> = (0..buckets)
                .map(|_| {
                    Some(wgpu::ColorTargetState {
                        format: BUCKET_FORMAT,
                        blend: Some(bucket_blend),
                        write_mask: wgpu::ColorWrites::ALL,
                    })
                })
                .collect();
            let bucket_pipeline = ScenePipeline {
                label: "oit.bucket_depth_peeling.buckets.pipeline",
                module: &bucket_module,
                fragment_entry: "fs_buckets",
                extra_layouts: &[&bucket_layout],
                targets: &bucket_color_targets,
                depth: None,
                samples: 1,
            }
            .variants(ctx, layouts);

            let mut resolve_entries = vec![wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2Array,
                    multisampled: false,
                },
                count: None,
            }];
            resolve_entries.push(uniform_entry(1));
            resolve_entries.push(storage_entry(2, false));
            let resolve_layout =
                device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("oit.bucket_depth_peeling.resolve.layout"),
                    entries: &resolve_entries,
                });
            let resolve_resources = [
                binding::view(0, &buckets_view),
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: stats.as_entire_binding(),
                },
            ];
            let resolve_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.bucket_depth_peeling.resolve.bind_group"),
                layout: &resolve_layout,
                entries: &resolve_resources,
            });
            let resolve_pipeline = fullscreen_pipeline(
                ctx,
                &resolve_module,
                "fs_resolve",
                &[Some(&resolve_layout)],
                wgpu::ColorTargetState {
                    format: HDR_FORMAT,
                    blend: Some(blend::OVER_OPAQUE),
                    write_mask: wgpu::ColorWrites::ALL,
                },
                "oit.bucket_depth_peeling.resolve.pipeline",
                1,
            );
            let pixels = u64::from(size.0) * u64::from(size.1);
            let memory_bytes = pixels * (8 + 16 * u64::from(buckets)) + 16 + STATS_BYTES;
            Self {
                buckets,
                depth_range,
                bucket_targets,
                minmax_pipeline,
                minmax_bind_group,
                bucket_pipeline,
                bucket_bind_group,
                resolve_pipeline,
                resolve_bind_group,
                stats,
                memory_bytes,
            }
        })
    }

    /// The number of depth buckets (render targets) per pixel.
    pub fn buckets(&self) -> u32 {
        self.buckets
    }
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Transparency for BucketDepthPeeling {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        let clear = |value: f64| {
            wgpu::LoadOp::Clear(wgpu::Color {
                r: value,
                g: value,
                b: value,
                a: value,
            })
        };
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("oit.bucket_depth_peeling.minmax"),
                timestamp_writes: inputs.timer.render_pass("oit.bucket_depth_peeling.minmax"),
                // An empty range: nearest 1 > farthest −1.
                color_attachments: &[Some(binding::color_attachment(
                    &self.depth_range.view,
                    clear(-1.0),
                ))],
                occlusion_query_set: Some(inputs.occlusion),
                ..Default::default()
            });
            pass.set_bind_group(0, inputs.frame_bind_group, &[]);
            pass.set_bind_group(2, &self.minmax_bind_group, &[]);
            pass.begin_occlusion_query(0);
            self.minmax_pipeline
                .draw(ctx, &mut pass, inputs.scene.transparent());
            pass.end_occlusion_query();
        }
        {
            let attachments: Vec<_> = self
                .bucket_targets
                .iter()
                .map(|view| Some(binding::color_attachment(view, clear(0.0))))
                .collect();
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("oit.bucket_depth_peeling.buckets"),
                timestamp_writes: inputs.timer.render_pass("oit.bucket_depth_peeling.buckets"),
                color_attachments: &attachments,
                ..Default::default()
            });
            pass.set_bind_group(0, inputs.frame_bind_group, &[]);
            pass.set_bind_group(2, &self.bucket_bind_group, &[]);
            self.bucket_pipeline
                .draw(ctx, &mut pass, inputs.scene.transparent());
        }
        encoder.clear_buffer(&self.stats, 0, None);
        fullscreen_pass(
            encoder,
            "oit.bucket_depth_peeling.resolve",
            inputs,
            &self.resolve_pipeline,
            &self.resolve_bind_group,
        );
    }

    fn stats_buffer(&self) -> Option<&wgpu::Buffer> {
        Some(&self.stats)
    }

    fn decode_stats(&mut self, bytes: &[u8]) -> Result<TransparencyStats> {
        let bytes = bytes
            .get(..STATS_BYTES as usize)
            .ok_or_else(|| Error::Readback("short statistics buffer".into()))?;
        let words: Vec<u32> = bytemuck::pod_collect_to_vec(bytes);
        let [fragments, stored, dropped, pixels_with_collisions, max_fragments, ..] = words[..]
        else {
            return Err(Error::Readback("short statistics buffer".into()));
        };
        Ok(TransparencyStats {
            fragments_requested: u64::from(fragments),
            fragments_stored: u64::from(stored),
            capacity: 0,
            fragments_dropped: u64::from(dropped),
            fragments_overflowed: 0,
            max_list_length: max_fragments,
            pixels_over_limit: pixels_with_collisions,
            memory_bytes: self.memory_bytes,
            geometry_passes: 2,
        })
    }
}
