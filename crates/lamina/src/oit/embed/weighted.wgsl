#program oit.embed.weighted
#library OIT_GROUP
// Weighted blended OIT inside an app's own transparent pass (lamina::oit::embed::WeightedOit;
// McGuire & Bavoil, JCGT 2013): the same calls as the exact library (oit/embed/exact/exact.wgsl), so
// an app swaps one for the other by changing one line. Approximate: order is replaced by a
// weight that falls with window depth (the paper's equation 10, on the depth-buffer value), and
// every blend mode is treated as `over`. `OIT_GROUP` keeps the exact library's meaning; this
// one binds nothing there, but an app's pipeline layout still puts the component's (empty)
// bind group at that index, so the swap changes no layout code.

struct OitOutput {
    // Σ w·α·c and Σ w·α: blended One, One.
    @location(0) accum: vec4<f32>,
    // Π (1 − α): blended Zero, OneMinusSrc.
    @location(1) revealage: vec4<f32>,
}

// The weight of a fragment at window depth `depth` with opacity `alpha` (equation 10).
fn oit_weight(depth: f32, alpha: f32) -> f32 {
    let near = 1.0 - clamp(depth, 0.0, 1.0);
    return alpha * max(1e-2, 3e3 * near * near * near);
}

// Accumulates a fragment of straight-alpha `color` (linear) at `frag_coord`. `coverage` and
// `mode` are accepted for the exact library's signature; MSAA is the hardware's here.
fn oit_store_blended(frag_coord: vec4<f32>, color: vec4<f32>, coverage: u32, mode: u32) -> OitOutput {
    let a = clamp(color.a, 0.0, 1.0);
    let w = oit_weight(frag_coord.z, a);
    return OitOutput(vec4<f32>(max(color.rgb, vec3<f32>(0.0)) * a * w, a * w), vec4<f32>(a, 0.0, 0.0, 0.0));
}

// `oit_store_blended` with the `over` blend mode.
fn oit_store(frag_coord: vec4<f32>, color: vec4<f32>, coverage: u32) -> OitOutput {
    return oit_store_blended(frag_coord, color, coverage, 0u);
}
