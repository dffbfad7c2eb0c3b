//! The frame: opaque pass → transparency technique → encode to the output target.
//!
//! [`Renderer`] owns the render targets, the shared pipelines and one transparency technique for
//! a fixed size; [`Renderer::render`] draws one [`GpuScene`] from one [`Camera`] and reads the
//! image and the frame's statistics back. Tests, `lamina render` and everything else use this
//! same path. Interactive callers use [`Renderer::submit`] instead, which records the same
//! passes but reads nothing back at once: the statistics arrive frames later through
//! [`Renderer::poll_stats`] (a [`ReadbackRing`]), and the pool grows from them, with no stall.

use crate::gpu::profiler::PassTimer;
use crate::gpu::readback::TextureCopy;
use crate::gpu::readback_ring::ReadbackRing;
use crate::gpu::Context;
use crate::gpu_scene::GpuMesh;
use crate::gpu_scene::{GpuScene, SceneLayouts};
use crate::oit::{self, TechniqueKind, Transparency, TransparencyStats};
use crate::shader;
use crate::{Error, Result};
use lamina_core::gi::{GiMode, GiSettings, OutputView};
use lamina_core::layout::{FrameUniforms, GpuLight, Node, MAX_LIGHTS};
use lamina_core::scene::{Camera, Stencil, StencilTest};
use wgpu::util::DeviceExt;

/// Linear HDR colour target.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth without stencil, at full `f32` precision: buffers a technique owns (depth peeling's
/// peel buffers). The frame's own depth buffer has a stencil aspect: see
/// [`depth_stencil_format`].
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The format of the frame's depth-stencil buffer on `ctx`'s device.
///
/// `Depth32FloatStencil8` when the device was opened with `DEPTH32FLOAT_STENCIL8` (requested
/// whenever the adapter has it): the same `f32` depth as [`DEPTH_FORMAT`], so depth precision
/// and every depth comparison are unchanged, plus 8 stencil bits. Otherwise
/// `Depth24PlusStencil8`, whose depth has at least 24 bits: fragments closer than about
/// `2⁻²⁴` in window depth to an opaque surface may then test differently than with `f32`.
pub fn depth_stencil_format(ctx: &Context) -> wgpu::TextureFormat {
    if ctx.has(wgpu::Features::DEPTH32FLOAT_STENCIL8) {
        wgpu::TextureFormat::Depth32FloatStencil8
    } else {
        wgpu::TextureFormat::Depth24PlusStencil8
    }
}
/// The output image: 8-bit, sRGB-encoded on store.
pub const OUTPUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The most screen tiles linked-list's work is split into (see [`Settings::tiles`]).
pub const MAX_TILES: u32 = 64;
/// Ambient light added to every lit surface.
pub const AMBIENT: [f32; 3] = [0.12, 0.12, 0.13];

/// How the linked-list store pass keeps hidden fragments out of the lists.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthTest {
    /// `Early` when the adapter has `SHADER_EARLY_DEPTH_TEST`, else `Explicit`.
    #[default]
    Auto,
    /// `@early_depth_test(force)`: the hardware test runs before the shader.
    Early,
    /// The shader loads the opaque depth and discards hidden fragments itself.
    Explicit,
}

/// Everything that shapes a frame.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// The transparency technique.
    pub technique: TechniqueKind,
    /// Node pool size in fragments; `None` picks the default (see [`crate::ppll`]).
    pub pool_fragments: Option<u64>,
    /// Grow the node pool after a frame that overflowed it (see [`FrameOutput::pool_grown_to`]);
    /// past the adapter's limit, split linked-list's work into more screen tiles instead.
    pub pool_growth: bool,
    /// Most nodes the pool may grow to; `None`: the adapter's binding limit. Lower it to bound
    /// memory (the work is then split into tiles sooner).
    pub pool_limit: Option<u64>,
    /// Horizontal screen strips that linked-list's store and resolve run in, one after the
    /// other, each with the whole node pool, so a frame may hold `tiles × capacity` fragments
    /// (for scenes past the binding limit, such as deep 3840×2160 frames). Raised automatically
    /// when a frame overflows a pool already at its limit.
    pub tiles: u32,
    /// How the store pass tests depth.
    pub depth_test: DepthTest,
    /// Read the per-pixel lists and the opaque image back with each frame (for tests and debugging).
    pub capture_lists: bool,
    /// Most layers a peeling technique peels (depth peeling: one per pass; dual: two per pass).
    pub max_layers: u32,
    /// MSAA samples per pixel: 1, 2, 4 or 8, as the adapter supports for the HDR and depth formats.
    pub msaa: u32,
    /// How linked-list OIT resolves under MSAA.
    pub msaa_resolve: MsaaResolve,
    /// What one linked-list node covers under MSAA.
    pub msaa_nodes: MsaaNodes,
    /// How the linked-list and precalc resolves sort each pixel's fragments (the image is the
    /// same for every sort; see [`crate::oit::sort`]).
    pub sort: crate::oit::sort::SortMethod,
    /// How linked-list OIT's store pass takes nodes from the pool (see [`crate::ppll::Alloc`]);
    /// other techniques accept only the default.
    pub alloc: crate::ppll::Alloc,
    /// How linked-list OIT lays out its nodes (see [`crate::ppll::NodeLayout`]); other
    /// techniques accept only the default.
    pub node_layout: crate::ppll::NodeLayout,
    /// One-bounce indirect illumination ([`crate::gi`]); [`GiMode::Off`] (the default)
    /// leaves the frame exactly as without it.
    pub gi: GiSettings,
    /// What the frame shows: the final image or a GI debug view (those need a GI mode).
    pub output: OutputView,
}

/// What one linked-list node stands for under MSAA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MsaaNodes {
    /// One node per fragment with its coverage mask: anti-aliased silhouettes and edges against
    /// anything behind, one node per covered pixel; surfaces that cross inside a pixel are
    /// ordered by their depth at the pixel centre.
    #[default]
    PerFragment,
    /// One node per covered sample, with that sample's depth: intersections are anti-aliased
    /// too, at up to `msaa` times the nodes.
    PerSample,
}

/// How linked-list OIT resolves its lists under MSAA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MsaaResolve {
    /// A shader invocation per sample composites the fragments covering it; the hardware averages.
    #[default]
    PerSample,
    /// One invocation per pixel walks the list once and averages its samples' composites itself.
    PerPixel,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 800,
            technique: TechniqueKind::LinkedList,
            pool_fragments: None,
            pool_growth: true,
            pool_limit: None,
            tiles: 1,
            depth_test: DepthTest::Auto,
            capture_lists: false,
            max_layers: 64,
            msaa: 1,
            msaa_resolve: MsaaResolve::PerSample,
            msaa_nodes: MsaaNodes::PerFragment,
            sort: crate::oit::sort::SortMethod::Insertion,
            alloc: crate::ppll::Alloc::Atomic,
            node_layout: crate::ppll::NodeLayout::Full16,
            gi: GiSettings::default(),
            output: OutputView::Final,
        }
    }
}

