#program renderer.opaque
#import shaders/common.wgsl
// Opaque surfaces (and glTF MASK surfaces, which discard below their cutoff) into the HDR target.

@fragment
fn fs_opaque(in: VertexOut) -> @location(0) vec4<f32> {
    let c = surface_color(in);
    if draw.flags.y > 0.0 && c.a < draw.flags.y {
        discard;
    }
    return vec4<f32>(c.rgb, 1.0);
}
