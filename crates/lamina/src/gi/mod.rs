//! One-bounce indirect illumination with indirect shadows (Yang & McKee, "Real-Time OIT and
//! Indirect Illumination using Direct3D 11", SIGGRAPH 2010 Advances course; Gruen, "Real-Time
//! One-Bounce Indirect Illumination and Shadows using Ray Tracing", GPU Pro 2; Dachsbacher &
//! Stamminger, "Reflective Shadow Maps", I3D 2005).
//!
//! The passes, in frame order, each in its own module with `new`, `resize` and `encode`:
//!
//! 1. `gbuffer`: world position, eye-facing normal and albedo of the opaque surfaces;
//! 2. `rsm`: one reflective shadow map per light (position, normal, flux, depth), the depth
//!    doubling as the direct shadow map;
//! 3. `gather`: at `frame / gather_divisor`, each pixel sums the dithered 1-in-`N²` subset of
//!    its `K × K` RSM kernel (the VPL term of [`lamina_core::gi`]);
//! 4. `grid` and `trace` (indirect shadows): blocker triangles binned into a `G³` grid of
//!    per-cell linked lists, rays toward kernel texels, the light they find blocked and the
//!    unshadowed luminance of the same rays;
//! 5. `upsample`: a joint bilateral upsample over the `N × N` dither neighbourhood (of the
//!    gather, and of the trace's two sums alike);
//! 6. `composite`: the opaque pass shades direct light with shadows from the RSM depth and adds
//!    the upsampled indirect light at its pixel less its blocked fraction, so MSAA and stencil
//!    keep working unchanged.
//!
//! # Conventions shared by the passes
//!
//! - Transparent meshes are in none of the GI passes; unlit meshes reflect (albedo = base
//!   colour) and block but receive no light.
//! - The gather and the blocked light carry the VPL sum **without the receiver's albedo**:
//!   `(1/π) Σ Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)` (times `N²` for the dithered subset,
//!   each ray weighted by its stratum's texel count). The composite multiplies by the
//!   receiver's full-resolution albedo, so texture detail survives the low-resolution passes.
//! - The indirect shadow is a blocked *fraction*, not a subtraction: Gruen (GPU Pro 2) and Yang
//!   & McKee subtract the blocked light from the gathered light, clamped at zero, which with
//!   few rays over a large kernel throws away over-estimates and keeps the leak where the rays
//!   miss. We deviate, for variance: with `B` the upsampled blocked light of the rays and `A`
//!   the upsampled unshadowed luminance of the same rays, `f = clamp(Y(B) / A, 0, 1)` (0 where
//!   `A = 0`, `Y` the Rec. 709 luminance), the shadowed light is `albedo × indirect × (1 − f)`
//!   and the `blocked` view `albedo × indirect × f`; they add up to the unshadowed light
//!   exactly and neither is negative ([`composite`]).
//!
//! # Texture formats (fixed; every GI pass codes against them)
//!
//! - `gbuffer.position`: `Rgba32Float`, full frame size; xyz world position, w = 1 where an
//!   opaque surface covers the pixel centre, 0 on the background.
//! - `gbuffer.normal`: `Rgba16Float`; xyz unit normal flipped to face the eye (as `shade()`
//!   does), w unused.
//! - `gbuffer.albedo`: `Rgba16Float`; rgb linear albedo, a = 1 for a lit receiver, 0 unlit.
//! - The RSM, one array layer per light, `rsm_size²`: `rsm.position` `Rgba32Float` (w = 1
//!   where a surface was drawn), `rsm.normal` `Rgba16Float` (the surface normal flipped toward
//!   the light), `rsm.flux` `Rgba16Float` (rgb flux `Φ`), `rsm.depth` `Depth32Float`.
//! - `lights`: a storage buffer of [`lamina_core::layout::GpuRsmLight`], one per light; light
//!   `i` is RSM layer `i`.
//! - `blocked` (written by the indirect shadow at `frame / shadow_divisor`): `Rgba16Float`, rgb
//!   the blocked VPL sum of the rays, a the luminance of the VPL sum of all the same rays, both
//!   without the receiver's albedo (see above), never negative; upsampled channel by channel.
//! - A low-resolution pass at `frame / divisor` has `ceil(width / divisor) × ceil(height /
//!   divisor)` pixels ([`lowres_size`]); its pixel `g` stands for the full-resolution pixel
//!   `min(g·divisor + divisor/2, size − 1)` (`lowres.wgsl`, [`gather::LOWRES`]), whose
//!   G-buffer texels are its receiver, and its dither position is `g`.