/// The render targets of one size and sample count.
pub struct Targets {
    /// Linear HDR colour, single-sampled: the composite ends here and the encode pass reads it.
    pub hdr: wgpu::Texture,
    /// View of `hdr`.
    pub hdr_view: wgpu::TextureView,
    /// Multisampled linear HDR colour that the opaque pass and MSAA techniques draw into; `None`
    /// without MSAA, where they draw into `hdr`.
    pub hdr_samples: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Depth-stencil buffer ([`depth_stencil_format`]), with `samples` samples. The opaque pass
    /// writes depth and stencil; every later pass only reads them.
    pub depth: wgpu::Texture,
    /// View of both aspects of `depth`: for depth-stencil attachments.
    pub depth_view: wgpu::TextureView,
    /// View of the depth aspect of `depth` alone: for binding as a `texture_depth_2d` (or
    /// `texture_depth_multisampled_2d`).
    pub depth_sample_view: wgpu::TextureView,
    /// View of the stencil aspect of `depth` alone: for binding as a `texture_2d<u32>`.
    pub stencil_sample_view: wgpu::TextureView,
    /// The format of `depth`.
    pub depth_format: wgpu::TextureFormat,
    /// The 8-bit sRGB output.
    pub output: wgpu::Texture,
    /// View of `output`.
    pub output_view: wgpu::TextureView,
    /// MSAA samples per pixel (1 without MSAA).
    pub samples: u32,
}

impl Targets {
    fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        samples: u32,
        depth_format: wgpu::TextureFormat,
    ) -> Self {
        let texture = |label: &str, format, usage, sample_count| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        use wgpu::TextureUsages as U;
        let hdr = texture(
            "frame.hdr",
            HDR_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
            1,
        );
        let hdr_samples = (samples > 1).then(|| {
            let t = texture(
                "frame.hdr.samples",
                HDR_FORMAT,
                // COPY_SRC: linked-list's per-sample resolve reads a copy of the opaque samples.
                U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
                samples,
            );
            let v = t.create_view(&Default::default());
            (t, v)
        });
        let depth = texture(
            "frame.depth",
            depth_format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
            samples,
        );
        let aspect_view = |label, aspect| {
            depth.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                aspect,
                ..Default::default()
            })
        };
        let output = texture(
            "frame.output",
            OUTPUT_FORMAT,
            U::RENDER_ATTACHMENT | U::COPY_SRC | U::TEXTURE_BINDING,
            1,
        );
        Self {
            hdr_view: hdr.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            depth_sample_view: aspect_view(
                "frame.depth.depth_only",
                wgpu::TextureAspect::DepthOnly,
            ),
            stencil_sample_view: aspect_view(
                "frame.depth.stencil_only",
                wgpu::TextureAspect::StencilOnly,
            ),
            depth_format,
            output_view: output.create_view(&Default::default()),
            hdr,
            hdr_samples,
            depth,
            output,
            samples,
        }
    }

    /// The colour view scene geometry draws into: the multisampled target under MSAA, else `hdr`.
    pub fn scene_color_view(&self) -> &wgpu::TextureView {
        self.hdr_samples.as_ref().map_or(&self.hdr_view, |(_, v)| v)
    }

    /// Where a pass drawing into [`Self::scene_color_view`] resolves to: `hdr` under MSAA.
    pub fn resolve_target(&self) -> Option<&wgpu::TextureView> {
        self.hdr_samples.as_ref().map(|_| &self.hdr_view)
    }

    /// A colour attachment on [`Self::scene_color_view`] that loads it and, under MSAA,
    /// resolves into `hdr` at the end of the pass.
    pub fn scene_color_attachment(&self) -> wgpu::RenderPassColorAttachment<'_> {
        wgpu::RenderPassColorAttachment {
            view: self.scene_color_view(),
            depth_slice: None,
            resolve_target: self.resolve_target(),
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        }
    }

    /// Records a pass that only resolves the multisampled HDR target into `hdr` (nothing without
    /// MSAA).
    pub fn resolve_samples(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.hdr_samples.is_some() {
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame.resolve_samples"),
                color_attachments: &[Some(self.scene_color_attachment())],
                ..Default::default()
            });
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.hdr.width(), self.hdr.height())
    }
}

/// What a technique's passes read and write.
pub struct PassInputs<'a> {
    /// The scene being drawn.
    pub scene: &'a GpuScene,
    /// `@group(0)`: frame uniforms.
    pub frame_bind_group: &'a wgpu::BindGroup,
    /// Render targets (HDR holds the opaque image, depth the opaque depth).
    pub targets: &'a Targets,
    /// Occlusion query set with one query, to wrap the technique's first transparent geometry
    /// pass (the renderer resolves it into [`FrameOutput::occluded_samples_passed`]).
    pub occlusion: &'a wgpu::QuerySet,
    /// Timestamp slots: pass `timer.render_pass("label")` as each pass's `timestamp_writes`.
    pub timer: &'a PassTimer,
    /// `[x, y, width, height]`: the pixels transparent fragments can reach this frame (see
    /// [`GpuScene::transparent_rect`]); full-screen passes scissor to it.
    pub transparent_rect: [u32; 4],
}

impl<'a> PassInputs<'a> {
    /// The same inputs with [`Self::transparent_rect`] cut down to `rect` (`[x, y, w, h]`).
    pub fn restricted_to(&self, rect: [u32; 4]) -> PassInputs<'a> {
        let [ax, ay, aw, ah] = self.transparent_rect;
        let [bx, by, bw, bh] = rect;
        let (x0, y0) = (ax.max(bx), ay.max(by));
        let (x1, y1) = ((ax + aw).min(bx + bw), (ay + ah).min(by + bh));
        PassInputs {
            scene: self.scene,
            frame_bind_group: self.frame_bind_group,
            targets: self.targets,
            occlusion: self.occlusion,
            timer: self.timer,
            transparent_rect: [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)],
        }
    }

    /// Restricts `pass` to [`Self::transparent_rect`]; false when the rectangle is empty and the
    /// pass should draw nothing.
    pub fn scissor(&self, pass: &mut wgpu::RenderPass<'_>) -> bool {
        let [x, y, w, h] = self.transparent_rect;
        if w == 0 || h == 0 {
            return false;
        }
        pass.set_scissor_rect(x, y, w, h);
        true
    }
}

/// What was read back for one frame.
#[derive(Clone, Debug)]
pub struct FrameOutput {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The image, RGBA8, sRGB-encoded, top row first.
    pub rgba8: Vec<u8>,
    /// The technique's statistics.
    pub stats: TransparencyStats,
    /// Samples that passed the depth test in the technique's first transparent geometry pass,
    /// counted by an occlusion query. For linked-list and precalc this is an independent count
    /// of the fragments the lists should hold.
    pub occluded_samples_passed: u64,
    /// The lists and the opaque image, when [`Settings::capture_lists`] is set.
    pub capture: Option<ListCapture>,
    /// GPU milliseconds per pass label (empty without `TIMESTAMP_QUERY`).
    pub pass_ms: Vec<(String, f64)>,
    /// When this frame overflowed the node pool and [`Settings::pool_growth`] is on: the
    /// capacity the pool was grown to for the next frame.
    pub pool_grown_to: Option<u64>,
    /// When this frame overflowed a pool already at its limit: the number of screen tiles the
    /// next frame's linked-list work is split into (see [`Settings::tiles`]).
    pub tiles_grown_to: Option<u32>,
    /// When this frame's blocker grid (GI mode shadowed or the grid view) asked for more cell
    /// overlaps than its pool holds: the capacity the pool was grown to for the next frame
    /// (this frame's indirect shadow missed the overlaps that did not fit).
    pub gi_grid_grown_to: Option<u64>,
}

