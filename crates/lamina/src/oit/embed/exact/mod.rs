//! [`ExactOit`]: the per-pixel linked list (Yang, Hensley, Grün, Thibieroz, EGSR 2010) as a
//! component of an app's own frame.
//!
//! # Implementation details
//! - The store is the app's pass: its fragment shader calls `oit_store` (`exact.wgsl`), which
//!   takes one node per fragment with an atomic counter and an atomic exchange on the pixel's
//!   head (`ppll/store_node.wgsl`, the code Lamina's own store runs). Fragments that find the
//!   pool full go to the overflow targets, the pass's colour attachments, so none is lost.
//! - The resolve is Lamina's (`oit/linked_list/resolve.wgsl`) compiled for the app's colour
//!   format: it composites the sorted list, then the overflow, over a copy of the app's colour
//!   target and writes the result without blending (multiply's per-channel transmittance has no
//!   fixed-function blend). The app's colour texture therefore needs `COPY_SRC` usage; the
//!   per-pixel MSAA resolve reads it instead, and needs `TEXTURE_BINDING`.
//! - Growth: [`ExactOit::resolve`] copies the counter into a [`ReadbackRing`] slot;
//!   [`ExactOit::after_submit`] maps it and, frames later, reads it with a non-blocking poll.
//!   A frame that asked for more nodes than the pool holds doubles the pool until it would
//!   have held them (within the device's limits); the lists and bind groups are rebuilt, so
//!   the app asks for [`ExactOit::bind_group`] each frame. Nothing here waits for the GPU.
//! - Memory: `4·W·H + 16·capacity + 16` bytes (`12·capacity` with compact nodes), the copy of
//!   the colour target (`W·H·samples` texels of its format; none for the per-pixel MSAA
//!   resolve) and the overflow targets (`10·W·H·samples`).

mod growth;

pub use growth::EmbedStats;

use super::{check_descriptor, library_source, store_targets, EmbedDescriptor};
use crate::gpu::readback_ring::ReadbackRing;
use crate::gpu::requirements::{self, Missing, Requirement};
use crate::gpu::Context;
use crate::oit::config::MsaaResolve;
use crate::oit::linked_list::overflow::OverflowTargets;
use crate::oit::linked_list::{resolve_group, resolve_program};
use crate::ppll::{self, storage_entry, ListBuffers};
use crate::raster::fullscreen::fullscreen_pipeline;
use crate::raster::opaque_copy::OpaqueCopy;
use crate::{Error, Result};
use wgpu::util::DeviceExt;

/// What a device needs for [`ExactOit`], whichever depth test it uses.
pub const EXACT_REQUIREMENTS: &[Requirement] = &[
    requirements::FRAGMENT_STORAGE,
    Requirement::downlevel(
        wgpu::DownlevelFlags::SHADER_F16_IN_F32,
        "shaders cannot pack half floats",
    ),
];

/// What the early depth test needs: the app's store entry point carries
/// `@early_depth_test(force)`, so that fragments hidden by its depth buffer take no node.
pub const EARLY_DEPTH_REQUIREMENTS: &[Requirement] = &[Requirement::feature(
    wgpu::Features::SHADER_EARLY_DEPTH_TEST,
    "the app's store entry point needs @early_depth_test(force) so that hidden fragments take no node",
)];

/// What the explicit depth test needs ([`ExactOit::with_depth`] on a device without the early
/// one): the store reads the depth buffer its pass has attached read-only.
pub const EXPLICIT_DEPTH_REQUIREMENTS: &[Requirement] = &[Requirement::downlevel(
    wgpu::DownlevelFlags::READ_ONLY_DEPTH_STENCIL,
    "the explicit depth test samples the depth buffer that its pass has attached read-only",
)];

/// The app's colour target for one frame's resolves ([`ExactOit::frame_target`]).
struct FrameTarget<'t> {
    color: &'t wgpu::Texture,
    view: wgpu::TextureView,
    resolve_target: Option<&'t wgpu::TextureView>,
    /// For the per-pixel MSAA resolve: its bind group over `color`'s samples, and the
    /// single-sample target it writes.
    per_pixel: Option<(wgpu::BindGroup, &'t wgpu::TextureView)>,
}

