//! WGSL sources and the one mechanism that composes them: a program is the concatenation of
//! named parts, shared parts first (camera and lighting in `common.wgsl`, the list layout in
//! `ppll.wgsl`). Every program is listed by [`all_programs`], so one unit test validates them all
//! with naga without a GPU.

use crate::gpu::Context;
use crate::oit::sort::SortMethod;
use crate::ppll::NodeLayout;
use crate::Result;

/// Frame and draw uniforms, the scene vertex shader and lighting.
pub const COMMON: &str = include_str!("shaders/common.wgsl");
/// Fragment shader for opaque and alpha-masked surfaces.
pub const OPAQUE: &str = include_str!("shaders/opaque.wgsl");
/// A vertex shader covering the target with one triangle.
pub const FULLSCREEN: &str = include_str!("shaders/fullscreen.wgsl");
/// HDR → output target.
pub const ENCODE: &str = include_str!("shaders/encode.wgsl");
/// The per-pixel linked list: what every node layout shares (stats, overflow outputs).
pub const PPLL: &str = include_str!("ppll/ppll.wgsl");
/// The 16-byte node layout ([`crate::ppll::NodeLayout::Full16`]), composed after [`PPLL`].
pub const NODE_FULL: &str = include_str!("ppll/node_full.wgsl");
/// The 12-byte node layout ([`crate::ppll::NodeLayout::Compact12`]), composed after [`PPLL`].
pub const NODE_COMPACT: &str = include_str!("ppll/node_compact.wgsl");
/// Linked-list OIT: fragment storage.
pub const LL_STORE: &str = include_str!("oit/linked_list/store.wgsl");
/// Linked-list OIT: fragment storage with one atomic per subgroup ([`crate::ppll::Alloc::Subgroup`]).
pub const LL_STORE_SUBGROUP: &str = include_str!("oit/linked_list/store_subgroup.wgsl");
/// Linked-list OIT: fragment storage in per-pixel pages ([`crate::ppll::Alloc::Paged`]).
pub const LL_STORE_PAGED: &str = include_str!("oit/linked_list/store_paged.wgsl");
/// Linked-list OIT: entry point with a forced early depth test.
pub const LL_STORE_EARLY: &str = include_str!("oit/linked_list/store_early.wgsl");
/// Linked-list OIT: entry point with an explicit depth compare.
pub const LL_STORE_EXPLICIT: &str = include_str!("oit/linked_list/store_explicit.wgsl");
/// Sorting and compositing a pixel's fragments, shared by the resolves: the key order, the
/// composite and the statistics. A resolve composes it with one sort part ([`SORT_INSERTION`]
/// or [`SORT_BLOCK`]).
pub const SORT: &str = include_str!("oit/sort.wgsl");
/// The insertion sort ([`crate::oit::sort::SortMethod::Insertion`]).
pub const SORT_INSERTION: &str = include_str!("oit/sort_insertion.wgsl");
/// The block sort-and-merge ([`crate::oit::sort::SortMethod::BlockMerge`]).
pub const SORT_BLOCK: &str = include_str!("oit/sort_block.wgsl");
/// Linked-list OIT: per-sample store entry point (one node per sample).
pub const LL_STORE_PER_SAMPLE: &str = include_str!("oit/linked_list/store_per_sample.wgsl");
/// Linked-list OIT: per-sample MSAA resolve entry point.
pub const LL_RESOLVE_SAMPLE: &str = include_str!("oit/linked_list/resolve_sample.wgsl");
/// Linked-list OIT: list walk for the resolve.
pub const LL_RESOLVE: &str = include_str!("oit/linked_list/resolve.wgsl");
/// Unsorted blending.
pub const UNSORTED: &str = include_str!("oit/unsorted/unsorted.wgsl");
/// Dual depth peeling: the initial min/max pass and the peel passes.
pub const DDP_PEEL: &str = include_str!("oit/dual_depth_peeling/peel.wgsl");
/// Dual depth peeling: the occlusion-query test for layers left to peel.
pub const DDP_CHECK: &str = include_str!("oit/dual_depth_peeling/check.wgsl");
/// Dual depth peeling: front layers over back layers over the opaque image.
pub const DDP_COMBINE: &str = include_str!("oit/dual_depth_peeling/combine.wgsl");
/// Bucket depth peeling: the per-pixel min/max depth pass.
pub const BDP_MINMAX: &str = include_str!("oit/bucket_depth_peeling/minmax.wgsl");
/// Bucket depth peeling: fragments into uniform depth buckets across render targets.
pub const BDP_BUCKETS: &str = include_str!("oit/bucket_depth_peeling/buckets.wgsl");
/// Bucket depth peeling: composite the buckets over the opaque image.
pub const BDP_RESOLVE: &str = include_str!("oit/bucket_depth_peeling/resolve.wgsl");
/// Depth peeling: the peel pass.
pub const DP_PEEL: &str = include_str!("oit/depth_peeling/peel.wgsl");
/// Depth peeling: blending a layer under the accumulation.
pub const DP_UNDER: &str = include_str!("oit/depth_peeling/accumulate.wgsl");
/// A front-to-back accumulation over the opaque image.
pub const COMPOSITE_ACCUMULATION: &str = include_str!("oit/composite_under.wgsl");
/// PreCalc A-buffer: count and store passes.
pub const PRECALC_GEOMETRY: &str = include_str!("oit/precalc/geometry.wgsl");
/// PreCalc A-buffer: prefix sum.
pub const PRECALC_SCAN: &str = include_str!("oit/precalc/scan.wgsl");
/// PreCalc A-buffer: resolve.
pub const PRECALC_RESOLVE: &str = include_str!("oit/precalc/resolve.wgsl");
/// Weighted blended OIT: accumulation.
pub const WBOIT_ACCUMULATE: &str = include_str!("oit/weighted_blended/weighted_blended.wgsl");
/// Weighted blended OIT: composite.
pub const WBOIT_COMPOSITE: &str = include_str!("oit/weighted_blended/composite.wgsl");

