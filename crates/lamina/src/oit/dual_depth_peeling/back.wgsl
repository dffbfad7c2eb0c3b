#program oit.dual_depth_peeling.back
#import shaders/fullscreen.wgsl
// Dual depth peeling, after each two-ended peel pass: the pass's back layer, (premultiplied
// colour, transmittance) composited front to back in draw order, goes over the back layers
// peeled before it (which lie behind it); the blend is `C = src.rgb + src.a · C`, `T *= src.a`.

@group(0) @binding(0) var back_layer: texture_2d<f32>;

@fragment
fn fs_back(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let layer = textureLoad(back_layer, vec2<i32>(frag_coord.xy), 0);
    if layer.a == 1.0 && all(layer.rgb == vec3<f32>(0.0)) {
        discard;
    }
    return layer;
}
