//! The store pass's overflow targets: where fragments that find no room in the pool are
//! blended order-independently (`docs/linked-list-oit.md`, "When the pool is full").

use crate::raster::targets::Targets;

/// The store pass's overflow targets (see the module docs, "Overflow"): `accum` (`Rgba16Float`,
/// cleared to 0) sums `(α·c, α)` of the fragments that found no room in the pool, `revealage`
/// (`R16Float`, cleared to 1) multiplies their `1 − α`. They have the scene's sample count.
pub(super) struct OverflowTargets {
    pub(super) accum: wgpu::Texture,
    pub(super) accum_view: wgpu::TextureView,
    pub(super) revealage: wgpu::Texture,
    pub(super) revealage_view: wgpu::TextureView,
}

/// The format of [`OverflowTargets::accum`].
pub(super) const OVERFLOW_ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The format of [`OverflowTargets::revealage`].
pub(super) const OVERFLOW_REVEALAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

impl OverflowTargets {
    pub(super) fn new(device: &wgpu::Device, targets: &Targets) -> Self {
        let (width, height) = targets.size();
        let make = |label, format| {
            let texture = crate::gpu::binding::texture_2d(
                device,
                label,
                (width, height),
                targets.samples,
                format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let view = texture.create_view(&Default::default());
            (texture, view)
        };
        let (accum, accum_view) = make("oit.linked_list.overflow.accum", OVERFLOW_ACCUM_FORMAT);
        let (revealage, revealage_view) = make(
            "oit.linked_list.overflow.revealage",
            OVERFLOW_REVEALAGE_FORMAT,
        );
        Self {
            accum,
            accum_view,
            revealage,
            revealage_view,
        }
    }

    /// The store pipeline's colour targets: `accum` adds, `revealage` multiplies by `1 − src`.
    pub(super) fn color_targets() -> [Option<wgpu::ColorTargetState>; 2] {
        crate::raster::blend::weighted_accumulation_targets(
            OVERFLOW_ACCUM_FORMAT,
            OVERFLOW_REVEALAGE_FORMAT,
        )
    }

    /// The store pass's colour attachments, cleared.
    pub(super) fn attachments(&self) -> [Option<wgpu::RenderPassColorAttachment<'_>>; 2] {
        let clear = |view, value| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(value),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        [
            clear(&self.accum_view, wgpu::Color::TRANSPARENT),
            clear(&self.revealage_view, wgpu::Color::WHITE),
        ]
    }

    /// Bytes of GPU memory held.
    pub(super) fn memory_bytes(&self) -> u64 {
        [&self.accum, &self.revealage]
            .iter()
            .map(|t| {
                let size = t.size();
                let texel = u64::from(t.format().block_copy_size(None).unwrap_or(8));
                texel * u64::from(size.width) * u64::from(size.height) * u64::from(t.sample_count())
            })
            .sum()
    }
}