/// One strip's transparent pass of [`ExactOit::render_tiled`], for the app to record.
pub struct StorePass<'a> {
    /// `[x, y, width, height]`: the strip; the app's pass sets it as its scissor rectangle.
    pub scissor: [u32; 4],
    /// The component's bind group, at [`EmbedDescriptor::group`].
    pub bind_group: &'a wgpu::BindGroup,
    /// The pass's colour attachments ([`ExactOit::store_attachments`]).
    pub color_attachments: [Option<wgpu::RenderPassColorAttachment<'a>>; 2],
}

/// Exact OIT for an app's own frame: see the module documentation and [`crate::oit::embed`].
///
/// ```no_run
/// use lamina::oit::embed::{EmbedDescriptor, ExactOit};
/// # fn app() -> (wgpu::Adapter, wgpu::Device, wgpu::Queue, wgpu::Texture, String) { unimplemented!() }
/// let (adapter, device, queue, color, app_wgsl) = app(); // all the app's own
/// let ctx = lamina::gpu::Context::from_device(&adapter, &device, &queue);
/// let desc = EmbedDescriptor { group: 1, ..EmbedDescriptor::new(1280, 800, color.format()) };
/// let mut oit = ExactOit::new(&ctx, &desc)?;
/// // The app's transparent pipeline: `oit.wgsl()? + &app_wgsl` (its fragment shader returns
/// // `oit_store(position, colour, mask)`), `oit.bind_group_layout()` at group 1, and
/// // `oit.store_targets()` as its colour targets.
/// let source = oit.wgsl()? + &app_wgsl;
/// # let _ = source;
/// let mut encoder = device.create_command_encoder(&Default::default());
/// // … the app's opaque pass into `color` …
/// oit.begin(&mut encoder);
/// {
///     let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
///         color_attachments: &oit.store_attachments(),
///         // … the app's depth buffer, read-only …
///         ..Default::default()
///     });
///     // … pass.set_bind_group(1, oit.bind_group(), &[]) and the app's draws …
/// #   drop(pass);
/// }
/// oit.resolve(&ctx, &mut encoder, &color, None)?;
/// queue.submit([encoder.finish()]);
/// oit.after_submit(&ctx)?; // never waits; grows the pool when a frame needed more
/// # Ok::<(), lamina::Error>(())
/// ```
pub struct ExactOit {
    desc: EmbedDescriptor,
    lists: ListBuffers,
    overflow: OverflowTargets,
    opaque_copy: Option<OpaqueCopy>,
    store_layout: wgpu::BindGroupLayout,
    store_bind_group: wgpu::BindGroup,
    store_params: wgpu::Buffer,
    resolve_layout: wgpu::BindGroupLayout,
    resolve_params: wgpu::Buffer,
    /// `None` for the per-pixel MSAA resolve, whose group binds the app's texture per call.
    resolve_bind_group: Option<wgpu::BindGroup>,
    resolve_pipeline: wgpu::RenderPipeline,
    stats_ring: ReadbackRing<(u64, u64)>,
    /// The per-tile statistics of [`Self::render_tiled`], for its last tile count.
    tile_stats: Option<(u32, wgpu::Buffer)>,
    /// The app's depth buffer, for the explicit depth test; `None` with the early one.
    opaque_depth: Option<wgpu::TextureView>,
    frames: u64,
    latest: Option<EmbedStats>,
    growths: u32,
}

/// `OitParams` in `exact.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct StoreParams {
    width: u32,
    pad: [u32; 3],
}

impl ExactOit {
    /// What `ctx`'s adapter and device lack for [`Self::new`] (empty: it can be created).
    pub fn missing(ctx: &Context) -> Vec<Missing> {
        let mut missing = Self::missing_base(ctx);
        if missing.is_empty() {
            missing =
                requirements::missing_on_device(ctx.device.features(), EARLY_DEPTH_REQUIREMENTS);
        }
        missing
    }

    /// What `ctx` lacks for [`Self::with_depth`]: the early depth test, or else the explicit one.
    pub fn missing_with_depth(ctx: &Context) -> Vec<Missing> {
        let base = Self::missing_base(ctx);
        if !base.is_empty() || ctx.has(wgpu::Features::SHADER_EARLY_DEPTH_TEST) {
            return base;
        }
        requirements::missing(&ctx.adapter, EXPLICIT_DEPTH_REQUIREMENTS)
    }

