//! The count-then-prefix-sum A-buffer, "PreCalc" in the paper's comparison (DirectX 11 SDK
//! OIT sample; Yang et al. 2010 table 1).
//!
//! 1. **Count**: a geometry pass counts each pixel's transparent fragments.
//! 2. **Prefix sum**: three compute dispatches turn the counts into each pixel's offset in one
//!    tightly packed fragment array.
//! 3. **Store**: a second geometry pass writes every fragment at its pixel's offset plus a
//!    per-pixel atomic increment; no global counter is touched.
//! 4. **Resolve**: the same sort and composite as linked-list (blend modes included) over each
//!    pixel's contiguous range, put over a copy of the opaque image.
//!
//! # Implementation details
//! - Needs `SHADER_EARLY_DEPTH_TEST`: both geometry passes must see exactly the same fragments.
//! - Nodes use the linked-list [`lamina_core::layout::Node`] layout with `next` unused, so the
//!   two resolves share one sort.
//! - Memory: `8·W·H` (counts, offsets) + `4·⌈W·H/256⌉` (block sums) + `16·capacity` + 16 bytes,
//!   plus `8·W·H` for the opaque copy.
//!   The pool is sized like linked-list's; fragments past it are dropped and reported.

use crate::gpu::requirements::Requirement;
use crate::gpu::{binding, Context};
use crate::oit::config::BuildInputs;
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::ppll::{self, NODE_BYTES};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pipeline};
use crate::raster::opaque_copy::OpaqueCopy;
use crate::raster::pass::{PassInputs, TransparentPass};
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::shaders;
use crate::{Error, Result};
use lamina_core::layout::ListStats;
use wgpu::util::DeviceExt;

/// What an adapter needs for the precalc A-buffer, beyond linked-list's
/// ([`crate::oit::linked_list::REQUIREMENTS`]): it stores the same nodes.
pub const REQUIREMENTS: &[Requirement] = &[Requirement::feature(
    wgpu::Features::SHADER_EARLY_DEPTH_TEST,
    "the count and store passes must see the same fragments",
)];

/// The PreCalc A-buffer: see the module documentation.
pub struct Precalc {
    counts: wgpu::Buffer,
    stats: wgpu::Buffer,
    capacity: u64,
    blocks: u32,
    count_pipelines: MeshPipelines,
    store_pipelines: MeshPipelines,
    geometry_bind_group: wgpu::BindGroup,
    scan_pipelines: [wgpu::ComputePipeline; 3],
    scan_bind_group: wgpu::BindGroup,
    resolve_pipeline: wgpu::RenderPipeline,
    resolve_bind_group: wgpu::BindGroup,
    opaque_copy: OpaqueCopy,
    memory_bytes: u64,
}

/// `ScanParams` in `scan.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ScanParams {
    pixels: u32,
    blocks: u32,
    pad: [u32; 2],
}

/// `ResolveUniforms` in `resolve.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ResolveUniforms {
    width: u32,
    pad: [u32; 3],
}

