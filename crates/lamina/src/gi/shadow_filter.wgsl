// Filtered direct shadows for the GI composite (composed into composite.wgsl after its
// bindings): percentage-closer filtering (Reeves, Salesin & Cook, "Rendering Antialiased
// Shadows with Depth Maps", SIGGRAPH 1987) of the RSM depth, each texel compared with the
// receiver's plane unless the surface it saw cannot shadow the receiver; see composite.rs
// (Implementation details).

// The receiver at a filtered shadow test, in one shadow-map layer.
struct Receiver {
    // World position and unit normal (facing the light).
    world: vec3<f32>,
    n: vec3<f32>,
    // Its map position in texels and its map depth.
    texel: vec2<f32>,
    depth: f32,
    // Depth change of its tangent plane per texel along u and v.
    gradient: vec2<f32>,
    // Largest distance from the tangent plane at which an RSM position is the receiver's own.
    tol: f32,
    // What the hard tap gives the point (0 or 1).
    hard: f32,
}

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

// How much light one texel of shadow-map `layer` lets through to receiver `r`, from the
// surface the texel saw (its RSM position and normal, the normal facing the light):
// - none seen (coverage 0): what the hard tap gives the point;
// - the receiver's own surface (within `r.tol` of its tangent plane, and facing as it does):
//   all; nothing of the receiver shadows itself, however steep it is;
// - a surface with the receiver on its lit side (or within a rounding error, a thousandth
//   of a texel, of its plane): all; a facet can only come between a point and the light when
//   the point is behind its plane (a wall meeting the receiver's floor at a corner, with the
//   light in the room);
// - else the comparison of the texel's depth with the receiver's plane at the texel (PCF).
//
// Where the hard tap lights the point and the depth comparison lights the texel, every case
// gives 1, so the RSM position and normal are not read (most texels of a lit receiver).
fn texel_light(layer: u32, texel: vec2<i32>, size: vec2<i32>, r: Receiver) -> f32 {
    let centre = vec2<f32>(texel) + vec2<f32>(0.5);
    let plane = r.depth + dot(r.gradient, centre - r.texel);
    let uv = centre / vec2<f32>(size);
    let compared = textureSampleCompareLevel(gi_shadow_map, gi_shadow_sampler, uv, layer, clamp(plane, 0.0, 1.0));
    if r.hard == 1.0 && compared == 1.0 {
        return 1.0;
    }
    let surface = textureLoad(gi_rsm_position, texel, i32(layer), 0);
    if surface.w < 0.5 {
        return r.hard;
    }
    let to_receiver = r.world - surface.xyz;
    let normal = textureLoad(gi_rsm_normal, texel, i32(layer), 0).xyz;
    if abs(dot(to_receiver, r.n)) <= r.tol && dot(normal, r.n) > 0.9 {
        return 1.0;
    }
    if dot(to_receiver, normal) >= -0.02 * r.tol {
        return 1.0;
    }
    return compared;
}

// Percentage-closer filtering of light `layer` for receiver `r`: the mean of `taps × taps`
// bilinear taps one texel apart centred on `uv` (the offset point's map coordinate), computed
// over the (taps + 1)² texels under them, each weighed by how much of the taps it feeds
// (1 − f, 1, …, 1, f per axis), lit as `texel_light` says and times its transmittance.
// Across a straight edge the light ramps linearly over `taps` texels. Texels are clamped to
// the map (a cube map's to the face: the neighbouring face is not read).
fn filtered_visibility(layer: u32, uv: vec2<f32>, r: Receiver, taps: u32) -> vec3<f32> {
    let size = vec2<i32>(textureDimensions(gi_shadow_map));
    // The first tap's position in texel centres: texel `base + j` weighs 1 − f, 1, …, 1, f.
    let start = uv * vec2<f32>(size) - vec2<f32>(0.5 + 0.5 * f32(taps - 1u));
    let base = vec2<i32>(floor(start));
    let f = start - floor(start);
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j <= taps; j++) {
        let wy = select(select(1.0, f.y, j == taps), 1.0 - f.y, j == 0u);
        for (var i = 0u; i <= taps; i++) {
            let wx = select(select(1.0, f.x, i == taps), 1.0 - f.x, i == 0u);
            let texel = clamp(base + vec2<i32>(i32(i), i32(j)), vec2<i32>(0), size - vec2<i32>(1));
            let light = texel_light(layer, texel, size, r);
            if light > 0.0 {
                sum += (wx * wy * light) * layer_transmittance(texel, layer);
            }
        }
    }
    return sum / f32(taps * taps);
}

// The filtered visibility of light `layer` at `world` (normal `n`, facing the light; `uv`:
// its offset point's map coordinate; `texel`: a texel's world size there; `hard`: the hard
// tap's result).
fn filtered_light(layer: u32, world: vec3<f32>, n: vec3<f32>, uv: vec2<f32>, texel: f32, taps: u32, hard: f32) -> vec3<f32> {
    let clip = gi.light_view_proj[layer] * vec4<f32>(world, 1.0);
    if !(clip.w > 0.0) {
        return vec3<f32>(hard);
    }
    let ndc = clip.xyz / clip.w;
    let size = vec2<f32>(textureDimensions(gi_shadow_map));
    let r = Receiver(
        world,
        n,
        vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * size,
        ndc.z,
        plane_depth_gradient(layer, world, n, ndc, texel, size),
        // A twentieth of a texel: far above the RSM positions' rounding, far below any
        // surface that stands on the receiver and could shadow it.
        0.05 * texel,
        hard,
    );
    return filtered_visibility(layer, uv, r, taps);
}
