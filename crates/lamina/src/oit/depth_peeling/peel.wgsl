#program oit.depth_peeling.peel
#import shaders/common.wgsl
// Depth peeling, peel pass: the nearest transparent fragment behind the previous layer and in
// front of the opaque surface. The hardware depth test (Less, write) on this layer's own depth
// buffer keeps the nearest survivor; its colour is what the layer target ends up holding.

@group(2) @binding(0) var opaque_depth: texture_2d<f32>;
@group(2) @binding(1) var previous_depth: texture_2d<f32>;

@fragment
fn fs_peel(in: VertexOut) -> @location(0) vec4<f32> {
    let p = vec2<i32>(in.clip.xy);
    let z = in.clip.z;
    if z >= textureLoad(opaque_depth, p, 0).r || z <= textureLoad(previous_depth, p, 0).r {
        discard;
    }
    return surface_color(in);
}