impl FrameOutput {
    /// Sum of the timed passes, or `None` when the adapter has no timestamp queries.
    pub fn gpu_ms(&self) -> Option<f64> {
        (!self.pass_ms.is_empty()).then(|| self.pass_ms.iter().map(|(_, ms)| ms).sum())
    }
}

/// The statistics of a frame recorded with [`Renderer::submit`], read back without waiting.
#[derive(Clone, Debug)]
pub struct FrameReport {
    /// The frame's number: 0 for the renderer's first [`Renderer::submit`].
    pub frame: u64,
    /// Frames submitted after this one by the time its statistics were read.
    pub latency_frames: u64,
    /// The technique's statistics.
    pub stats: TransparencyStats,
    /// GPU milliseconds per pass label (empty without `TIMESTAMP_QUERY`).
    pub pass_ms: Vec<(String, f64)>,
    /// As [`FrameOutput::pool_grown_to`]: the pool was grown after this frame.
    pub pool_grown_to: Option<u64>,
    /// As [`FrameOutput::tiles_grown_to`].
    pub tiles_grown_to: Option<u32>,
    /// As [`FrameOutput::gi_grid_grown_to`]: the blocker grid's pool was grown after this
    /// frame, or after an older one whose statistics arrived in the same call.
    pub gi_grid_grown_to: Option<u64>,
}

/// Frames whose statistics may be in flight at once before [`Renderer::submit`] skips one's.
pub const STATS_FRAMES_IN_FLIGHT: usize = 4;

/// What a submitted frame's readback needs to be decoded: its number, the technique that
/// recorded it ([`Renderer`] rebuilds the technique when the pool grows) and its pass labels.
struct PendingFrame {
    frame: u64,
    technique_generation: u64,
    has_counters: bool,
    has_grid_counter: bool,
    pass_labels: Vec<&'static str>,
}

/// Per-pixel lists as the GPU built them, plus the opaque image they are composited over.
#[derive(Clone, Debug)]
pub struct ListCapture {
    /// Head pointer per pixel (node index + 1; 0 = empty).
    pub heads: Vec<u32>,
    /// The node pool.
    pub nodes: Vec<Node>,
    /// Linear opaque colour per pixel, before transparency (under MSAA, the mean of the samples).
    pub opaque: Vec<[f32; 3]>,
    /// MSAA samples per pixel the lists' coverage masks refer to.
    pub samples: u32,
}

/// Renders scenes at one size with one technique.
pub struct Renderer {
    settings: Settings,
    layouts: SceneLayouts,
    frame_uniforms: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    /// The opaque pass's pipelines (stencil writers that are visible draw with them too).
    opaque_pipelines: MeshPipelines,
    /// The opaque pass's pipelines for invisible stencil writers: no colour, no depth writes.
    stencil_mask_pipelines: MeshPipelines,
    encode_pipeline: wgpu::RenderPipeline,
    encode_bind_group: wgpu::BindGroup,
    targets: Targets,
    technique: Box<dyn Transparency>,
    occlusion: wgpu::QuerySet,
    occlusion_resolve: wgpu::Buffer,
    timer: PassTimer,
    /// Counters and timestamps of submitted frames on their way back.
    readbacks: ReadbackRing<PendingFrame>,
    /// Frames recorded with [`Self::submit`].
    frames_submitted: u64,
    /// Incremented each time the technique is rebuilt (pool or tile growth).
    technique_generation: u64,
    /// The GI passes, when [`Settings::gi`] has a mode other than off.
    gi: Option<crate::gi::GiFrame>,
}

