//! Exact order-independent transparency with per-pixel linked lists (Yang, Hensley, Grün and
//! Thibieroz, EGSR 2010; Yang & McKee, SIGGRAPH 2010 Advances course).
//!
//! 1. The opaque pass (in [`crate::renderer`]) fills the HDR target and the depth buffer.
//! 2. **Store**: transparent meshes are drawn with depth test on and depth writes off; the
//!    colour attachments are the overflow targets (below), which stored fragments leave alone. Each surviving fragment takes one node from the pool with an atomic counter and
//!    swaps itself in as its pixel's head ([`crate::ppll`]). Hidden fragments never allocate: the
//!    hardware tests depth first under `@early_depth_test(force)`, or the shader compares against
//!    the opaque depth when `SHADER_EARLY_DEPTH_TEST` is missing. Fragments of meshes that
//!    test the stencil are kept out the same way: by the early hardware stencil test, or by the
//!    shader loading the stencil (`docs/linked-list-oit.md`, "Stencil").
//! 3. **Resolve**: a full-screen pass walks each list, sorts it by depth into a local array
//!    ([`Settings::sort`](crate::Settings::sort): insertion, or blocks sorted by a network and merged; see
//!    [`crate::oit::sort`]) and composites it front to back, each fragment with its material's
//!    [`lamina_core::scene::BlendMode`], over a copy of the opaque image.
//!
//! # Implementation details
//! - Node: 16 bytes, colour and alpha as four half floats (linear HDR, straight alpha), 24-bit
//!   window depth with the coverage mask, next pointer. See [`lamina_core::layout::Node`]. Or,
//!   with [`Settings::node_layout`](crate::Settings::node_layout) `Compact12`, 12 bytes ([`lamina_core::layout::CompactNode`]:
//!   rgb9e5 colour, 24-bit depth with 8-bit alpha, 24-bit next pointer with the coverage; `over`
//!   only, at most 2^24 − 1 nodes). The layout is a WGSL part (`ppll/node_full.wgsl`,
//!   `ppll/node_compact.wgsl`) that the store and resolve reach only through its functions.
//! - Ties: fragments are ordered by depth, then by their packed colour, a total order on their
//!   contents, so the image never depends on rasterization or draw order.
//! - Blend modes: over, additive and multiply travel in the sign bits of the node's b and a
//!   halves. Multiply needs a per-channel transmittance, which the fixed-function blend
//!   `dst = src.rgb + src.a·dst` cannot apply, so before the resolve the opaque colour is copied
//!   (`OpaqueCopy`) and the resolve writes `C + T·opaque` without blending. Under MSAA the
//!   per-sample resolve reads a copy of the multisampled target; the per-pixel resolve reads the
//!   multisampled target itself and writes the single-sample one.
//! - Limit: the resolve keeps the nearest [`MAX_SORTED`] fragments of a pixel exactly and merges
//!   the farther ones order-independently into one layer right behind them (weighted average
//!   colour, product of `1 − α`, all as "over"; `sort.wgsl`, `sort_evict`); the pixel is counted
//!   in `pixels_over_limit`. Lists of at most [`MAX_SORTED`] are unchanged, bit for bit.
//! - Overflow: the counter keeps counting past the pool; a fragment beyond it (or, paged, that
//!   finds no page) is not lost but blended into the overflow targets, an `Rgba16Float` sum of
//!   `(α·c, α)` and an `R16Float` product of `1 − α` with the scene's sample count, cleared
//!   every frame. The resolve composites the sorted fragments, then the overflow as one
//!   weighted-average layer (McGuire & Bavoil, unit weights), then the opaque colour: overflowed
//!   fragments go behind every stored fragment of their pixel. They are reported as
//!   `fragments_dropped` and `fragments_overflowed` (none lost), and `fragments_requested` is
//!   the capacity that would have held them all (`docs/linked-list-oit.md`, "When the pool is
//!   full").
//! - Memory: `4·W·H + 16·capacity + 16` bytes (`12·capacity` with compact nodes), plus the opaque copy (`8·W·H·samples`, none
//!   for the per-pixel MSAA resolve) and the overflow targets (`10·W·H·samples`).
//! - Allocation ([`Settings::alloc`](crate::Settings::alloc), [`ppll::Alloc`]): one atomic per fragment (`store.wgsl`),
//!   one per subgroup (`store_subgroup.wgsl`) or per-pixel pages of 4 nodes (`store_paged.wgsl`,
//!   walked by `gather_pages` in `resolve.wgsl`; 16 more bytes of page counters). The image is
//!   the same; `docs/linked-list-oit.md`, "Allocation strategies".

