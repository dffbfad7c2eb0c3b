//! Everything that shapes a frame, and its checks against the adapter.

use crate::gpu::Context;
use crate::oit::{Config, DepthTest, MsaaNodes, MsaaResolve, TechniqueKind};
use crate::raster::formats::{depth_stencil_format, HDR_FORMAT};
use crate::{Error, Result};
use lamina_core::gi::{GiSettings, OutputView};

/// Everything that shapes a frame.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// The transparency technique.
    pub technique: TechniqueKind,
    /// Node pool size in fragments; `None` picks the default (see [`crate::ppll`]).
    pub pool_fragments: Option<u64>,
    /// Grow the node pool after a frame that overflowed it (see [`FrameOutput::pool_grown_to`](crate::FrameOutput::pool_grown_to));
    /// past the adapter's limit, split linked-list's work into more screen tiles instead.
    pub pool_growth: bool,
    /// Most nodes the pool may grow to; `None`: the adapter's binding limit. Lower it to bound
    /// memory (the work is then split into tiles sooner).
    pub pool_limit: Option<u64>,
    /// Horizontal screen strips that linked-list's store and resolve run in, one after the
    /// other, each with the whole node pool, so a frame may hold `tiles × capacity` fragments
    /// (for scenes past the binding limit, such as deep 3840×2160 frames). Raised automatically
    /// when a frame overflows a pool already at its limit.
    pub tiles: u32,
    /// How the store pass tests depth.
    pub depth_test: DepthTest,
    /// Read the per-pixel lists and the opaque image back with each frame (for tests and debugging).
    pub capture_lists: bool,
    /// Most layers a peeling technique peels (depth peeling: one per pass; dual: two per pass).
    pub max_layers: u32,
    /// MSAA samples per pixel: 1, 2, 4 or 8, as the adapter supports for the HDR and depth formats.
    pub msaa: u32,
    /// How linked-list OIT resolves under MSAA.
    pub msaa_resolve: MsaaResolve,
    /// What one linked-list node covers under MSAA.
    pub msaa_nodes: MsaaNodes,
    /// How the linked-list and precalc resolves sort each pixel's fragments (the image is the
    /// same for every sort; see [`crate::oit::sort`]).
    pub sort: crate::oit::sort::SortMethod,
    /// How linked-list OIT's store pass takes nodes from the pool (see [`crate::ppll::Alloc`]);
    /// other techniques accept only the default.
    pub alloc: crate::ppll::Alloc,
    /// How linked-list OIT lays out its nodes (see [`crate::ppll::NodeLayout`]); other
    /// techniques accept only the default.
    pub node_layout: crate::ppll::NodeLayout,
    /// One-bounce indirect illumination ([`crate::gi`]); [`GiMode::Off`](lamina_core::gi::GiMode::Off) (the default)
    /// leaves the frame exactly as without it.
    pub gi: GiSettings,
    /// What the frame shows: the final image or a GI debug view (those need a GI mode).
    pub output: OutputView,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 800,
            technique: TechniqueKind::LinkedList,
            pool_fragments: None,
            pool_growth: true,
            pool_limit: None,
            tiles: 1,
            depth_test: DepthTest::Auto,
            capture_lists: false,
            max_layers: 64,
            msaa: 1,
            msaa_resolve: MsaaResolve::PerSample,
            msaa_nodes: MsaaNodes::PerFragment,
            sort: crate::oit::sort::SortMethod::Insertion,
            alloc: crate::ppll::Alloc::Atomic,
            node_layout: crate::ppll::NodeLayout::Full16,
            gi: GiSettings::default(),
            output: OutputView::Final,
        }
    }
}

/// Checks the MSAA sample count against the formats and the technique.
pub(super) fn check_msaa(ctx: &Context, settings: &Settings) -> Result<()> {
    let n = settings.msaa;
    let supported = |format: wgpu::TextureFormat| {
        let flags = ctx.adapter.get_texture_format_features(format).flags;
        [1, 2, 4, 8, 16]
            .into_iter()
            .filter(|&c| flags.sample_count_supported(c))
            .collect::<Vec<u32>>()
    };
    let depth_format = depth_stencil_format(ctx);
    let (hdr, depth) = (supported(HDR_FORMAT), supported(depth_format));
    if !hdr.contains(&n) || !depth.contains(&n) {
        let both: Vec<String> = hdr
            .iter()
            .filter(|c| depth.contains(c))
            .map(u32::to_string)
            .collect();
        return Err(Error::invalid(crate::error::Setting::Msaa, format!(
            "{n} samples are not supported for {HDR_FORMAT:?} colour with {depth_format:?} depth on '{}'; supported sample counts: {}",
            ctx.info.name,
            both.join(", ")
        )));
    }
    if n > 1 && !settings.technique.supports_msaa() {
        return Err(Error::unsupported(
            &ctx.info.name,
            format!("{} with {n}× MSAA", settings.technique),
            "MSAA in this technique",
            "only linked-list and unsorted run under MSAA",
        ));
    }
    let sample_rate = settings.msaa_resolve == MsaaResolve::PerSample
        || settings.msaa_nodes == MsaaNodes::PerSample;
    let has_sample_rate = ctx
        .adapter
        .get_downlevel_capabilities()
        .flags
        .contains(wgpu::DownlevelFlags::MULTISAMPLED_SHADING);
    if n > 1 && settings.technique == TechniqueKind::LinkedList && sample_rate && !has_sample_rate {
        return Err(Error::unsupported(
            &ctx.info.name,
            "linked-list with a per-sample MSAA resolve or per-sample nodes",
            "downlevel MULTISAMPLED_SHADING",
            "sample-rate shading; the per-pixel resolve does without it",
        ));
    }
    if n > 1
        && settings.technique == TechniqueKind::LinkedList
        && settings.depth_test == DepthTest::Explicit
    {
        return Err(Error::invalid(crate::error::Setting::DepthTest,
            "linked-list under MSAA needs the early depth test for per-sample coverage, not the explicit one",
        ));
    }
    Ok(())
}

impl Settings {
    /// The part of these settings that the transparency technique is built from.
    pub fn oit_config(&self) -> Config {
        Config {
            technique: self.technique,
            pool_fragments: self.pool_fragments,
            tiles: self.tiles,
            depth_test: self.depth_test,
            max_layers: self.max_layers,
            msaa_resolve: self.msaa_resolve,
            msaa_nodes: self.msaa_nodes,
            sort: self.sort,
            alloc: self.alloc,
            node_layout: self.node_layout,
        }
    }
}
