#program oit.precalc.resolve
#variant SORT insertion block_merge
#import shaders/fullscreen.wgsl
#import ppll/ppll.wgsl
#import ppll/node_full.wgsl
// PreCalc A-buffer, the resolve: a pixel's fragments are the contiguous range
// nodes[offset .. offset + count]; they go through the same sort and composite as linked-list
// (blend modes included) and are put over `opaque`, a copy of the opaque image, without blending.

struct ResolveUniforms {
    width: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> counts: array<u32>;
@group(0) @binding(1) var<storage, read> offsets: array<u32>;
@group(0) @binding(2) var<storage, read> nodes: array<Node>;
@group(0) @binding(3) var<storage, read_write> stats: Stats;
@group(0) @binding(4) var<uniform> params: ResolveUniforms;
@group(0) @binding(5) var opaque: texture_2d<f32>;

@fragment
fn fs_resolve(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = u32(frag_coord.y) * params.width + u32(frag_coord.x);
    let length = counts[pixel];
    if length == 0u {
        discard;
    }
    let first = offsets[pixel];
    let end = min(first + length, arrayLength(&nodes));
    var state: SortState;
    for (var i = first; i < end; i++) {
        sort_insert(&state, nodes[i]);
    }
    sort_finish(&state);
    record_length(length);
    let behind = textureLoad(opaque, vec2<i32>(frag_coord.xy), 0);
    return vec4<f32>(composite_over(sort_composite(&state, 0xffu), behind.rgb), behind.a);
}
#import oit/sort_{SORT}.wgsl
