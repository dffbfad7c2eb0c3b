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

// A reference surface: a point, its normal and its plane tolerance; `seen` false on the
// background (the other fields unset).
struct Surface {
    position: vec3<f32>,
    normal: vec3<f32>,
    tolerance: f32,
    seen: bool,
}

fn surface_at(pixel: vec2<u32>) -> Surface {
    let p = textureLoad(g_position, pixel, 0);
    if p.w < 0.5 {
        return Surface(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
    }
    let tolerance = max(params.eye.w * distance(p.xyz, params.eye.xyz), 1e-6);
    return Surface(p.xyz, textureLoad(g_normal, pixel, 0).xyz, tolerance, true);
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

// The matching pixels of the input window `centre + lo ..= centre + hi` per axis (clipped to
// the input), each weighted by how well its receiver matches `s`.
fn blend_window(s: Surface, centre: vec2<i32>, lo: i32, hi: i32) -> Blend {
    let divisor = params.shape.x;
    let frame_size = params.shape.zw;
    let low_size = vec2<i32>(textureDimensions(low));
    var b = Blend(vec4<f32>(0.0), vec4<f32>(0.0), 0.0);
    for (var dy = lo; dy <= hi; dy++) {
        for (var dx = lo; dx <= hi; dx++) {
            let g = centre + vec2<i32>(dx, dy);
            if any(g < vec2<i32>(0)) || any(g >= low_size) {
                continue;
            }
            let w = match_weight(s, lowres_pixel(vec2<u32>(g), divisor, frame_size));
            if w > 0.0 {
                add(&b, g, w);
            }
        }
    }
    return b;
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
    let s = surface_at(lowres_pixel(id.xy, params.shape.x, params.shape.zw));
    if !s.seen {
        store_zero(id.xy);
        return;
    }
    let dither = i32(params.shape.y);
    let b = blend_window(s, vec2<i32>(id.xy), -(dither / 2), dither - dither / 2 - 1);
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
    let s = surface_at(id.xy);
    if !s.seen {
        store_zero(id.xy);
        return;
    }
    let divisor = params.shape.x;
    let low_size = vec2<i32>(textureDimensions(low));
    let own = min(vec2<i32>(id.xy / divisor), low_size - vec2<i32>(1));
    if match_weight(s, lowres_pixel(vec2<u32>(own), divisor, frame_size)) >= OWN_MATCH {
        store(id.xy, Blend(vec4<f32>(0.0), vec4<f32>(0.0), 0.0), own);
        return;
    }
    store(id.xy, blend_window(s, own, -1, 1), own);
}
