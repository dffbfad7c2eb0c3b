//! The renderer: what it holds, how it is built and how scenes are uploaded for it.

use super::output::{PendingFrame, STATS_FRAMES_IN_FLIGHT};
use super::passes::encode_pipeline;
use super::settings::{check_msaa, Settings};
use crate::gpu::profiler::PassTimer;
use crate::gpu::readback_ring::ReadbackRing;
use crate::gpu::Context;
use crate::oit::{self, TechniqueKind, Transparency};
use crate::raster::formats::{depth_stencil_format, HDR_FORMAT};
use crate::raster::scene::{GpuScene, SceneLayouts};
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::raster::targets::Targets;
use crate::shaders;
use crate::{Error, Result};
use lamina_core::gi::{GiMode, GiSettings, OutputView};
use lamina_core::layout::FrameUniforms;
use wgpu::util::DeviceExt;

/// Renders scenes at one size with one technique.
pub struct Renderer {
    pub(super) settings: Settings,
    pub(super) layouts: SceneLayouts,
    pub(super) frame_uniforms: wgpu::Buffer,
    /// The frame uniforms and the glass probes: the GI frame's, or [`Self::unlit_probes`].
    pub(super) frame_bind_group: wgpu::BindGroup,
    /// Glass probes that hold no light, for frames without GI.
    pub(super) unlit_probes: crate::raster::glass_probes::ProbeResources,
    /// The opaque pass's pipelines (stencil writers that are visible draw with them too).
    pub(super) opaque_pipelines: MeshPipelines,
    /// The opaque pass's pipelines for invisible stencil writers: no colour, no depth writes.
    pub(super) stencil_mask_pipelines: MeshPipelines,
    pub(super) encode_pipeline: wgpu::RenderPipeline,
    pub(super) encode_bind_group: wgpu::BindGroup,
    pub(super) targets: Targets,
    pub(super) technique: Box<dyn Transparency>,
    pub(super) occlusion: wgpu::QuerySet,
    pub(super) occlusion_resolve: wgpu::Buffer,
    pub(super) timer: PassTimer,
    /// Counters and timestamps of submitted frames on their way back.
    pub(super) readbacks: ReadbackRing<PendingFrame>,
    /// Frames recorded with [`Self::submit`].
    pub(super) frames_submitted: u64,
    /// Incremented each time the technique is rebuilt (pool or tile growth).
    pub(super) technique_generation: u64,
    /// The GI passes, when [`Settings::gi`] has a mode other than off.
    pub(super) gi: Option<crate::gi::GiFrame>,
    /// The blocker proxies of the meshes uploaded so far, so that uploading the same meshes
    /// again (an animated scene, each frame) does not simplify them again.
    pub(super) proxy_cache: std::sync::Mutex<lamina_core::scene::proxy::ProxyCache>,
}

impl Renderer {
    /// Checks `settings` against the adapter and builds targets, pipelines and the technique.
    pub fn new(ctx: &Context, settings: Settings) -> Result<Self> {
        ctx.check_size(settings.width, settings.height)?;
        check_msaa(ctx, &settings)?;
        if settings.alloc != crate::ppll::Alloc::Atomic
            && settings.technique != TechniqueKind::LinkedList
        {
            return Err(Error::invalid(
                crate::error::Setting::Alloc,
                format!(
                    "the {} node allocation is for linked-list OIT only, not {}",
                    settings.alloc, settings.technique
                ),
            ));
        }
        if settings.node_layout != crate::ppll::NodeLayout::Full16
            && settings.technique != TechniqueKind::LinkedList
        {
            return Err(Error::invalid(
                crate::error::Setting::NodeLayout,
                format!(
                    "the {} node layout is for linked-list OIT only, not {}",
                    settings.node_layout, settings.technique
                ),
            ));
        }
        settings.technique.check_support(&ctx.adapter)?;
        crate::gi::support::check_support(&ctx.adapter, settings.gi.mode)?;
        let layouts = SceneLayouts::new(&ctx.device);
        let opaque_module = shaders::program("renderer.opaque", &[])?.module(ctx)?;
        let encode_module = shaders::program("renderer.encode", &[])?.module(ctx)?;
        ctx.scoped("creating the frame", || {
            let device = &ctx.device;
            let frame_uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("frame.uniforms"),
                contents: bytemuck::bytes_of(&FrameUniforms::default()),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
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
            // The technique and the GI passes scope their own work (nested error scopes).
            let technique = oit::create(ctx, &layouts, &targets, &settings.oit_config())?;
            let gi = gi_frame(ctx, &layouts, &settings)?;
            let unlit_probes = crate::raster::glass_probes::unlit_probes(device);
            let frame_bind_group = frame_bind_group(
                device,
                &layouts,
                &frame_uniforms,
                gi.as_ref(),
                &unlit_probes,
            );
            Ok(Self {
                settings,
                layouts,
                frame_uniforms,
                frame_bind_group,
                unlit_probes,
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
                proxy_cache: Default::default(),
            })
        })?
    }

    /// True when this renderer's technique waits for the GPU inside a frame (depth peeling and
    /// dual depth peeling read an occlusion query after each peel), so that
    /// [`Self::submit`] is not wait-free; false for every other technique.
    pub fn waits_mid_frame(&self) -> bool {
        self.settings.technique.waits_mid_frame()
    }

