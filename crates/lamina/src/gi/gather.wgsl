#program gi.gather
#variant GATHER pyramid local
#import gi/lowres.wgsl
#import gi/rsm_kernel.wgsl
// The indirect gather (Yang & McKee, SIGGRAPH 2010; Dachsbacher & Stamminger, I3D 2005),
// composed after lowres.wgsl and rsm_kernel.wgsl: each low-resolution pixel sums, over every
// light, the VPLs of the dithered 1-in-N² subset of its K×K RSM kernel (offsets congruent to
// the pixel's position modulo N), scaled by N²:
//   (N² / π) Σ Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²)
// without the receiver's albedo, which the composite applies at full resolution.
//
// With GATHER == pyramid every lit texel of every map reaches every receiver through the
// pyramid's three levels of cells, blocks and texels (pyramid_taps.wgsl).
#import gi/pyramid_taps.wgsl

@group(0) @binding(7) var gathered: texture_storage_2d<rgba16float, write>;

// The gather's accumulator (pyramid_taps.wgsl): the VPL sum.
struct Taps {
    sum: vec3<f32>,
}

fn take_tap(t: Taps, vpl: Vpl, level: u32, layer: u32, unit: vec2<i32>) -> Taps {
    return Taps(t.sum + vpl.term);
}

// The VPL sum of light `layer`'s dithered kernel at a receiver.
fn gather_light(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<i32>) -> vec3<f32> {
    let kernel = kernel_centre(layer, p);
    if !kernel.inside {
        return vec3<f32>(0.0);
    }
    let size = i32(params.kernel.w);
    let centre = kernel.texel;
    let k = i32(params.kernel.y);
    let step = i32(params.kernel.z);
    let lo = -(k / 2);
    let hi = k - k / 2 - 1;
    let first = vec2<i32>(
        lo + positive_mod(dither.x - lo, step),
        lo + positive_mod(dither.y - lo, step),
    );
    let r2 = params.guard.x * params.guard.x;
    var taps = Taps(vec3<f32>(0.0));
    for (var oy = first.y; oy <= hi; oy += step) {
        let ty = centre.y + oy;
        if ty < 0 || ty >= size {
            continue;
        }
        for (var ox = first.x; ox <= hi; ox += step) {
            let tx = centre.x + ox;
            if tx < 0 || tx >= size {
                continue;
            }
            let t = vec2<i32>(tx, ty);
            taps = take_tap(taps, vpl_term(layer, t, p, n, r2), LEVEL_TEXEL, layer, t);
        }
    }
    return taps.sum;
}

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_gather(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.size.x || id.y >= params.size.y {
        return;
    }
    let r = receiver(id.xy);
    var sum = vec3<f32>(0.0);
    if r.surface {
        for (var layer = 0u; layer < params.counts.x; layer++) {
#if GATHER == local
            sum += gather_light(layer, r.position, r.normal, vec2<i32>(id.xy));
#endif
#if GATHER == pyramid
            sum += pyramid_taps(layer, r.position, r.normal, vec2<i32>(id.xy), Taps(vec3<f32>(0.0))).sum;
#endif
        }
        let step = f32(params.kernel.z);
        sum *= step * step / PI;
    }
    textureStore(gathered, id.xy, vec4<f32>(sum, 1.0));
}
