//! The GI composite: a variant of the frame's opaque pass that shades direct light with
//! shadows from each light's RSM depth (the RSM doubles as the shadow map, Dachsbacher &
//! Stamminger, I3D 2005) and adds the upsampled indirect light times the albedo at the
//! fragment's pixel (Yang & McKee, SIGGRAPH 2010), less its blocked fraction in mode shadowed.
//! Drawing the opaque meshes again, rather than compositing full-screen, keeps MSAA, depth and
//! stencil exactly as without GI, and the transparency technique runs over it unchanged.
//!
//! # The indirect shadow: a blocked fraction, not a subtraction
//!
//! Gruen (GPU Pro 2) and Yang & McKee subtract the light the shadow rays find blocked from the
//! gathered light, clamped at zero. With few rays over a large kernel that is a biased, noisy
//! estimate: where the lit VPLs are a small part of the kernel, a pixel's rays either miss them
//! (nothing subtracted, the light leaks) or hit them with a large weight (several times too
//! much subtracted, thrown away by the clamp). We deviate, for variance: the trace writes per
//! shadow pixel the blocked light of its rays (rgb) and the unshadowed luminance of the same
//! rays (a) ([`super::trace`]), the bilateral upsample averages both with the same weights,
//! and this pass takes the blocked fraction
//! `f = clamp(luminance(blocked.rgb) / blocked.a, 0, 1)` (`f = 0` where `blocked.a = 0`), a
//! ratio estimator whose numerator and denominator share the rays' noise. It shades
//! `albedo × indirect × (1 − f)`, and the `blocked` view shows `albedo × indirect × f`: the two
//! add up to the unshadowed light exactly, neither is ever negative, and nothing is clamped
//! away. Luminance uses the Rec. 709 weights in both passes. Mode `indirect` and GI off do not
//! read the blocked texture (`f = 0`) and shade exactly as before.
//!
//! Through transparent blockers a ray's blocked light is its term times `1 − T`, `T` the
//! product of the crossed layers' transmittances per channel ([`super::trace`]), so `f` is
//! the luminance-weighted blocked fraction of the rays. It stays one number per pixel, not one
//! per channel: a per-channel fraction needs the rays' unshadowed light per channel, three more
//! values through a second texture and upsample, and would change every opaque-only image (its
//! fraction is the same in every channel only when the blocked and the unshadowed light have
//! the same colour). The price: behind coloured glass the second leg's shadow takes away the
//! right amount of light but in the gathered light's colour, not the glass's complement; a
//! grey layer (`over`) is exact. The first leg's colour (the flux through glass) is kept.
//!
//! # Implementation details
//!
//! - No ambient term: the indirect light replaces it.
//! - The upsample's full-resolution half runs here, at each fragment
//!   (`upsample_resolve.wgsl`, [`super::upsample`]): the pass reads the low-resolution window
//!   averages of the gather and of the shadow's sums, matched against the fragment's own
//!   position and normal, and needs the G-buffer's normals besides its positions.
//! - The shadow test offsets the point along its normal by 1.5 shadow-map texels (measured at
//!   the point's distance for perspective maps) and compares depth without further bias.
//! - Filtered direct shadows ([`GiSettings::shadow_filter`] `k > 1`): percentage-closer
//!   filtering (Reeves, Salesin & Cook, "Rendering Antialiased Shadows with Depth Maps",
//!   SIGGRAPH 1987), the mean of `k × k` bilinear taps one texel apart around the offset
//!   point's map coordinate. The taps are summed over the `(k + 1)²` texels under them, each
//!   weighed by its share of the taps (`1 − f, 1, …, 1, f` per axis) and given 0 or 1 on its
//!   own, so across a straight edge the light ramps linearly over `k` texels and is 0.5 where
//!   the map's edge lies. `k = 1` is the one nearest tap, exactly as before filtering was
//!   added. Texels are clamped to the map, a cube map's to the point's face (within `k/2`
//!   texels of a face's border the border texels weigh more and the next face is not read: a
//!   penumbra across a face's border is cut there). Each texel's light is multiplied by the
//!   transmittance at it.
//! - A filtered texel is told apart by the surface the RSM saw there (its position and its
//!   normal facing the light, `gi_rsm_position` / `gi_rsm_normal`): the receiver's own surface
//!   (within a twentieth of a texel of its tangent plane) lights it, so no receiver shadows
//!   itself however steep and however wide the filter; a surface with the receiver on its
//!   lit side cannot come between the receiver and the light (a planar facet blocks a point
//!   only from behind its plane), so a wall meeting the floor in a room lit from inside does
//!   not darken the corner; an empty texel (nothing seen) counts as the hard tap counts the
//!   point, so a point in the shadow of an occluder standing at the edge of its floor takes
//!   no light from the void beyond (the `glass` window wall). Any other texel is compared
//!   with the receiver's tangent plane at the texel (a receiver-plane depth, as in Isidoro's
//!   bias, GDC 2006, but from the normal: depth is affine in the map coordinate over a plane,
//!   so two tangent points give its gradient exactly; where the plane is seen edge-on the
//!   gradient is undefined and the point's own depth is used). The plane goes through the
//!   surface point, not the offset one, so the lowest part of an occluder standing on the
//!   receiver is not taken for lit.
//! - A point light's shadow map is its cube map (six layers, Gerasimov, "Omnidirectional
//!   Shadow Mapping", GPU Gems 2004): the test picks the face of the largest component of the
//!   offset point's direction from the light (`cube_face`, the rule of
//!   [`lamina_core::gi::cube_face`]) and clamps the map coordinate to that face, so no
//!   direction falls between faces. A directional or spot light reads its one layer as before.
//! - Light through transparent surfaces: each light's direct light is multiplied by the
//!   transmittance map ([`super::transmittance`]) at the shadow test's texel and layer (one
//!   `textureLoad` of the texel the comparison sampler's nearest tap reads, each texel when
//!   filtered), so a pane tints or dims the light behind it; outside a map it is 1, as the
//!   visibility is.
//! - Unlit meshes show their base colour in the final and direct views and nothing in the
//!   indirect and blocked views.
//! - The grid view replaces the whole frame with the blocker heat map ([`GridBlit`]) after
//!   this pass.
//!
//! [`GiSettings::shadow_filter`]: lamina_core::gi::GiSettings::shadow_filter

