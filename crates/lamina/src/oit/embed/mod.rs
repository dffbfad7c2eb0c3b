//! Lamina's OIT inside an app that owns its device, its pipelines and its render targets.
//!
//! The app keeps its own opaque pass, its own materials and its own transparent pipelines. A
//! component adds what order-independent transparency needs around them:
//!
//! 1. [`ExactOit::new`] (or [`WeightedOit::new`]) on a [`Context::from_device`] for the app's
//!    size, sample count and colour format;
//! 2. the app's transparent pipelines add [`ExactOit::bind_group_layout`] at the index the app
//!    chose ([`EmbedDescriptor::group`]), draw into [`ExactOit::store_targets`] with the app's
//!    depth buffer tested and not written, and their WGSL includes [`ExactOit::wgsl`] (or
//!    imports it through naga_oil, [`ExactOit::composable_module`]) and returns
//!    `oit_store(position, colour, coverage)` with its own shaded colour;
//! 3. each frame: [`ExactOit::begin`] clears the lists; the app's transparent pass, begun on
//!    [`ExactOit::store_attachments`], draws with [`ExactOit::bind_group`];
//!    [`ExactOit::resolve`] composites onto the app's colour target; after the app submits,
//!    [`ExactOit::after_submit`] collects the statistics of earlier frames without waiting and
//!    grows the pool when a frame needed more.
//!
//! [`ExactOit`] is the linked list of Yang, Hensley, Grün and Thibieroz (EGSR 2010) with what
//! Lamina's own renderer has: MSAA with both resolves, blend modes, both node layouts and
//! lossless overflow. [`WeightedOit`] (McGuire & Bavoil, JCGT 2013) has the same shape and WGSL
//! calls, so an app swaps one for the other by changing one line. See `docs/embedding.md`.
//!
//! [`Context::from_device`]: crate::gpu::Context::from_device

mod exact;
mod weighted;

pub use exact::{
    EmbedStats, ExactOit, StorePass, EARLY_DEPTH_REQUIREMENTS, EXACT_REQUIREMENTS,
    EXPLICIT_DEPTH_REQUIREMENTS,
};
pub use weighted::WeightedOit;

use crate::oit::config::MsaaResolve;
use crate::oit::linked_list::overflow::OverflowTargets;
use crate::oit::sort::SortMethod;
use crate::ppll::NodeLayout;

/// What a component is created for: the app's target and the OIT settings.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbedDescriptor {
    /// Width of the app's colour and depth targets, in pixels.
    pub width: u32,
    /// Height, in pixels.
    pub height: u32,
    /// Their sample count: 1, or the MSAA count of the app's transparent pass.
    pub samples: u32,
    /// The format of the colour target that [`ExactOit::resolve`] composites onto.
    pub color_format: wgpu::TextureFormat,
    /// The bind group index at which the app's transparent pipelines bind the component.
    pub group: u32,
    /// Pool capacity in fragments; `None` for Lamina's default,
    /// [`DEFAULT_FRAGMENTS_PER_PIXEL`](crate::ppll::DEFAULT_FRAGMENTS_PER_PIXEL) per pixel (per
    /// sample under MSAA).
    pub pool_fragments: Option<u64>,
    /// Node layout of the pool ([`NodeLayout`]). `Compact12` stores the `over` blend mode only:
    /// with it, `oit_store_blended`'s `mode` is not kept, so use it only for `over` materials.
    pub node_layout: NodeLayout,
    /// Which MSAA resolve runs when `samples > 1`.
    pub msaa_resolve: MsaaResolve,
    /// How the resolve sorts each list.
    pub sort: SortMethod,
    /// Grow the pool, a few frames late and without waiting, when a frame needed more.
    pub pool_growth: bool,
}

impl EmbedDescriptor {
    /// A descriptor for a `width × height` single-sample target of `color_format`, the
    /// component at bind group 2, every other setting at Lamina's default.
    pub fn new(width: u32, height: u32, color_format: wgpu::TextureFormat) -> Self {
        Self {
            width,
            height,
            samples: 1,
            color_format,
            group: 2,
            pool_fragments: None,
            node_layout: NodeLayout::default(),
            msaa_resolve: MsaaResolve::default(),
            sort: SortMethod::default(),
            pool_growth: true,
        }
    }
}

/// The source of a component's WGSL library for the app's bind group index `group`: the library
/// reads the constant `OIT_GROUP`, defined first.
fn library_source(library: &crate::shaders::Program, group: u32) -> String {
    let constant = library.library.unwrap_or("OIT_GROUP");
    format!("const {constant}: u32 = {group}u;\n{}", library.source)
}

/// The naga_oil module of a component's library, imported as `lamina::oit`.
#[cfg(feature = "naga_oil")]
fn composable(source: String) -> naga_oil::compose::ComposableModuleDescriptor<'static> {
    naga_oil::compose::ComposableModuleDescriptor {
        source: Box::leak(source.into_boxed_str()),
        file_path: "lamina/oit.wgsl",
        language: naga_oil::compose::ShaderLanguage::Wgsl,
        as_name: Some("lamina::oit".into()),
        ..Default::default()
    }
}

/// The two store targets of both components (see [`ExactOit::store_targets`]).
fn store_targets() -> [Option<wgpu::ColorTargetState>; 2] {
    OverflowTargets::color_targets()
}

/// Rejects a size or sample count the device cannot render.
fn check_descriptor(ctx: &crate::gpu::Context, desc: &EmbedDescriptor) -> crate::Result<()> {
    ctx.check_size(desc.width, desc.height)?;
    if !matches!(desc.samples, 1 | 2 | 4 | 8 | 16) {
        return Err(crate::Error::invalid(
            crate::error::Setting::Msaa,
            format!("{} samples: 1, 2, 4, 8 or 16", desc.samples),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