pub mod blockers;
pub mod composite;
pub mod gather;
pub mod gbuffer;
pub mod grid;
pub mod grid_view;
pub mod reference;
pub mod rsm;
pub mod trace;
pub mod upsample;

use lamina_core::gi::{GiMode, GiSettings, OutputView};

use crate::gpu::profiler::PassTimer;
use crate::gpu::Context;
use crate::gpu_scene::{GpuScene, SceneLayouts};
use crate::{Error, Result};
use lamina_core::scene::Camera;

/// The G-buffer position format.
pub const GBUFFER_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The G-buffer normal format.
pub const GBUFFER_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The G-buffer albedo format.
pub const GBUFFER_ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM position format.
pub const RSM_POSITION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The RSM normal format.
pub const RSM_NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM flux format.
pub const RSM_FLUX_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The RSM depth (direct shadow map) format.
pub const RSM_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The gather, blocked and upsampled indirect light format.
pub const LIGHT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// What the GI passes of one frame read: the G-buffer, the RSMs and the light projections.
/// Views are `D2` (G-buffer) and `D2Array` (RSM, one layer per light).
pub struct GiResources<'a> {
    /// `gbuffer.position` (`Rgba32Float`, full frame size).
    pub gbuffer_position: &'a wgpu::TextureView,
    /// `gbuffer.normal` (`Rgba16Float`).
    pub gbuffer_normal: &'a wgpu::TextureView,
    /// `gbuffer.albedo` (`Rgba16Float`).
    pub gbuffer_albedo: &'a wgpu::TextureView,
    /// `rsm.position` (`Rgba32Float`, `D2Array`).
    pub rsm_position: &'a wgpu::TextureView,
    /// `rsm.normal` (`Rgba16Float`, `D2Array`).
    pub rsm_normal: &'a wgpu::TextureView,
    /// `rsm.flux` (`Rgba16Float`, `D2Array`).
    pub rsm_flux: &'a wgpu::TextureView,
    /// `rsm.depth` (`Depth32Float`, `D2Array`, depth aspect).
    pub rsm_depth: &'a wgpu::TextureView,
    /// `array<GpuRsmLight>`, one per light (storage, read-only).
    pub lights: &'a wgpu::Buffer,
    /// Lights in `lights` (and RSM layers in use).
    pub light_count: u32,
    /// The frame's GI settings.
    pub settings: &'a GiSettings,
    /// Full frame width in pixels.
    pub width: u32,
    /// Full frame height in pixels.
    pub height: u32,
    /// The frame's timestamp scopes.
    pub timer: &'a PassTimer,
}

/// The bounds `(min, max)` of the scene's opaque meshes (the RSM reflectors and the blockers),
/// which every light projection is fitted to; `None` without opaque meshes.
pub fn opaque_bounds(scene: &GpuScene) -> Option<([f32; 3], [f32; 3])> {
    scene
        .opaque()
        .map(|m| m.bounds)
        .reduce(|(a0, a1), (b0, b1)| {
            (
                std::array::from_fn(|k| a0[k].min(b0[k])),
                std::array::from_fn(|k| a1[k].max(b1[k])),
            )
        })
}

/// The size of a pass run at `width × height` divided by `divisor` (rounded up).
pub fn lowres_size(width: u32, height: u32, divisor: u32) -> (u32, u32) {
    let d = divisor.max(1);
    (width.div_ceil(d), height.div_ceil(d))
}

