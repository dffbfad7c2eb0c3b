#program oit.depth_peeling.under
#import shaders/fullscreen.wgsl
// Depth peeling, accumulation: the peeled layer goes *under* everything peeled before it.
// The target holds (C, T), premultiplied colour and transmittance, starting at (0, 0, 0, 1);
// the blend state (DstAlpha, One) / (Zero, OneMinusSrcAlpha) gives C += T·α·c and T *= 1 − α.

@group(0) @binding(0) var layer: texture_2d<f32>;

@fragment
fn fs_under(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(layer, vec2<i32>(frag_coord.xy), 0);
    if c.a <= 0.0 {
        discard;
    }
    return vec4<f32>(c.rgb * c.a, c.a);
}
