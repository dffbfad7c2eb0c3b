#program gi.upsample
#variant INPUTS one two
#import gi/lowres.wgsl
// Joint bilateral upsample (Kopf et al. 2007, as in Yang & McKee, SIGGRAPH 2010), composed
// after lowres.wgsl, in two passes that weigh samples by how well their surface matches a
// reference surface: its normal (cos^16) and the sample's distance from the reference's
// tangent plane relative to the eye distance.
// - cs_window, at low resolution: each pixel averages all four channels of the N×N pixels
//   around its own against its own receiver, so every dither subset of the gather (and every
//   ray class of the indirect shadow, whose blocked and unshadowed sums average alike) enters
//   once.
// - cs_upsample, at full resolution: each pixel takes its own low-resolution pixel's window
//   average where that pixel's receiver matches its surface, else blends the 3×3 around it by
//   their match against its surface.
// Variant two carries a second input of the same size with the same weights (the gather and
// the indirect shadow's sums at equal divisors), reading the G-buffer once for both.

struct UpsampleParams {
    // x: divisor of the low-resolution input; y: dither N; z, w: the frame's size.
    shape: vec4<u32>,
    // xyz: the eye; w: the plane tolerance as a fraction of the eye distance.
    eye: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> params: UpsampleParams;
@group(0) @binding(1) var g_position: texture_2d<f32>;
@group(0) @binding(2) var g_normal: texture_2d<f32>;
@group(0) @binding(3) var low: texture_2d<f32>;
@group(0) @binding(4) var upsampled: texture_storage_2d<rgba16float, write>;
#if INPUTS == two
@group(0) @binding(5) var low_second: texture_2d<f32>;
@group(0) @binding(6) var upsampled_second: texture_storage_2d<rgba16float, write>;
#endif

// A reference surface: a point, its normal and its plane tolerance.
struct Surface {
    position: vec3<f32>,
    normal: vec3<f32>,
    tolerance: f32,
}

fn surface_at(pixel: vec2<u32>) -> Surface {
    let p = textureLoad(g_position, pixel, 0).xyz;
    let tolerance = max(params.eye.w * distance(p, params.eye.xyz), 1e-6);
    return Surface(p, textureLoad(g_normal, pixel, 0).xyz, tolerance);
}

// How well the surface at G-buffer pixel `q` matches `s`: 0 on the background.
fn match_weight(s: Surface, q: vec2<u32>) -> f32 {
    let qp = textureLoad(g_position, q, 0);
    if qp.w < 0.5 {
        return 0.0;
    }
    let c = max(dot(s.normal, textureLoad(g_normal, q, 0).xyz), 0.0);
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let plane = dot(s.normal, qp.xyz - s.position) / s.tolerance;
    return c8 * c8 * exp(-plane * plane);
}

fn on_background(pixel: vec2<u32>) -> bool {
    return textureLoad(g_position, pixel, 0).w < 0.5;
}

// The weighted sums of the inputs' pixels and their total weight.
struct Blend {
    first: vec4<f32>,
    second: vec4<f32>,
    weight: f32,
}

fn add(b: ptr<function, Blend>, g: vec2<i32>, w: f32) {
    (*b).first += w * textureLoad(low, g, 0);
#if INPUTS == two
    (*b).second += w * textureLoad(low_second, g, 0);
#endif
    (*b).weight += w;
}

fn store(pixel: vec2<u32>, b: Blend, own: vec2<i32>) {
    var first = textureLoad(low, own, 0);
    if b.weight > 1e-6 {
        first = b.first / b.weight;
    }
    textureStore(upsampled, pixel, first);
#if INPUTS == two
    var second = textureLoad(low_second, own, 0);
    if b.weight > 1e-6 {
        second = b.second / b.weight;
    }
    textureStore(upsampled_second, pixel, second);
#endif
}

fn store_zero(pixel: vec2<u32>) {
    textureStore(upsampled, pixel, vec4<f32>(0.0));
#if INPUTS == two
    textureStore(upsampled_second, pixel, vec4<f32>(0.0));
#endif
}

#import gi/workgroup.wgsl

// Low resolution: the N×N window around each pixel, weighed against its own receiver (the
// full-resolution pixel `lowres_pixel` picks), into outputs of the input's size.
@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_window(@builtin(global_invocation_id) id: vec3<u32>) {
    let low_size = vec2<i32>(textureDimensions(low));
    if any(vec2<i32>(id.xy) >= low_size) {
        return;
    }
    let divisor = params.shape.x;
    let frame_size = params.shape.zw;
    let own = lowres_pixel(id.xy, divisor, frame_size);
    if on_background(own) {
        store_zero(id.xy);
        return;
    }
    let s = surface_at(own);
    let dither = i32(params.shape.y);
    var b = Blend(vec4<f32>(0.0), vec4<f32>(0.0), 0.0);
    for (var dy = -(dither / 2); dy < dither - dither / 2; dy++) {
        for (var dx = -(dither / 2); dx < dither - dither / 2; dx++) {
            let g = vec2<i32>(id.xy) + vec2<i32>(dx, dy);
            if any(g < vec2<i32>(0)) || any(g >= low_size) {
                continue;
            }
            let w = match_weight(s, lowres_pixel(vec2<u32>(g), divisor, frame_size));
            if w > 0.0 {
                add(&b, g, w);
            }
        }
    }
    store(id.xy, b, vec2<i32>(id.xy));
}

// Full resolution: the window average of the pixel's own low-resolution pixel (the window
// the one-pass upsample averaged for it) where that pixel's receiver matches its surface well
// (OWN_MATCH), else the 3×3 window averages around it weighted by how well their receivers
// match; its own where none matches.
const OWN_MATCH: f32 = 0.5;

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_upsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let frame_size = params.shape.zw;
    if id.x >= frame_size.x || id.y >= frame_size.y {
        return;
    }
    if on_background(id.xy) {
        store_zero(id.xy);
        return;
    }
    let s = surface_at(id.xy);
    let divisor = params.shape.x;
    let low_size = vec2<i32>(textureDimensions(low));
    let own = min(vec2<i32>(id.xy / divisor), low_size - vec2<i32>(1));
    var b = Blend(vec4<f32>(0.0), vec4<f32>(0.0), 0.0);
    if match_weight(s, lowres_pixel(vec2<u32>(own), divisor, frame_size)) >= OWN_MATCH {
        store(id.xy, b, own);
        return;
    }
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let g = own + vec2<i32>(dx, dy);
            if any(g < vec2<i32>(0)) || any(g >= low_size) {
                continue;
            }
            let w = match_weight(s, lowres_pixel(vec2<u32>(g), divisor, frame_size));
            if w > 0.0 {
                add(&b, g, w);
            }
        }
    }
    store(id.xy, b, own);
}
