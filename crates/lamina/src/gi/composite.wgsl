#program gi.composite
#import shaders/common.wgsl
#import gi/lowres.wgsl
#import gi/bilateral.wgsl
// The GI variant of the opaque pass (composed after common.wgsl, lowres.wgsl and
// bilateral.wgsl): direct light with shadows from each light's RSM depth (a point light's cube
// map; one hard tap, or k × k filtered taps, Reeves et al. 1987), plus the indirect light
// times the albedo, upsampled at the fragment's pixel from the low-resolution window averages
// (upsample_resolve.wgsl); no ambient term. In mode shadowed the indirect light is scaled by
// 1 − f, f = clamp(luminance(blocked.rgb) / blocked.a, 0, 1) the blocked fraction of the
// shadow rays (blocked.rgb their blocked light, blocked.a their unshadowed luminance, both
// upsampled alike; f = 0 where blocked.a is 0): a ratio estimator instead of the plain
// subtraction of Gruen (GPU Pro 2) and Yang & McKee (SIGGRAPH 2010), see composite.rs.
// Drawing it as the opaque pass keeps MSAA, depth and stencil exactly as without GI.

// RSM layers: six per light, a point light's cube faces (lamina_core::layout::MAX_RSM_LAYERS).
const MAX_RSM_LAYERS: u32 = 6u * MAX_LIGHTS;

struct GiShade {
    // World → clip of each RSM layer: a light's map or a face of a point light's cube map
    // (all zero for a view without one).
    light_view_proj: array<mat4x4<f32>, MAX_RSM_LAYERS>,
    // Per light, x: a shadow-map texel's world size at unit distance (perspective) or
    // anywhere (orthographic); y: 1 for perspective; z: the light's first layer; w: its layers
    // (6: a point light's cube map, whose face cube_face picks).
    shadow: array<vec4<f32>, MAX_LIGHTS>,
    // x: output view (0 final, 1 direct, 2 indirect, 3 blocked: the part of the indirect light
    // taken away, albedo × gathered × f); y: 1 when the blocked fraction is taken away (mode
    // shadowed); z: the direct-shadow filter k (k × k taps; 1 one hard tap); w: 1 when a mesh
    // filters the light (else every transmittance map is exactly 1 and is not read).
    view: vec4<u32>,
    // x: 1 when the G-buffer's surface at the fragment's pixel decides visibility (one sample
    // a pixel): a fragment behind it is overwritten later and is not shaded.
    gbuffer: vec4<u32>,
    // x: the gather's divisor; y: the indirect shadow's (the sizes of gi_indirect and
    // gi_blocked relative to the frame).
    upsample: vec4<u32>,
}

@group(2) @binding(0) var<uniform> gi: GiShade;
// The window averages of the gather (frame / gather divisor) and of the indirect shadow's
// ray sums (frame / shadow divisor), upsample.wgsl's output.
@group(2) @binding(1) var gi_indirect: texture_2d<f32>;
@group(2) @binding(2) var gi_blocked: texture_2d<f32>;
@group(2) @binding(3) var gi_shadow_map: texture_depth_2d_array;
@group(2) @binding(4) var gi_shadow_sampler: sampler_comparison;
// Per RSM layer, the transmittance of the transparent layers in front of each texel's surface
// (gi/transmittance.rs): 1 where nothing filters the light.
@group(2) @binding(5) var gi_transmittance: texture_2d_array<f32>;
// Per RSM layer, the world position each texel saw (w: 1 where it saw a surface), for the
// filtered shadow.
@group(2) @binding(6) var gi_rsm_position: texture_2d_array<f32>;
// Per RSM layer, the normal of the surface each texel saw, facing the light.
@group(2) @binding(7) var gi_rsm_normal: texture_2d_array<f32>;
// The G-buffer's world positions (w: 1 where it saw a surface), the frame's visible surfaces.
@group(2) @binding(8) var gi_g_position: texture_2d<f32>;
// The G-buffer's normals, facing the eye: with its positions, the receivers of the
// low-resolution passes that the upsample matches.
@group(2) @binding(9) var gi_g_normal: texture_2d<f32>;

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

// The cube map face (lamina_core::gi::CUBE_FACES order: +X, −X, +Y, −Y, +Z, −Z) that sees
// direction d from a point light: the axis of d's largest component by magnitude, ties to X
// before Y before Z, a zero component counting as positive (lamina_core::gi::cube_face).
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x >= 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

// The transmittance of texel `t` of RSM layer `layer` (the transmittance maps have the shadow
// maps' size, gi/transmittance.rs): exactly 1 where no mesh filters the light, which then costs
// no read.
fn layer_transmittance(t: vec2<i32>, layer: u32) -> vec3<f32> {
    if gi.view.w == 0u {
        return vec3<f32>(1.0);
    }
    return textureLoad(gi_transmittance, t, i32(layer), 0).rgb;
}