impl Renderer {
    /// Checks `settings` against the adapter and builds targets, pipelines and the technique.
    pub fn new(ctx: &Context, settings: Settings) -> Result<Self> {
        ctx.check_size(settings.width, settings.height)?;
        check_msaa(ctx, &settings)?;
        if settings.alloc != crate::ppll::Alloc::Atomic
            && settings.technique != TechniqueKind::LinkedList
        {
            return Err(Error::InvalidSetting(format!(
                "the {} node allocation is for linked-list OIT only, not {}",
                settings.alloc, settings.technique
            )));
        }
        if settings.node_layout != crate::ppll::NodeLayout::Full16
            && settings.technique != TechniqueKind::LinkedList
        {
            return Err(Error::InvalidSetting(format!(
                "the {} node layout is for linked-list OIT only, not {}",
                settings.node_layout, settings.technique
            )));
        }
        settings
            .technique
            .check_support(&ctx.adapter)
            .map_err(|missing| Error::Unsupported {
                adapter: ctx.info.name.clone(),
                technique: settings.technique.name().into(),
                missing,
            })?;
        let layouts = SceneLayouts::new(&ctx.device);
        let opaque_module = shader::OPAQUE_PROGRAM.module(ctx)?;
        let encode_module = shader::ENCODE_PROGRAM.module(ctx)?;
        ctx.scoped("creating the frame", || {
            let device = &ctx.device;
            let frame_uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame.uniforms"),
                contents: bytemuck::bytes_of(&FrameUniforms::default()),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("frame.bind_group"),
                layout: &layouts.frame,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_uniforms.as_entire_binding(),
                }],
            });
            let targets = Targets::new(
                device,
                settings.width,
                settings.height,
                settings.msaa,
                depth_stencil_format(ctx),
            );
            let opaque_pipelines = ScenePipeline {
                label: "frame.opaque.pipeline",
                module: &opaque_module,
                fragment_entry: "fs_opaque",
                extra_layouts: &[],
                targets: &[Some(HDR_FORMAT.into())],
                depth: Some(SceneDepth::TEST_AND_WRITE),
                samples: settings.msaa,
            }
            .variants(ctx, &layouts);
            let stencil_mask_pipelines = ScenePipeline {
                label: "frame.opaque.stencil_mask.pipeline",
                module: &opaque_module,
                fragment_entry: "fs_opaque",
                extra_layouts: &[],
                targets: &[Some(wgpu::ColorTargetState {
                    format: HDR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::empty(),
                })],
                depth: Some(SceneDepth::TEST),
                samples: settings.msaa,
            }
            .lazy_variants(&layouts);
            let (encode_pipeline, encode_bind_group) =
                encode_pipeline(ctx, &encode_module, &targets);
            let occlusion = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("frame.occlusion"),
                ty: wgpu::QueryType::Occlusion,
                count: 1,
            });
            let occlusion_resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame.occlusion.resolve"),
                size: 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (
                frame_uniforms,
                frame_bind_group,
                targets,
                opaque_pipelines,
                stencil_mask_pipelines,
                encode_pipeline,
                encode_bind_group,
                occlusion,
                occlusion_resolve,
            )
        })
        .and_then(
            |(
                frame_uniforms,
                frame_bind_group,
                targets,
                opaque_pipelines,
                stencil_mask_pipelines,
                encode_pipeline,
                encode_bind_group,
                occlusion,
                occlusion_resolve,
            )| {
                let technique = oit::create(ctx, &layouts, &targets, &settings)?;
                let gi = gi_frame(ctx, &layouts, &settings)?;
                Ok(Self {
                    settings,
                    layouts,
                    frame_uniforms,
                    frame_bind_group,
                    opaque_pipelines,
                    stencil_mask_pipelines,
                    encode_pipeline,
                    encode_bind_group,
                    targets,
                    technique,
                    occlusion,
                    occlusion_resolve,
                    timer: PassTimer::new(ctx),
                    readbacks: ReadbackRing::new("frame.stats.readback", STATS_FRAMES_IN_FLIGHT),
                    frames_submitted: 0,
                    technique_generation: 0,
                    gi,
                })
            },
        )
    }

    /// The settings this renderer was built with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Changes the GI settings and the output view, rebuilding only the GI passes (the targets,
    /// the transparency technique and its pools stay). Returns true when scenes uploaded before
    /// must be uploaded again with [`Self::upload`]: the new settings trace blocker triangles
    /// (mode shadowed or the grid view) and the old ones did not. On error nothing changes.
    pub fn set_gi(&mut self, ctx: &Context, gi: GiSettings, output: OutputView) -> Result<bool> {
        let settings = Settings {
            gi,
            output,
            ..self.settings.clone()
        };
        let frame = gi_frame(ctx, &self.layouts, &settings)?;
        let needed =
            |f: &Option<crate::gi::GiFrame>| f.as_ref().is_some_and(|g| g.needs_blockers());
        let reupload = needed(&frame) && !needed(&self.gi);
        self.gi = frame;
        self.settings = settings;
        Ok(reupload)
    }

    /// The bind group layouts scenes must be uploaded with.
    pub fn layouts(&self) -> &SceneLayouts {
        &self.layouts
    }

    /// Uploads `scene` for this renderer, with its blocker triangles when this renderer's GI
    /// traces them (mode shadowed or the grid view). A scene that moves is uploaded anew for
    /// each frame.
    pub fn upload(&self, ctx: &Context, scene: &lamina_core::scene::Scene) -> Result<GpuScene> {
        let mut gpu_scene = GpuScene::upload(ctx, &self.layouts, scene)?;
        if self.gi.as_ref().is_some_and(|gi| gi.needs_blockers()) {
            gpu_scene.blockers = Some(crate::gi::blockers::BlockerTriangles::from_scene(
                ctx, scene,
            )?);
        }
        Ok(gpu_scene)
    }

    /// Renders one frame and reads back the image and statistics (waiting for the GPU).
    pub fn render(
        &mut self,
        ctx: &Context,
        scene: &GpuScene,
        camera: &Camera,
    ) -> Result<FrameOutput> {
        let transparent_rect = self.prepare(ctx, scene, camera)?;
        let (width, height) = self.targets.size();
        let capture_lists = self.settings.capture_lists;
        let (image_copy, opaque_copy, occlusion_copy, stats_copy, timestamps) =
            ctx.scoped("recording the frame", || {
                let device = &ctx.device;
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame"),
                });
                let opaque_copy =
                    self.encode_scene(ctx, &mut encoder, scene, transparent_rect, capture_lists)?;
                encoder.resolve_query_set(&self.occlusion, 0..1, &self.occlusion_resolve, 0);
                let occlusion_copy =
                    crate::gpu::readback::staging_buffer(device, "frame.occlusion.readback", 8);
                encoder.copy_buffer_to_buffer(&self.occlusion_resolve, 0, &occlusion_copy, 0, 8);
                let stats_copy = self.technique.stats_buffer().map(|counters| {
                    let staging = crate::gpu::readback::staging_buffer(
                        device,
                        "frame.stats.readback",
                        counters.size(),
                    );
                    encoder.copy_buffer_to_buffer(counters, 0, &staging, 0, counters.size());
                    staging
                });
                self.encode_output(&mut encoder);
                let image_copy = TextureCopy::record(device, &mut encoder, &self.targets.output, 4);
                let timestamps = self.timer.resolve(device, &mut encoder);
                ctx.queue.submit([encoder.finish()]);
                Ok::<_, Error>((
                    image_copy,
                    opaque_copy,
                    occlusion_copy,
                    stats_copy,
                    timestamps,
                ))
            })??;
        let rgba8 = image_copy.read(ctx)?;
        let pass_ms = match &timestamps {
            Some(staging) => self.timer.read(ctx, staging)?,
            None => Vec::new(),
        };
        let occlusion_bytes = crate::gpu::readback::read_buffer(ctx, &occlusion_copy)?;
        let occluded_samples_passed =
            u64::from_le_bytes(occlusion_bytes[..8].try_into().unwrap_or([0; 8]));
        let counters = match &stats_copy {
            Some(staging) => crate::gpu::readback::read_buffer(ctx, staging)?,
            None => Vec::new(),
        };
        let stats = self.technique.decode_stats(&counters)?;
        // The lists are read before the pool grows: growing rebuilds the technique's buffers.
        let capture = match opaque_copy {
            Some(copy) => {
                let opaque = decode_rgba16f(&copy.read(ctx)?);
                let (heads, nodes) = self.technique.read_lists(ctx)?.ok_or_else(|| {
                    Error::InvalidSetting(format!(
                        "{} keeps no per-pixel lists to capture",
                        self.settings.technique
                    ))
                })?;
                Some(ListCapture {
                    heads,
                    nodes,
                    opaque,
                    samples: self.settings.msaa,
                })
            }
            None => None,
        };
        let (pool_grown_to, tiles_grown_to) = self.grow_pool(ctx, &stats)?;
        let gi_grid_grown_to = match &mut self.gi {
            Some(gi) => gi.grow_grid(ctx)?,
            None => None,
        };
        Ok(FrameOutput {
            width,
            height,
            rgba8,
            stats,
            occluded_samples_passed,
            capture,
            pass_ms,
            pool_grown_to,
            tiles_grown_to,
            gi_grid_grown_to,
        })
    }

    /// Records and submits one frame without reading anything back and without waiting for the
    /// GPU: the image stays in [`Self::output_texture`]; the frame's statistics are copied into
    /// a [`ReadbackRing`] and reach [`Self::poll_stats`] a few frames later (when
    /// [`STATS_FRAMES_IN_FLIGHT`] frames are already in flight, this one's are skipped). Returns
    /// the frame's number. Pool growth happens when the statistics arrive, so an overflowing
    /// frame is followed, a few frames later, by exact ones.
    pub fn submit(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<u64> {
        let transparent_rect = self.prepare(ctx, scene, camera)?;
        let frame = self.frames_submitted;
        ctx.scoped("recording the frame", || {
            let device = &ctx.device;
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
            self.encode_scene(ctx, &mut encoder, scene, transparent_rect, false)?;
            self.encode_output(&mut encoder);
            let counters = self.technique.stats_buffer().map(|b| (b, b.size()));
            let grid_counter = self
                .gi
                .as_ref()
                .and_then(|gi| gi.grid.as_ref())
                .map(|g| (g.counter_buffer(), g.counter_buffer().size()));
            let timestamps = self.timer.resolve_source(&mut encoder);
            let sources: Vec<(&wgpu::Buffer, u64)> = counters
                .into_iter()
                .chain(grid_counter)
                .chain(timestamps.as_ref().map(|&(b, bytes, _)| (b, bytes)))
                .collect();
            let pending = PendingFrame {
                frame,
                technique_generation: self.technique_generation,
                has_counters: counters.is_some(),
                has_grid_counter: grid_counter.is_some(),
                pass_labels: timestamps.map(|(_, _, labels)| labels).unwrap_or_default(),
            };
            self.readbacks
                .record(device, &mut encoder, &sources, pending);
            ctx.queue.submit([encoder.finish()]);
            self.readbacks.start_maps();
            Ok::<_, Error>(())
        })??;
        self.frames_submitted += 1;
        ctx.check_faults()?;
        Ok(frame)
    }

    /// The statistics of the newest submitted frame whose readback has arrived since the last
    /// call, without blocking (`None` when none has). Frames recorded by a technique since
    /// rebuilt (the pool grew) are dropped: their numbers describe a pool that is gone.
    pub fn poll_stats(&mut self, ctx: &Context) -> Result<Option<FrameReport>> {
        let mut newest = None;
        let mut grid_grown_to = None;
        for (pending, buffers) in self.readbacks.take_ready(&ctx.device)? {
            if pending.technique_generation != self.technique_generation {
                continue;
            }
            let mut buffers = buffers.into_iter();
            let counters = if pending.has_counters {
                buffers.next().unwrap_or_default()
            } else {
                Vec::new()
            };
            let stats = self.technique.decode_stats(&counters)?;
            let grid_counter = if pending.has_grid_counter {
                buffers.next()
            } else {
                None
            };
            let pass_ms = buffers
                .next()
                .map(|bytes| self.timer.decode(&bytes, &pending.pass_labels))
                .unwrap_or_default();
            let (pool_grown_to, tiles_grown_to) = self.grow_pool(ctx, &stats)?;
            if let (Some(gi), Some(bytes)) = (&mut self.gi, grid_counter) {
                grid_grown_to = gi.grow_grid_from(ctx, &bytes)?.or(grid_grown_to);
            }
            newest = Some(FrameReport {
                frame: pending.frame,
                latency_frames: self.frames_submitted - 1 - pending.frame,
                stats,
                pass_ms,
                pool_grown_to,
                tiles_grown_to,
                gi_grid_grown_to: grid_grown_to,
            });
        }
        Ok(newest)
    }

    /// The sRGB output image of the last frame ([`OUTPUT_FORMAT`], usable as a texture and a
    /// copy source), for callers that present it themselves.
    pub fn output_texture(&self) -> &wgpu::Texture {
        &self.targets.output
    }

    /// Frames whose statistics [`Self::submit`] skipped because too many were in flight.
    pub fn stats_frames_skipped(&self) -> u64 {
        self.readbacks.skipped()
    }

    /// Checks the scene against the settings, writes the frame uniforms and starts the pass
    /// timer; returns the screen rectangle the transparent meshes cover.
    fn prepare(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<[u32; 4]> {
        camera.validate()?;
        let technique = self.settings.technique;
        if scene.has_transparent_stencil_test() && !honours_stencil(technique) {
            return Err(Error::Unsupported {
                adapter: ctx.info.name.clone(),
                technique: format!("{technique} with stencil-tested transparent meshes"),
                missing: "a stencil test in this technique's transparent passes (linked-list, precalc, weighted-blended and unsorted have it; see docs/peers.md)".into(),
            });
        }
        if self.settings.node_layout == crate::ppll::NodeLayout::Compact12
            && technique == TechniqueKind::LinkedList
            && scene.has_non_over_blend()
        {
            return Err(Error::InvalidSetting(
                "the compact node layout (--nodes compact) has no room for a blend mode and \
                 supports only `over`; this scene has additive or multiply transparent \
                 materials: use --nodes full"
                    .into(),
            ));
        }
        let (width, height) = self.targets.size();
        let uniforms = frame_uniforms(camera, scene, width, height, self.technique_capacity());
        ctx.queue
            .write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));
        if let Some(gi) = &mut self.gi {
            gi.prepare(ctx, scene, camera)?;
        }
        self.timer.begin_frame();
        let view_proj = camera.view_projection(width as f32 / height as f32);
        Ok(scene.transparent_rect(&view_proj, width, height))
    }

    /// Records the passes that draw the scene into the HDR target: opaque, then transparency.
    /// With `capture_opaque`, also a copy of the opaque image (for [`ListCapture`]).
    fn encode_scene(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        transparent_rect: [u32; 4],
        capture_opaque: bool,
    ) -> Result<Option<TextureCopy>> {
        if let Some(gi) = &mut self.gi {
            gi.encode(ctx, encoder, scene, &self.frame_bind_group, &self.timer)?;
        }
        self.encode_opaque(ctx, encoder, scene);
        let opaque_copy = capture_opaque.then(|| {
            self.targets.resolve_samples(encoder);
            TextureCopy::record(&ctx.device, encoder, &self.targets.hdr, 8)
        });
        let inputs = PassInputs {
            scene,
            frame_bind_group: &self.frame_bind_group,
            targets: &self.targets,
            occlusion: &self.occlusion,
            timer: &self.timer,
            transparent_rect,
        };
        // The GI debug views show opaque geometry only (the grid view the heat map alone);
        // under MSAA they resolve here, as the technique would have.
        if self.settings.output == OutputView::Final {
            self.technique.encode(ctx, encoder, &inputs);
        } else if !self.gi.as_ref().is_some_and(|gi| {
            gi.encode_overlay(encoder, self.targets.scene_color_attachment(), &self.timer)
        }) {
            self.targets.resolve_samples(encoder);
        }
        Ok(opaque_copy)
    }

    /// After a frame whose fragments did not all fit in the pool (blended or dropped), grows the
    /// node pool geometrically (doubling until it holds what the frame asked for), never past the
    /// adapter's binding and buffer limits, by rebuilding the technique with the new capacity.
    /// Returns the new capacity, if any.
    fn grow_pool(
        &mut self,
        ctx: &Context,
        stats: &TransparencyStats,
    ) -> Result<(Option<u64>, Option<u32>)> {
        let adapter_max = crate::ppll::max_capacity_for(&ctx.limits(), self.settings.node_layout);
        let max = self
            .settings
            .pool_limit
            .map_or(adapter_max, |l| l.clamp(1, adapter_max));
        let has_pool = stats.capacity > 0;
        if !self.settings.pool_growth || !has_pool || stats.fragments_dropped == 0 {
            return Ok((None, None));
        }
        if stats.capacity >= max {
            return self.grow_tiles(ctx, stats).map(|tiles| (None, tiles));
        }
        // Paged allocation may leave part of each covered pixel's last page empty.
        let slots = u64::from(self.settings.width)
            * u64::from(self.settings.height)
            * u64::from(self.settings.msaa);
        let needed = self
            .settings
            .alloc
            .nodes_for(stats.fragments_requested, slots);
        let mut capacity = stats.capacity.max(1);
        while capacity < needed && capacity < max {
            capacity = capacity.saturating_mul(2);
        }
        let capacity = capacity.min(max);
        let settings = Settings {
            pool_fragments: Some(capacity),
            ..self.settings.clone()
        };
        self.technique = oit::create(ctx, &self.layouts, &self.targets, &settings)?;
        self.settings = settings;
        Ok((Some(capacity), None))
    }

    /// With the pool at its limit, splits linked-list's work into more screen tiles: enough
    /// that each would hold the frame's fragments if they were spread evenly, at least double
    /// the current number, at most [`MAX_TILES`] (and one per row).
    fn grow_tiles(&mut self, ctx: &Context, stats: &TransparencyStats) -> Result<Option<u32>> {
        let most = MAX_TILES.min(self.settings.height);
        if self.settings.technique != TechniqueKind::LinkedList || self.settings.tiles >= most {
            return Ok(None);
        }
        let even = stats.fragments_requested.div_ceil(stats.capacity.max(1));
        let tiles = (u64::from(self.settings.tiles) * 2)
            .max(even)
            .min(u64::from(most)) as u32;
        let settings = Settings {
            tiles,
            ..self.settings.clone()
        };
        self.technique = oit::create(ctx, &self.layouts, &self.targets, &settings)?;
        self.settings = settings;
        Ok(Some(tiles))
    }

    fn technique_capacity(&self) -> u64 {
        self.technique.capacity()
    }

    /// The opaque pass: clears colour, depth and stencil, draws the stencil writers (so every
    /// stencil test sees the finished mask), then the other opaque meshes.
    fn encode_opaque(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
    ) {
        // The GI debug views show their light on black.
        let background = match self.settings.output {
            OutputView::Final => scene.background,
            _ => [0.0; 3],
        };
        let [r, g, b] = background.map(f64::from);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame.opaque"),
            timestamp_writes: self.timer.render_pass("frame.opaque"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: self.targets.scene_color_view(),
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Store,
                }),
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        let visible = match &mut self.gi {
            Some(gi) => {
                if let Some(group) = gi.opaque_bind_group() {
                    pass.set_bind_group(2, group, &[]);
                }
                &mut gi.composite.pipelines
            }
            None => &mut self.opaque_pipelines,
        };
        draw_opaque_meshes(
            ctx,
            &mut pass,
            scene,
            visible,
            &mut self.stencil_mask_pipelines,
        );
    }

    fn encode_output(&self, encoder: &mut wgpu::CommandEncoder) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame.encode"),
            timestamp_writes: self.timer.render_pass("frame.encode"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.targets.output_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            ..Default::default()
        });
        pass.set_pipeline(&self.encode_pipeline);
        pass.set_bind_group(0, &self.encode_bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// Draws `scene`'s opaque meshes in the opaque pass's order: stencil writers first (so every
/// stencil test sees the finished mask), then the rest; invisible stencil writers with `mask`
/// (no colour), the others with `visible`. The caller has set every bind group but group 1.
pub fn draw_opaque_meshes(
    ctx: &Context,
    pass: &mut wgpu::RenderPass<'_>,
    scene: &GpuScene,
    visible: &mut MeshPipelines,
    mask: &mut MeshPipelines,
) {
    let mut bound = None;
    for mesh in scene.opaque_stencil_order() {
        let invisible = matches!(
            mesh.stencil,
            Some(Stencil::Write {
                invisible: true,
                ..
            })
        );
        let (stencil, reference) = SceneStencil::of(mesh.stencil);
        if bound != Some((invisible, stencil)) {
            let set = if invisible { &mut *mask } else { &mut *visible };
            pass.set_pipeline(set.get(ctx, stencil));
            bound = Some((invisible, stencil));
        }
        pass.set_stencil_reference(reference);
        mesh.draw(pass);
    }
}

/// The GI passes `settings` ask for: `None` with GI off (then only the final view exists).
fn gi_frame(
    ctx: &Context,
    layouts: &SceneLayouts,
    settings: &Settings,
) -> Result<Option<crate::gi::GiFrame>> {
    if settings.gi.mode == GiMode::Off {
        if settings.output != OutputView::Final {
            return Err(Error::InvalidSetting(format!(
                "the {} view shows GI light: it needs a GI mode other than off (indirect or shadowed)",
                settings.output
            )));
        }
        return Ok(None);
    }
    crate::gi::GiFrame::new(
        ctx,
        layouts,
        &settings.gi,
        settings.output,
        (settings.width, settings.height),
        settings.msaa,
    )
    .map(Some)
}

/// Checks the MSAA sample count against the formats and the technique.
fn check_msaa(ctx: &Context, settings: &Settings) -> Result<()> {
    let n = settings.msaa;
    let supported = |format: wgpu::TextureFormat| {
        let flags = ctx.adapter.get_texture_format_features(format).flags;
        [1, 2, 4, 8, 16]
            .into_iter()
            .filter(|&c| flags.sample_count_supported(c))
            .collect::<Vec<u32>>()
    };
    let depth_format = depth_stencil_format(ctx);
    let (hdr, depth) = (supported(HDR_FORMAT), supported(depth_format));
    if !hdr.contains(&n) || !depth.contains(&n) {
        let both: Vec<String> = hdr
            .iter()
            .filter(|c| depth.contains(c))
            .map(u32::to_string)
            .collect();
        return Err(Error::InvalidSetting(format!(
            "--msaa {n} is not supported for {HDR_FORMAT:?} colour with {depth_format:?} depth on '{}'; supported sample counts: {}",
            ctx.info.name,
            both.join(", ")
        )));
    }
    if n > 1 && !settings.technique.supports_msaa() {
        return Err(Error::Unsupported {
            adapter: ctx.info.name.clone(),
            technique: format!("{} with --msaa {n}", settings.technique),
            missing: "MSAA support in this technique (linked-list and unsorted have it)".into(),
        });
    }
    let sample_rate = settings.msaa_resolve == MsaaResolve::PerSample
        || settings.msaa_nodes == MsaaNodes::PerSample;
    let has_sample_rate = ctx
        .adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::MULTISAMPLED_SHADING);
    if n > 1 && settings.technique == TechniqueKind::LinkedList && sample_rate && !has_sample_rate {
        return Err(Error::Unsupported {
            adapter: ctx.info.name.clone(),
            technique: "linked-list with a per-sample MSAA resolve or per-sample nodes".into(),
            missing:
                "sample-rate shading (downlevel MULTISAMPLED_SHADING); use --resolve per-pixel"
                    .into(),
        });
    }
    if n > 1
        && settings.technique == TechniqueKind::LinkedList
        && settings.depth_test == DepthTest::Explicit
    {
        return Err(Error::InvalidSetting(
            "linked-list under MSAA needs the early depth test for per-sample coverage; drop --depth-test explicit".into(),
        ));
    }
    Ok(())
}