/// Bind group layout entries of the GI compute passes.
pub mod compute_layout_entry {
    fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
        wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        }
    }

    /// A uniform buffer.
    pub fn uniform(binding: u32) -> wgpu::BindGroupLayoutEntry {
        crate::gpu::binding::uniform(binding, wgpu::ShaderStages::COMPUTE)
    }

    /// A pass's parameters: a read-only storage buffer, not a uniform buffer. Lavapipe (Mesa
    /// 22.3) specialises a large shader on the uniforms its loop bounds and branch conditions
    /// read at fixed offsets, rebuilds it whenever the bind group is set and never frees the
    /// old build (see [`super::rsm`]); storage buffers are never inlined. Pair with
    /// [`super::params_buffer`].
    pub fn params(binding: u32) -> wgpu::BindGroupLayoutEntry {
        storage(binding)
    }

    /// A read-only storage buffer.
    pub fn storage(binding: u32) -> wgpu::BindGroupLayoutEntry {
        crate::gpu::binding::buffer(
            binding,
            wgpu::ShaderStages::COMPUTE,
            wgpu::BufferBindingType::Storage { read_only: true },
        )
    }

    /// An unfilterable float texture read with `textureLoad`.
    pub fn texture(
        binding: u32,
        dimension: wgpu::TextureViewDimension,
    ) -> wgpu::BindGroupLayoutEntry {
        entry(
            binding,
            wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: dimension,
                multisampled: false,
            },
        )
    }

    /// A write-only 2D storage texture.
    pub fn storage_texture(
        binding: u32,
        format: wgpu::TextureFormat,
    ) -> wgpu::BindGroupLayoutEntry {
        entry(
            binding,
            wgpu::BindingType::StorageTexture {
                access: wgpu::StorageTextureAccess::WriteOnly,
                format,
                view_dimension: wgpu::TextureViewDimension::D2,
            },
        )
    }
}

/// The buffer of a pass's parameters, `size` bytes, written with `Queue::write_buffer` and bound
/// with [`compute_layout_entry::params`] (`var<storage, read>` in the WGSL).
pub fn params_buffer(device: &wgpu::Device, label: &str, size: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: size as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A compute pipeline of one bind group, from `ctx`'s cache when built before under `label`.
pub fn compute_pipeline(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    entry: &str,
    layout: &wgpu::BindGroupLayout,
    label: &str,
) -> wgpu::ComputePipeline {
    ctx.compute_pipeline(format!("{label}|{entry}"), || {
        let pipeline_layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: &[Some(layout)],
                immediate_size: 0,
            });
        ctx.device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
    })
}

/// The WGSL the passes over a receiver's RSM kernel (the gather and the indirect shadow)
/// share: their parameters, the G-buffer, RSM and light bindings at group 0 bindings 0–6,
/// `kernel_centre` (the receiver's RSM texel) and `vpl_term` (the VPL term of
/// [`lamina_core::gi`]). Composed after `lowres.wgsl`, before the pass's own part.
pub const RSM_KERNEL: &str = include_str!("rsm_kernel.wgsl");

/// `KernelParams` in `rsm_kernel.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct KernelParams {
    /// This pass's size, then the frame's size.
    size: [u32; 4],
    /// The divisor, the kernel `K`, the dither `N` (gather) or the rays (trace), the RSM size.
    kernel: [u32; 4],
    /// The light count.
    counts: [u32; 4],
    /// `r_min`, then (the trace) the rays' normal offset as a fraction of the grid's diagonal.
    guard: [f32; 4],
}

/// What a pass over the receivers' RSM kernels (`rsm_kernel.wgsl`) holds besides its output:
/// its size, its parameters, its group 0 (the parameters, the G-buffer, the RSMs, the lights
/// and, at binding 7, the pass's [`LIGHT_FORMAT`] output) and its pipeline.
pub struct KernelPass {
    label: &'static str,
    size: (u32, u32),
    params: KernelParams,
    buffer: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
}