impl Precalc {
    /// Allocates counts, offsets and the fragment array, and builds the passes.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, settings) = inputs.parts();
        let (width, height) = targets.size();
        let pixels = u64::from(width) * u64::from(height);
        let capacity = ppll::pool_capacity(settings.pool_fragments, pixels, &ctx.limits())?;
        let scan_program = shaders::program("oit.precalc.scan", &[])?;
        // Pixels per prefix-sum workgroup: `BLOCK` in `scan.wgsl`.
        let scan_block = u64::from(scan_program.constant("BLOCK")?);
        let blocks = pixels.div_ceil(scan_block);
        let max_groups = u64::from(ctx.limits().max_compute_workgroups_per_dimension);
        if blocks > max_groups {
            return Err(Error::InvalidSize {
                width,
                height,
                reason: format!("precalc's prefix sum needs {blocks} workgroups; the adapter allows {max_groups}"),
            });
        }
        let geometry_module = shaders::program("oit.precalc.geometry", &[])?.module(ctx)?;
        let scan_module = scan_program.module(ctx)?;
        let resolve_program =
            shaders::program("oit.precalc.resolve", &[("SORT", settings.sort.variant())])?;
        let resolve_module = resolve_program.module(ctx)?;
        // The pipeline cache is keyed by label: one per sort.
        let resolve_pipeline_label = format!("{}.pipeline", resolve_program.label);
        ctx.scoped("creating the precalc A-buffer", || {
            let device = &ctx.device;
            let storage = wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST;
            let buffer = |label, size: u64| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: size.max(4),
                    usage: storage,
                    mapped_at_creation: false,
                })
            };
            let counts = buffer("oit.precalc.counts", 4 * pixels);
            let offsets = buffer("oit.precalc.offsets", 4 * pixels);
            let block_sums = buffer("oit.precalc.block_sums", 4 * blocks);
            let nodes = buffer("oit.precalc.nodes", NODE_BYTES * capacity);
            let stats = buffer("oit.precalc.stats", std::mem::size_of::<ListStats>() as u64);
            let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("oit.precalc.params"),
                contents: bytemuck::bytes_of(&ScanParams {
                    pixels: pixels as u32,
                    blocks: blocks as u32,
                    pad: [0; 2],
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let resolve_params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("oit.precalc.resolve.params"),
                contents: bytemuck::bytes_of(&ResolveUniforms { width, pad: [0; 3] }),
                usage: wgpu::BufferUsages::UNIFORM,
            });

            let geometry_layout = binding::layout(
                device,
                "oit.precalc.geometry.layout",
                &[
                    binding::storage(0, false),
                    binding::storage(1, true),
                    binding::storage(2, false),
                ],
            );
            let geometry_bind_group = binding::group(
                device,
                "oit.precalc.geometry.bind_group",
                &geometry_layout,
                &[
                    (0, counts.as_entire_binding()),
                    (1, offsets.as_entire_binding()),
                    (2, nodes.as_entire_binding()),
                ],
            );
            let geometry = |label, entry| {
                ScenePipeline {
                    label,
                    module: &geometry_module,
                    fragment_entry: entry,
                    extra_layouts: &[&geometry_layout],
                    targets: &[],
                    depth: Some(SceneDepth::TEST),
                    samples: 1,
                }
                .variants(ctx, layouts)
            };
            let count_pipelines = geometry("oit.precalc.count.pipeline", "fs_count");
            let store_pipelines = geometry("oit.precalc.store.pipeline", "fs_store");

            let compute = wgpu::ShaderStages::COMPUTE;
            let scan_layout = binding::layout(
                device,
                "oit.precalc.scan.layout",
                &[
                    binding::buffer(
                        0,
                        compute,
                        wgpu::BufferBindingType::Storage { read_only: true },
                    ),
                    binding::buffer(
                        1,
                        compute,
                        wgpu::BufferBindingType::Storage { read_only: false },
                    ),
                    binding::buffer(
                        2,
                        compute,
                        wgpu::BufferBindingType::Storage { read_only: false },
                    ),
                    binding::buffer(
                        3,
                        compute,
                        wgpu::BufferBindingType::Storage { read_only: false },
                    ),
                    binding::uniform(4, compute),
                ],
            );
            let scan_bind_group = binding::group(
                device,
                "oit.precalc.scan.bind_group",
                &scan_layout,
                &[
                    (0, counts.as_entire_binding()),
                    (1, offsets.as_entire_binding()),
                    (2, block_sums.as_entire_binding()),
                    (3, stats.as_entire_binding()),
                    (4, params.as_entire_binding()),
                ],
            );
            let scan_pipeline_layout =
                device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("oit.precalc.scan.pipeline_layout"),
                    bind_group_layouts: &[Some(&scan_layout)],
                    immediate_size: 0,
                });
            let scan_pipelines =
                ["scan_blocks", "scan_block_sums", "add_block_offsets"].map(|entry| {
                    ctx.compute_pipeline(format!("oit.precalc.{entry}"), || {
                        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                            label: Some(entry),
                            layout: Some(&scan_pipeline_layout),
                            module: &scan_module,
                            entry_point: Some(entry),
                            compilation_options: Default::default(),
                            cache: None,
                        })
                    })
                });

            let resolve_layout = binding::layout(
                device,
                "oit.precalc.resolve.layout",
                &[
                    binding::storage(0, true),
                    binding::storage(1, true),
                    binding::storage(2, true),
                    binding::storage(3, false),
                    binding::uniform(4, wgpu::ShaderStages::FRAGMENT),
                    binding::color_texture(5),
                ],
            );
            let opaque_copy = OpaqueCopy::new(device, targets, "oit.precalc.resolve.opaque");
            let resolve_bind_group = binding::group(
                device,
                "oit.precalc.resolve.bind_group",
                &resolve_layout,
                &[
                    (0, counts.as_entire_binding()),
                    (1, offsets.as_entire_binding()),
                    (2, nodes.as_entire_binding()),
                    (3, stats.as_entire_binding()),
                    (4, resolve_params.as_entire_binding()),
                    (5, wgpu::BindingResource::TextureView(&opaque_copy.view)),
                ],
            );
            let resolve_pipeline = fullscreen_pipeline(
                ctx,
                &resolve_module,
                "fs_resolve",
                &[Some(&resolve_layout)],
                HDR_FORMAT.into(),
                &resolve_pipeline_label,
                1,
            );
            let memory_bytes = counts.size()
                + offsets.size()
                + block_sums.size()
                + nodes.size()
                + stats.size()
                + opaque_copy.memory_bytes();
            Self {
                counts,
                stats,
                capacity,
                blocks: blocks as u32,
                count_pipelines,
                store_pipelines,
                geometry_bind_group,
                scan_pipelines,
                scan_bind_group,
                resolve_pipeline,
                resolve_bind_group,
                opaque_copy,
                memory_bytes,
            }
        })
    }

    /// The count pass (`count_fragments`, wrapped in the occlusion query) or the store pass.
    fn geometry_pass(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        label: &'static str,
        count_fragments: bool,
    ) {
        let pipelines = if count_fragments {
            &mut self.count_pipelines
        } else {
            &mut self.store_pipelines
        };
        // Both passes test the same read-only stencil, so they see the same fragments.
        inputs.transparent_pass(
            ctx,
            encoder,
            TransparentPass {
                label,
                color_attachments: &[],
                groups: &[&self.geometry_bind_group],
                pipelines,
                counted: count_fragments,
                scissored: false,
            },
        );
    }
}

