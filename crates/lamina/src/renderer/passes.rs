//! The renderer's own pieces of a frame: the frame uniforms and the encode pipeline.

use crate::gpu::{binding, Context};
use crate::raster::formats::OUTPUT_FORMAT;
use crate::raster::fullscreen::fullscreen_pipeline;
use crate::raster::scene::GpuScene;
use crate::raster::targets::Targets;
use lamina_core::layout::{FrameUniforms, GpuLight, MAX_LIGHTS};
use lamina_core::scene::Camera;

/// Ambient light added to every lit surface.
pub const AMBIENT: [f32; 3] = [0.12, 0.12, 0.13];

/// Builds the frame uniforms for `camera` at `width × height`.
pub(super) fn frame_uniforms(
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

pub(super) fn encode_pipeline(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    targets: &Targets,
) -> (wgpu::RenderPipeline, wgpu::BindGroup) {
    let device = &ctx.device;
    let layout = binding::layout(device, "frame.encode.layout", &[binding::color_texture(0)]);
    let pipeline = fullscreen_pipeline(
        ctx,
        module,
        "fs_encode",
        &[Some(&layout)],
        OUTPUT_FORMAT.into(),
        "frame.encode.pipeline",
        1,
    );
    let bind_group = binding::group(
        device,
        "frame.encode.bind_group",
        &layout,
        &[(0, wgpu::BindingResource::TextureView(&targets.hdr_view))],
    );
    (pipeline, bind_group)
}
