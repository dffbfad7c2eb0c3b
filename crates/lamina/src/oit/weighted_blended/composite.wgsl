#program oit.weighted_blended.composite
#import shaders/fullscreen.wgsl
// Weighted blended OIT, composite: `dst = avg · (1 − revealage) + revealage · dst`, with the
// blend state (SrcAlpha, OneMinusSrcAlpha) and alpha = 1 − revealage.

@group(0) @binding(0) var accum_texture: texture_2d<f32>;
@group(0) @binding(1) var revealage_texture: texture_2d<f32>;

@fragment
fn fs_composite(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(frag_coord.xy);
    let revealage = textureLoad(revealage_texture, p, 0).r;
    if revealage >= 1.0 {
        discard;
    }
    let accum = textureLoad(accum_texture, p, 0);
    let average = accum.rgb / max(accum.a, 1e-5);
    return vec4<f32>(average, 1.0 - revealage);
}