use crate::gi::rsm::RsmView;
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::raster::formats::HDR_FORMAT;
use crate::raster::scene::SceneLayouts;
use crate::raster::scene_pipeline::{MeshPipelines, SceneDepth, ScenePipeline};
use crate::Result;
use lamina_core::gi::{OutputView, ProjectionKind};
use lamina_core::layout::{MAX_LIGHTS, MAX_RSM_LAYERS};

/// `GiShade` in `composite.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GiShade {
    /// World → clip of each RSM layer (a light's map or a cube face).
    pub light_view_proj: [[[f32; 4]; 4]; MAX_RSM_LAYERS],
    /// Per light, x: texel world size; y: 1 for perspective; z: its first RSM layer; w: its
    /// layers (6 for a point light's cube map, else 1).
    pub shadow: [[f32; 4]; MAX_LIGHTS],
    /// x: output view; y: 1 when the blocked fraction is taken away (mode shadowed); z: the
    /// direct-shadow filter `k` (`GiSettings::shadow_filter`); w: 1 when a mesh filters the
    /// light (else the transmittance maps are exactly 1 and the shading skips them).
    pub view: [u32; 4],
    /// x: 1 when the G-buffer decides which fragments are shaded (one sample a pixel).
    pub gbuffer: [u32; 4],
    /// x: the gather's divisor; y: the indirect shadow's (of the window averages read).
    pub upsample: [u32; 4],
}
const _: () = assert!(std::mem::size_of::<GiShade>() == 64 * MAX_RSM_LAYERS + 16 * MAX_LIGHTS + 48);

