#program oit.precalc.geometry
#requires early_depth_test
#import shaders/common.wgsl
#import ppll/ppll.wgsl
#import ppll/node_full.wgsl
// PreCalc A-buffer, the two geometry passes. Both run with a forced early depth test against the
// opaque depth, so they see exactly the same fragments.
//   fs_count: one atomicAdd on the pixel's own counter.
//   fs_store: the fragment's slot is the pixel's prefix-sum offset plus a second per-pixel
//             atomicAdd (the counters were cleared in between), so no global counter is touched.

@group(2) @binding(0) var<storage, read_write> counts: array<atomic<u32>>;
@group(2) @binding(1) var<storage, read> offsets: array<u32>;
@group(2) @binding(2) var<storage, read_write> nodes: array<Node>;

@fragment
@early_depth_test(force)
fn fs_count(in: VertexOut) {
    atomicAdd(&counts[pixel_index(in.clip)], 1u);
}

@fragment
@early_depth_test(force)
fn fs_store(in: VertexOut) {
    let pixel = pixel_index(in.clip);
    let slot = offsets[pixel] + atomicAdd(&counts[pixel], 1u);
    if slot < arrayLength(&nodes) {
        nodes[slot] = pack_node(surface_color(in), blend_mode(), in.clip.z, 1u, END_OF_LIST);
    }
}