/// A WGSL program: a label and the parts it is made of, in order.
#[derive(Clone, Copy, Debug)]
pub struct Program {
    /// Label of the shader module.
    pub label: &'static str,
    /// Parts, concatenated in order.
    pub parts: &'static [&'static str],
    /// Device capabilities beyond the baseline that the program needs.
    pub requires: Requires,
}

/// Optional device capabilities a program needs (all others are baseline for Lamina).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Requires {
    /// `@early_depth_test(force)`: the `SHADER_EARLY_DEPTH_TEST` feature.
    pub early_depth_test: bool,
    /// `@builtin(sample_index)`: the `MULTISAMPLED_SHADING` downlevel capability.
    pub sample_rate_shading: bool,
    /// Subgroup operations in fragment shaders: the `SUBGROUP` feature (naga's `SUBGROUP`
    /// capability).
    pub subgroups: bool,
}

impl Requires {
    /// Nothing beyond the baseline.
    pub const NONE: Requires = Requires {
        early_depth_test: false,
        sample_rate_shading: false,
        subgroups: false,
    };
    /// `SHADER_EARLY_DEPTH_TEST`.
    pub const EARLY_DEPTH_TEST: Requires = Requires {
        early_depth_test: true,
        sample_rate_shading: false,
        subgroups: false,
    };
    /// Sample-rate shading.
    pub const SAMPLE_RATE_SHADING: Requires = Requires {
        early_depth_test: false,
        sample_rate_shading: true,
        subgroups: false,
    };
}

impl Program {
    /// The composed source.
    pub fn source(&self) -> String {
        self.parts.join("\n")
    }

    /// Compiles the program on `ctx`'s device, catching shader errors as [`crate::Error::Gpu`].
    /// A module that compiled cleanly is kept, so later calls on the same device reuse it.
    pub fn module(&self, ctx: &Context) -> Result<wgpu::ShaderModule> {
        if let Some(module) = ctx.cached_shader_module(self.label) {
            return Ok(module);
        }
        let source = self.source();
        let module = ctx.scoped(&format!("compiling shader {}", self.label), || {
            ctx.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(self.label),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                })
        })?;
        ctx.keep_shader_module(self.label, &module);
        Ok(module)
    }
}

