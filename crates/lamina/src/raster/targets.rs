//! The render targets of one size and sample count.

use crate::gpu::binding;
use crate::raster::formats::{HDR_FORMAT, OUTPUT_FORMAT};

/// The render targets of one size and sample count.
pub struct Targets {
    /// Linear HDR colour, single-sampled: the composite ends here and the encode pass reads it.
    pub hdr: wgpu::Texture,
    /// View of `hdr`.
    pub hdr_view: wgpu::TextureView,
    /// Multisampled linear HDR colour that the opaque pass and MSAA techniques draw into; `None`
    /// without MSAA, where they draw into `hdr`.
    pub hdr_samples: Option<(wgpu::Texture, wgpu::TextureView)>,
    /// Depth-stencil buffer ([`depth_stencil_format`](crate::raster::formats::depth_stencil_format)), with `samples` samples. The opaque pass
    /// writes depth and stencil; every later pass only reads them.
    pub depth: wgpu::Texture,
    /// View of both aspects of `depth`: for depth-stencil attachments.
    pub depth_view: wgpu::TextureView,
    /// View of the depth aspect of `depth` alone: for binding as a `texture_depth_2d` (or
    /// `texture_depth_multisampled_2d`).
    pub depth_sample_view: wgpu::TextureView,
    /// View of the stencil aspect of `depth` alone: for binding as a `texture_2d<u32>`.
    pub stencil_sample_view: wgpu::TextureView,
    /// The format of `depth`.
    pub depth_format: wgpu::TextureFormat,
    /// The 8-bit sRGB output.
    pub output: wgpu::Texture,
    /// View of `output`.
    pub output_view: wgpu::TextureView,
    /// MSAA samples per pixel (1 without MSAA).
    pub samples: u32,
}

impl Targets {
    /// Targets of `width × height` with `samples` samples and a `depth_format` depth-stencil
    /// buffer ([`crate::raster::formats::depth_stencil_format`] for the frame's own).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        samples: u32,
        depth_format: wgpu::TextureFormat,
    ) -> Self {
        let texture = |label: &str, format, usage, sample_count| {
            binding::texture_2d(device, label, (width, height), sample_count, format, usage)
        };
        use wgpu::TextureUsages as U;
        let hdr = texture(
            "frame.hdr",
            HDR_FORMAT,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
            1,
        );
        let hdr_samples = (samples > 1).then(|| {
            let t = texture(
                "frame.hdr.samples",
                HDR_FORMAT,
                // COPY_SRC: linked-list's per-sample resolve reads a copy of the opaque samples.
                U::RENDER_ATTACHMENT | U::TEXTURE_BINDING | U::COPY_SRC,
                samples,
            );
            let v = t.create_view(&Default::default());
            (t, v)
        });
        let depth = texture(
            "frame.depth",
            depth_format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
            samples,
        );
        let aspect_view = |label, aspect| {
            depth.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                aspect,
                ..Default::default()
            })
        };
        let output = texture(
            "frame.output",
            OUTPUT_FORMAT,
            U::RENDER_ATTACHMENT | U::COPY_SRC | U::TEXTURE_BINDING,
            1,
        );
        Self {
            hdr_view: hdr.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            depth_sample_view: aspect_view(
                "frame.depth.depth_only",
                wgpu::TextureAspect::DepthOnly,
            ),
            stencil_sample_view: aspect_view(
                "frame.depth.stencil_only",
                wgpu::TextureAspect::StencilOnly,
            ),
            depth_format,
            output_view: output.create_view(&Default::default()),
            hdr,
            hdr_samples,
            depth,
            output,
            samples,
        }
    }

    /// The colour view scene geometry draws into: the multisampled target under MSAA, else `hdr`.
    pub fn scene_color_view(&self) -> &wgpu::TextureView {
        self.hdr_samples.as_ref().map_or(&self.hdr_view, |(_, v)| v)
    }

    /// Where a pass drawing into [`Self::scene_color_view`] resolves to: `hdr` under MSAA.
    pub fn resolve_target(&self) -> Option<&wgpu::TextureView> {
        self.hdr_samples.as_ref().map(|_| &self.hdr_view)
    }

    /// A colour attachment on [`Self::scene_color_view`] that loads it and, under MSAA,
    /// resolves into `hdr` at the end of the pass.
    pub fn scene_color_attachment(&self) -> wgpu::RenderPassColorAttachment<'_> {
        wgpu::RenderPassColorAttachment {
            view: self.scene_color_view(),
            depth_slice: None,
            resolve_target: self.resolve_target(),
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        }
    }

    /// Records a pass that only resolves the multisampled HDR target into `hdr` (nothing without
    /// MSAA).
    pub fn resolve_samples(&self, encoder: &mut wgpu::CommandEncoder) {
        if self.hdr_samples.is_some() {
            encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("frame.resolve_samples"),
                color_attachments: &[Some(self.scene_color_attachment())],
                ..Default::default()
            });
        }
    }

    /// Width and height in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.hdr.width(), self.hdr.height())
    }
}

/// A single-sample screen-sized texture that a pass draws into and a later pass reads (a
/// technique's own intermediate target).
pub struct ScreenTarget {
    _texture: wgpu::Texture,
    /// The texture's default view.
    pub view: wgpu::TextureView,
}

impl ScreenTarget {
    /// A `size` texture of `format`, usable as a render attachment and a texture binding.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        size: (u32, u32),
        format: wgpu::TextureFormat,
    ) -> Self {
        use wgpu::TextureUsages as U;
        let (texture, view) = binding::screen_texture(
            device,
            label,
            size,
            format,
            U::RENDER_ATTACHMENT | U::TEXTURE_BINDING,
        );
        Self {
            _texture: texture,
            view,
        }
    }
}
