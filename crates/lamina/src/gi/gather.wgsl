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
// With GATHER == pyramid every lit texel of every map reaches every receiver: the map is cut
// into cells (counts.y per side, counts.z texels each; vpl_map.wgsl reduces each to one VPL);
// the F × F cells around the receiver's projection (F = K / cell, odd, at least 1) are summed
// texel by texel as above and every other cell as its one VPL, with the same dithered 1-in-N²
// subset (cells congruent to the pixel's position modulo N). A receiver outside a light's map
// gathers every cell of it.

@group(0) @binding(7) var gathered: texture_storage_2d<rgba16float, write>;

// x mod n for n > 0, in 0..n.
fn positive_mod(x: i32, n: i32) -> i32 {
    return ((x % n) + n) % n;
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
    var sum = vec3<f32>(0.0);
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
            sum += vpl_term(layer, vec2<i32>(tx, ty), p, n, r2).term;
        }
    }
    return sum;
}

// The first value ≥ lo congruent to d modulo n.
fn first_congruent(lo: i32, d: i32, n: i32) -> i32 {
    return lo + positive_mod(d - lo, n);
}

#if GATHER == pyramid
// The VPL sum of the whole map of light `layer` at a receiver: cells, and texels near its
// projection.
fn gather_light_pyramid(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<i32>) -> vec3<f32> {
    let cells = i32(params.counts.y);
    let cell = i32(params.counts.z);
    let size = i32(params.kernel.w);
    let step = i32(params.kernel.z);
    let r2 = params.guard.x * params.guard.x;
    // The fine window in cells: empty when the receiver projects outside the map.
    var fine_lo = vec2<i32>(1);
    var fine_hi = vec2<i32>(0);
    let kernel = kernel_centre(layer, p);
    if kernel.inside {
        let radius = max(i32(params.kernel.y) / cell - 1, 0) / 2;
        let centre = kernel.texel / cell;
        fine_lo = max(centre - vec2<i32>(radius), vec2<i32>(0));
        fine_hi = min(centre + vec2<i32>(radius), vec2<i32>(cells - 1));
    }
    var sum = vec3<f32>(0.0);
    for (var cy = positive_mod(dither.y, step); cy < cells; cy += step) {
        for (var cx = positive_mod(dither.x, step); cx < cells; cx += step) {
            let c = vec2<i32>(cx, cy);
            if all(c >= fine_lo) && all(c <= fine_hi) {
                continue;
            }
            sum += cell_vpl_term(layer, c, p, n, r2).term;
        }
    }
    let lo = fine_lo * cell;
    let hi = min((fine_hi + vec2<i32>(1)) * cell, vec2<i32>(size)) - vec2<i32>(1);
    for (var ty = first_congruent(lo.y, dither.y, step); ty <= hi.y; ty += step) {
        for (var tx = first_congruent(lo.x, dither.x, step); tx <= hi.x; tx += step) {
            sum += vpl_term(layer, vec2<i32>(tx, ty), p, n, r2).term;
        }
    }
    return sum;
}
#endif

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
            sum += gather_light_pyramid(layer, r.position, r.normal, vec2<i32>(id.xy));
#endif
        }
        let step = f32(params.kernel.z);
        sum *= step * step / PI;
    }
    textureStore(gathered, id.xy, vec4<f32>(sum, 1.0));
}
