// Transparent pass of linked-list OIT, `Alloc::Atomic`: every fragment that survives the depth
// test against the opaque depth buffer takes one node from the pool (one atomicAdd on the
// counter), swaps itself in as the pixel's head (one atomicExchange) and links to the previous
// head. A fragment that finds the pool full is not lost: it returns its colour for the overflow
// targets (ppll.wgsl, `overflow_out`); stored ones write no colour.

@group(2) @binding(0) var<storage, read_write> heads: array<atomic<u32>>;
@group(2) @binding(1) var<storage, read_write> nodes: array<Node>;
@group(2) @binding(2) var<storage, read_write> stats: Stats;

// `coverage`: the samples this fragment covers and that passed the depth test (bit 0 without
// MSAA). `request`: false for a fragment that stores nothing (hidden, or a helper invocation);
// every variant takes it so that the subgroup one can keep its subgroup operations in uniform
// control flow (store_subgroup.wgsl).
fn store_fragment(in: VertexOut, coverage: u32, request: bool) -> OverflowOut {
    let color = surface_color(in);
    if !request {
        return overflow_out(color, false);
    }
    // The counter keeps counting past the pool, so the host learns how many nodes were needed.
    let index = atomicAdd(&stats.requested, 1u);
    if index >= arrayLength(&nodes) {
        return overflow_out(color, true);
    }
    let previous = atomicExchange(&heads[pixel_index(in.clip)], index + 1u);
    nodes[index] = pack_node(color, blend_mode(), in.clip.z, coverage, previous);
    return overflow_out(color, false);
}