    fn missing_base(ctx: &Context) -> Vec<Missing> {
        requirements::missing(&ctx.adapter, EXACT_REQUIREMENTS)
    }

    /// Creates the lists, the overflow targets and the resolve for `desc`, or says what is
    /// missing ([`Error::Unsupported`]) or wrong ([`Error::InvalidSetting`], [`Error::InvalidSize`],
    /// [`Error::PoolTooLarge`]) before any GPU work. The app's store entry point carries
    /// `@early_depth_test(force)`, which needs `SHADER_EARLY_DEPTH_TEST` on the device; without
    /// it, use [`Self::with_depth`].
    pub fn new(ctx: &Context, desc: &EmbedDescriptor) -> Result<Self> {
        Self::refuse_unless_empty(ctx, Self::missing(ctx))?;
        Self::build(ctx, desc, None)
    }

    /// [`Self::new`] that also works without `SHADER_EARLY_DEPTH_TEST` (Metal, for one): there
    /// the store compares each fragment's depth with `depth` (the app's single-sample opaque
    /// depth buffer, bound with `TEXTURE_BINDING` usage, the transparent pass attaching it
    /// read-only) instead, and the app's entry point has no `@early_depth_test` (see
    /// [`Self::uses_early_depth_test`]). MSAA needs the early test.
    pub fn with_depth(
        ctx: &Context,
        desc: &EmbedDescriptor,
        depth: &wgpu::TextureView,
    ) -> Result<Self> {
        Self::refuse_unless_empty(ctx, Self::missing_with_depth(ctx))?;
        if ctx.has(wgpu::Features::SHADER_EARLY_DEPTH_TEST) {
            return Self::build(ctx, desc, None);
        }
        if desc.samples > 1 {
            return Err(Error::unsupported(
                &ctx.info.name,
                format!("embedded linked-list OIT with {} samples", desc.samples),
                "feature SHADER_EARLY_DEPTH_TEST",
                "without it the store compares one depth per pixel, not per sample",
            ));
        }
        Self::build(ctx, desc, Some(depth.clone()))
    }

    fn refuse_unless_empty(ctx: &Context, missing: Vec<Missing>) -> Result<()> {
        if missing.is_empty() {
            return Ok(());
        }
        Err(Error::Unsupported {
            adapter: ctx.info.name.clone(),
            technique: "embedded linked-list OIT".into(),
            missing,
        })
    }

    /// True when the app's store entry point must carry `@early_depth_test(force)`; false when
    /// the library compares depths itself ([`Self::with_depth`] without the feature).
    pub fn uses_early_depth_test(&self) -> bool {
        self.opaque_depth.is_none()
    }