impl KernelPass {
    /// The pass `label` over a `frame_size` frame at `frame / kernel[0]`, with `kernel` and
    /// `guard` its `KernelParams::kernel` and the first two of `KernelParams::guard`; `pipeline`
    /// builds the pipeline from group 0's layout.
    pub fn new(
        ctx: &Context,
        label: &'static str,
        frame_size: (u32, u32),
        kernel: [u32; 4],
        guard: [f32; 2],
        pipeline: impl FnOnce(&wgpu::BindGroupLayout) -> Result<wgpu::ComputePipeline>,
    ) -> Result<Self> {
        let device = &ctx.device;
        let size = lowres_size(frame_size.0, frame_size.1, kernel[0]);
        use wgpu::TextureViewDimension as D;
        let layout = crate::gpu::binding::layout(
            device,
            &format!("{label}.layout"),
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2),
                compute_layout_entry::texture(2, D::D2),
                compute_layout_entry::texture(3, D::D2Array),
                compute_layout_entry::texture(4, D::D2Array),
                compute_layout_entry::texture(5, D::D2Array),
                compute_layout_entry::storage(6),
                compute_layout_entry::storage_texture(7, LIGHT_FORMAT),
            ],
        );
        let pipeline = pipeline(&layout)?;
        let buffer = params_buffer(
            device,
            &format!("{label}.params"),
            std::mem::size_of::<KernelParams>(),
        );
        let params = KernelParams {
            size: [size.0, size.1, frame_size.0, frame_size.1],
            kernel,
            counts: [0; 4],
            guard: [guard[0], guard[1], 0.0, 0.0],
        };
        Ok(Self {
            label,
            size,
            params,
            buffer,
            layout,
            pipeline,
        })
    }

    /// The pass's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Bytes of the parameters buffer.
    pub fn memory_bytes(&self) -> u64 {
        self.buffer.size()
    }

    /// Writes the parameters for `res`'s lights and records the pass (timestamp scope the
    /// pass's label) into `output` with `res`'s G-buffer, RSMs and lights at group 0 and
    /// `groups` at their indices.
    pub fn record(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        output: &wgpu::TextureView,
        groups: &[(u32, &wgpu::BindGroup)],
    ) {
        let params = KernelParams {
            counts: [res.light_count, 0, 0, 0],
            ..self.params
        };
        ctx.queue
            .write_buffer(&self.buffer, 0, bytemuck::bytes_of(&params));
        use wgpu::BindingResource as R;
        let group = crate::gpu::binding::group(
            &ctx.device,
            &format!("{}.bind_group", self.label),
            &self.layout,
            &[
                (0, self.buffer.as_entire_binding()),
                (1, R::TextureView(res.gbuffer_position)),
                (2, R::TextureView(res.gbuffer_normal)),
                (3, R::TextureView(res.rsm_position)),
                (4, R::TextureView(res.rsm_normal)),
                (5, R::TextureView(res.rsm_flux)),
                (6, res.lights.as_entire_binding()),
                (7, R::TextureView(output)),
            ],
        );
        let groups: Vec<_> = [(0, &group)]
            .into_iter()
            .chain(groups.iter().copied())
            .collect();
        dispatch_pixels(
            encoder,
            res.timer,
            self.label,
            &self.pipeline,
            &groups,
            self.size,
        );
    }
}

/// A GI compute pass's output: an [`LIGHT_FORMAT`] texture of `size` written as a storage
/// texture and read back as a texture (or copied, by the tests), and its view.
pub fn light_texture(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
) -> (wgpu::Texture, wgpu::TextureView) {
    crate::gpu::binding::screen_texture(
        device,
        label,
        size,
        LIGHT_FORMAT,
        wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
    )
}

/// Records a compute pass `label` (timestamp scope `label`) running `pipeline` with `groups`
/// bound at their indices over `size` pixels, one invocation each in 8 × 8 workgroups.
pub fn dispatch_pixels(
    encoder: &mut wgpu::CommandEncoder,
    timer: &PassTimer,
    label: &'static str,
    pipeline: &wgpu::ComputePipeline,
    groups: &[(u32, &wgpu::BindGroup)],
    size: (u32, u32),
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some(label),
        timestamp_writes: timer.compute_pass(label),
    });
    pass.set_pipeline(pipeline);
    for &(index, group) in groups {
        pass.set_bind_group(index, group, &[]);
    }
    pass.dispatch_workgroups(size.0.div_ceil(8), size.1.div_ceil(8), 1);
}

