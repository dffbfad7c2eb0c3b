#program gi.composite
#import shaders/common.wgsl
// The GI variant of the opaque pass (composed after common.wgsl): direct light with shadows
// from each light's RSM depth, plus the upsampled indirect light times the albedo, at the
// fragment's pixel; no ambient term. In mode shadowed the indirect light is scaled by
// 1 − f, f = clamp(luminance(blocked.rgb) / blocked.a, 0, 1) the blocked fraction of the
// shadow rays (blocked.rgb their blocked light, blocked.a their unshadowed luminance, both
// upsampled alike; f = 0 where blocked.a is 0): a ratio estimator instead of the plain
// subtraction of Gruen (GPU Pro 2) and Yang & McKee (SIGGRAPH 2010), see composite.rs.
// Drawing it as the opaque pass keeps MSAA, depth and stencil exactly as without GI.

struct GiShade {
    // World → clip of each light's RSM (all zero for a light without one).
    light_view_proj: array<mat4x4<f32>, MAX_LIGHTS>,
    // x: a shadow-map texel's world size at unit distance (perspective) or anywhere
    // (orthographic); y: 1 for perspective.
    shadow: array<vec4<f32>, MAX_LIGHTS>,
    // x: output view (0 final, 1 direct, 2 indirect, 3 blocked: the part of the indirect light
    // taken away, albedo × gathered × f); y: 1 when the blocked fraction is taken away (mode
    // shadowed).
    view: vec4<u32>,
}

@group(2) @binding(0) var<uniform> gi: GiShade;
@group(2) @binding(1) var gi_indirect: texture_2d<f32>;
@group(2) @binding(2) var gi_blocked: texture_2d<f32>;
@group(2) @binding(3) var gi_shadow_map: texture_depth_2d_array;
@group(2) @binding(4) var gi_shadow_sampler: sampler_comparison;

const VIEW_FINAL: u32 = 0u;
const VIEW_DIRECT: u32 = 1u;
const VIEW_INDIRECT: u32 = 2u;
const VIEW_BLOCKED: u32 = 3u;
// Rec. 709 luminance weights (as the trace's unshadowed sum).
const LUMINANCE: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

// The blocked fraction of the shadow rays at a pixel: the luminance of their blocked light
// over their unshadowed luminance, in [0, 1]; 0 where the rays carried no light.
fn blocked_fraction(rays: vec4<f32>) -> f32 {
    if !(rays.a > 0.0) {
        return 0.0;
    }
    return clamp(dot(rays.rgb, LUMINANCE) / rays.a, 0.0, 1.0);
}

// 1 where light `i` reaches `world` (offset along the normal by 1.5 shadow-map texels), 0 in
// its shadow; 1 outside its map.
fn light_visibility(i: u32, world: vec3<f32>, n: vec3<f32>) -> f32 {
    var texel = gi.shadow[i].x;
    if gi.shadow[i].y > 0.5 {
        texel *= distance(frame.lights[i].position_kind.xyz, world);
    }
    let clip = gi.light_view_proj[i] * vec4<f32>(world + n * (1.5 * texel), 1.0);
    if !(clip.w > 0.0) {
        return 1.0;
    }
    let ndc = clip.xyz / clip.w;
    if any(abs(ndc.xy) > vec2<f32>(1.0)) || ndc.z < 0.0 || ndc.z > 1.0 {
        return 1.0;
    }
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    return textureSampleCompareLevel(gi_shadow_map, gi_shadow_sampler, uv, i, ndc.z);
}

@fragment
fn fs_opaque_gi(in: VertexOut) -> @location(0) vec4<f32> {
    let c = base_color(in);
    if draw.flags.y > 0.0 && c.a < draw.flags.y {
        discard;
    }
    let view = gi.view.x;
    if draw.flags.x > 0.5 {
        // Unlit: its base colour, and no light of any kind received.
        let shown = view == VIEW_FINAL || view == VIEW_DIRECT;
        return vec4<f32>(select(vec3<f32>(0.0), c.rgb, shown), 1.0);
    }
    let n = eye_facing(in.normal, in.world);
    var direct = vec3<f32>(0.0);
    let count = min(u32(frame.viewport.z), MAX_LIGHTS);
    for (var i = 0u; i < count; i++) {
        let s = sample_light(frame.lights[i], in.world);
        let lambert = max(dot(n, s.to_light), 0.0);
        if lambert > 0.0 {
            direct += s.radiance * (lambert * light_visibility(i, in.world, n));
        }
    }
    let pixel = vec2<i32>(in.clip.xy);
    let gathered = textureLoad(gi_indirect, pixel, 0).rgb;
    var fraction = 0.0;
    if gi.view.y == 1u {
        fraction = blocked_fraction(textureLoad(gi_blocked, pixel, 0));
    }
    let unshadowed = c.rgb * gathered;
    let indirect = unshadowed * (1.0 - fraction);
    var out = c.rgb * direct + indirect;
    if view == VIEW_DIRECT {
        out = c.rgb * direct;
    } else if view == VIEW_INDIRECT {
        out = indirect;
    } else if view == VIEW_BLOCKED {
        out = unshadowed * fraction;
    }
    return vec4<f32>(out, 1.0);
}
