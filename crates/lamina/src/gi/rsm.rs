//! Reflective shadow maps, one array layer per view of a light (Dachsbacher & Stamminger,
//! "Reflective Shadow Maps", I3D 2005; Yang & McKee, SIGGRAPH 2010): every texel is a virtual
//! point light with a world position, a normal and a flux, and the depth layer is the light's
//! direct shadow map.
//!
//! # Views and layers
//!
//! A directional or spot light has one view; a point light has six, the faces of a cube map
//! (90° each, [`lamina_core::gi::CUBE_FACES`]; the omnidirectional shadow map of Gerasimov,
//! GPU Gems 2004), so that it lights, shadows and bounces in every direction. The views of
//! the scene's lights take consecutive layers in light order ([`rsm_views`]); every pass after
//! this one (the VPL map, the gather, the indirect shadow) loops over layers and needs no
//! notion of lights, and the composite finds a point light's face by the direction to it.
//!
//! # Implementation details
//!
//! - Each view is projected by [`lamina_core::gi::light_views`] over the bounds of the opaque
//!   meshes and the filtering transparent ones ([`super::light_bounds`]; the opaque meshes'
//!   alone, [`super::opaque_bounds`], in a scene without filters), the same projections the
//!   CPU references use over the same bounds, so GPU and CPU texels are the same texels.
//! - The layers must fit the adapter: `rsm_size` within `max_texture_dimension_2d` and the
//!   layers within `max_texture_array_layers` ([`check_limits`]), checked before any GPU
//!   object is made.
//! - The pass reuses `common.wgsl`'s vertex shader: its `frame.view_proj` is bound to a copy of
//!   the frame uniforms holding the light's `view_proj`. The fragment shader computes
//!   `Φ = albedo × E × A⊥` per texel (`rsm.wgsl`).
//! - The surfaces of [`super::is_surface`]: unlit ones reflect their base colour; invisible
//!   stencil writers are masks, not surfaces; stencil tests do not apply (a light sees every
//!   surface).
//! - A view without a projection (see [`LightProjection::for_light`] and
//!   [`LightProjection::cube_face`]) gets an empty layer and a zero `view_proj`, which every
//!   pass reads as "outside the map": no VPLs, no shadow.
//! - The fragment shader has no branch whose condition is a constant-offset uniform (it reads
//!   the base colour through `common.wgsl`'s `base_color`, which selects rather than branches
//!   on `draw.flags.z`, and the light through the uniform index `shape.w`). lavapipe (Mesa 22.3) specialises a shader with such a
//!   branch on the uniform's value ("inlinable uniforms"); when that uniform is in the per-draw
//!   group it recompiles the shader at every draw that rebinds the group and never frees the
//!   old build: one LLVM module, about 0.45 MB, per RSM draw, measured as 7 modules and
//!   +3 MiB a frame in the cornell box. Without such a branch the pipeline's shader is built
//!   once. `tests/gi_memory.rs` holds the resident set to its bound.

use crate::error::Setting;
use crate::gi::resources::{
    light_bounds, RSM_DEPTH_FORMAT, RSM_FLUX_FORMAT, RSM_NORMAL_FORMAT, RSM_POSITION_FORMAT,
};
use crate::gi::transmittance::{FilterLayer, TransmittanceMap};
use crate::gpu::profiler::PassTimer;
use crate::gpu::{binding, Context};
use crate::raster::scene::{outside_view_sides, GpuScene, SceneLayouts};
use crate::raster::scene_pipeline::{SceneDepth, ScenePipeline};
use crate::{Error, Result};
use lamina_core::gi::{light_views, view_count, LightProjection, ProjectionKind};
use lamina_core::layout::{FrameUniforms, GpuLight, GpuRsmLight, MAX_LIGHTS, MAX_RSM_LAYERS};
use lamina_core::scene::Light;
use wgpu::util::DeviceExt;

/// `RsmParams` in `rsm.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct RsmParams {
    /// x: 0 orthographic, 1 perspective; y: orthographic `A⊥` or `tan(fov/2)`; z: size; w: light.
    shape: [f32; 4],
}

/// One RSM view (a light's map, or a face of a point light's cube map) as the GI passes use
/// it: RSM layer `i` is view `i` of [`rsm_views`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RsmView {
    /// The index of the view's light in the scene's lights.
    pub light: usize,
    /// The projection, or `None` for a view with nothing to project.
    pub projection: Option<LightProjection>,
    /// The world size of one texel at unit distance (perspective) or anywhere (orthographic):
    /// the scale of the shadow map's normal offset.
    pub texel_world: f32,
}

