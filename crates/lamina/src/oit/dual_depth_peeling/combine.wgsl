#program oit.dual_depth_peeling.combine
#import shaders/fullscreen.wgsl
// The final pass of dual depth peeling: the front layers (composited front to back) over the back
// layers (composited back to front), as (premultiplied colour, transmittance); the fixed-function
// blend `dst = src.rgb + src.a · dst` puts them over the opaque image.

@group(0) @binding(0) var front_layers: texture_2d<f32>;
@group(0) @binding(1) var back_layers: texture_2d<f32>;

@fragment
fn fs_combine(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(frag_coord.xy);
    // rgb: premultiplied colour; a: transmittance of the layers.
    let front = textureLoad(front_layers, texel, 0);
    let back = textureLoad(back_layers, texel, 0);
    if front.a == 1.0 && back.a == 1.0 && all(front.rgb == vec3<f32>(0.0)) && all(back.rgb == vec3<f32>(0.0)) {
        discard;
    }
    return vec4<f32>(front.rgb + front.a * back.rgb, front.a * back.a);
}