/// Builds the frame uniforms for `camera` at `width × height`.
fn frame_uniforms(
    camera: &Camera,
    scene: &GpuScene,
    width: u32,
    height: u32,
    capacity: u64,
) -> FrameUniforms {
    let mut lights = [GpuLight::default(); MAX_LIGHTS];
    for (slot, light) in lights.iter_mut().zip(&scene.lights) {
        *slot = *light;
    }
    FrameUniforms {
        view_proj: camera
            .view_projection(width as f32 / height as f32)
            .to_cols_array_2d(),
        eye: [camera.eye[0], camera.eye[1], camera.eye[2], 1.0],
        viewport: [
            width as f32,
            height as f32,
            scene.lights.len().min(MAX_LIGHTS) as f32,
            capacity as f32,
        ],
        ambient: [AMBIENT[0], AMBIENT[1], AMBIENT[2], 0.0],
        lights,
    }
}

/// How a scene-drawing pipeline uses the depth-stencil buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SceneDepth {
    /// The depth test.
    pub compare: wgpu::CompareFunction,
    /// Whether passing fragments write depth.
    pub write: bool,
    /// The attachment's format; `None`: the frame's depth-stencil buffer
    /// ([`depth_stencil_format`]).
    pub format: Option<wgpu::TextureFormat>,
    /// The stencil test and write ([`MeshPipelines`] builds the other variants).
    pub stencil: SceneStencil,
}