impl Transparency for Precalc {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        encoder.clear_buffer(&self.counts, 0, None);
        encoder.clear_buffer(&self.stats, 0, None);
        self.geometry_pass(ctx, encoder, inputs, "oit.precalc.count", true);
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("oit.precalc.scan"),
                timestamp_writes: inputs.timer.compute_pass("oit.precalc.scan"),
            });
            pass.set_bind_group(0, &self.scan_bind_group, &[]);
            for (pipeline, groups) in self
                .scan_pipelines
                .iter()
                .zip([self.blocks, 1, self.blocks])
            {
                pass.set_pipeline(pipeline);
                pass.dispatch_workgroups(groups, 1, 1);
            }
        }
        encoder.clear_buffer(&self.counts, 0, None);
        self.geometry_pass(ctx, encoder, inputs, "oit.precalc.store", false);
        self.opaque_copy.encode(encoder, inputs);
        fullscreen_pass(
            encoder,
            "oit.precalc.resolve",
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
            .get(..std::mem::size_of::<ListStats>())
            .ok_or_else(|| crate::Error::Readback("short statistics buffer".into()))?;
        let stats: ListStats = bytemuck::pod_read_unaligned(bytes);
        let requested = u64::from(stats.requested);
        let stored = requested.min(self.capacity);
        Ok(TransparencyStats {
            fragments_requested: requested,
            fragments_stored: stored,
            capacity: self.capacity,
            fragments_dropped: requested - stored,
            fragments_overflowed: 0,
            max_list_length: stats.max_list_length,
            pixels_over_limit: stats.pixels_over_limit,
            memory_bytes: self.memory_bytes,
            geometry_passes: 2,
        })
    }

    fn capacity(&self) -> u64 {
        self.capacity
    }
}