/// Opaque surfaces.
pub const OPAQUE_PROGRAM: Program = Program {
    label: "frame.opaque",
    parts: &[COMMON, OPAQUE],
    requires: Requires::NONE,
};
/// The final encode pass.
pub const ENCODE_PROGRAM: Program = Program {
    label: "frame.encode",
    parts: &[FULLSCREEN, ENCODE],
    requires: Requires::NONE,
};
/// Linked-list resolve, insertion sort.
pub const LL_RESOLVE_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_FULL,
        LL_RESOLVE,
        SORT,
        SORT_INSERTION,
    ],
    requires: Requires::NONE,
};
/// Linked-list resolve, block sort-and-merge.
pub const LL_RESOLVE_BLOCK_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.block_merge",
    parts: &[FULLSCREEN, PPLL, NODE_FULL, LL_RESOLVE, SORT, SORT_BLOCK],
    requires: Requires::NONE,
};
/// Unsorted blending.
pub const UNSORTED_PROGRAM: Program = Program {
    label: "oit.unsorted",
    parts: &[COMMON, UNSORTED],
    requires: Requires::NONE,
};

/// Weighted blended OIT, accumulation pass.
pub const WBOIT_ACCUMULATE_PROGRAM: Program = Program {
    label: "oit.weighted_blended.accumulate",
    parts: &[COMMON, WBOIT_ACCUMULATE],
    requires: Requires::NONE,
};
/// Weighted blended OIT, composite pass.
pub const WBOIT_COMPOSITE_PROGRAM: Program = Program {
    label: "oit.weighted_blended.composite",
    parts: &[FULLSCREEN, WBOIT_COMPOSITE],
    requires: Requires::NONE,
};

/// Depth peeling, peel pass.
pub const DP_PEEL_PROGRAM: Program = Program {
    label: "oit.depth_peeling.peel",
    parts: &[COMMON, DP_PEEL],
    requires: Requires::NONE,
};
/// Depth peeling, layer accumulation.
pub const DP_UNDER_PROGRAM: Program = Program {
    label: "oit.depth_peeling.under",
    parts: &[FULLSCREEN, DP_UNDER],
    requires: Requires::NONE,
};
/// Accumulation `(C, T)` over the opaque image.
pub const COMPOSITE_ACCUMULATION_PROGRAM: Program = Program {
    label: "oit.composite_accumulation",
    parts: &[FULLSCREEN, COMPOSITE_ACCUMULATION],
    requires: Requires::NONE,
};

/// Dual depth peeling: `fs_init` and `fs_peel`.
pub const DDP_PEEL_PROGRAM: Program = Program {
    label: "oit.dual_depth_peeling.peel",
    parts: &[COMMON, DDP_PEEL],
    requires: Requires::NONE,
};
/// Dual depth peeling: the layers-left test.
pub const DDP_CHECK_PROGRAM: Program = Program {
    label: "oit.dual_depth_peeling.check",
    parts: &[DDP_CHECK],
    requires: Requires::NONE,
};
/// Dual depth peeling: the final combine.
pub const DDP_COMBINE_PROGRAM: Program = Program {
    label: "oit.dual_depth_peeling.combine",
    parts: &[FULLSCREEN, DDP_COMBINE],
    requires: Requires::NONE,
};

/// Bucket depth peeling: the min/max pass.
pub const BDP_MINMAX_PROGRAM: Program = Program {
    label: "oit.bucket_depth_peeling.minmax",
    parts: &[COMMON, BDP_MINMAX],
    requires: Requires::NONE,
};
/// Bucket depth peeling: the bucket pass.
pub const BDP_BUCKETS_PROGRAM: Program = Program {
    label: "oit.bucket_depth_peeling.buckets",
    parts: &[COMMON, BDP_BUCKETS],
    requires: Requires::NONE,
};
/// Bucket depth peeling: the resolve.
pub const BDP_RESOLVE_PROGRAM: Program = Program {
    label: "oit.bucket_depth_peeling.resolve",
    parts: &[FULLSCREEN, BDP_RESOLVE],
    requires: Requires::NONE,
};