/// Every GI pass of one frame size, in frame order, and the bind group of the GI opaque pass.
///
/// Mode `shadowed` (and the grid view) also build, every frame, the blocker grid over the
/// scene's blocker triangles ([`GpuScene::blockers`], uploaded by [`crate::Renderer::upload`])
/// with bounds fitted to them that frame, trace the indirect shadow through it and upsample
/// its sums like the gather; the composite takes their blocked fraction of the indirect light.
pub struct GiFrame {
    settings: GiSettings,
    view: OutputView,
    layouts: SceneLayouts,
    /// The G-buffer.
    pub gbuffer: gbuffer::GBuffer,
    /// The reflective shadow maps.
    pub rsm: rsm::Rsm,
    /// The gather at `frame / gather_divisor`.
    pub gather: gather::Gather,
    /// The gather upsampled to the frame size.
    pub indirect: upsample::Upsample,
    /// The trace's sums (blocked light, unshadowed luminance) upsampled to the frame size
    /// (written in mode shadowed only).
    pub blocked: upsample::Upsample,
    /// The GI opaque pipelines.
    pub composite: composite::Composite,
    /// The blocker grid (mode shadowed or the grid view): built at the first frame, rebuilt
    /// larger when a scene brings more blockers than its pool was sized for, and grown after
    /// a frame that overflowed it ([`Self::grow_grid`]).
    pub grid: Option<grid::BlockerGrid>,
    /// The indirect shadow at `frame / shadow_divisor` (mode shadowed).
    pub shadow: Option<trace::IndirectShadow>,
    /// The grid heat map at the frame size and its copy into the frame (the grid view).
    pub grid_view: Option<(grid_view::GridView, composite::GridBlit)>,
    /// Blocker triangles the grid's first pool was sized for.
    grid_sized_for: u64,
    opaque_group: Option<wgpu::BindGroup>,
    eye: [f32; 3],
    view_proj: glam::Mat4,
}

impl GiFrame {
    /// The passes for `width × height` frames with `samples` MSAA samples. `settings` must
    /// have a mode other than [`GiMode::Off`].
    pub fn new(
        ctx: &Context,
        layouts: &SceneLayouts,
        settings: &GiSettings,
        view: OutputView,
        (width, height): (u32, u32),
        samples: u32,
    ) -> Result<Self> {
        settings.validate().map_err(Error::InvalidSetting)?;
        if settings.mode == GiMode::Off {
            return Err(Error::InvalidSetting(
                "the GI passes need a GI mode other than off".into(),
            ));
        }
        let max = ctx.limits().max_texture_dimension_2d;
        if settings.rsm_size > max {
            return Err(Error::InvalidSetting(format!(
                "--rsm-size {} exceeds the adapter's max_texture_dimension_2d {max}",
                settings.rsm_size
            )));
        }
        let layouts = SceneLayouts {
            frame: layouts.frame.clone(),
            draw: layouts.draw.clone(),
        };
        let shadow = match settings.mode {
            GiMode::Shadowed => Some(trace::IndirectShadow::new(ctx, settings, width, height)?),
            _ => None,
        };
        let grid_view = match view {
            OutputView::Grid => {
                let heat = grid_view::GridView::new(ctx, width, height)?;
                let blit = composite::GridBlit::new(ctx, &heat.view, samples)?;
                Some((heat, blit))
            }
            _ => None,
        };
        Ok(Self {
            gbuffer: gbuffer::GBuffer::new(ctx, &layouts, width, height)?,
            rsm: rsm::Rsm::new(ctx, &layouts, settings.rsm_size, 1)?,
            gather: gather::Gather::new(ctx, settings, width, height)?,
            indirect: upsample::Upsample::new(
                ctx,
                "indirect",
                width,
                height,
                settings.gather_divisor,
                settings.dither,
            )?,
            blocked: upsample::Upsample::new(
                ctx,
                "blocked",
                width,
                height,
                settings.shadow_divisor,
                settings.dither,
            )?,
            composite: composite::Composite::new(ctx, &layouts, samples)?,
            grid: None,
            shadow,
            grid_view,
            grid_sized_for: 0,
            settings: *settings,
            view,
            layouts,
            opaque_group: None,
            eye: [0.0; 3],
            view_proj: glam::Mat4::IDENTITY,
        })
    }