/// The RSM textures (`layers` layers of `size²`) and the per-layer uniforms.
pub struct Rsm {
    size: u32,
    layers: u32,
    /// `rsm.position`.
    pub position: wgpu::Texture,
    /// `rsm.normal`.
    pub normal: wgpu::Texture,
    /// `rsm.flux`.
    pub flux: wgpu::Texture,
    /// `rsm.depth`.
    pub depth: wgpu::Texture,
    /// Per layer, the transmittance of the transparent layers in front of each texel's
    /// surface, which has also filtered `flux` ([`crate::gi::transmittance`]).
    pub transmittance: TransmittanceMap,
    /// `D2Array` views of position, normal, flux and depth.
    pub array_views: [wgpu::TextureView; 4],
    /// Per layer, the `D2` attachment views of position, normal, flux and depth, made once.
    layer_views: Vec<[wgpu::TextureView; 4]>,
    /// `array<GpuRsmLight>`, [`MAX_RSM_LAYERS`] entries, one per layer.
    pub lights: wgpu::Buffer,
    /// The views of the last [`Self::prepare`], one per layer in use.
    pub views: Vec<RsmView>,
    per_layer: Vec<(wgpu::Buffer, wgpu::BindGroup, wgpu::Buffer, wgpu::BindGroup)>,
    pipeline: wgpu::RenderPipeline,
}

