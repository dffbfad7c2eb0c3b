#program oit.unsorted
#import shaders/common.wgsl
// The wrong-but-cheap baseline: transparent surfaces alpha-blended in draw order.

@fragment
fn fs_blend(in: VertexOut) -> @location(0) vec4<f32> {
    return surface_color(in);
}
