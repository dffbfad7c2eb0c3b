//! A copy of the opaque image for resolves that composite over it without blending.

use crate::raster::formats::HDR_FORMAT;
use crate::raster::pass::PassInputs;
use crate::raster::targets::Targets;

/// A copy of the opaque colour that a resolve reads and composites over, because it writes its
/// result without blending (see `docs/linked-list-oit.md`, "Blend modes"). It has the sample count of the
/// scene colour target it copies ([`Targets::scene_color_view`]).
pub struct OpaqueCopy {
    texture: wgpu::Texture,
    /// View for binding as `texture_2d` (one sample) or `texture_multisampled_2d`.
    pub view: wgpu::TextureView,
}

impl OpaqueCopy {
    /// A texture matching the scene colour target of `targets`.
    pub fn new(device: &wgpu::Device, targets: &Targets, label: &str) -> Self {
        let (width, height) = targets.size();
        // Multisampled textures must allow RENDER_ATTACHMENT, though this one is only copied to.
        let texture = crate::gpu::binding::texture_2d(
            device,
            label,
            (width, height),
            targets.samples,
            HDR_FORMAT,
            wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let view = texture.create_view(&Default::default());
        Self { texture, view }
    }

    /// Bytes of GPU memory held.
    pub fn memory_bytes(&self) -> u64 {
        let size = self.texture.size();
        8 * u64::from(size.width) * u64::from(size.height) * u64::from(self.texture.sample_count())
    }

    /// Records the copy of the scene colour target: only the transparent rectangle with one
    /// sample (the resolve reads nothing else), the whole image under MSAA (multisampled copies
    /// must be whole).
    pub fn encode(&self, encoder: &mut wgpu::CommandEncoder, inputs: &PassInputs<'_>) {
        let targets = inputs.targets;
        let source = targets
            .hdr_samples
            .as_ref()
            .map_or(&targets.hdr, |(t, _)| t);
        let (width, height) = targets.size();
        let [x, y, w, h] = if targets.samples > 1 {
            [0, 0, width, height]
        } else {
            inputs.transparent_rect
        };
        if w == 0 || h == 0 {
            return;
        }
        let at = |texture| wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x, y, z: 0 },
            aspect: wgpu::TextureAspect::All,
        };
        encoder.copy_texture_to_texture(
            at(source),
            at(&self.texture),
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
    }
}