pub(crate) mod overflow;
mod programs;
pub(crate) mod resolve_group;

use crate::gpu::requirements::{self, Requirement};
use crate::gpu::{binding, readback, Context};
use crate::oit::config::BuildInputs;
use crate::oit::config::{DepthTest, MsaaNodes, MsaaResolve};
use crate::oit::technique::{Transparency, TransparencyStats};
use crate::ppll::{self, storage_entry, ListBuffers};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::fullscreen::{fullscreen_pass, fullscreen_pass_into, fullscreen_pipeline};
use crate::raster::opaque_copy::OpaqueCopy;
use crate::raster::pass::{PassInputs, TransparentPass};
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::Result;
use lamina_core::layout::{CompactNode, ListStats, Node};
use overflow::OverflowTargets;
pub use programs::{resolve_program, store_program};

/// The resolve sorts at most this many fragments per pixel exactly (see the module docs).
pub const MAX_SORTED: u32 = 64;

/// What an adapter needs for linked-list OIT.
pub const REQUIREMENTS: &[Requirement] = &[
    requirements::FRAGMENT_STORAGE,
    Requirement::downlevel(
        wgpu::DownlevelFlags::SHADER_F16_IN_F32,
        "shaders cannot pack half floats",
    ),
    Requirement::limit(
        "max_storage_buffers_per_shader_stage",
        |l| l.max_storage_buffers_per_shader_stage.into(),
        3,
        "the store pass binds heads, nodes and counters",
    ),
];

/// What an adapter needs for linked-list OIT under MSAA, beyond [`REQUIREMENTS`]: the store pass
/// reads which samples each fragment covers.
pub const MSAA_REQUIREMENTS: &[Requirement] = &[requirements::SAMPLE_MASK_INPUT];

/// What an adapter needs for the explicit depth test ([`DepthTest::Explicit`], and `Auto`
/// without `SHADER_EARLY_DEPTH_TEST`), beyond [`REQUIREMENTS`].
pub const EXPLICIT_DEPTH_REQUIREMENTS: &[Requirement] = &[Requirement::downlevel(
    wgpu::DownlevelFlags::READ_ONLY_DEPTH_STENCIL,
    "the explicit depth test samples the depth-stencil buffer that its pass has attached read-only",
)];

/// The store program's entry point: per sample, or per pixel with the input sample mask, or
/// without it where it cannot be read (then [`MSAA_REQUIREMENTS`] rules MSAA out).
fn store_entry(ctx: &Context, per_sample_nodes: bool) -> &'static str {
    if per_sample_nodes {
        "fs_store_per_sample"
    } else if requirements::SAMPLE_MASK_INPUT
        .missing_on(&ctx.adapter)
        .is_none()
    {
        "fs_store"
    } else {
        "fs_store_single"
    }
}

/// `Ok` when `ctx`'s adapter meets `requirements`, else [`crate::Error::Unsupported`] for
/// linked-list with `what`.
fn refuse_unless_met(ctx: &Context, what: &str, requirements: &[Requirement]) -> Result<()> {
    let missing = requirements::missing(&ctx.adapter, requirements);
    if missing.is_empty() {
        return Ok(());
    }
    Err(crate::Error::Unsupported {
        adapter: ctx.info.name.clone(),
        technique: format!("linked-list with {what}"),
        missing,
    })
}

