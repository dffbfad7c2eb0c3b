#program oit.depth_peeling.composite
#import shaders/fullscreen.wgsl
// Puts a front-to-back accumulation (C, T) over the opaque image; with the blend state
// (One, SrcAlpha) this is dst = C + T·dst, the same final step as the linked-list resolve.

@group(0) @binding(0) var accumulation: texture_2d<f32>;

@fragment
fn fs_composite_accumulation(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(accumulation, vec2<i32>(frag_coord.xy), 0);
}
