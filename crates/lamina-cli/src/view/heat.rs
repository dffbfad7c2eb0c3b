//! The depth-complexity view: captured lists as a heat-map texture.

use super::panel::RendererChoice;

/// The depth-complexity heat map of captured lists, as a texture the blit can show: fragments
/// per pixel on the bench's ramp, scaled to the frame's maximum; `None` when the lists are not
/// one per pixel.
pub fn heat_texture(
    ctx: &lamina::gpu::Context,
    choice: &RendererChoice,
    capture: &lamina::ListCapture,
) -> Option<wgpu::Texture> {
    let (w, h) = (choice.width, choice.height);
    if capture.heads.len() != (w * h) as usize {
        return None;
    }
    let c = crate::bench::measure::DepthComplexity::from_lists(&capture.heads, &capture.nodes);
    let mut rgba8 = Vec::with_capacity(c.counts.len() * 4);
    for &n in &c.counts {
        let [r, g, b] = if n == 0 {
            [20, 20, 24]
        } else {
            crate::bench::chart::ramp(n as f32 / c.max.max(1) as f32)
        };
        rgba8.extend_from_slice(&[r, g, b, 255]);
    }
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("view.heat_map"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: lamina::frame::OUTPUT_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    ctx.queue.write_texture(
        texture.as_image_copy(),
        &rgba8,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * w),
            rows_per_image: Some(h),
        },
        texture.size(),
    );
    Some(texture)
}
