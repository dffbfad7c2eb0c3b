#requires subgroups
// Transparent pass of linked-list OIT, `Alloc::Subgroup`: the same lists as store.wgsl, but the
// lanes of a subgroup that store a fragment take their nodes with one atomicAdd between them.
// Each lane's request (1 or 0) is summed across the subgroup; the first requesting lane (the one
// whose exclusive prefix sum is 0) adds the total to the counter, the base it gets back is
// shared with subgroupAdd (every other lane contributes 0), and each lane's node is base + its
// exclusive prefix sum. The subgroup operations run in uniform control flow: every lane reaches
// them, requesting or not, and only then branches.
//
// Helper invocations and hidden fragments (explicit depth test) reach the subgroup operations
// with request 0, so they neither count nor get elected: a helper invocation's atomicAdd would
// not happen. Lanes culled by the early depth test never run and are simply inactive.

@group(2) @binding(0) var<storage, read_write> heads: array<atomic<u32>>;
@group(2) @binding(1) var<storage, read_write> nodes: array<Node>;
@group(2) @binding(2) var<storage, read_write> stats: Stats;

fn store_fragment(in: VertexOut, coverage: u32, request: bool) -> OverflowOut {
    let color = surface_color(in);
    let want = select(0u, 1u, request);
    let offset = subgroupExclusiveAdd(want);
    let total = subgroupAdd(want);
    var base = 0u;
    if want == 1u && offset == 0u {
        // The counter keeps counting past the pool, as in store.wgsl.
        base = atomicAdd(&stats.requested, total);
    }
    base = subgroupAdd(base);
    let index = base + offset;
    if !request || index >= arrayLength(&nodes) {
        // Past the pool: to the overflow targets, as in store.wgsl.
        return overflow_out(color, request);
    }
    let previous = atomicExchange(&heads[pixel_index(in.clip)], index + 1u);
    nodes[index] = pack_node(color, blend_mode(), in.clip.z, coverage, previous);
    return overflow_out(color, false);
}