    /// The settings this renderer was built with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Changes the GI settings and the output view, rebuilding only the GI passes (the targets,
    /// the transparency technique and its pools stay). Returns true when scenes uploaded before
    /// must be uploaded again with [`Self::upload`]: the new settings trace blocker triangles
    /// (mode shadowed or the grid view) and the old ones did not, or they have another blocker
    /// budget, or [`GiSettings::transparent_light`] changed. On error nothing changes.
    pub fn set_gi(&mut self, ctx: &Context, gi: GiSettings, output: OutputView) -> Result<bool> {
        let settings = Settings {
            gi,
            output,
            ..self.settings.clone()
        };
        let frame = gi_frame(ctx, &self.layouts, &settings)?;
        let needed =
            |f: &Option<crate::gi::GiFrame>| f.as_ref().is_some_and(|g| g.needs_blockers());
        let reupload = (needed(&frame)
            && (!needed(&self.gi) || gi.blocker_budget != self.settings.gi.blocker_budget))
            || gi.transparent_light != self.settings.gi.transparent_light;
        self.gi = frame;
        self.settings = settings;
        self.frame_bind_group = frame_bind_group(
            &ctx.device,
            &self.layouts,
            &self.frame_uniforms,
            self.gi.as_ref(),
            &self.unlit_probes,
        );
        Ok(reupload)
    }

    /// The GI passes, when GI is on (for inspection: their targets and the glass probes).
    pub fn gi(&self) -> Option<&crate::gi::GiFrame> {
        self.gi.as_ref()
    }

    /// The bind group layouts scenes must be uploaded with.
    pub fn layouts(&self) -> &SceneLayouts {
        &self.layouts
    }

    /// Uploads `scene` for this renderer. With GI on, where the frame traces blockers or the
    /// scene has light filters, its blocker proxies are built under
    /// [`GiSettings::blocker_budget`] (`raster::opaque_triangles::blocker_proxies`), simplified
    /// only where a mesh's triangles changed since an earlier upload: the light filters over
    /// their share get their proxy as their light proxy (the transmittance maps draw it), and
    /// where this renderer's GI traces blockers (mode shadowed or the grid view) the proxies
    /// are uploaded as the blocker triangles. A scene that moves is uploaded anew for each
    /// frame.
    pub fn upload(&self, ctx: &Context, scene: &lamina_core::scene::Scene) -> Result<GpuScene> {
        use crate::raster::opaque_triangles::{
            blocker_places, blocker_proxies, proxy_transmittances, BlockerTriangles,
        };
        let mut gpu_scene = GpuScene::upload(ctx, &self.layouts, scene)?;
        let filters = self.settings.gi.transparent_light;
        gpu_scene.transparent_light = filters;
        let Some(gi) = &self.gi else {
            return Ok(gpu_scene);
        };
        // The proxies serve the blocker grid and the light filters; a frame with neither
        // simplifies nothing.
        if !gi.needs_blockers() && gpu_scene.light_filters().next().is_none() {
            return Ok(gpu_scene);
        }
        let proxies = {
            let mut cache = self
                .proxy_cache
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let proxies =
                blocker_proxies(scene, self.settings.gi.blocker_budget, filters, &mut cache);
            for (k, i) in blocker_places(scene, filters).enumerate() {
                let mesh = &mut gpu_scene.meshes[i];
                if let (true, Some(indices)) = (mesh.filters_light(), cache.simplified_indices(k)) {
                    mesh.set_light_proxy(&ctx.device, indices);
                }
            }
            proxies
        };
        if gi.needs_blockers() {
            let transmittances = proxy_transmittances(scene, filters, &proxies);
            gpu_scene.blockers = Some(BlockerTriangles::from_proxies(
                ctx,
                &proxies,
                &transmittances,
            )?);
        }
        Ok(gpu_scene)
    }

    /// Blocker meshes simplified by [`Self::upload`] since this renderer was made (a scene
    /// uploaded again with the same meshes adds none).
    pub fn proxy_simplifications(&self) -> u64 {
        self.proxy_cache
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .simplifications()
    }

    /// The sRGB output image of the last frame ([`OUTPUT_FORMAT`](crate::raster::formats::OUTPUT_FORMAT), usable as a texture and a
    /// copy source), for callers that present it themselves.
    pub fn output_texture(&self) -> &wgpu::Texture {
        &self.targets.output
    }

    /// Frames whose statistics [`Self::submit`] skipped because too many were in flight.
    pub fn stats_frames_skipped(&self) -> u64 {
        self.readbacks.skipped()
    }

    pub(super) fn technique_capacity(&self) -> u64 {
        self.technique.capacity()
    }
}

/// The frame group over `uniforms` and the glass probes of `gi`, or `unlit` without GI.
fn frame_bind_group(
    device: &wgpu::Device,
    layouts: &SceneLayouts,
    uniforms: &wgpu::Buffer,
    gi: Option<&crate::gi::GiFrame>,
    unlit: &crate::raster::glass_probes::ProbeResources,
) -> wgpu::BindGroup {
    let probes = gi.map_or(unlit, |gi| &gi.glass_light.probes);
    layouts.frame_group(device, "frame.bind_group", uniforms, probes)
}

/// The GI passes `settings` ask for: `None` with GI off (then only the final view exists).
pub(super) fn gi_frame(
    ctx: &Context,
    layouts: &SceneLayouts,
    settings: &Settings,
) -> Result<Option<crate::gi::GiFrame>> {
    if settings.gi.mode == GiMode::Off {
        if settings.output != OutputView::Final {
            return Err(Error::invalid(crate::error::Setting::OutputView, format!(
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

impl Context {
    /// Opens a device on the adapter named `name` (or by `LAMINA_ADAPTER`), else on the best
    /// adapter that runs linked-list OIT (see [`Context::with_requirements`]).
    pub fn new(name: Option<&str>) -> Result<Self> {
        Context::with_requirements(name, &TechniqueKind::LinkedList.requirements())
    }
}
