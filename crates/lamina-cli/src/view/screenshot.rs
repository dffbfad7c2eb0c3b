//! Screenshots: the image the window shows (`--screenshot`, F12) and the whole window
//! (`--window-screenshot`) as PNGs.

use super::surface::Gpu;
use anyhow::{bail, Context as _, Result};
use lamina::gpu::readback::TextureCopy;
use lamina::gpu::Context;
use std::path::Path;

/// Saves `texture` (the image without the panel) as a PNG.
pub fn save_texture(ctx: &Context, texture: &wgpu::Texture, path: &Path) -> Result<()> {
    let mut encoder = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view.screenshot"),
        });
    let copy = TextureCopy::record(&ctx.device, &mut encoder, texture, 4);
    ctx.queue.submit([encoder.finish()]);
    let rgba8 = copy.read(ctx)?;
    lamina::image::write_png(path, texture.width(), texture.height(), &rgba8)
        .with_context(|| format!("saving the screenshot {}", path.display()))?;
    eprintln!(
        "view: saved {}×{} screenshot {}",
        texture.width(),
        texture.height(),
        path.display()
    );
    Ok(())
}

/// With `path`, records a copy of the surface's `texture` for [`save_window`]; fails where the
/// surface allows no copies from it.
pub fn record_window(
    gpu: &Gpu,
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    path: Option<&Path>,
) -> Result<Option<TextureCopy>> {
    match path {
        Some(_) if gpu.config.usage.contains(wgpu::TextureUsages::COPY_SRC) => Ok(Some(
            TextureCopy::record(&gpu.ctx.device, encoder, texture, 4),
        )),
        Some(path) => bail!(
            "this surface does not allow copies from it; cannot save {}",
            path.display()
        ),
        None => Ok(None),
    }
}

/// Saves the window's pixels that `copy` recorded (a `width`×`height` surface in `format`)
/// as an opaque RGBA PNG.
pub fn save_window(
    ctx: &Context,
    copy: TextureCopy,
    (width, height, format): (u32, u32, wgpu::TextureFormat),
    path: &Path,
) -> Result<()> {
    let mut pixels = copy.read(ctx)?;
    if matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    ) {
        pixels.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
    }
    pixels.chunks_exact_mut(4).for_each(|p| p[3] = 255);
    lamina::image::write_png(path, width, height, &pixels)
        .with_context(|| format!("saving the window screenshot {}", path.display()))?;
    eprintln!(
        "view: saved the window ({width}×{height}) to {}",
        path.display()
    );
    Ok(())
}
