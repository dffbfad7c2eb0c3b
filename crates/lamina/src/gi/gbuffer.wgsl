#program gi.gbuffer
#import shaders/common.wgsl
// The G-buffer of the opaque surfaces (composed after common.wgsl): world position and the
// normal flipped to face the eye as shade() flips it. No albedo: the composite applies it at
// each fragment.

struct GbufferOut {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
}

@fragment
fn fs_gbuffer(in: VertexOut) -> GbufferOut {
    let c = base_color(in);
    if draw.flags.y > 0.0 && c.a < draw.flags.y {
        discard;
    }
    var out: GbufferOut;
    out.position = vec4<f32>(in.world, 1.0);
    out.normal = vec4<f32>(eye_facing(in.normal, in.world), 0.0);
    return out;
}
