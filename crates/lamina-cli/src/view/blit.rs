//! Puts the renderer's output image on the window: one full-screen triangle that loads the
//! `Rgba8UnormSrgb` output texel for texel into whatever format the surface reports
//! (`Bgra8UnormSrgb` on most X11 and Wayland drivers; a linear format gets the sRGB encoding in
//! the shader, so the picture is the same either way).

use lamina::gpu::{binding, Context};

/// The blit's fragment shaders, composed after lamina's full-screen vertex shader.
pub const SHADER: &str = include_str!("blit.wgsl");

/// The blit program: [`lamina::shaders::FULLSCREEN`] and [`SHADER`].
fn program() -> String {
    format!("{}\n{SHADER}", lamina::shaders::FULLSCREEN)
}

/// A pipeline for one surface format.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl Blit {
    /// Builds the pipeline that draws into `format`: an sRGB surface encodes on store, a
    /// linear one gets the encoding in the shader (`fs_blit_encode`).
    pub fn new(ctx: &Context, format: wgpu::TextureFormat) -> lamina::Result<Self> {
        let module = lamina::shaders::compile(ctx, "view.blit", &program())?;
        let layout = binding::layout(
            &ctx.device,
            "view.blit.layout",
            &[binding::texture(
                0,
                wgpu::TextureSampleType::Float { filterable: false },
            )],
        );
        let entry = if format.is_srgb() {
            "fs_blit"
        } else {
            "fs_blit_encode"
        };
        let pipeline = lamina::frame::fullscreen_pipeline(
            ctx,
            &module,
            entry,
            &[Some(&layout)],
            format.into(),
            "view.blit.pipeline",
            1,
        );
        Ok(Self { pipeline, layout })
    }

    /// Records a pass that clears `target` and copies `source` (the renderer's output, which
    /// has `TEXTURE_BINDING`) onto it.
    pub fn draw(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::Texture,
        target: &wgpu::TextureView,
    ) {
        let view = source.create_view(&Default::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view.blit.bind_group"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            }],
        });
        lamina::raster::fullscreen::fullscreen_draw(
            encoder,
            "view.blit",
            None,
            target,
            &self.pipeline,
            &bind_group,
        );
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn blit_shader_parses_and_validates() {
        let module =
            naga::front::wgsl::parse_str(&crate::view::blit::program()).expect("blit.wgsl parses");
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .expect("blit.wgsl validates");
    }
}
