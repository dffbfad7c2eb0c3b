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
        Self::with_format(device, label, targets.size(), targets.samples, HDR_FORMAT)
    }

    /// A texture of `size`, `samples` and `format` (an app's colour target, for
    /// [`crate::oit::embed`]).
    pub fn with_format(
        device: &wgpu::Device,
        label: &str,
        size: (u32, u32),
        samples: u32,
        format: wgpu::TextureFormat,
    ) -> Self {
        // Multisampled textures must allow RENDER_ATTACHMENT, though this one is only copied to.
        let texture = crate::gpu::binding::texture_2d(
            device,
            label,
            size,
            samples,
            format,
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
        let texel = u64::from(self.texture.format().block_copy_size(None).unwrap_or(8));
        texel
            * u64::from(size.width)
            * u64::from(size.height)
            * u64::from(self.texture.sample_count())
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
        self.copy_from(encoder, source, inputs.transparent_rect);
    }

    /// Records the copy of `rect` (`[x, y, w, h]`) of `source`, which has this copy's size,
    /// samples and format; all of it under MSAA (multisampled copies must be whole).
    pub fn copy_from(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::Texture,
        rect: [u32; 4],
    ) {
        let size = self.texture.size();
        let [x, y, w, h] = if self.texture.sample_count() > 1 {
            [0, 0, size.width, size.height]
        } else {
            rect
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
