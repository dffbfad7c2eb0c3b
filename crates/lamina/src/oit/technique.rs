//! What every transparency technique is: its name ([`TechniqueKind`]), what it reports
//! ([`TransparencyStats`]) and the trait the renderer drives ([`Transparency`]).

use crate::gpu::Context;
use crate::raster::pass::PassInputs;
use crate::Result;
use lamina_core::layout::Node;

/// The transparency techniques Lamina implements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TechniqueKind {
    /// Exact OIT with per-pixel linked lists (Yang et al. 2010).
    LinkedList,
    /// Alpha blending in draw order: fast and wrong where surfaces overlap out of order.
    Unsorted,
    /// Front-to-back depth peeling, one layer per geometry pass (Everitt 2001).
    DepthPeeling,
    /// Dual depth peeling: nearest and farthest layer per pass (Bavoil & Myers 2008).
    DualDepthPeeling,
    /// Bucket depth peeling: uniform depth buckets in multiple render targets (Liu et al. 2009).
    BucketDepthPeeling,
    /// The count-then-prefix-sum A-buffer ("PreCalc", DirectX 11 SDK).
    Precalc,
    /// Weighted blended OIT (McGuire & Bavoil 2013): one pass, approximate.
    WeightedBlended,
}

impl TechniqueKind {
    /// Every technique, in the order `lamina info` lists them.
    pub const ALL: &'static [TechniqueKind] = &[
        TechniqueKind::LinkedList,
        TechniqueKind::Precalc,
        TechniqueKind::DepthPeeling,
        TechniqueKind::DualDepthPeeling,
        TechniqueKind::BucketDepthPeeling,
        TechniqueKind::WeightedBlended,
        TechniqueKind::Unsorted,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            TechniqueKind::LinkedList => "linked-list",
            TechniqueKind::Unsorted => "unsorted",
            TechniqueKind::DepthPeeling => "depth-peeling",
            TechniqueKind::DualDepthPeeling => "dual-depth-peeling",
            TechniqueKind::BucketDepthPeeling => "bucket-depth-peeling",
            TechniqueKind::Precalc => "precalc",
            TechniqueKind::WeightedBlended => "weighted-blended",
        }
    }

    /// Looks a technique up by its command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|t| t.name() == name)
    }

    /// True for techniques that run under MSAA (`--msaa` above 1).
    pub fn supports_msaa(self) -> bool {
        matches!(self, TechniqueKind::LinkedList | TechniqueKind::Unsorted)
    }

    /// True when the technique's transparent passes test the stencil: the others reject scenes
    /// whose transparent meshes test it (see `docs/peers.md`).
    pub fn honours_stencil(self) -> bool {
        matches!(
            self,
            TechniqueKind::LinkedList
                | TechniqueKind::Precalc
                | TechniqueKind::WeightedBlended
                | TechniqueKind::Unsorted
        )
    }

    /// True when the technique's `encode` submits the frame so far and waits for the GPU
    /// between its passes: the depth peelers read an occlusion query after each peel to stop
    /// when no layer is left (Everitt 2001; Bavoil & Myers 2008), so a frame of theirs is never
    /// wait-free. [`crate::Renderer::submit`] keeps its no-wait promise only for the others.
    pub fn waits_mid_frame(self) -> bool {
        matches!(
            self,
            TechniqueKind::DepthPeeling | TechniqueKind::DualDepthPeeling
        )
    }

    /// True for techniques whose image is exact (equal to linked-list within 1/255 on scenes
    /// within their limits); false for approximations and the unsorted baseline.
    pub fn is_exact(self) -> bool {
        !matches!(
            self,
            TechniqueKind::Unsorted
                | TechniqueKind::WeightedBlended
                | TechniqueKind::BucketDepthPeeling
        )
    }
}

impl std::fmt::Display for TechniqueKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a technique reports about one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TransparencyStats {
    /// Fragments that asked for storage (stored + dropped); 0 for techniques that store none.
    pub fragments_requested: u64,
    /// Fragments stored in the node pool.
    pub fragments_stored: u64,
    /// Node pool capacity in fragments (0 when there is no pool).
    pub capacity: u64,
    /// Fragments that did not fit in the node pool. Linked-list OIT blends them into its
    /// overflow target instead ([`Self::fragments_overflowed`]); the other techniques with a
    /// pool lose them ([`Self::fragments_lost`]).
    pub fragments_dropped: u64,
    /// Of [`Self::fragments_dropped`], those blended order-independently behind the sorted
    /// fragments instead of lost (linked-list OIT; `docs/linked-list-oit.md`, "When the pool is
    /// full").
    pub fragments_overflowed: u64,
    /// The longest per-pixel list.
    pub max_list_length: u32,
    /// Pixels whose list exceeded the resolve's sort limit: linked-list and precalc merge their
    /// farthest fragments into one layer; the peeling techniques drop them.
    pub pixels_over_limit: u32,
    /// Bytes of GPU memory the technique holds.
    pub memory_bytes: u64,
    /// Passes over the transparent geometry this frame.
    pub geometry_passes: u32,
}

impl TransparencyStats {
    /// Fragments that did not fit in the pool and were not blended either: lost.
    pub fn fragments_lost(&self) -> u64 {
        self.fragments_dropped
            .saturating_sub(self.fragments_overflowed)
    }
}

/// One transparency technique: draws the scene's transparent meshes over the opaque HDR image.
pub trait Transparency {
    /// Records the technique's passes. On entry the HDR target holds the opaque image and the
    /// depth buffer the opaque depth; on exit the HDR target holds the composite. Only a
    /// technique whose [`TechniqueKind::waits_mid_frame`] is true may submit what `encoder` holds and
    /// wait for the GPU in here.
    fn encode(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        inputs: &PassInputs<'_>,
    );

    /// The buffer that holds this frame's GPU counters once its commands have run (usage
    /// `COPY_SRC`), for techniques that count on the GPU; `None` for those whose statistics are
    /// known on the CPU. The frame copies it into a staging buffer that it maps at once
    /// ([`crate::Renderer::render`]) or frames later ([`crate::Renderer::submit`]).
    fn stats_buffer(&self) -> Option<&wgpu::Buffer> {
        None
    }

    /// This frame's statistics from the bytes of [`Self::stats_buffer`] (empty without one).
    fn decode_stats(&mut self, counters: &[u8]) -> Result<TransparencyStats>;

    /// Node pool capacity in fragments; 0 for techniques without a pool.
    fn capacity(&self) -> u64 {
        0
    }

    /// The per-pixel lists of the last frame (heads, nodes), for techniques that keep them.
    fn read_lists(&mut self, _ctx: &Context) -> Result<Option<(Vec<u32>, Vec<Node>)>> {
        Ok(None)
    }
}