impl SceneDepth {
    /// Test `Less` against the frame's depth buffer without writing it (the transparent passes).
    pub const TEST: SceneDepth = SceneDepth {
        compare: wgpu::CompareFunction::Less,
        write: false,
        format: None,
        stencil: SceneStencil::Ignore,
    };
    /// Test `Less` and write (the opaque pass, peeling passes).
    pub const TEST_AND_WRITE: SceneDepth = SceneDepth {
        compare: wgpu::CompareFunction::Less,
        write: true,
        format: None,
        stencil: SceneStencil::Ignore,
    };
}

/// How a scene-drawing pipeline uses the stencil aspect (see [`Stencil`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SceneStencil {
    /// No stencil test, no stencil write.
    #[default]
    Ignore,
    /// Always passes; writes the stencil reference where the depth test passes (stencil
    /// writers, in the opaque pass only).
    Replace,
    /// Passes where the stencil compares to the reference as given; writes nothing.
    Test(StencilTest),
}

impl SceneStencil {
    /// The variant and stencil reference a mesh with material stencil use `stencil` draws with.
    pub fn of(stencil: Option<Stencil>) -> (Self, u32) {
        match stencil {
            None => (Self::Ignore, 0),
            Some(Stencil::Write { reference, .. }) => (Self::Replace, u32::from(reference)),
            // Testers draw as in a pass without stencil where the pass cannot test (see
            // `MeshPipelines::draw`); the renderer rejects such scenes before they get there.
            Some(Stencil::Test { test, reference }) => (Self::Test(test), u32::from(reference)),
        }
    }

