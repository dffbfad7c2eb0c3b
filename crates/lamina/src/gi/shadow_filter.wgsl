// Filtered direct shadows for the GI composite (composed into composite.wgsl after its
// bindings): percentage-closer filtering (Reeves, Salesin & Cook, "Rendering Antialiased
// Shadows with Depth Maps", SIGGRAPH 1987) of the RSM depth with a one-sided receiver-plane
// depth per tap; see composite.rs (Implementation details).

// The depth change of the plane through `p` with normal `n`, per shadow-map texel along u and
// v of `layer`'s map (`ndc`: p's; `step`: a length near one texel at p). Depth is affine in
// the map coordinate over a plane, for orthographic and perspective maps alike, so two
// tangent points give it exactly; zero where the plane is seen edge-on (or a tangent point
// lies behind the light).
fn plane_depth_gradient(layer: u32, p: vec3<f32>, n: vec3<f32>, ndc: vec3<f32>, step: f32, size: vec2<f32>) -> vec2<f32> {
    let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
    let t1 = normalize(cross(n, a));
    let t2 = cross(n, t1);
    let m = gi.light_view_proj[layer];
    let c1 = m * vec4<f32>(p + t1 * step, 1.0);
    let c2 = m * vec4<f32>(p + t2 * step, 1.0);
    if !(c1.w > 0.0 && c2.w > 0.0) {
        return vec2<f32>(0.0);
    }
    let to_uv = vec2<f32>(0.5, -0.5) * size;
    let d1 = (c1.xy / c1.w - ndc.xy) * to_uv;
    let d2 = (c2.xy / c2.w - ndc.xy) * to_uv;
    let dz = vec2<f32>(c1.z / c1.w - ndc.z, c2.z / c2.w - ndc.z);
    // g · d1 = dz.x and g · d2 = dz.y.
    let det = d1.x * d2.y - d2.x * d1.y;
    if !(abs(det) > 1e-4 * (dot(d1, d1) + dot(d2, d2))) {
        return vec2<f32>(0.0);
    }
    return vec2<f32>(dz.x * d2.y - dz.y * d1.y, dz.y * d1.x - dz.x * d2.x) / det;
}

// Percentage-closer filtering (Reeves, Salesin & Cook, SIGGRAPH 1987) of shadow-map `layer`:
// the mean of `taps × taps` bilinear depth comparisons one texel apart, centred on `uv`, each
// tap's light times the transmittance at its texel. A tap compares min(z + gradient · offset,
// z): the receiver's plane where it comes nearer the light than the point (so that a wide
// filter does not shadow a sloped receiver with its own depth), the point's depth where the
// plane falls away (so that the plane is not carried on behind another surface, as where a
// wall meets the floor). Across a straight edge the light ramps linearly over `taps` texels.
// Taps are clamped to the map (a cube map's to the face: the neighbouring face is not read),
// so a point inside the map near its border is shadowed as the hard tap shadows it.
fn filtered_visibility(layer: u32, uv: vec2<f32>, z: f32, gradient: vec2<f32>, taps: u32) -> vec3<f32> {
    let size = vec2<f32>(textureDimensions(gi_shadow_map));
    let t_size = vec2<i32>(textureDimensions(gi_transmittance));
    let centre = 0.5 * f32(taps - 1u);
    var sum = vec3<f32>(0.0);
    for (var y = 0u; y < taps; y++) {
        for (var x = 0u; x < taps; x++) {
            let offset = vec2<f32>(f32(x), f32(y)) - vec2<f32>(centre);
            let at = clamp(uv + offset / size, vec2<f32>(0.0), vec2<f32>(1.0));
            let depth = clamp(min(z + dot(gradient, (at - uv) * size), z), 0.0, 1.0);
            let visible = textureSampleCompareLevel(gi_shadow_map, gi_pcf_sampler, at, layer, depth);
            let tap = clamp(vec2<i32>(at * vec2<f32>(t_size)), vec2<i32>(0), t_size - vec2<i32>(1));
            sum += visible * textureLoad(gi_transmittance, tap, i32(layer), 0).rgb;
        }
    }
    return sum / f32(taps * taps);
}