    fn build(
        ctx: &Context,
        desc: &EmbedDescriptor,
        opaque_depth: Option<wgpu::TextureView>,
    ) -> Result<Self> {
        check_descriptor(ctx, desc)?;
        // Under MSAA the app's shader passes `@builtin(sample_mask)` as the coverage.
        if desc.samples > 1 {
            if let Some(missing) = requirements::SAMPLE_MASK_INPUT.missing_on(&ctx.adapter) {
                return Err(Error::Unsupported {
                    adapter: ctx.info.name.clone(),
                    technique: format!("embedded linked-list OIT with {} samples", desc.samples),
                    missing: vec![missing],
                });
            }
        }
        let pixels = u64::from(desc.width) * u64::from(desc.height);
        let capacity = ppll::pool_capacity_for(
            desc.pool_fragments,
            pixels * u64::from(desc.samples),
            &ctx.limits(),
            desc.node_layout,
        )?;
        let per_sample = desc.samples > 1 && desc.msaa_resolve == MsaaResolve::PerSample;
        let program = resolve_program(desc.sort, per_sample, desc.node_layout)?;
        let module = program.module(ctx)?;
        ctx.scoped("creating embedded linked-list OIT", || {
            let device = &ctx.device;
            let size = (desc.width, desc.height);
            let lists = ListBuffers::with_layout(device, pixels, capacity, desc.node_layout);
            let overflow = OverflowTargets::new(device, size, desc.samples, "oit.embed.overflow");
            let mut entries = vec![
                storage_entry(0, false),
                storage_entry(1, false),
                storage_entry(2, false),
                crate::gpu::binding::uniform(3, wgpu::ShaderStages::FRAGMENT),
            ];
            if opaque_depth.is_some() {
                entries.push(crate::gpu::binding::depth_texture(4));
            }
            let store_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("oit.embed.store.layout"),
                entries: &entries,
            });
            let store_params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("oit.embed.store.params"),
                contents: bytemuck::bytes_of(&StoreParams {
                    width: desc.width,
                    pad: [0; 3],
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let store_bind_group = store_group(
                device,
                &store_layout,
                &lists,
                &store_params,
                opaque_depth.as_ref(),
            );
            let per_pixel = desc.samples > 1 && !per_sample;
            let opaque_copy = (!per_pixel).then(|| {
                OpaqueCopy::with_format(
                    device,
                    "oit.embed.resolve.opaque",
                    size,
                    desc.samples,
                    desc.color_format,
                )
            });
            let resolve_layout =
                resolve_group::layout(device, "oit.embed.resolve.layout", desc.samples);
            let resolve_params = resolve_group::params(
                device,
                "oit.embed.resolve.params",
                desc.width,
                desc.samples,
                false,
            );
            let (entry, pipeline_samples) = match (desc.samples, per_sample) {
                (1, _) => ("fs_resolve", 1),
                (n, true) => ("fs_resolve_sample", n),
                (_, false) => ("fs_resolve_pixel", 1),
            };
            let resolve_pipeline = fullscreen_pipeline(
                ctx,
                &module,
                entry,
                &[Some(&resolve_layout)],
                desc.color_format.into(),
                &format!("{}.embed.{:?}", program.label, desc.color_format),
                pipeline_samples,
            );
            let mut oit = Self {
                desc: desc.clone(),
                lists,
                overflow,
                opaque_copy,
                store_layout,
                store_bind_group,
                store_params,
                resolve_layout,
                resolve_params,
                resolve_bind_group: None,
                resolve_pipeline,
                stats_ring: ReadbackRing::new("oit.embed.stats", growth::STATS_IN_FLIGHT),
                tile_stats: None,
                opaque_depth,
                frames: 0,
                latest: None,
                growths: 0,
            };
            oit.resolve_bind_group = oit
                .opaque_copy
                .as_ref()
                .map(|copy| oit.resolve_group(device, &copy.view));
            oit
        })
    }

    /// The resolve's bind group over `opaque`.
    fn resolve_group(&self, device: &wgpu::Device, opaque: &wgpu::TextureView) -> wgpu::BindGroup {
        resolve_group::bind_group(
            device,
            "oit.embed.resolve.bind_group",
            &self.resolve_layout,
            &resolve_group::ResolveSources {
                lists: &self.lists,
                params: &self.resolve_params,
                opaque,
                overflow: &self.overflow,
                samples: self.desc.samples,
            },
        )
    }

    /// The WGSL library for the app's transparent fragment shader, with `OIT_GROUP` set to
    /// [`EmbedDescriptor::group`]. It defines `oit_store(position, colour, coverage) ->
    /// OitOutput`, `oit_store_blended(…, mode)`, and the list's own names (`heads`, `nodes`,
    /// `stats`, `Node`, `Stats`, `pack_node`, `store_node`, `overflow_out`, …), which the app's
    /// module must not reuse (the naga_oil module, [`Self::composable_module`], has no such
    /// limit).
    pub fn wgsl(&self) -> Result<String> {
        Self::library(
            self.desc.node_layout,
            self.uses_early_depth_test(),
            self.desc.group,
        )
    }

    /// [`Self::wgsl`] without a component: the library for `nodes`, the early depth test
    /// (`early`) or the explicit one, at bind group `group`.
    pub fn library(nodes: ppll::NodeLayout, early: bool, group: u32) -> Result<String> {
        let depth = if early { "early" } else { "explicit" };
        let program = crate::shaders::program(
            "oit.embed.exact",
            &[("DEPTH", depth), ("NODES", nodes.name())],
        )?;
        Ok(library_source(program, group))
    }