/// Which resolve runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Resolve {
    /// No MSAA: one invocation per pixel, blended over the opaque image.
    Pixels,
    /// Per-sample MSAA: one invocation per sample into the multisampled target, hardware-resolved.
    Samples,
    /// Per-pixel MSAA: the opaque samples are resolved first, then one invocation per pixel
    /// composites every sample and writes their mean.
    SamplesInShader,
}

/// Linked-list OIT: see the module documentation.
pub struct LinkedList {
    lists: ListBuffers,
    store_pipelines: MeshPipelines,
    store_bind_group: wgpu::BindGroup,
    resolve_pipeline: wgpu::RenderPipeline,
    resolve_bind_group: wgpu::BindGroup,
    resolve: Resolve,
    /// The opaque colour the resolve composites over; `None` for the per-pixel MSAA resolve,
    /// which reads the multisampled target directly.
    opaque_copy: Option<OpaqueCopy>,
    /// Where the fragments that find no room in the pool are blended.
    overflow: OverflowTargets,
    /// Each tile's [`ListStats`], then (paged) each tile's page counters.
    stats_snapshot: wgpu::Buffer,
    uses_early_depth_test: bool,
    /// How the store pass takes nodes ([`Settings::alloc`]).
    alloc: ppll::Alloc,
    /// How the pool lays out nodes ([`Settings::node_layout`]).
    node_layout: ppll::NodeLayout,
    /// For [`ppll::Alloc::Paged`]: the page counters (pages taken, fragments dropped).
    page_counters: Option<wgpu::Buffer>,
    /// Horizontal screen strips the store and resolve run in ([`Settings::tiles`]).
    tiles: u32,
}

/// Bytes of the paged store's counters (store_paged.wgsl, `PageCounters`).
const PAGE_COUNTER_BYTES: u64 = 16;

