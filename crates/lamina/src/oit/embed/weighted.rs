//! [`WeightedOit`]: weighted blended OIT (McGuire & Bavoil, JCGT 2013) with [`ExactOit`]'s
//! shape, for apps that trade exactness for one pass and no per-pixel storage.
//!
//! # Implementation details
//! - The app's pass accumulates into two targets, the same formats and blend states as
//!   [`ExactOit::store_targets`] (`weighted.wgsl`: weight from the window depth, the paper's
//!   equation 10); [`WeightedOit::resolve`] divides out the weights and blends the average over
//!   the app's colour target (Lamina's `oit.weighted_blended.composite`).
//! - The bind group at [`EmbedDescriptor::group`] is empty, so the app's pipeline layouts are
//!   the same for both components.
//! - Single-sample targets only: under MSAA, [`WeightedOit::new`] refuses.
//! - Memory: `10·W·H` bytes (`Rgba16Float` and `R16Float`).
//!
//! [`ExactOit`]: super::ExactOit
//! [`ExactOit::store_targets`]: super::ExactOit::store_targets

use super::{check_descriptor, library_source, store_targets, EmbedDescriptor};
use crate::gpu::requirements::{self, Missing};
use crate::gpu::{binding, Context};
use crate::oit::linked_list::overflow::OverflowTargets;
use crate::oit::weighted_blended::{composite_target, REQUIREMENTS};
use crate::raster::fullscreen::fullscreen_pipeline;
use crate::{Error, Result};

/// Weighted blended OIT for an app's own frame: see the module documentation.
pub struct WeightedOit {
    desc: EmbedDescriptor,
    targets: OverflowTargets,
    layout: wgpu::BindGroupLayout,
    bind_group: wgpu::BindGroup,
    composite_pipeline: wgpu::RenderPipeline,
    composite_bind_group: wgpu::BindGroup,
}

impl WeightedOit {
    /// What `ctx`'s adapter lacks for the component (empty: it can be created).
    pub fn missing(ctx: &Context) -> Vec<Missing> {
        requirements::missing(&ctx.adapter, REQUIREMENTS)
    }

    /// Creates the accumulation targets and the composite for `desc` (single-sample only).
    pub fn new(ctx: &Context, desc: &EmbedDescriptor) -> Result<Self> {
        let missing = Self::missing(ctx);
        if !missing.is_empty() {
            return Err(Error::Unsupported {
                adapter: ctx.info.name.clone(),
                technique: "embedded weighted blended OIT".into(),
                missing,
            });
        }
        check_descriptor(ctx, desc)?;
        if desc.samples != 1 {
            return Err(Error::invalid(
                crate::error::Setting::Msaa,
                format!(
                    "{} samples: the embedded weighted blended component composites single-sample targets only; use ExactOit under MSAA",
                    desc.samples
                ),
            ));
        }
        let module = crate::shaders::program("oit.weighted_blended.composite", &[])?.module(ctx)?;
        ctx.scoped("creating embedded weighted blended OIT", || {
            let device = &ctx.device;
            let targets =
                OverflowTargets::new(device, (desc.width, desc.height), 1, "oit.embed.weighted");
            let layout = binding::layout(device, "oit.embed.weighted.layout", &[]);
            let bind_group = binding::group(device, "oit.embed.weighted.bind_group", &layout, &[]);
            let composite_layout = binding::layout(
                device,
                "oit.embed.weighted.composite.layout",
                &[binding::color_texture(0), binding::color_texture(1)],
            );
            let composite_bind_group = binding::group(
                device,
                "oit.embed.weighted.composite.bind_group",
                &composite_layout,
                &[
                    (0, wgpu::BindingResource::TextureView(&targets.accum_view)),
                    (
                        1,
                        wgpu::BindingResource::TextureView(&targets.revealage_view),
                    ),
                ],
            );
            let composite_pipeline = fullscreen_pipeline(
                ctx,
                &module,
                "fs_composite",
                &[Some(&composite_layout)],
                composite_target(desc.color_format),
                &format!("oit.embed.weighted.composite.{:?}", desc.color_format),
                1,
            );
            Self {
                desc: desc.clone(),
                targets,
                layout,
                bind_group,
                composite_pipeline,
                composite_bind_group,
            }
        })
    }

    /// The WGSL library: the same functions as [`super::ExactOit::wgsl`].
    pub fn wgsl(&self) -> Result<String> {
        Self::library(self.desc.group)
    }

    /// [`Self::wgsl`] without a component.
    pub fn library(group: u32) -> Result<String> {
        Ok(library_source(
            crate::shaders::program("oit.embed.weighted", &[])?,
            group,
        ))
    }

    /// The library as a naga_oil composable module, imported as `lamina::oit`.
    #[cfg(feature = "naga_oil")]
    pub fn composable_module(
        &self,
    ) -> Result<naga_oil::compose::ComposableModuleDescriptor<'static>> {
        Ok(super::composable(self.wgsl()?))
    }

    /// The (empty) bind group layout for [`EmbedDescriptor::group`].
    pub fn bind_group_layout(&self) -> &wgpu::BindGroupLayout {
        &self.layout
    }

    /// The (empty) bind group for [`EmbedDescriptor::group`].
    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    /// The colour targets of the app's transparent pipelines (as [`super::ExactOit::store_targets`]).
    pub fn store_targets(&self) -> [Option<wgpu::ColorTargetState>; 2] {
        store_targets()
    }

    /// The colour attachments of the app's transparent pass, cleared at its start.
    pub fn store_attachments(&self) -> [Option<wgpu::RenderPassColorAttachment<'_>>; 2] {
        self.targets.attachments()
    }

    /// Nothing to clear: the accumulation targets are cleared by the transparent pass itself.
    /// Kept so that the two components are called the same way.
    pub fn begin(&self, _encoder: &mut wgpu::CommandEncoder) {}

    /// Records the composite over `color` (the app's single-sample colour target).
    /// `resolve_target` must be `None`.
    pub fn resolve(
        &mut self,
        _ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::Texture,
        resolve_target: Option<&wgpu::TextureView>,
    ) -> Result<()> {
        let size = color.size();
        if (size.width, size.height) != (self.desc.width, self.desc.height)
            || color.format() != self.desc.color_format
            || color.sample_count() != 1
            || resolve_target.is_some()
        {
            return Err(Error::invalid(
                crate::error::Setting::EmbedTarget,
                format!(
                    "composite onto a {}x{} {:?} target with {} samples: the component was created for a single-sample {}x{} {:?} target",
                    size.width, size.height, color.format(), color.sample_count(),
                    self.desc.width, self.desc.height, self.desc.color_format
                ),
            ));
        }
        let view = color.create_view(&Default::default());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("oit.embed.weighted.composite"),
            color_attachments: &[Some(binding::color_attachment(&view, wgpu::LoadOp::Load))],
            ..Default::default()
        });
        pass.set_pipeline(&self.composite_pipeline);
        pass.set_bind_group(0, &self.composite_bind_group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }

    /// No statistics to collect; kept so that the two components are called the same way.
    pub fn after_submit(&mut self, _ctx: &Context) -> Result<Option<super::EmbedStats>> {
        Ok(None)
    }

    /// Bytes of GPU memory the component holds.
    pub fn memory_bytes(&self) -> u64 {
        self.targets.memory_bytes()
    }
}