    /// The settings the passes were built with.
    pub fn settings(&self) -> &GiSettings {
        &self.settings
    }

    /// True when the frame reads the scene's blocker triangles (mode shadowed or the grid
    /// view), which [`crate::Renderer::upload`] then uploads with the scene.
    pub fn needs_blockers(&self) -> bool {
        self.shadow.is_some() || self.grid_view.is_some()
    }

    /// What the passes hand the indirect shadow.
    pub fn resources<'a>(&'a self, scene: &GpuScene, timer: &'a PassTimer) -> GiResources<'a> {
        let [position, normal, flux, depth] = &self.rsm.array_views;
        let (width, height) = (
            self.gbuffer.position.width(),
            self.gbuffer.position.height(),
        );
        GiResources {
            gbuffer_position: &self.gbuffer.position_view,
            gbuffer_normal: &self.gbuffer.normal_view,
            gbuffer_albedo: &self.gbuffer.albedo_view,
            rsm_position: position,
            rsm_normal: normal,
            rsm_flux: flux,
            rsm_depth: depth,
            lights: &self.rsm.lights,
            light_count: scene
                .light_sources
                .len()
                .min(lamina_core::layout::MAX_LIGHTS) as u32,
            settings: &self.settings,
            width,
            height,
            timer,
        }
    }

    /// Projects `scene`'s lights (growing the RSM array when the scene has more lights than
    /// it has layers), writes the passes' uniforms for `camera`, makes sure the blocker grid
    /// can hold the scene's blockers, and prepares the GI opaque pass's bind group
    /// ([`Self::opaque_bind_group`]). Fails when the frame needs blocker triangles and
    /// `scene` was uploaded without them.
    pub fn prepare(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<()> {
        let lights = scene
            .light_sources
            .len()
            .min(lamina_core::layout::MAX_LIGHTS) as u32;
        if lights > self.rsm.layers() {
            self.rsm = rsm::Rsm::new(ctx, &self.layouts, self.settings.rsm_size, lights)?;
        }
        self.rsm.prepare(ctx, scene);
        if self.needs_blockers() {
            let blockers = scene.blockers.as_ref().ok_or_else(|| {
                Error::InvalidSetting(format!(
                    "GI mode {} with the {} view traces the scene's blocker triangles, but this \
                     scene was uploaded without them: upload it with this renderer's \
                     Renderer::upload",
                    self.settings.mode, self.view
                ))
            })?;
            let triangles = u64::from(blockers.count);
            if self.grid.is_none() || triangles > self.grid_sized_for {
                let capacity = grid::nodes_estimate(triangles, self.settings.grid)
                    .max(self.grid.as_ref().map_or(0, |g| g.capacity()));
                self.grid = Some(grid::BlockerGrid::with_capacity(
                    ctx,
                    &self.settings,
                    capacity,
                )?);
                self.grid_sized_for = triangles;
            }
        }
        self.eye = camera.eye;
        let (width, height) = (
            self.gbuffer.position.width(),
            self.gbuffer.position.height(),
        );
        self.view_proj = camera.view_projection(width as f32 / height as f32);
        let shade = composite::GiShade::new(
            &self.rsm.light_info,
            self.view,
            self.settings.mode == GiMode::Shadowed,
        );
        self.opaque_group = Some(self.composite.bind_group(
            ctx,
            &shade,
            &self.indirect.view,
            &self.blocked.view,
            &self.rsm.array_views[3],
        ));
        Ok(())
    }

    /// Records the G-buffer, the RSMs, the gather and its upsample and, where the frame needs
    /// them, the blocker grid (`gi.grid`), the indirect shadow (`gi.shadow`) and its upsample,
    /// and the grid heat map, for one frame of `scene` after [`Self::prepare`] (the frame
    /// uniforms in `frame_bind_group` must hold the camera).
    pub fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame_bind_group: &wgpu::BindGroup,
        timer: &PassTimer,
    ) -> Result<()> {
        self.gbuffer
            .encode(ctx, encoder, scene, frame_bind_group, timer);
        self.rsm.encode(encoder, scene, timer);
        let res = self.resources(scene, timer);
        self.gather.encode(ctx, encoder, &res);
        self.indirect
            .encode(ctx, encoder, &res, &self.gather.view, self.eye);
        let (Some(grid), Some(blockers)) = (&self.grid, &scene.blockers) else {
            return Ok(());
        };
        // Without blocker triangles there is nothing to bin: an empty grid over a unit box.
        let bounds = blockers.grid_bounds.unwrap_or(([0.0; 3], [1.0; 3]));
        grid.encode(ctx, encoder, blockers, bounds, timer);
        if let Some(shadow) = &self.shadow {
            shadow.encode(ctx, encoder, &res, grid)?;
            self.blocked
                .encode(ctx, encoder, &res, shadow.blocked_view(), self.eye);
        }
        if let Some((heat, _)) = &self.grid_view {
            heat.encode(
                ctx,
                encoder,
                grid,
                &self.gbuffer.position_view,
                (self.eye, self.view_proj),
                timer,
            )?;
        }
        Ok(())
    }