    /// The wgpu stencil state, the same for front and back faces (scene pipelines do not cull).
    pub fn state(self) -> wgpu::StencilState {
        let face = |compare, pass_op| wgpu::StencilFaceState {
            compare,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op: wgpu::StencilOperation::Keep,
            pass_op,
        };
        let (compare, pass_op, write_mask) = match self {
            Self::Ignore => return wgpu::StencilState::default(),
            Self::Replace => (
                wgpu::CompareFunction::Always,
                wgpu::StencilOperation::Replace,
                0xff,
            ),
            Self::Test(StencilTest::Equal) => (
                wgpu::CompareFunction::Equal,
                wgpu::StencilOperation::Keep,
                0,
            ),
            Self::Test(StencilTest::NotEqual) => (
                wgpu::CompareFunction::NotEqual,
                wgpu::StencilOperation::Keep,
                0,
            ),
        };
        wgpu::StencilState {
            front: face(compare, pass_op),
            back: face(compare, pass_op),
            read_mask: 0xff,
            write_mask,
        }
    }
}

/// True when `technique`'s transparent passes test the stencil: the others reject scenes whose
/// transparent meshes test it (see `docs/peers.md`).
pub fn honours_stencil(technique: TechniqueKind) -> bool {
    matches!(
        technique,
        TechniqueKind::LinkedList
            | TechniqueKind::Precalc
            | TechniqueKind::WeightedBlended
            | TechniqueKind::Unsorted
    )
}

/// A pipeline that draws scene meshes with `vs_main` from `common.wgsl`: bind groups 0 (frame)
/// and 1 (draw) from [`SceneLayouts`], then `extra_layouts`; no culling, since transparent
/// surfaces show both sides.
pub struct ScenePipeline<'a> {
    /// Debug label.
    pub label: &'a str,
    /// A module composed with `common.wgsl`.
    pub module: &'a wgpu::ShaderModule,
    /// Fragment entry point.
    pub fragment_entry: &'a str,
    /// Bind group layouts from group 2 on.
    pub extra_layouts: &'a [&'a wgpu::BindGroupLayout],
    /// Colour targets (may be empty).
    pub targets: &'a [Option<wgpu::ColorTargetState>],
    /// Depth and stencil use, or `None` for passes without a depth-stencil attachment.
    pub depth: Option<SceneDepth>,
    /// MSAA samples of the pass's attachments.
    pub samples: u32,
}

