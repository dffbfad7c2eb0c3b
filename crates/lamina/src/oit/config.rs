//! What shapes a transparency technique: pool, tiles, depth test, MSAA, sort, nodes; and what
//! it is built from ([`BuildInputs`]).

use crate::gpu::Context;
use crate::raster::scene::SceneLayouts;
use crate::raster::targets::Targets;

/// The most screen tiles linked-list's work is split into (see [`Config::tiles`]).
pub const MAX_TILES: u32 = 64;

/// How the linked-list store pass keeps hidden fragments out of the lists.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthTest {
    /// `Early` when the adapter has `SHADER_EARLY_DEPTH_TEST`, else `Explicit`.
    #[default]
    Auto,
    /// `@early_depth_test(force)`: the hardware test runs before the shader.
    Early,
    /// The shader loads the opaque depth and discards hidden fragments itself.
    Explicit,
}

/// What one linked-list node stands for under MSAA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MsaaNodes {
    /// One node per fragment with its coverage mask: anti-aliased silhouettes and edges against
    /// anything behind, one node per covered pixel; surfaces that cross inside a pixel are
    /// ordered by their depth at the pixel centre.
    #[default]
    PerFragment,
    /// One node per covered sample, with that sample's depth: intersections are anti-aliased
    /// too, at up to `msaa` times the nodes.
    PerSample,
}

/// How linked-list OIT resolves its lists under MSAA.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MsaaResolve {
    /// A shader invocation per sample composites the fragments covering it; the hardware averages.
    #[default]
    PerSample,
    /// One invocation per pixel walks the list once and averages its samples' composites itself.
    PerPixel,
}

/// Everything a transparency technique is built for, besides the targets it draws into: the
/// part of [`crate::Settings`] that [`crate::oit`] reads (see each field there).
#[derive(Clone, Debug)]
pub struct Config {
    /// The technique.
    pub technique: crate::oit::technique::TechniqueKind,
    /// Node pool size in fragments; `None` picks the default (see [`crate::ppll`]).
    pub pool_fragments: Option<u64>,
    /// Horizontal screen strips that linked-list's store and resolve run in, one after the
    /// other (1 to [`MAX_TILES`]).
    pub tiles: u32,
    /// How the linked-list store pass tests depth.
    pub depth_test: DepthTest,
    /// Most layers a peeling technique peels (depth peeling: one per pass; dual: two per pass).
    pub max_layers: u32,
    /// How linked-list OIT resolves under MSAA.
    pub msaa_resolve: MsaaResolve,
    /// What one linked-list node covers under MSAA.
    pub msaa_nodes: MsaaNodes,
    /// How the linked-list and precalc resolves sort each pixel's fragments.
    pub sort: crate::oit::sort::SortMethod,
    /// How linked-list OIT's store pass takes nodes from the pool.
    pub alloc: crate::ppll::Alloc,
    /// How linked-list OIT lays out its nodes.
    pub node_layout: crate::ppll::NodeLayout,
}

/// What a technique is built from: the device, the layouts scenes are uploaded with, the
/// targets it draws into and its configuration.
#[derive(Clone, Copy)]
pub struct BuildInputs<'a> {
    /// The device.
    pub ctx: &'a Context,
    /// The bind group layouts of uploaded scenes.
    pub layouts: &'a SceneLayouts,
    /// The frame's targets (their size and sample count fix the technique's buffers).
    pub targets: &'a Targets,
    /// The technique's configuration.
    pub config: &'a Config,
}

impl<'a> BuildInputs<'a> {
    /// The device, the scene layouts, the targets and the configuration, in that order.
    pub fn parts(&self) -> (&'a Context, &'a SceneLayouts, &'a Targets, &'a Config) {
        (self.ctx, self.layouts, self.targets, self.config)
    }
}
