// Transparent pass of linked-list OIT, `Alloc::Atomic`: every fragment that survives the depth
// test against the opaque depth buffer takes one node from the pool (ppll/store_node.wgsl).

@group(2) @binding(0) var<storage, read_write> heads: array<atomic<u32>>;
@group(2) @binding(1) var<storage, read_write> nodes: array<Node>;
@group(2) @binding(2) var<storage, read_write> stats: Stats;

#import ppll/store_node.wgsl

// `coverage`: the samples this fragment covers and that passed the depth test (bit 0 without
// MSAA). `request`: false for a fragment that stores nothing (hidden, or a helper invocation);
// every variant takes it so that the subgroup one can keep its subgroup operations in uniform
// control flow (store_subgroup.wgsl).
fn store_fragment(in: VertexOut, coverage: u32, request: bool) -> OverflowOut {
    return store_node(pixel_index(in.clip), surface_color(in), blend_mode(), in.clip.z, coverage, request);
}
