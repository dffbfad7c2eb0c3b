// The taps of the pyramid gather over one light's map (composed after rsm_kernel.wgsl), for
// every pass that visits them: the gather sums them, the importance-sampled indirect shadow
// (importance_rays.wgsl) draws its rays from them. The importing program defines the
// accumulator `Taps` and `fn take_tap(t: Taps, vpl: Vpl, level: u32, layer: u32, unit:
// vec2<i32>) -> Taps`, which sees every tap of the pixel's dithered subset in order.
//
// Every lit texel of the map reaches every receiver through three levels (vpl_map.wgsl
// reduces each cell and each block to one VPL): the map is cut into cells (counts.y per side,
// counts.z texels each) and cells into blocks (counts.w texels each). With F = K / cell made
// odd (at least 1), the F × F cells around the receiver's projection are resolved into blocks,
// the F × F blocks around it into texels, and every other cell is taken as its one VPL: each
// level's window is F of its own units wide, so a lumped VPL is never nearer the projection,
// in map texels, than about F/2 of its own sizes. Without a block level (counts.w = 1) the
// F × F cells are resolved into texels. Every level uses the same dithered 1-in-N² subset
// (units congruent to the pixel's position modulo N; N = params.guard.w in every such pass).
// A receiver outside a light's map gathers every cell of it.

// Which level of the pyramid a tap is a unit of.
const LEVEL_TEXEL: u32 = 0u;
const LEVEL_BLOCK: u32 = 1u;
const LEVEL_CELL: u32 = 2u;

// x mod n for n > 0, in 0..n.
fn positive_mod(x: i32, n: i32) -> i32 {
    return ((x % n) + n) % n;
}

// The first value ≥ lo congruent to d modulo n.
fn first_congruent(lo: i32, d: i32, n: i32) -> i32 {
    return lo + positive_mod(d - lo, n);
}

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

// A window of cells or blocks in the units of a level `ratio` times finer, clipped to `side`.
fn refine(w: Window, ratio: i32, side: i32) -> Window {
    return Window(w.lo * ratio, min((w.hi + vec2<i32>(1)) * ratio, vec2<i32>(side)) - vec2<i32>(1));
}

// The units of one level (its maps `positions`, `normals`, `fluxes`: the RSM's texels, the
// blocks or the cells) in `outer` but not in `inner`, of the dithered subset, each given to
// take_tap as a VPL.
fn pyramid_ring(
    positions: texture_2d_array<f32>,
    normals: texture_2d_array<f32>,
    fluxes: texture_2d_array<f32>,
    level: u32,
    layer: u32,
    outer: Window,
    inner: Window,
    p: vec3<f32>,
    n: vec3<f32>,
    dither: vec2<i32>,
    taps_in: Taps,
) -> Taps {
    var taps = taps_in;
    let step = i32(params.guard.w);
    let r2 = params.guard.x * params.guard.x;
    for (var y = first_congruent(outer.lo.y, dither.y, step); y <= outer.hi.y; y += step) {
        for (var x = first_congruent(outer.lo.x, dither.x, step); x <= outer.hi.x; x += step) {
            let u = vec2<i32>(x, y);
            if all(u >= inner.lo) && all(u <= inner.hi) {
                continue;
            }
            taps = take_tap(taps, vpl_term_in(positions, normals, fluxes, layer, u, p, n, r2), level, layer, u);
        }
    }
    return taps;
}

// Every tap of light `layer`'s map at a receiver (p, n): cells, blocks nearer its projection
// and texels nearest.
fn pyramid_taps(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<i32>, taps_in: Taps) -> Taps {
    var taps = taps_in;
    let cells = i32(params.counts.y);
    let cell = i32(params.counts.z);
    let block = i32(params.counts.w);
    let size = i32(params.kernel.w);
    let all_cells = Window(vec2<i32>(0), vec2<i32>(cells - 1));
    let kernel = kernel_centre(layer, p);
    if !kernel.inside {
        return pyramid_ring(vpl_position, vpl_normal, vpl_flux, LEVEL_CELL, layer, all_cells, EMPTY, p, n, dither, taps);
    }
    let radius = max(i32(params.kernel.y) / cell - 1, 0) / 2;
    let near_cells = window_around(kernel.texel / cell, radius, cells);
    taps = pyramid_ring(vpl_position, vpl_normal, vpl_flux, LEVEL_CELL, layer, all_cells, near_cells, p, n, dither, taps);
    var near_texels = refine(near_cells, cell, size);
    if block > 1 {
        let blocks = (size + block - 1) / block;
        let near_blocks = window_around(kernel.texel / block, radius, blocks);
        taps = pyramid_ring(block_position, block_normal, block_flux, LEVEL_BLOCK, layer, refine(near_cells, cell / block, blocks), near_blocks, p, n, dither, taps);
        near_texels = refine(near_blocks, block, size);
    }
    return pyramid_ring(rsm_position, rsm_normal, rsm_flux, LEVEL_TEXEL, layer, near_texels, EMPTY, p, n, dither, taps);
}
