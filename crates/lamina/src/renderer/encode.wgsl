#program renderer.encode
#import shaders/fullscreen.wgsl
// Copies the linear HDR image to the output target; an sRGB target encodes on store.

@group(0) @binding(0) var hdr: texture_2d<f32>;

@fragment
fn fs_encode(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(hdr, vec2<i32>(frag_coord.xy), 0);
    return vec4<f32>(clamp(c.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