impl LinkedList {
    /// Allocates the lists for `targets` and builds the store and resolve pipelines.
    pub fn new(inputs: &BuildInputs<'_>) -> Result<Self> {
        let (ctx, layouts, targets, settings) = inputs.parts();
        let (width, height) = targets.size();
        if settings.tiles == 0 || settings.tiles > crate::oit::config::MAX_TILES.min(height) {
            return Err(crate::Error::invalid(
                crate::error::Setting::Tiles,
                format!(
                    "{} tiles: linked-list splits a frame into 1 to {} tiles (at most one per row)",
                    settings.tiles,
                    crate::oit::config::MAX_TILES.min(height)
                ),
            ));
        }
        let tiles = settings.tiles;
        let pixels = u64::from(width) * u64::from(height);
        let per_sample_nodes = targets.samples > 1 && settings.msaa_nodes == MsaaNodes::PerSample;
        // The default pool holds the same average depth per sample as per pixel without MSAA.
        let node_slots = if per_sample_nodes {
            pixels * u64::from(targets.samples)
        } else {
            pixels
        };
        let capacity = ppll::pool_capacity_for(
            settings.pool_fragments,
            node_slots,
            &ctx.limits(),
            settings.node_layout,
        )?;
        let has_early = ctx.has(wgpu::Features::SHADER_EARLY_DEPTH_TEST);
        let uses_early_depth_test = match settings.depth_test {
            DepthTest::Auto => has_early,
            DepthTest::Early if !has_early => {
                return Err(crate::Error::unsupported(
                    &ctx.info.name,
                    "linked-list with the early depth test",
                    "feature SHADER_EARLY_DEPTH_TEST",
                    "the forced early depth test needs it",
                ))
            }
            DepthTest::Early => true,
            DepthTest::Explicit => false,
        };
        if targets.samples > 1 {
            refuse_unless_met(ctx, "MSAA", MSAA_REQUIREMENTS)?;
        }
        if !uses_early_depth_test {
            refuse_unless_met(ctx, "the explicit depth test", EXPLICIT_DEPTH_REQUIREMENTS)?;
        }
        if settings.alloc == ppll::Alloc::Subgroup && !ctx.has(wgpu::Features::SUBGROUP) {
            return Err(crate::Error::unsupported(
                &ctx.info.name,
                "linked-list with subgroup allocation",
                "feature SUBGROUP",
                "subgroup allocation runs subgroup operations in fragment shaders",
            ));
        }
        let store_program = store_program(
            settings.alloc,
            uses_early_depth_test,
            per_sample_nodes,
            settings.node_layout,
        )?;
        let store_module = store_program.module(ctx)?;
        let per_sample_resolve =
            targets.samples > 1 && settings.msaa_resolve == MsaaResolve::PerSample;
        let resolve_program =
            resolve_program(settings.sort, per_sample_resolve, settings.node_layout)?;
        let resolve_module = resolve_program.module(ctx)?;
        // The pipeline cache is keyed by label: one per resolve program (sort and MSAA mode).
        let resolve_pipeline_label = format!("{}.pipeline", resolve_program.label);
        ctx.scoped("creating linked-list OIT", || {
            let device = &ctx.device;
            let lists = ListBuffers::with_layout(device, pixels, capacity, settings.node_layout);
            let overflow = OverflowTargets::new(
                device,
                targets.size(),
                targets.samples,
                "oit.linked_list.overflow",
            );
            let overflow_targets = OverflowTargets::color_targets();
            let page_counters = (settings.alloc == ppll::Alloc::Paged).then(|| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("oit.ppll.page_counters"),
                    size: PAGE_COUNTER_BYTES,
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            });
            let mut store_entries = vec![
                storage_entry(0, false),
                storage_entry(1, false),
                storage_entry(2, false),
            ];
            if !uses_early_depth_test {
                store_entries.push(binding::depth_texture(3));
                // The stencil, which the explicit path tests itself (see store_explicit.wgsl).
                store_entries.push(binding::texture(4, wgpu::TextureSampleType::Uint));
            }
            let store_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.linked_list.store.layout"),
                entries: &store_entries,
            });
            let mut store_resources = vec![
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: lists.heads.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lists.nodes.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    // The paged store counts pages and drops; its resolve counts what it stored.
                    resource: page_counters
                        .as_ref()
                        .map_or(&lists.stats, |counters| counters)
                        .as_entire_binding(),
                },
            ];
            if !uses_early_depth_test {
                store_resources.push(wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&targets.depth_sample_view),
                });
                store_resources.push(wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&targets.stencil_sample_view),
                });
            }
            let store_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("oit.linked_list.store.bind_group"),
                layout: &store_layout,
                entries: &store_resources,
            });
            let store_pipelines = ScenePipeline {
                // The program's label names the variant (early, explicit, per-sample): the cache key.
                label: store_program.label,
                module: &store_module,
                fragment_entry: store_entry(ctx, per_sample_nodes),
                extra_layouts: &[&store_layout],
                targets: &overflow_targets,
                depth: Some(SceneDepth::TEST),
                samples: targets.samples,
            }
            .variants(ctx, layouts);
            let per_pixel_msaa =
                targets.samples > 1 && settings.msaa_resolve == MsaaResolve::PerPixel;
            let opaque_copy = (!per_pixel_msaa)
                .then(|| OpaqueCopy::new(device, targets, "oit.linked_list.resolve.opaque"));
            let resolve_layout =
                resolve_group::layout(device, "oit.linked_list.resolve.layout", targets.samples);
            let params = resolve_group::params(
                device,
                "oit.linked_list.resolve.params",
                width,
                targets.samples,
                settings.alloc == ppll::Alloc::Paged,
            );
            // Without a copy (the per-pixel MSAA resolve) it reads the multisampled target.
            let opaque = opaque_copy
                .as_ref()
                .map_or_else(|| targets.scene_color_view(), |copy| &copy.view);
            let resolve_bind_group = resolve_group::bind_group(
                device,
                "oit.linked_list.resolve.bind_group",
                &resolve_layout,
                &resolve_group::ResolveSources {
                    lists: &lists,
                    params: &params,
                    opaque,
                    overflow: &overflow,
                    samples: targets.samples,
                },
            );
            let (entry, samples, resolve) = match (targets.samples, settings.msaa_resolve) {
                (1, _) => ("fs_resolve", 1, Resolve::Pixels),
                (n, MsaaResolve::PerSample) => ("fs_resolve_sample", n, Resolve::Samples),
                (_, MsaaResolve::PerPixel) => ("fs_resolve_pixel", 1, Resolve::SamplesInShader),
            };
            let resolve_pipeline = fullscreen_pipeline(
                ctx,
                &resolve_module,
                entry,
                &[Some(&resolve_layout)],
                HDR_FORMAT.into(),
                &resolve_pipeline_label,
                samples,
            );
            // One slot per tile: each tile clears and refills the stats (and page counters).
            let page_bytes = page_counters.as_ref().map_or(0, |_| PAGE_COUNTER_BYTES);
            let stats_snapshot = readback::snapshot_buffer(
                device,
                "oit.linked_list.stats.snapshot",
                (lists.stats.size() + page_bytes) * u64::from(tiles),
            );
            Self {
                lists,
                store_pipelines,
                store_bind_group,
                resolve_pipeline,
                resolve_bind_group,
                resolve,
                opaque_copy,
                overflow,
                stats_snapshot,
                uses_early_depth_test,
                alloc: settings.alloc,
                node_layout: settings.node_layout,
                page_counters,
                tiles,
            }
        })
    }

    /// True when the store pass uses `@early_depth_test(force)`, false for the explicit compare.
    pub fn uses_early_depth_test(&self) -> bool {
        self.uses_early_depth_test
    }
}

