#program gi.upsample
#variant INPUTS one two
#import gi/lowres.wgsl
// Joint bilateral upsample (Kopf et al. 2007, as in Yang & McKee, SIGGRAPH 2010), composed
// after lowres.wgsl: each full-resolution pixel averages all four channels of the N×N
// low-resolution pixels around its own, so every dither subset of the gather (and every ray
// pattern of the indirect shadow, whose blocked and unshadowed sums average alike) enters
// once, weighted by how well each sample's surface matches the pixel's: its normal (cos^16)
// and its distance from the pixel's tangent plane relative to the eye distance. Variant two
// upsamples a second input of the same size with the same weights (the gather and the
// indirect shadow's sums at equal divisors), reading the G-buffer once for both.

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

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_upsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let frame_size = params.shape.zw;
    if id.x >= frame_size.x || id.y >= frame_size.y {
        return;
    }
    let position = textureLoad(g_position, id.xy, 0);
    if position.w < 0.5 {
        textureStore(upsampled, id.xy, vec4<f32>(0.0));
#if INPUTS == two
        textureStore(upsampled_second, id.xy, vec4<f32>(0.0));
#endif
        return;
    }
    let n = textureLoad(g_normal, id.xy, 0).xyz;
    let divisor = params.shape.x;
    let dither = i32(params.shape.y);
    let low_size = vec2<i32>(textureDimensions(low));
    let own = min(vec2<i32>(id.xy / divisor), low_size - vec2<i32>(1));
    let tolerance = max(params.eye.w * distance(position.xyz, params.eye.xyz), 1e-6);
    var sum = vec4<f32>(0.0);
#if INPUTS == two
    var sum_second = vec4<f32>(0.0);
#endif
    var weight = 0.0;
    for (var dy = -(dither / 2); dy < dither - dither / 2; dy++) {
        for (var dx = -(dither / 2); dx < dither - dither / 2; dx++) {
            let g = own + vec2<i32>(dx, dy);
            if any(g < vec2<i32>(0)) || any(g >= low_size) {
                continue;
            }
            let q = lowres_pixel(vec2<u32>(g), divisor, frame_size);
            let qp = textureLoad(g_position, q, 0);
            if qp.w < 0.5 {
                continue;
            }
            let qn = textureLoad(g_normal, q, 0).xyz;
            let c = max(dot(n, qn), 0.0);
            let c2 = c * c;
            let c4 = c2 * c2;
            let c8 = c4 * c4;
            let plane = dot(n, qp.xyz - position.xyz) / tolerance;
            let w = c8 * c8 * exp(-plane * plane);
            sum += w * textureLoad(low, g, 0);
#if INPUTS == two
            sum_second += w * textureLoad(low_second, g, 0);
#endif
            weight += w;
        }
    }
    var result = textureLoad(low, own, 0);
    if weight > 1e-6 {
        result = sum / weight;
    }
    textureStore(upsampled, id.xy, result);
#if INPUTS == two
    var second = textureLoad(low_second, own, 0);
    if weight > 1e-6 {
        second = sum_second / weight;
    }
    textureStore(upsampled_second, id.xy, second);
#endif
}