impl GiShade {
    /// The uniforms for the RSM layers `views` (see [`super::rsm::rsm_views`]), `view`,
    /// whether the blocked fraction is taken away (mode shadowed), the direct-shadow filter
    /// `shadow_filter` (taps per side, `GiSettings::shadow_filter`; 0 counts as 1) and whether
    /// any mesh filters the light ([`crate::raster::scene::GpuScene::light_filters`]).
    pub fn new(
        views: &[RsmView],
        view: OutputView,
        shadowed: bool,
        shadow_filter: u32,
        filtered: bool,
    ) -> Self {
        let mut shade = Self {
            light_view_proj: [[[0.0; 4]; 4]; MAX_RSM_LAYERS],
            shadow: [[0.0; 4]; MAX_LIGHTS],
            view: [
                view_code(view),
                u32::from(shadowed),
                shadow_filter.max(1),
                u32::from(filtered),
            ],
            gbuffer: [0; 4],
            upsample: [1, 1, 0, 0],
        };
        for (layer, v) in views.iter().enumerate().take(MAX_RSM_LAYERS) {
            let Some(slot) = shade.shadow.get_mut(v.light) else {
                continue;
            };
            if slot[3] == 0.0 {
                slot[2] = layer as f32;
            }
            slot[3] += 1.0;
            if let Some(p) = v.projection {
                shade.light_view_proj[layer] = p.view_proj.to_cols_array_2d();
                let perspective = matches!(p.kind, ProjectionKind::Perspective { .. });
                slot[0] = v.texel_world;
                slot[1] = f32::from(u8::from(perspective));
            }
        }
        shade
    }
}

/// The view codes of `composite.wgsl` (the grid view is drawn by the indirect shadow).
fn view_code(view: OutputView) -> u32 {
    match view {
        OutputView::Final | OutputView::Grid => 0,
        OutputView::Direct => 1,
        OutputView::Indirect => 2,
        OutputView::Blocked => 3,
    }
}

/// What the GI opaque pass reads besides its uniforms.
#[derive(Clone, Copy)]
pub struct CompositeInputs<'a> {
    /// The gather's window averages ([`super::upsample::Upsample::windows`]).
    pub indirect: &'a wgpu::TextureView,
    /// The window averages of the indirect shadow's ray sums.
    pub blocked: &'a wgpu::TextureView,
    /// The divisors of `indirect` and `blocked` (their sizes relative to the frame).
    pub divisors: [u32; 2],
    /// The RSM's `[position, normal, flux, depth]` array views (`Rsm::array_views`).
    pub rsm: &'a [wgpu::TextureView; 4],
    /// The transmittance maps' array view.
    pub transmittance: &'a wgpu::TextureView,
    /// The G-buffer's positions.
    pub gbuffer_position: &'a wgpu::TextureView,
    /// The G-buffer's normals.
    pub gbuffer_normal: &'a wgpu::TextureView,
}

/// The GI opaque pipelines (in every stencil variant) and their `@group(2)` uniforms.
pub struct Composite {
    /// The opaque pipelines with `fs_opaque_gi`.
    pub pipelines: MeshPipelines,
    uniforms: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    /// The shadow test's comparison sampler (nearest).
    sampler: wgpu::Sampler,
    /// MSAA samples of the target: with one, the G-buffer decides which fragments are shaded.
    samples: u32,
}