/// PreCalc count and store passes.
pub const PRECALC_GEOMETRY_PROGRAM: Program = Program {
    label: "oit.precalc.geometry",
    parts: &[COMMON, PPLL, NODE_FULL, PRECALC_GEOMETRY],
    requires: Requires::EARLY_DEPTH_TEST,
};
/// PreCalc prefix sum.
pub const PRECALC_SCAN_PROGRAM: Program = Program {
    label: "oit.precalc.scan",
    parts: &[PPLL, NODE_FULL, PRECALC_SCAN],
    requires: Requires::NONE,
};
/// PreCalc resolve, insertion sort.
pub const PRECALC_RESOLVE_PROGRAM: Program = Program {
    label: "oit.precalc.resolve",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_FULL,
        PRECALC_RESOLVE,
        SORT,
        SORT_INSERTION,
    ],
    requires: Requires::NONE,
};
/// PreCalc resolve, block sort-and-merge.
pub const PRECALC_RESOLVE_BLOCK_PROGRAM: Program = Program {
    label: "oit.precalc.resolve.block_merge",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_FULL,
        PRECALC_RESOLVE,
        SORT,
        SORT_BLOCK,
    ],
    requires: Requires::NONE,
};

/// Linked-list per-sample MSAA resolve, insertion sort.
pub const LL_RESOLVE_SAMPLE_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.sample",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_FULL,
        LL_RESOLVE,
        LL_RESOLVE_SAMPLE,
        SORT,
        SORT_INSERTION,
    ],
    requires: Requires::SAMPLE_RATE_SHADING,
};
/// Linked-list per-sample MSAA resolve, block sort-and-merge.
pub const LL_RESOLVE_SAMPLE_BLOCK_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.sample.block_merge",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_FULL,
        LL_RESOLVE,
        LL_RESOLVE_SAMPLE,
        SORT,
        SORT_BLOCK,
    ],
    requires: Requires::SAMPLE_RATE_SHADING,
};

/// The linked-list resolve program for `sort`: the per-sample MSAA one when `per_sample`.
pub fn ll_resolve_program(sort: SortMethod, per_sample: bool) -> Program {
    ll_resolve_program_for(sort, per_sample, NodeLayout::Full16)
}

/// [`ll_resolve_program`] for the node layout `nodes`.
pub fn ll_resolve_program_for(sort: SortMethod, per_sample: bool, nodes: NodeLayout) -> Program {
    match (sort, per_sample, nodes) {
        (SortMethod::Insertion, false, NodeLayout::Full16) => LL_RESOLVE_PROGRAM,
        (SortMethod::Insertion, true, NodeLayout::Full16) => LL_RESOLVE_SAMPLE_PROGRAM,
        (SortMethod::BlockMerge, false, NodeLayout::Full16) => LL_RESOLVE_BLOCK_PROGRAM,
        (SortMethod::BlockMerge, true, NodeLayout::Full16) => LL_RESOLVE_SAMPLE_BLOCK_PROGRAM,
        (SortMethod::Insertion, false, NodeLayout::Compact12) => LL_RESOLVE_COMPACT_PROGRAM,
        (SortMethod::Insertion, true, NodeLayout::Compact12) => LL_RESOLVE_SAMPLE_COMPACT_PROGRAM,
        (SortMethod::BlockMerge, false, NodeLayout::Compact12) => LL_RESOLVE_BLOCK_COMPACT_PROGRAM,
        (SortMethod::BlockMerge, true, NodeLayout::Compact12) => {
            LL_RESOLVE_SAMPLE_BLOCK_COMPACT_PROGRAM
        }
    }
}

