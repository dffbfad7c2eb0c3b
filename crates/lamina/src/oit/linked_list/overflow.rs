//! The store pass's overflow targets: where fragments that find no room in the pool are
//! blended order-independently (`docs/linked-list-oit.md`, "When the pool is full").

/// The store pass's overflow targets (see the module docs, "Overflow"): `accum` (`Rgba16Float`,
/// cleared to 0) sums `(α·c, α)` of the fragments that found no room in the pool, `revealage`
/// (`R16Float`, cleared to 1) multiplies their `1 − α`. They have the scene's sample count.
/// The embeddable components ([`crate::oit::embed`]) give them to the app's transparent pass.
pub(crate) struct OverflowTargets {
    pub(crate) accum: wgpu::Texture,
    pub(crate) accum_view: wgpu::TextureView,
    pub(crate) revealage: wgpu::Texture,
    pub(crate) revealage_view: wgpu::TextureView,
}

/// The format of [`OverflowTargets::accum`].
pub(crate) const OVERFLOW_ACCUM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The format of [`OverflowTargets::revealage`].
pub(crate) const OVERFLOW_REVEALAGE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

impl OverflowTargets {
    /// Targets of `size` with `samples` samples, labelled `{prefix}.accum` and
    /// `{prefix}.revealage`.
    pub(crate) fn new(
        device: &wgpu::Device,
        (width, height): (u32, u32),
        samples: u32,
        prefix: &str,
    ) -> Self {
        let make = |label: String, format| {
            let texture = crate::gpu::binding::texture_2d(
                device,
                &label,
                (width, height),
                samples,
                format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let view = texture.create_view(&Default::default());
            (texture, view)
        };
        let (accum, accum_view) = make(format!("{prefix}.accum"), OVERFLOW_ACCUM_FORMAT);
        let (revealage, revealage_view) =
            make(format!("{prefix}.revealage"), OVERFLOW_REVEALAGE_FORMAT);
        Self {
            accum,
            accum_view,
            revealage,
            revealage_view,
        }
    }

    /// The store pipeline's colour targets: `accum` adds, `revealage` multiplies by `1 − src`.
    pub(crate) fn color_targets() -> [Option<wgpu::ColorTargetState>; 2] {
        crate::raster::blend::weighted_accumulation_targets(
            OVERFLOW_ACCUM_FORMAT,
            OVERFLOW_REVEALAGE_FORMAT,
        )
    }

    /// The store pass's colour attachments, cleared.
    pub(crate) fn attachments(&self) -> [Option<wgpu::RenderPassColorAttachment<'_>>; 2] {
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
    pub(crate) fn memory_bytes(&self) -> u64 {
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
