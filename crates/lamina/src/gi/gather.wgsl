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
// With GATHER == pyramid every lit texel of every map reaches every receiver through three
// levels (vpl_map.wgsl reduces each cell and each block to one VPL): the map is cut into cells
// (counts.y per side, counts.z texels each) and cells into blocks (counts.w texels each). With
// F = K / cell made odd (at least 1), the F × F cells around the receiver's projection are
// resolved into blocks, the F × F blocks around it into texels, and every other cell is taken
// as its one VPL: each level's window is F of its own units wide, so a lumped VPL is never
// nearer the projection, in map texels, than about F/2 of its own sizes. Without a block level
// (counts.w = 1) the F × F cells are resolved into texels. Every level uses the same dithered
// 1-in-N² subset (units congruent to the pixel's position modulo N). A receiver outside a
// light's map gathers every cell of it.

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
// A window [lo, hi] of a level's units (inclusive; empty when any lo > hi).
struct Window {
    lo: vec2<i32>,
    hi: vec2<i32>,
}

const EMPTY: Window = Window(vec2<i32>(1), vec2<i32>(0));

// The window `radius` units around `centre`, clipped to a level of `side` units a side.
fn window_around(centre: vec2<i32>, radius: i32, side: i32) -> Window {
    return Window(max(centre - vec2<i32>(radius), vec2<i32>(0)), min(centre + vec2<i32>(radius), vec2<i32>(side - 1)));
}

// The units of one level (its maps `positions`, `normals`, `fluxes`: the RSM's texels, the
// blocks or the cells) in `outer` but not in `inner`, of the dithered subset, summed as VPLs.
fn gather_ring(
    positions: texture_2d_array<f32>,
    normals: texture_2d_array<f32>,
    fluxes: texture_2d_array<f32>,
    layer: u32,
    outer: Window,
    inner: Window,
    p: vec3<f32>,
    n: vec3<f32>,
    dither: vec2<i32>,
) -> vec3<f32> {
    let step = i32(params.kernel.z);
    let r2 = params.guard.x * params.guard.x;
    var sum = vec3<f32>(0.0);
    for (var y = first_congruent(outer.lo.y, dither.y, step); y <= outer.hi.y; y += step) {
        for (var x = first_congruent(outer.lo.x, dither.x, step); x <= outer.hi.x; x += step) {
            let u = vec2<i32>(x, y);
            if all(u >= inner.lo) && all(u <= inner.hi) {
                continue;
            }
            sum += vpl_term_in(positions, normals, fluxes, layer, u, p, n, r2).term;
        }
    }
    return sum;
}

// A window of cells or blocks in the units of a level `ratio` times finer, clipped to `side`.
fn refine(w: Window, ratio: i32, side: i32) -> Window {
    return Window(w.lo * ratio, min((w.hi + vec2<i32>(1)) * ratio, vec2<i32>(side)) - vec2<i32>(1));
}

// The VPL sum of the whole map of light `layer` at a receiver: cells, blocks nearer its
// projection and texels nearest.
fn gather_light_pyramid(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<i32>) -> vec3<f32> {
    let cells = i32(params.counts.y);
    let cell = i32(params.counts.z);
    let block = i32(params.counts.w);
    let size = i32(params.kernel.w);
    let all_cells = Window(vec2<i32>(0), vec2<i32>(cells - 1));
    let kernel = kernel_centre(layer, p);
    if !kernel.inside {
        return gather_ring(vpl_position, vpl_normal, vpl_flux, layer, all_cells, EMPTY, p, n, dither);
    }
    let radius = max(i32(params.kernel.y) / cell - 1, 0) / 2;
    let near_cells = window_around(kernel.texel / cell, radius, cells);
    var sum = gather_ring(vpl_position, vpl_normal, vpl_flux, layer, all_cells, near_cells, p, n, dither);
    var near_texels = refine(near_cells, cell, size);
    if block > 1 {
        let blocks = (size + block - 1) / block;
        let near_blocks = window_around(kernel.texel / block, radius, blocks);
        sum += gather_ring(block_position, block_normal, block_flux, layer, refine(near_cells, cell / block, blocks), near_blocks, p, n, dither);
        near_texels = refine(near_blocks, block, size);
    }
    return sum + gather_ring(rsm_position, rsm_normal, rsm_flux, layer, near_texels, EMPTY, p, n, dither);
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