    /// After the opaque pass: in the grid view, draws the heat map over the whole frame into
    /// `attachment` (the scene colour target, resolved under MSAA) and returns true; in every
    /// other view records nothing and returns false.
    pub fn encode_overlay(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        attachment: wgpu::RenderPassColorAttachment<'_>,
        timer: &PassTimer,
    ) -> bool {
        match &self.grid_view {
            Some((_, blit)) => {
                blit.encode(encoder, attachment, timer);
                true
            }
            None => false,
        }
    }

    /// After a frame was submitted: reads how many cell overlaps the blocker grid asked for
    /// and, when they did not fit, grows its pool for the next frame (the OIT pools' policy;
    /// that frame's grid missed the overlaps that did not fit). Returns the new capacity.
    /// Waits for the GPU.
    pub fn grow_grid(&mut self, ctx: &Context) -> Result<Option<u64>> {
        let Some(grid) = &self.grid else {
            return Ok(None);
        };
        let counter = crate::gpu::readback::copy_and_read_buffer(ctx, grid.counter_buffer())?;
        self.grow_grid_from(ctx, &counter)
    }

    /// [`Self::grow_grid`] from the bytes of the grid's counter of an earlier frame, brought
    /// back asynchronously ([`grid::BlockerGrid::counter_buffer`]); does not wait.
    pub fn grow_grid_from(&mut self, ctx: &Context, counter: &[u8]) -> Result<Option<u64>> {
        match &mut self.grid {
            Some(grid) => {
                let stats = grid.decode_stats(counter);
                grid.grow(ctx, &stats)
            }
            None => Ok(None),
        }
    }

    /// The GI opaque pass's `@group(2)`, once [`Self::prepare`] has run.
    pub fn opaque_bind_group(&self) -> Option<&wgpu::BindGroup> {
        self.opaque_group.as_ref()
    }
}

/// True when `mesh` is a surface the G-buffer and the RSM see: drawn by the opaque pass into
/// colour and depth (invisible stencil writers are masks, not surfaces; they still block).
pub fn is_surface(mesh: &crate::gpu_scene::GpuMesh) -> bool {
    !mesh.transparent
        && !matches!(
            mesh.stencil,
            Some(lamina_core::scene::Stencil::Write {
                invisible: true,
                ..
            })
        )
}
