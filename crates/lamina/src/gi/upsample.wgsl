#program gi.upsample
#variant INPUTS one two
#import gi/lowres.wgsl
#import gi/bilateral.wgsl
// The low-resolution half of the joint bilateral upsample (Kopf et al. 2007, as in Yang &
// McKee, SIGGRAPH 2010), composed after lowres.wgsl and bilateral.wgsl: each pixel averages
// all four channels of the N×N pixels around its own, weighed by how well their receivers
// match its own receiver, so every dither subset of the gather (and every ray class of the
// indirect shadow, whose blocked and unshadowed sums average alike) enters once. The
// composite brings these window averages to each full-resolution pixel
// (upsample_resolve.wgsl). Variant two carries a second input of the same size with the same
// weights (the gather and the indirect shadow's sums at equal divisors), reading the G-buffer
// once for both.

struct UpsampleParams {
    // x: divisor of the low-resolution input; y: dither N; z, w: the frame's size.
    shape: vec4<u32>,
    // xyz: the eye.
    eye: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> params: UpsampleParams;
@group(0) @binding(1) var g_position: texture_2d<f32>;
@group(0) @binding(2) var g_normal: texture_2d<f32>;
@group(0) @binding(3) var low: texture_2d<f32>;
@group(0) @binding(4) var window_out: texture_storage_2d<rgba16float, write>;
#if INPUTS == two
@group(0) @binding(5) var low_second: texture_2d<f32>;
@group(0) @binding(6) var window_out_second: texture_storage_2d<rgba16float, write>;
#endif

fn store(pixel: vec2<u32>, first: vec4<f32>, second: vec4<f32>) {
    textureStore(window_out, pixel, first);
#if INPUTS == two
    textureStore(window_out_second, pixel, second);
#endif
}

#import gi/workgroup.wgsl

// Each pixel's N×N window, weighed against its own receiver (the full-resolution pixel
// `lowres_pixel` picks); its own value where nothing in the window matches, 0 on the
// background.
@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_window(@builtin(global_invocation_id) id: vec3<u32>) {
    let low_size = vec2<i32>(textureDimensions(low));
    if any(vec2<i32>(id.xy) >= low_size) {
        return;
    }
    let divisor = params.shape.x;
    let frame_size = params.shape.zw;
    let receiver = lowres_pixel(id.xy, divisor, frame_size);
    let p = textureLoad(g_position, receiver, 0);
    if p.w < 0.5 {
        store(id.xy, vec4<f32>(0.0), vec4<f32>(0.0));
        return;
    }
    let s = bilateral_surface(p.xyz, textureLoad(g_normal, receiver, 0).xyz, params.eye.xyz);
    let dither = i32(params.shape.y);
    let lo = -(dither / 2);
    let hi = dither - dither / 2 - 1;
    var first = vec4<f32>(0.0);
    var second = vec4<f32>(0.0);
    var weight = 0.0;
    for (var dy = lo; dy <= hi; dy++) {
        for (var dx = lo; dx <= hi; dx++) {
            let g = vec2<i32>(id.xy) + vec2<i32>(dx, dy);
            if any(g < vec2<i32>(0)) || any(g >= low_size) {
                continue;
            }
            let q = lowres_pixel(vec2<u32>(g), divisor, frame_size);
            let w = bilateral_match(s, textureLoad(g_position, q, 0), textureLoad(g_normal, q, 0).xyz);
            if w > 0.0 {
                first += w * textureLoad(low, g, 0);
#if INPUTS == two
                second += w * textureLoad(low_second, g, 0);
#endif
                weight += w;
            }
        }
    }
    if weight > 1e-6 {
        store(id.xy, first / weight, second / weight);
        return;
    }
#if INPUTS == two
    second = textureLoad(low_second, id.xy, 0);
#endif
    store(id.xy, textureLoad(low, id.xy, 0), second);
}