impl Composite {
    /// The pipelines for an HDR target of `samples` samples.
    pub fn new(ctx: &Context, layouts: &SceneLayouts, samples: u32) -> Result<Self> {
        let module = crate::shaders::program("gi.composite", &[])?.module(ctx)?;
        let device = &ctx.device;
        let fragment = |b, ty| wgpu::BindGroupLayoutEntry {
            binding: b,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let rsm_array = wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        };
        let gbuffer_texture = wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        };
        let layout = binding::layout(
            device,
            "gi.composite.layout",
            &[
                binding::uniform(0, wgpu::ShaderStages::FRAGMENT),
                binding::color_texture(1),
                binding::color_texture(2),
                fragment(
                    3,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                ),
                fragment(
                    4,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                ),
                fragment(5, rsm_array),
                fragment(6, rsm_array),
                fragment(7, rsm_array),
                fragment(8, gbuffer_texture),
                fragment(9, gbuffer_texture),
            ],
        );
        let pipelines = ScenePipeline {
            label: "gi.composite.pipeline",
            module: &module,
            fragment_entry: "fs_opaque_gi",
            extra_layouts: &[&layout],
            targets: &[Some(HDR_FORMAT.into())],
            depth: Some(SceneDepth::TEST_AND_WRITE),
            samples,
        }
        .variants(ctx, layouts);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gi.composite.uniforms"),
            size: std::mem::size_of::<GiShade>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gi.composite.shadow_sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        Ok(Self {
            pipelines,
            uniforms,
            layout,
            sampler,
            samples,
        })
    }

    /// Writes `shade` and returns the `@group(2)` bind group over `inputs`. The G-buffer's
    /// positions decide the shaded fragments where the target has one sample a pixel (under
    /// MSAA a fragment behind the surface at its pixel's centre can still own some of its
    /// samples).
    pub fn bind_group(
        &self,
        ctx: &Context,
        shade: &GiShade,
        inputs: &CompositeInputs<'_>,
    ) -> wgpu::BindGroup {
        let CompositeInputs {
            indirect,
            blocked,
            divisors: [gather_divisor, shadow_divisor],
            rsm,
            transmittance,
            gbuffer_position,
            gbuffer_normal,
        } = *inputs;
        let shade = GiShade {
            gbuffer: [u32::from(self.samples == 1), 0, 0, 0],
            upsample: [gather_divisor, shadow_divisor, 0, 0],
            ..*shade
        };
        ctx.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&shade));
        use wgpu::BindingResource as R;
        binding::group(
            &ctx.device,
            "gi.composite.bind_group",
            &self.layout,
            &[
                (0, self.uniforms.as_entire_binding()),
                (1, R::TextureView(indirect)),
                (2, R::TextureView(blocked)),
                (3, R::TextureView(&rsm[3])),
                (4, R::Sampler(&self.sampler)),
                (5, R::TextureView(transmittance)),
                (6, R::TextureView(&rsm[0])),
                (7, R::TextureView(&rsm[1])),
                (8, R::TextureView(gbuffer_position)),
                (9, R::TextureView(gbuffer_normal)),
            ],
        )
    }
}

/// The grid view: a full-screen pass that replaces every pixel of the frame's colour target
/// (every sample under MSAA) with the heat map of [`super::grid_view::GridView`].
pub struct GridBlit {
    pipeline: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
}

impl GridBlit {
    /// The pass reading `heat` (the heat map at the frame size) into a target of `samples`
    /// samples.
    pub fn new(ctx: &Context, heat: &wgpu::TextureView, samples: u32) -> Result<Self> {
        let module = crate::shaders::program("gi.grid.blit", &[])?.module(ctx)?;
        let layout = binding::layout(
            &ctx.device,
            "gi.grid.blit.layout",
            &[binding::color_texture(0)],
        );
        let pipeline = crate::raster::fullscreen::fullscreen_pipeline(
            ctx,
            &module,
            "fs_grid_blit",
            &[Some(&layout)],
            HDR_FORMAT.into(),
            "gi.grid.blit.pipeline",
            samples,
        );
        let group = binding::group(
            &ctx.device,
            "gi.grid.blit.bind_group",
            &layout,
            &[(0, wgpu::BindingResource::TextureView(heat))],
        );
        Ok(Self { pipeline, group })
    }

    /// Records the copy into `attachment` (timestamp scope `gi.grid.blit`).
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        attachment: wgpu::RenderPassColorAttachment<'_>,
        timer: &PassTimer,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gi.grid.blit"),
            timestamp_writes: timer.render_pass("gi.grid.blit"),
            color_attachments: &[Some(attachment)],
            ..Default::default()
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.group, &[]);
        pass.draw(0..3, 0..1);
    }
}