impl ScenePipeline<'_> {
    /// The pipeline, from `ctx`'s cache when one with the same label, entry point, targets,
    /// depth use and sample count was built before.
    pub fn build(&self, ctx: &Context, layouts: &SceneLayouts) -> wgpu::RenderPipeline {
        let format = self
            .depth
            .map(|d| d.format.unwrap_or_else(|| depth_stencil_format(ctx)));
        let key = format!(
            "scene|{}|{}|{}|{:?}|{:?}|{:?}|{}",
            self.label,
            self.fragment_entry,
            self.samples,
            self.depth,
            format,
            self.targets,
            self.extra_layouts.len()
        );
        ctx.render_pipeline(key, || self.create(&ctx.device, layouts, format))
    }

    /// The pipeline in its stencil variants: this one ([`SceneStencil::Ignore`] unless `depth`
    /// says otherwise) is built now, the others when a mesh first needs them.
    pub fn variants(&self, ctx: &Context, layouts: &SceneLayouts) -> MeshPipelines {
        let mut set = self.lazy_variants(layouts);
        set.get(ctx, self.depth.map_or(SceneStencil::Ignore, |d| d.stencil));
        set
    }

    /// [`Self::variants`] without building any pipeline yet (for pipelines that most frames
    /// never need).
    pub fn lazy_variants(&self, layouts: &SceneLayouts) -> MeshPipelines {
        MeshPipelines {
            label: self.label.to_owned(),
            module: self.module.clone(),
            fragment_entry: self.fragment_entry.to_owned(),
            extra_layouts: self.extra_layouts.iter().map(|&l| l.clone()).collect(),
            targets: self.targets.to_vec(),
            depth: self.depth,
            samples: self.samples,
            layouts: SceneLayouts {
                frame: layouts.frame.clone(),
                draw: layouts.draw.clone(),
            },
            built: Vec::new(),
        }
    }

    fn create(
        &self,
        device: &wgpu::Device,
        layouts: &SceneLayouts,
        format: Option<wgpu::TextureFormat>,
    ) -> wgpu::RenderPipeline {
        let mut groups: Vec<Option<&wgpu::BindGroupLayout>> =
            vec![Some(&layouts.frame), Some(&layouts.draw)];
        groups.extend(self.extra_layouts.iter().map(|&l| Some(l)));
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(self.label),
            bind_group_layouts: &groups,
            immediate_size: 0,
        });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(SceneLayouts::vertex_layout())],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: self
                .depth
                .zip(format)
                .map(|(d, format)| wgpu::DepthStencilState {
                    format,
                    depth_write_enabled: Some(d.write),
                    depth_compare: Some(d.compare),
                    stencil: d.stencil.state(),
                    bias: Default::default(),
                }),
            multisample: wgpu::MultisampleState {
                count: self.samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: self.module,
                entry_point: Some(self.fragment_entry),
                compilation_options: Default::default(),
                targets: self.targets,
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// One [`ScenePipeline`] in each stencil variant ([`SceneStencil`]) the meshes drawn with it
/// need, each built on first use (from `ctx`'s pipeline cache). Techniques draw their
/// transparent meshes through [`Self::draw`], which honours each mesh's stencil test.
pub struct MeshPipelines {
    label: String,
    module: wgpu::ShaderModule,
    fragment_entry: String,
    extra_layouts: Vec<wgpu::BindGroupLayout>,
    targets: Vec<Option<wgpu::ColorTargetState>>,
    depth: Option<SceneDepth>,
    samples: u32,
    layouts: SceneLayouts,
    built: Vec<(SceneStencil, wgpu::RenderPipeline)>,
}

impl MeshPipelines {
    /// The variant for `stencil`, built now if it was not before. Without a depth-stencil
    /// attachment (`depth: None`) there is one variant, which ignores the stencil.
    pub fn get(&mut self, ctx: &Context, stencil: SceneStencil) -> &wgpu::RenderPipeline {
        let stencil = if self.depth.is_some() {
            stencil
        } else {
            SceneStencil::Ignore
        };
        let index = match self.built.iter().position(|(s, _)| *s == stencil) {
            Some(i) => i,
            None => {
                let extra: Vec<&wgpu::BindGroupLayout> = self.extra_layouts.iter().collect();
                let pipeline = ScenePipeline {
                    label: &self.label,
                    module: &self.module,
                    fragment_entry: &self.fragment_entry,
                    extra_layouts: &extra,
                    targets: &self.targets,
                    depth: self.depth.map(|d| SceneDepth { stencil, ..d }),
                    samples: self.samples,
                }
                .build(ctx, &self.layouts);
                self.built.push((stencil, pipeline));
                self.built.len() - 1
            }
        };
        &self.built[index].1
    }

    /// Draws `meshes` in order, each with the variant its stencil use needs and its stencil
    /// reference set; the caller has set every bind group but group 1 (the mesh's own). In a
    /// pass whose depth-stencil attachment is read-only, only [`SceneStencil::Ignore`] and
    /// [`SceneStencil::Test`] meshes may be drawn (stencil writers are opaque).
    pub fn draw<'m>(
        &mut self,
        ctx: &Context,
        pass: &mut wgpu::RenderPass<'_>,
        meshes: impl IntoIterator<Item = &'m GpuMesh>,
    ) {
        let mut bound = None;
        for mesh in meshes {
            let (stencil, reference) = SceneStencil::of(mesh.stencil);
            if bound != Some(stencil) {
                pass.set_pipeline(self.get(ctx, stencil));
                bound = Some(stencil);
            }
            pass.set_stencil_reference(reference);
            mesh.draw(pass);
        }
    }
}

/// Records a full-screen pass with one bind group into the scene colour target (loaded, and
/// under MSAA resolved into `hdr` at the end), scissored to the transparent geometry.
pub fn fullscreen_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: &'static str,
    inputs: &PassInputs<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let attachment = inputs.targets.scene_color_attachment();
    fullscreen_pass_into(encoder, label, inputs, attachment, pipeline, bind_group);
}

/// [`fullscreen_pass`] into an explicit colour attachment.
pub fn fullscreen_pass_into(
    encoder: &mut wgpu::CommandEncoder,
    label: &'static str,
    inputs: &PassInputs<'_>,
    attachment: wgpu::RenderPassColorAttachment<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        timestamp_writes: inputs.timer.render_pass(label),
        color_attachments: &[Some(attachment)],
        ..Default::default()
    });
    if inputs.scissor(&mut pass) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// A single-sample full-screen pipeline: `vs_fullscreen` plus `fragment_entry`, with the given
/// layout, from `ctx`'s pipeline cache when built before under the same label.
pub fn fullscreen_pipeline(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    fragment_entry: &str,
    bind_group_layouts: &[Option<&wgpu::BindGroupLayout>],
    target: wgpu::ColorTargetState,
    label: &str,
) -> wgpu::RenderPipeline {
    fullscreen_pipeline_samples(
        ctx,
        module,
        fragment_entry,
        bind_group_layouts,
        target,
        label,
        1,
    )
}

/// [`fullscreen_pipeline`] for a target of `samples` samples.
pub fn fullscreen_pipeline_samples(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    fragment_entry: &str,
    bind_group_layouts: &[Option<&wgpu::BindGroupLayout>],
    target: wgpu::ColorTargetState,
    label: &str,
    samples: u32,
) -> wgpu::RenderPipeline {
    let key = format!(
        "fullscreen|{label}|{fragment_entry}|{samples}|{target:?}|{}",
        bind_group_layouts.len()
    );
    ctx.render_pipeline(key, || {
        create_fullscreen_pipeline(
            &ctx.device,
            module,
            fragment_entry,
            bind_group_layouts,
            target,
            label,
            samples,
        )
    })
}

fn create_fullscreen_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    fragment_entry: &str,
    bind_group_layouts: &[Option<&wgpu::BindGroupLayout>],
    target: wgpu::ColorTargetState,
    label: &str,
    samples: u32,
) -> wgpu::RenderPipeline {
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts,
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState {
            count: samples,
            ..Default::default()
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment_entry),
            compilation_options: Default::default(),
            targets: &[Some(target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn encode_pipeline(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    targets: &Targets,
) -> (wgpu::RenderPipeline, wgpu::BindGroup) {
    let device = &ctx.device;
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("frame.encode.layout"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        }],
    });
    let pipeline = fullscreen_pipeline(
        ctx,
        module,
        "fs_encode",
        &[Some(&layout)],
        OUTPUT_FORMAT.into(),
        "frame.encode.pipeline",
    );
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("frame.encode.bind_group"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::TextureView(&targets.hdr_view),
        }],
    });
    (pipeline, bind_group)
}

/// Decodes tightly packed `Rgba16Float` texels to linear RGB.
fn decode_rgba16f(bytes: &[u8]) -> Vec<[f32; 3]> {
    bytes
        .chunks_exact(8)
        .map(|t| {
            let half =
                |i: usize| lamina_core::color::f16_to_f32(u16::from_le_bytes([t[i], t[i + 1]]));
            [half(0), half(2), half(4)]
        })
        .collect()
}
