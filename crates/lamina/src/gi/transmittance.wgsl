#program gi.rsm.filter
#import shaders/common.wgsl
// Light through transparent surfaces (docs/indirect-illumination.md): after a view's RSM pass,
// its transparent meshes are drawn from the light (common.wgsl's vs_main with the view's
// view_proj), depth-tested against the RSM depth without writing it, into two targets that
// blend dst · src: the view's transmittance map (cleared to 1) and its flux. Each fragment's
// source is its per-channel transmittance, the slope of its blend mode
// (lamina_core::scene::BlendMode::transmittance; docs/linked-list-oit.md): over 1 − α,
// multiply 1 − α + α·c, additive 1. Products commute, so both targets end up multiplied by
// the product over every layer in front of the first opaque surface, in any draw order.

struct FilterOut {
    @location(0) transmittance: vec4<f32>,
    @location(1) flux: vec4<f32>,
}

@fragment
fn fs_rsm_filter(in: VertexOut) -> FilterOut {
    let c = base_color(in);
    let a = clamp(c.a, 0.0, 1.0);
    let mode = blend_mode();
    // Selects, not branches, on the draw's uniforms (see rsm.rs on lavapipe).
    var t = vec3<f32>(1.0 - a);
    t = select(t, vec3<f32>(1.0), mode == 1u);
    t = select(t, vec3<f32>(1.0 - a) + a * max(c.rgb, vec3<f32>(0.0)), mode == 2u);
    var out: FilterOut;
    out.transmittance = vec4<f32>(t, 1.0);
    out.flux = vec4<f32>(t, 1.0);
    return out;
}