impl Rsm {
    /// Maps of `size²` with room for `layers` views (at least one, at most
    /// [`MAX_RSM_LAYERS`]). Fails with [`Error::InvalidSetting`] before making anything when
    /// they do not fit the adapter ([`check_limits`]).
    pub fn new(ctx: &Context, layouts: &SceneLayouts, size: u32, layers: u32) -> Result<Self> {
        let layers = layers.clamp(1, MAX_RSM_LAYERS as u32);
        check_limits(&ctx.limits(), size, layers)?;
        let module = crate::shaders::program("gi.rsm", &[])?.module(ctx)?;
        let device = &ctx.device;
        let params_layout = binding::layout(
            device,
            "gi.rsm.params.layout",
            &[binding::uniform(0, wgpu::ShaderStages::FRAGMENT)],
        );
        let targets = [RSM_POSITION_FORMAT, RSM_NORMAL_FORMAT, RSM_FLUX_FORMAT].map(|f| {
            Some(wgpu::ColorTargetState {
                format: f,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        });
        let pipeline = ScenePipeline {
            label: "gi.rsm.pipeline",
            module: &module,
            fragment_entry: "fs_rsm",
            extra_layouts: &[&params_layout],
            targets: &targets,
            depth: Some(SceneDepth {
                format: Some(RSM_DEPTH_FORMAT),
                ..SceneDepth::TEST_AND_WRITE
            }),
            samples: 1,
        }
        .build(ctx, layouts);
        let texture = |label: &str, format| {
            crate::gi::resources::layered_target(device, label, size, layers, format)
        };
        let position = texture("gi.rsm.position", RSM_POSITION_FORMAT);
        let normal = texture("gi.rsm.normal", RSM_NORMAL_FORMAT);
        let flux = texture("gi.rsm.flux", RSM_FLUX_FORMAT);
        let depth = texture("gi.rsm.depth", RSM_DEPTH_FORMAT);
        let array_views = [&position, &normal, &flux, &depth].map(crate::gi::resources::array_view);
        let layer_views = (0..layers)
            .map(|layer| {
                [&position, &normal, &flux, &depth]
                    .map(|t| crate::gi::resources::layer_view(t, "gi.rsm.layer", layer))
            })
            .collect();
        let lights = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gi.rsm.lights"),
            size: (MAX_RSM_LAYERS * std::mem::size_of::<GpuRsmLight>()) as u64,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::UNIFORM
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // A uniform buffer holding `contents` and its one-binding group on `layout`.
        let uniform_group = |label: String, contents: &[u8], layout| {
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&label),
                contents,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            let group = binding::group(
                device,
                &format!("{label}.bind_group"),
                layout,
                &[(0, buffer.as_entire_binding())],
            );
            (buffer, group)
        };
        // The RSM shades no transparent surface: its frame groups hold unlit probes.
        let unlit = crate::raster::glass_probes::unlit_probes(device);
        let per_layer = (0..layers)
            .map(|i| {
                let frame = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some(&format!("gi.rsm.{i}.frame")),
                    contents: bytemuck::bytes_of(&FrameUniforms::default()),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                let frame_group = layouts.frame_group(
                    device,
                    &format!("gi.rsm.{i}.frame.bind_group"),
                    &frame,
                    &unlit,
                );
                let (params, params_group) = uniform_group(
                    format!("gi.rsm.{i}.params"),
                    bytemuck::bytes_of(&RsmParams::default()),
                    &params_layout,
                );
                (frame, frame_group, params, params_group)
            })
            .collect();
        Ok(Self {
            size,
            layers,
            position,
            normal,
            flux,
            depth,
            transmittance: TransmittanceMap::new(ctx, layouts, size, layers)?,
            array_views,
            layer_views,
            lights,
            views: Vec::new(),
            per_layer,
            pipeline,
        })
    }

    /// Map size in texels per axis.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// Array layers (views) the maps have room for.
    pub fn layers(&self) -> u32 {
        self.layers
    }

    /// Projects `scene`'s lights and writes every layer's uniforms and the `lights` buffer.
    /// The maps must have room for the scene's views ([`layers_for`]); views past
    /// [`Self::layers`] are left out.
    pub fn prepare(&mut self, ctx: &Context, scene: &GpuScene) {
        self.views = rsm_views(scene, self.size);
        self.views.truncate(self.layers as usize);
        let mut gpu_lights = [GpuLight::default(); MAX_LIGHTS];
        for (slot, light) in gpu_lights.iter_mut().zip(&scene.lights) {
            *slot = *light;
        }
        let rsm_lights: Vec<GpuRsmLight> = self
            .views
            .iter()
            .map(|l| GpuRsmLight {
                view_proj: l
                    .projection
                    .map_or([[0.0; 4]; 4], |p| p.view_proj.to_cols_array_2d()),
            })
            .collect();
        if !rsm_lights.is_empty() {
            ctx.queue
                .write_buffer(&self.lights, 0, bytemuck::cast_slice(&rsm_lights));
        }
        let count = scene.lights.len().min(MAX_LIGHTS) as f32;
        for (view, (frame, _, params, _)) in self.views.iter().zip(&self.per_layer) {
            let Some(projection) = view.projection else {
                continue;
            };
            let uniforms = FrameUniforms {
                view_proj: projection.view_proj.to_cols_array_2d(),
                eye: [0.0, 0.0, 0.0, 1.0],
                viewport: [self.size as f32, self.size as f32, count, 0.0],
                ambient: [0.0; 4],
                lights: gpu_lights,
            };
            ctx.queue
                .write_buffer(frame, 0, bytemuck::bytes_of(&uniforms));
            let size = self.size as f32;
            let i = view.light;
            let shape = match projection.kind {
                ProjectionKind::Orthographic { width, height } => {
                    [0.0, (width / size) * (height / size), size, i as f32]
                }
                ProjectionKind::Perspective { fov } => [1.0, (fov * 0.5).tan(), size, i as f32],
            };
            ctx.queue
                .write_buffer(params, 0, bytemuck::bytes_of(&RsmParams { shape }));
        }
    }

    /// Records one pass per layer in use (timestamp scope `gi.rsm`): clears the layer (w = 0,
    /// depth 1) and draws the opaque meshes from the view, skipping those whose bounds lie
    /// outside it ([`outside_view_sides`]: most of a scene for each face of a point light's
    /// cube); then the layer's transmittance pass (`gi.rsm.filter`, [`TransmittanceMap::encode`]).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, scene: &GpuScene, timer: &PassTimer) {
        for (layer, info) in self.views.iter().enumerate() {
            let (_, frame_group, _, params_group) = &self.per_layer[layer];
            let [position, normal, flux, depth] = &self.layer_views[layer];
            {
                let color = |view| {
                    Some(binding::color_attachment(
                        view,
                        wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    ))
                };
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("gi.rsm"),
                    timestamp_writes: timer.render_pass("gi.rsm"),
                    color_attachments: &[color(position), color(normal), color(flux)],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: depth,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    ..Default::default()
                });
                if let Some(projection) = &info.projection {
                    pass.set_pipeline(&self.pipeline);
                    pass.set_bind_group(0, frame_group, &[]);
                    pass.set_bind_group(2, params_group, &[]);
                    for mesh in scene.opaque().filter(|m| {
                        crate::gi::resources::is_surface(m)
                            && !outside_view_sides(m.bounds, &projection.view_proj)
                    }) {
                        mesh.draw(&mut pass);
                    }
                }
            }
            let target = FilterLayer {
                layer,
                flux,
                depth,
                frame_group,
            };
            self.transmittance.encode(
                encoder,
                scene,
                target,
                info.projection.as_ref().map(|p| &p.view_proj),
                timer,
            );
        }
    }
}

