#program oit.depth_peeling.peel
#variant TIES primitive depth
#if TIES == primitive
enable primitive_index;
#requires primitive_index
#endif
#import shaders/common.wgsl
// Depth peeling, peel pass: the nearest transparent fragment behind the previous layer and in
// front of the opaque surface. The hardware depth test (Less, write) on this layer's own depth
// buffer keeps the nearest survivor; its colour is what the layer target ends up holding, and
// its rank (below) what the rank target holds.
//
// Ties: a fragment's rank is `draw.first_triangle.x + primitive_index`, which grows with draw
// order. Fragments are peeled in (depth, rank) order: one at exactly the previous layer's depth
// survives when it ranks after the previous layer's fragment. Among survivors at one depth the
// Less test keeps the first drawn, the one of least rank, so fragments at equal depth peel one
// at a time, first drawn in front. In the `depth` variant (adapters without primitive_index)
// every rank is 0 and fragments at equal depth collapse into one layer.

@group(2) @binding(0) var opaque_depth: texture_2d<f32>;
@group(2) @binding(1) var previous_depth: texture_2d<f32>;
@group(2) @binding(2) var previous_rank: texture_2d<u32>;

struct PeelOut {
    @location(0) color: vec4<f32>,
    @location(1) rank: u32,
}

@fragment
#if TIES == primitive
fn fs_peel(in: VertexOut, @builtin(primitive_index) primitive: u32) -> PeelOut {
    let rank = draw.first_triangle.x + primitive;
#endif
#if TIES == depth
fn fs_peel(in: VertexOut) -> PeelOut {
    let rank = 0u;
#endif
    let p = vec2<i32>(in.clip.xy);
    let z = in.clip.z;
    let previous = textureLoad(previous_depth, p, 0).r;
    let peeled_before = z < previous || (z == previous && rank <= textureLoad(previous_rank, p, 0).r);
    if z >= textureLoad(opaque_depth, p, 0).r || peeled_before {
        discard;
    }
    return PeelOut(surface_color(in), rank);
}