impl LinkedList {
    /// One tile's store and resolve: clear the lists, store the tile's fragments, composite
    /// them, and copy the tile's statistics into its readback slot.
    fn encode_tile(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
        tile: u32,
    ) {
        // The renderer's occlusion query counts the first tile's store pass.
        let first = tile == 0;
        self.lists.clear(encoder);
        if let Some(counters) = &self.page_counters {
            encoder.clear_buffer(counters, 0, None);
        }
        inputs.transparent_pass(
            ctx,
            encoder,
            TransparentPass {
                label: "oit.linked_list.store",
                color_attachments: &self.overflow.attachments(),
                groups: &[&self.store_bind_group],
                pipelines: &mut self.store_pipelines,
                counted: first,
                scissored: self.tiles > 1,
            },
        );
        if self.resolve == Resolve::SamplesInShader {
            // Later tiles must not overwrite the earlier tiles' composites with the opaque image.
            if first {
                inputs.targets.resolve_samples(encoder);
            }
            let attachment = wgpu::RenderPassColorAttachment {
                view: &inputs.targets.hdr_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            };
            fullscreen_pass_into(
                encoder,
                "oit.linked_list.resolve",
                inputs,
                attachment,
                &self.resolve_pipeline,
                &self.resolve_bind_group,
            );
        } else {
            if let Some(copy) = &self.opaque_copy {
                copy.encode(encoder, inputs);
            }
            fullscreen_pass(
                encoder,
                "oit.linked_list.resolve",
                inputs,
                &self.resolve_pipeline,
                &self.resolve_bind_group,
            );
        }
        let stats_bytes = self.lists.stats.size();
        let slot = u64::from(tile) * stats_bytes;
        encoder.copy_buffer_to_buffer(
            &self.lists.stats,
            0,
            &self.stats_snapshot,
            slot,
            stats_bytes,
        );
        if let Some(counters) = &self.page_counters {
            let slot = u64::from(self.tiles) * stats_bytes + u64::from(tile) * PAGE_COUNTER_BYTES;
            encoder.copy_buffer_to_buffer(
                counters,
                0,
                &self.stats_snapshot,
                slot,
                PAGE_COUNTER_BYTES,
            );
        }
    }
}

