#program oit.weighted_blended.accumulate
#import shaders/common.wgsl
// Weighted blended OIT (McGuire & Bavoil, JCGT 2013). One geometry pass accumulates
// weighted premultiplied colour and the product of (1 − α); a full-screen pass normalises the
// weighted average and puts it over the opaque image. Order independent, but approximate.

struct AccumOut {
    @location(0) accum: vec4<f32>,
    @location(1) revealage: vec4<f32>,
}

// The paper's depth weight (its equation 10), with the eye distance standing in for |z|.
fn depth_weight(distance: f32, alpha: f32) -> f32 {
    let a = distance / 5.0;
    let b = distance / 200.0;
    let b2 = b * b;
    return alpha * clamp(10.0 / (1e-5 + a * a + b2 * b2 * b2), 1e-2, 3e3);
}

@fragment
fn fs_accumulate(in: VertexOut) -> AccumOut {
    let c = surface_color(in);
    let w = depth_weight(length(frame.eye.xyz - in.world), c.a);
    var out: AccumOut;
    out.accum = vec4<f32>(c.rgb * c.a * w, c.a * w);
    out.revealage = vec4<f32>(c.a);
    return out;
}