    /// The library as a naga_oil composable module, imported as `lamina::oit`.
    #[cfg(feature = "naga_oil")]
    pub fn composable_module(
        &self,
    ) -> Result<naga_oil::compose::ComposableModuleDescriptor<'static>> {
        Ok(super::composable(self.wgsl()?))
    }

    /// The bind group layout the app's transparent pipelines put at [`EmbedDescriptor::group`].
    pub fn bind_group_layout(&self) -> &wgpu::BindGroupLayout {
        &self.store_layout
    }

    /// The bind group for the app's transparent pass. It changes when the pool grows
    /// ([`Self::after_submit`]): ask for it each frame.
    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.store_bind_group
    }

    /// The colour targets of the app's transparent pipelines: where fragments that find the pool
    /// full are blended (formats and blend states).
    pub fn store_targets(&self) -> [Option<wgpu::ColorTargetState>; 2] {
        store_targets()
    }

    /// The colour attachments of the app's transparent pass, cleared at its start.
    pub fn store_attachments(&self) -> [Option<wgpu::RenderPassColorAttachment<'_>>; 2] {
        self.overflow.attachments()
    }

    /// Records the clearing of the lists; call it before the app's transparent pass.
    pub fn begin(&self, encoder: &mut wgpu::CommandEncoder) {
        self.lists.clear(encoder);
    }

    /// Records the resolve: the frame's lists, sorted, and the overflow composited over
    /// `color` (the app's colour target, of [`EmbedDescriptor::color_format`] and size, with
    /// `COPY_SRC` usage; `TEXTURE_BINDING` instead for the per-pixel MSAA resolve). Under MSAA
    /// the result is resolved into `resolve_target`, which the per-pixel resolve requires.
    pub fn resolve(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::Texture,
        resolve_target: Option<&wgpu::TextureView>,
    ) -> Result<()> {
        let target = self.frame_target(ctx, color, resolve_target)?;
        let whole = [0, 0, self.desc.width, self.desc.height];
        self.resolve_rect(encoder, &target, whole, true);
        let stats = self.lists.stats.clone();
        self.record_stats(&ctx.device, encoder, &[&stats]);
        Ok(())
    }

    /// A whole frame in `tiles` horizontal strips, for scenes whose fragments do not fit the
    /// pool at once (Lamina's renderer does the same when its pool is at the adapter's limit):
    /// for each strip, the lists are cleared, `draw(encoder, pass)` records the app's
    /// transparent pass on `pass.color_attachments` with `pass.bind_group`, scissored to
    /// `pass.scissor`, and the strip is resolved. Call it instead of `begin`, the app's pass and
    /// [`Self::resolve`]. `tiles` is 1 to [`MAX_TILES`](crate::oit::MAX_TILES) (and at most one
    /// per row).
    pub fn render_tiled(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::Texture,
        resolve_target: Option<&wgpu::TextureView>,
        tiles: u32,
        mut draw: impl FnMut(&mut wgpu::CommandEncoder, StorePass<'_>),
    ) -> Result<()> {
        let target = self.frame_target(ctx, color, resolve_target)?;
        let (width, height) = (self.desc.width, self.desc.height);
        let most = crate::oit::MAX_TILES.min(height);
        if tiles == 0 || tiles > most {
            return Err(Error::invalid(
                crate::error::Setting::Tiles,
                format!("{tiles} tiles: 1 to {most} (at most one per row)"),
            ));
        }
        let strip = height.div_ceil(tiles);
        let snapshots = self.tile_snapshots(&ctx.device, tiles);
        let stats_bytes = self.lists.stats.size();
        for tile in 0..tiles {
            let top = tile * strip;
            let rect = [0, top, width, strip.min(height.saturating_sub(top))];
            if rect[3] == 0 {
                continue;
            }
            self.begin(encoder);
            draw(
                encoder,
                StorePass {
                    scissor: rect,
                    bind_group: &self.store_bind_group,
                    color_attachments: self.overflow.attachments(),
                },
            );
            self.resolve_rect(encoder, &target, rect, tile == 0);
            encoder.copy_buffer_to_buffer(
                &self.lists.stats,
                0,
                &snapshots,
                u64::from(tile) * stats_bytes,
                stats_bytes,
            );
        }
        self.record_stats(&ctx.device, encoder, &[&snapshots]);
        Ok(())
    }

    /// What a frame's resolves write onto, checked once before anything is recorded: `color`
    /// must have the descriptor's size, sample count and format, and the per-pixel MSAA resolve
    /// needs `resolve_target` (it binds `color`'s samples itself).
    fn frame_target<'t>(
        &self,
        ctx: &Context,
        color: &'t wgpu::Texture,
        resolve_target: Option<&'t wgpu::TextureView>,
    ) -> Result<FrameTarget<'t>> {
        let size = color.size();
        if (size.width, size.height) != (self.desc.width, self.desc.height)
            || color.sample_count() != self.desc.samples
            || color.format() != self.desc.color_format
        {
            return Err(Error::invalid(
                crate::error::Setting::EmbedTarget,
                format!(
                    "resolve onto a {}x{} {:?} target with {} samples: the component was created for {}x{} {:?} with {}",
                    size.width, size.height, color.format(), color.sample_count(),
                    self.desc.width, self.desc.height, self.desc.color_format, self.desc.samples
                ),
            ));
        }
        let view = color.create_view(&Default::default());
        let per_pixel = match &self.resolve_bind_group {
            Some(_) => None,
            None => {
                let target = resolve_target.ok_or_else(|| {
                    Error::invalid(
                        crate::error::Setting::EmbedTarget,
                        "the per-pixel MSAA resolve writes the app's single-sample resolve target: pass one",
                    )
                })?;
                let group = ctx.scoped("binding the app's colour target", || {
                    self.resolve_group(&ctx.device, &view)
                })?;
                Some((group, target))
            }
        };
        Ok(FrameTarget {
            color,
            view,
            resolve_target,
            per_pixel,
        })
    }

    /// The resolve of `rect` (`[x, y, w, h]`) onto `target`; `first`: the frame's first
    /// resolve, which, for the per-pixel MSAA resolve, first resolves the opaque samples into
    /// the resolve target.
    fn resolve_rect(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &FrameTarget<'_>,
        rect: [u32; 4],
        first: bool,
    ) {
        let (group, attachment_view, resolve_into) = match (
            &target.per_pixel,
            &self.resolve_bind_group,
            &self.opaque_copy,
        ) {
            (Some((group, resolved)), _, _) => {
                if first {
                    // Pixels without fragments keep the opaque samples' average: resolve them
                    // first (once: later tiles must not overwrite earlier tiles' composites).
                    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("oit.embed.resolve_opaque_samples"),
                        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                            view: &target.view,
                            depth_slice: None,
                            resolve_target: Some(resolved),
                            ops: wgpu::Operations {
                                load: wgpu::LoadOp::Load,
                                store: wgpu::StoreOp::Store,
                            },
                        })],
                        ..Default::default()
                    });
                }
                (group, *resolved, None)
            }
            (None, Some(group), Some(copy)) => {
                // Without MSAA each strip copies its own rows. A multisampled copy is whole, so
                // it is taken once, before any strip is composited: lavapipe also shades the
                // row above a scissored strip under MSAA, and must find the opaque colour
                // there, not the strip above's composite.
                if first || self.desc.samples == 1 {
                    copy.copy_from(encoder, target.color, rect);
                }
                (group, &target.view, target.resolve_target)
            }
            // Built together: a copy and its group, or neither (the per-pixel resolve).
            (None, _, _) => return,
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.embed.resolve"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: attachment_view,
                depth_slice: None,
                resolve_target: resolve_into,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        let [x, y, w, h] = rect;
        pass.set_scissor_rect(x, y, w, h);
        pass.set_pipeline(&self.resolve_pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// The pool's capacity in nodes.
    pub fn capacity(&self) -> u64 {
        self.lists.capacity
    }

    /// Bytes of GPU memory the component holds (see the module docs, "Memory").
    pub fn memory_bytes(&self) -> u64 {
        self.lists.memory_bytes()
            + self
                .opaque_copy
                .as_ref()
                .map_or(0, OpaqueCopy::memory_bytes)
            + self.overflow.memory_bytes()
    }
}

/// The store's bind group: the lists, the store's uniforms and, for the explicit depth test,
/// the app's depth buffer.
fn store_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    lists: &ListBuffers,
    params: &wgpu::Buffer,
    opaque_depth: Option<&wgpu::TextureView>,
) -> wgpu::BindGroup {
    let mut resources = vec![
        (0, lists.heads.as_entire_binding()),
        (1, lists.nodes.as_entire_binding()),
        (2, lists.stats.as_entire_binding()),
        (3, params.as_entire_binding()),
    ];
    if let Some(depth) = opaque_depth {
        resources.push((4, wgpu::BindingResource::TextureView(depth)));
    }
    crate::gpu::binding::group(device, "oit.embed.store.bind_group", layout, &resources)
}