#import gi/shadow_filter.wgsl
#import gi/upsample_resolve.wgsl

// The fraction of light `i` that reaches `world` (offset along the normal by 1.5 shadow-map
// texels), per channel: the transmittance map's texel where the light reaches it, 0 in its
// shadow; 1 outside its map. A point light (six layers) reads the face of its cube map that
// sees the offset point, clamped to that face. With a filter (gi.view.z > 1) it is the mean
// of filtered_visibility's taps; with 1, one hard tap.
fn light_visibility(i: u32, world: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let shadow = gi.shadow[i];
    var texel = shadow.x;
    if shadow.y > 0.5 {
        texel *= distance(frame.lights[i].position_kind.xyz, world);
    }
    let p = world + n * (1.5 * texel);
    let cube = shadow.w > 1.5;
    var layer = u32(shadow.z);
    if cube {
        layer += cube_face(p - frame.lights[i].position_kind.xyz);
    }
    let clip = gi.light_view_proj[layer] * vec4<f32>(p, 1.0);
    if !(clip.w > 0.0) {
        return vec3<f32>(1.0);
    }
    let ndc = clip.xyz / clip.w;
    if (!cube && any(abs(ndc.xy) > vec2<f32>(1.0))) || ndc.z < 0.0 || ndc.z > 1.0 {
        return vec3<f32>(1.0);
    }
    var uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if cube {
        uv = clamp(uv, vec2<f32>(0.0), vec2<f32>(1.0));
    }
    let visible = textureSampleCompareLevel(gi_shadow_map, gi_shadow_sampler, uv, layer, ndc.z);
    let taps = gi.view.z;
    if taps > 1u {
        return filtered_light(layer, world, n, uv, texel, taps, visible);
    }
    let size = vec2<i32>(textureDimensions(gi_transmittance));
    let tap = clamp(vec2<i32>(uv * vec2<f32>(size)), vec2<i32>(0), size - vec2<i32>(1));
    return visible * layer_transmittance(tap, layer);
}

// True when a fragment at `world` lies clearly behind the surface the G-buffer saw at `pixel`
// (a thousandth of its eye distance): the G-buffer drew the same opaque meshes with the same
// depth and stencil rules, so that surface's fragment wins this pixel's depth test whenever it
// comes, and what this one writes is overwritten or never shown.
fn hidden(pixel: vec2<i32>, world: vec3<f32>) -> bool {
    let seen = textureLoad(gi_g_position, pixel, 0);
    if seen.w < 0.5 {
        return false;
    }
    let eye = frame.eye.xyz;
    let d = distance(seen.xyz, eye);
    return distance(world, eye) > d * 1.001 + 1e-6;
}

@fragment
fn fs_opaque_gi(in: VertexOut) -> @location(0) vec4<f32> {
    let c = base_color(in);
    if draw.flags.y > 0.0 && c.a < draw.flags.y {
        discard;
    }
    let pixel = vec2<i32>(in.clip.xy);
    if gi.gbuffer.x == 1u && hidden(pixel, in.world) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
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
    // The upsample's reference surface is the fragment's own, so that under MSAA a fragment
    // that does not own its pixel's centre still finds the receivers of its surface.
    let surface = bilateral_surface(in.world, n, frame.eye.xyz);
    let at = vec2<u32>(pixel);
    let shadowed = gi.view.y == 1u;
    let shared_taps = shadowed && gi.upsample.y == gi.upsample.x;
    let gather_size = vec2<i32>(textureDimensions(gi_indirect));
    let up = upsample_at(surface, at, gi.upsample.x, gather_size, select(READ_INDIRECT, READ_INDIRECT | READ_BLOCKED, shared_taps));
    let gathered = up.indirect.rgb;
    var fraction = 0.0;
    if shared_taps {
        fraction = blocked_fraction(up.blocked);
    } else if shadowed {
        let shadow_size = vec2<i32>(textureDimensions(gi_blocked));
        fraction = blocked_fraction(upsample_at(surface, at, gi.upsample.y, shadow_size, READ_BLOCKED).blocked);
    }
    let unshadowed = c.rgb * gathered;
    let indirect = unshadowed * (1.0 - fraction);
    // Emission is light the surface sends the camera, shown with the direct light.
    var out = c.rgb * direct + draw.emissive.rgb + indirect;
    if view == VIEW_DIRECT {
        out = c.rgb * direct + draw.emissive.rgb;
    } else if view == VIEW_INDIRECT {
        out = indirect;
    } else if view == VIEW_BLOCKED {
        out = unshadowed * fraction;
    }
    return vec4<f32>(out, 1.0);
}