/// The precalc resolve program for `sort`.
pub fn precalc_resolve_program(sort: SortMethod) -> Program {
    match sort {
        SortMethod::Insertion => PRECALC_RESOLVE_PROGRAM,
        SortMethod::BlockMerge => PRECALC_RESOLVE_BLOCK_PROGRAM,
    }
}

/// The linked-list store program for `alloc`: with `@early_depth_test(force)` when `early`
/// (else the explicit depth compare), one node per sample when `per_sample` (which needs
/// `early`; without it the explicit program is returned).
pub fn ll_store_program(alloc: crate::ppll::Alloc, early: bool, per_sample: bool) -> Program {
    ll_store_program_for(alloc, early, per_sample, NodeLayout::Full16)
}

/// [`ll_store_program`] for the node layout `nodes`.
pub fn ll_store_program_for(
    alloc: crate::ppll::Alloc,
    early: bool,
    per_sample: bool,
    nodes: NodeLayout,
) -> Program {
    use crate::ppll::Alloc;
    let layout = match nodes {
        NodeLayout::Full16 => 0,
        NodeLayout::Compact12 => 1,
    };
    let allocation = match alloc {
        Alloc::Atomic => 0,
        Alloc::Subgroup => 1,
        Alloc::Paged => 2,
    };
    let depth = match (early, per_sample) {
        (true, false) => 0,
        (false, _) => 1,
        (true, true) => 2,
    };
    LL_STORE_PROGRAMS[layout][allocation][depth]
}

/// One linked-list store program: a node layout, an allocation part and a depth-test part; the
/// label names each choice (the shader-module and pipeline caches are keyed by it).
macro_rules! ll_store {
    ($nodes:ident $nodes_label:literal, $alloc:ident $alloc_label:literal $subgroups:literal,
     $depth:ident $depth_label:literal $early:literal $per_sample:literal) => {
        Program {
            label: concat!(
                "oit.linked_list.store",
                $alloc_label,
                ".",
                $depth_label,
                $nodes_label
            ),
            parts: &[COMMON, PPLL, $nodes, $alloc, $depth],
            requires: Requires {
                early_depth_test: $early,
                sample_rate_shading: $per_sample,
                subgroups: $subgroups,
            },
        }
    };
}

/// The three depth tests of one layout and allocation: early, explicit, per-sample.
macro_rules! ll_store_depths {
    ($nodes:ident $nodes_label:literal, $alloc:ident $alloc_label:literal $subgroups:literal) => {
        [
            ll_store!($nodes $nodes_label, $alloc $alloc_label $subgroups, LL_STORE_EARLY "early" true false),
            ll_store!($nodes $nodes_label, $alloc $alloc_label $subgroups, LL_STORE_EXPLICIT "explicit" false false),
            ll_store!($nodes $nodes_label, $alloc $alloc_label $subgroups, LL_STORE_PER_SAMPLE "per_sample" true true),
        ]
    };
}

/// The three allocations of one node layout: atomic, subgroup, paged.
macro_rules! ll_store_allocations {
    ($nodes:ident $nodes_label:literal) => {
        [
            ll_store_depths!($nodes $nodes_label, LL_STORE "" false),
            ll_store_depths!($nodes $nodes_label, LL_STORE_SUBGROUP ".subgroup" true),
            ll_store_depths!($nodes $nodes_label, LL_STORE_PAGED ".paged" false),
        ]
    };
}

/// Every linked-list store program, indexed by node layout (full, compact), allocation
/// (atomic, subgroup, paged) and depth test (`@early_depth_test(force)`, an explicit compare,
/// one node per MSAA sample): see [`ll_store_program_for`].
pub const LL_STORE_PROGRAMS: [[[Program; 3]; 3]; 2] = [
    ll_store_allocations!(NODE_FULL ""),
    ll_store_allocations!(NODE_COMPACT ".compact"),
];

/// Every program Lamina compiles: [`PROGRAMS`] and [`LL_STORE_PROGRAMS`].
pub fn all_programs() -> impl Iterator<Item = Program> {
    PROGRAMS
        .iter()
        .copied()
        .chain(LL_STORE_PROGRAMS.into_iter().flatten().flatten())
}

