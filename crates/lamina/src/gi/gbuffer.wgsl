#program gi.gbuffer
#import shaders/common.wgsl
// The G-buffer of the opaque surfaces (composed after common.wgsl): world position, the normal
// flipped to face the eye as shade() flips it, and the albedo with a lit/unlit flag.

struct GbufferOut {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) albedo: vec4<f32>,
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
    out.albedo = vec4<f32>(c.rgb, select(1.0, 0.0, draw.flags.x > 0.5));
    return out;
}