impl Transparency for LinkedList {
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    ) {
        let (width, height) = inputs.targets.size();
        let strip = height.div_ceil(self.tiles);
        for tile in 0..self.tiles {
            let top = tile * strip;
            let rows = strip.min(height.saturating_sub(top));
            let tile_inputs = inputs.restricted_to([0, top, width, rows]);
            self.encode_tile(ctx, encoder, &tile_inputs, tile);
        }
    }

    fn stats_buffer(&self) -> Option<&wgpu::Buffer> {
        Some(&self.stats_snapshot)
    }

    fn decode_stats(&mut self, bytes: &[u8]) -> Result<TransparencyStats> {
        let stats_bytes = std::mem::size_of::<ListStats>();
        let tiles = self.tiles as usize;
        let page_bytes = self
            .page_counters
            .as_ref()
            .map_or(0, |_| PAGE_COUNTER_BYTES as usize);
        if bytes.len() < tiles * (stats_bytes + page_bytes) {
            return Err(crate::Error::Readback("short statistics buffer".into()));
        }
        let (bytes, page_counters) = bytes.split_at(tiles * stats_bytes);
        let page_counters = self.page_counters.as_ref().map(|_| page_counters);
        let (mut requested, mut stored) = (0u64, 0u64);
        let mut stats = ListStats::default();
        // Each tile refilled the pool; its statistics are in slot `tile`.
        for tile in 0..self.tiles as usize {
            let t: ListStats =
                bytemuck::pod_read_unaligned(&bytes[tile * stats_bytes..(tile + 1) * stats_bytes]);
            let (tile_requested, tile_stored) = match &page_counters {
                // Paged: word 0 holds the fragments the resolve found in the pages; the store
                // counted the fragments that found no page.
                Some(counters) => {
                    let at = tile * PAGE_COUNTER_BYTES as usize;
                    let words: [u32; 4] = bytemuck::pod_read_unaligned(
                        &counters[at..at + PAGE_COUNTER_BYTES as usize],
                    );
                    (
                        u64::from(t.requested) + u64::from(words[1]),
                        u64::from(t.requested),
                    )
                }
                None => (
                    u64::from(t.requested),
                    u64::from(t.requested).min(self.lists.capacity),
                ),
            };
            requested += tile_requested;
            stored += tile_stored;
            stats.max_list_length = stats.max_list_length.max(t.max_list_length);
            stats.pixels_over_limit += t.pixels_over_limit;
        }
        Ok(TransparencyStats {
            fragments_requested: requested,
            fragments_stored: stored,
            capacity: self.lists.capacity,
            fragments_dropped: requested - stored,
            // Every fragment past the pool went to the overflow targets.
            fragments_overflowed: requested - stored,
            max_list_length: stats.max_list_length,
            pixels_over_limit: stats.pixels_over_limit,
            memory_bytes: self.lists.memory_bytes()
                + self
                    .page_counters
                    .as_ref()
                    .map_or(0, |_| PAGE_COUNTER_BYTES)
                + self
                    .opaque_copy
                    .as_ref()
                    .map_or(0, OpaqueCopy::memory_bytes)
                + self.overflow.memory_bytes(),
            geometry_passes: 1,
        })
    }

    fn capacity(&self) -> u64 {
        self.lists.capacity
    }

    fn read_lists(&mut self, ctx: &Context) -> Result<Option<(Vec<u32>, Vec<Node>)>> {
        let heads = readback::copy_and_read_buffer(ctx, &self.lists.heads)?;
        let nodes = readback::copy_and_read_buffer(ctx, &self.lists.nodes)?;
        let heads: Vec<u32> = bytemuck::pod_collect_to_vec(&heads);
        let nodes: Vec<Node> = match self.node_layout {
            ppll::NodeLayout::Full16 => bytemuck::pod_collect_to_vec(&nodes),
            // Compact nodes are read as 16-byte ones (`over`), so every list reader works.
            ppll::NodeLayout::Compact12 => bytemuck::pod_collect_to_vec::<u8, CompactNode>(&nodes)
                .iter()
                .map(CompactNode::to_node)
                .collect(),
        };
        Ok(Some(match self.alloc {
            // Pages are rewritten as plain lists, so every list reader works on them.
            ppll::Alloc::Paged => ppll::pages_to_lists(&heads, &nodes),
            ppll::Alloc::Atomic | ppll::Alloc::Subgroup => (heads, nodes),
        }))
    }
}