/// Linked-list resolve, insertion sort.
/// With compact 12-byte nodes.
pub const LL_RESOLVE_COMPACT_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.compact",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_COMPACT,
        LL_RESOLVE,
        SORT,
        SORT_INSERTION,
    ],
    requires: Requires::NONE,
};

/// Linked-list resolve, block sort-and-merge.
/// With compact 12-byte nodes.
pub const LL_RESOLVE_BLOCK_COMPACT_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.block_merge.compact",
    parts: &[FULLSCREEN, PPLL, NODE_COMPACT, LL_RESOLVE, SORT, SORT_BLOCK],
    requires: Requires::NONE,
};

/// Linked-list per-sample MSAA resolve, insertion sort.
/// With compact 12-byte nodes.
pub const LL_RESOLVE_SAMPLE_COMPACT_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.sample.compact",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_COMPACT,
        LL_RESOLVE,
        LL_RESOLVE_SAMPLE,
        SORT,
        SORT_INSERTION,
    ],
    requires: Requires::SAMPLE_RATE_SHADING,
};

/// Linked-list per-sample MSAA resolve, block sort-and-merge.
/// With compact 12-byte nodes.
pub const LL_RESOLVE_SAMPLE_BLOCK_COMPACT_PROGRAM: Program = Program {
    label: "oit.linked_list.resolve.sample.block_merge.compact",
    parts: &[
        FULLSCREEN,
        PPLL,
        NODE_COMPACT,
        LL_RESOLVE,
        LL_RESOLVE_SAMPLE,
        SORT,
        SORT_BLOCK,
    ],
    requires: Requires::SAMPLE_RATE_SHADING,
};

/// Every program Lamina compiles.
pub const PROGRAMS: &[Program] = &[
    OPAQUE_PROGRAM,
    ENCODE_PROGRAM,
    LL_RESOLVE_PROGRAM,
    LL_RESOLVE_BLOCK_PROGRAM,
    LL_RESOLVE_SAMPLE_PROGRAM,
    LL_RESOLVE_SAMPLE_BLOCK_PROGRAM,
    UNSORTED_PROGRAM,
    WBOIT_ACCUMULATE_PROGRAM,
    WBOIT_COMPOSITE_PROGRAM,
    DP_PEEL_PROGRAM,
    DP_UNDER_PROGRAM,
    COMPOSITE_ACCUMULATION_PROGRAM,
    DDP_PEEL_PROGRAM,
    DDP_CHECK_PROGRAM,
    DDP_COMBINE_PROGRAM,
    BDP_MINMAX_PROGRAM,
    BDP_BUCKETS_PROGRAM,
    BDP_RESOLVE_PROGRAM,
    PRECALC_GEOMETRY_PROGRAM,
    PRECALC_SCAN_PROGRAM,
    PRECALC_RESOLVE_PROGRAM,
    PRECALC_RESOLVE_BLOCK_PROGRAM,
    LL_RESOLVE_COMPACT_PROGRAM,
    LL_RESOLVE_BLOCK_COMPACT_PROGRAM,
    LL_RESOLVE_SAMPLE_COMPACT_PROGRAM,
    LL_RESOLVE_SAMPLE_BLOCK_COMPACT_PROGRAM,
    crate::gi::grid::BUILD_PROGRAM,
    crate::gi::grid::PROBE_PROGRAM,
    crate::gi::trace::TRACE_PROGRAM,
    crate::gi::grid_view::GRID_VIEW_PROGRAM,
    crate::gi::gbuffer::GBUFFER_PROGRAM,
    crate::gi::rsm::RSM_PROGRAM,
    crate::gi::gather::GATHER_PROGRAM,
    crate::gi::upsample::UPSAMPLE_PROGRAM,
    crate::gi::composite::COMPOSITE_PROGRAM,
    crate::gi::composite::GRID_BLIT_PROGRAM,
];