/// The RSM views of `scene`'s lights (at most [`MAX_LIGHTS`]) over [`light_bounds`], for maps of `size²`, in layer order: each light's [`light_views`] in turn.
pub fn rsm_views(scene: &GpuScene, size: u32) -> Vec<RsmView> {
    let bounds = light_bounds(scene);
    let lights = scene.light_sources.iter().take(MAX_LIGHTS).enumerate();
    lights
        .flat_map(|(index, light)| {
            let projections = match bounds {
                Some((min, max)) => light_views(light, min, max),
                None => vec![None; view_count(light)],
            };
            projections.into_iter().map(move |projection| {
                let texel_world = projection.map_or(0.0, |p| match p.kind {
                    ProjectionKind::Orthographic { width, height } => {
                        width.max(height) / size as f32
                    }
                    ProjectionKind::Perspective { fov } => 2.0 * (fov * 0.5).tan() / size as f32,
                });
                RsmView {
                    light: index,
                    projection,
                    texel_world,
                }
            })
        })
        .collect()
}

/// The RSM layers `lights` need (the first [`MAX_LIGHTS`] of them): six per point light, one
/// per directional or spot light ([`view_count`]).
pub fn layers_for(lights: &[Light]) -> u32 {
    lights
        .iter()
        .take(MAX_LIGHTS)
        .map(view_count)
        .sum::<usize>() as u32
}

/// Checks that `layers` RSM layers of `size²` fit `limits` (for every RSM texture and the
/// reduced VPL map alike): [`Error::InvalidSetting`] naming the RSM size
/// ([`Setting::RsmSize`]) beyond `max_texture_dimension_2d`, or the scene's lights
/// ([`Setting::Lights`]) needing more layers than `max_texture_array_layers`.
pub fn check_limits(limits: &wgpu::Limits, size: u32, layers: u32) -> Result<()> {
    let max = limits.max_texture_dimension_2d;
    if size > max {
        return Err(Error::invalid(
            Setting::RsmSize,
            format!("{size} exceeds the adapter's max_texture_dimension_2d {max}"),
        ));
    }
    let max = limits.max_texture_array_layers;
    if layers > max {
        return Err(Error::invalid(
            Setting::Lights,
            format!(
                "the lights need {layers} RSM layers (6 per point light for its cube map, 1 per \
                 directional or spot light), beyond the adapter's max_texture_array_layers {max}"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point() -> Light {
        Light::Point {
            position: [0.0; 3],
            color: [1.0; 3],
            intensity: 1.0,
        }
    }

    #[test]
    fn point_lights_take_six_layers_and_the_limits_are_checked() {
        let spot = Light::Spot {
            position: [0.0; 3],
            direction: [0.0, -1.0, 0.0],
            color: [1.0; 3],
            intensity: 1.0,
            cone_degrees: 30.0,
        };
        assert_eq!(layers_for(&[point(), spot.clone(), point()]), 13);
        assert_eq!(layers_for(&vec![point(); 20]), 6 * MAX_LIGHTS as u32);
        let limits = wgpu::Limits {
            max_texture_dimension_2d: 1024,
            max_texture_array_layers: 12,
            ..wgpu::Limits::default()
        };
        assert!(check_limits(&limits, 1024, 12).is_ok());
        let e = check_limits(&limits, 1024, 13).unwrap_err().to_string();
        assert!(
            e.contains("13 RSM layers") && e.contains("max_texture_array_layers 12"),
            "{e}"
        );
        assert!(e.starts_with("invalid light count"), "{e}");
        let e = check_limits(&limits, 1025, 1).unwrap_err().to_string();
        assert!(
            e.contains("RSM size") && e.contains("max_texture_dimension_2d 1024"),
            "{e}"
        );
    }
}
