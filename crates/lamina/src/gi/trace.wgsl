#program gi.shadow
#variant GATHER pyramid local
#variant RAYS strata importance
#import gi/rsm_kernel.wgsl
#import gi/grid_walk.wgsl
// The indirect shadow (Yang & McKee, SIGGRAPH 2010 course; Gruen, GPU Pro 2), composed after
// lowres.wgsl, rsm_kernel.wgsl, grid_types.wgsl, the list types, lists_read.wgsl and
// grid_walk.wgsl: each pixel of the pass traces `rays` segments from its receiver toward
// texels of its K×K RSM kernel per light through the blocker grid and writes, without the
// receiver's albedo (the composite applies it),
//   rgb = (1/π) Σ_rays w_j (1 − T_j) Φ_j sat(N_p·D) sat(N_L·−D) / max(d², r_min²),
//   a   = (1/π) Σ_rays w_j luminance(Φ_j sat(N_p·D) sat(N_L·−D) / max(d², r_min²)),
// T_j the product of the transmittances of the blocker triangles ray j crosses, per channel (0
// behind an opaque one, 1 where it is open): the blocked light of its rays and the unshadowed estimate of the same rays (Rec. 709
// luminance), so that the composite can take the blocked fraction of the two (trace.rs).
//
// The rays: the kernel (clipped to the map) is cut into min(rays, kernel texels) strata that
// partition it (`strata_rows` bands of rows, each split into columns; see `strata` in
// trace.rs). Each stratum gets one ray, to the texel (position · stride) mod size per axis
// (`stratum_step`: the dither, spread over the stratum), weighted by w_j = the stratum's texel count: an unbiased
// stratified estimate whose weights add up to the kernel's texels.
//
// With GATHER == pyramid the rays follow the pyramid gather's reach: the strata cut the whole
// reduced VPL map (vpl_map.wgsl, counts.y cells per side) and each ray goes to its cell's VPL,
// weighted by the stratum's cell count, so receivers outside a light's map are shadowed too.
// The strata are then the same for every pixel: trace.rs computes them once (`strata`,
// `stratum_stride`) into `pyramid_strata`, and a ray costs no integer division but its step.
// With RAYS == importance (pyramid only) the rays are drawn from the receiver's gather taps in
// proportion to their light instead (importance_rays.wgsl), and no strata table is bound.

// Rec. 709 luminance weights.
const LUMINANCE: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

@group(0) @binding(7) var blocked_out: texture_storage_2d<rgba16float, write>;

#if GATHER == pyramid
#if RAYS == strata
// One stratum of the whole reduced map: its first cell, its size, the stride of its step per
// axis and its ray's weight (its cell count). `GpuStratum` in trace.rs.
struct PyramidStratum {
    origin: vec2<u32>,
    size: vec2<u32>,
    stride: vec2<u32>,
    weight: f32,
    pad: u32,
}

// The strata, shared out over the upsample window's N × N pixels: the pixel of class
// c = (x mod N) + N·(y mod N) traces the strata j ≡ c (mod classes), whose weights already
// carry N² / (the window's pixels that trace j). `GpuRaySharing` and `pyramid_strata` in trace.rs.
struct PyramidStrata {
    window: u32,
    classes: u32,
    strata: array<PyramidStratum>,
}

@group(1) @binding(0) var<storage, read> pyramid: PyramidStrata;
#endif
#endif
#if GATHER == local

// The row bands of the strata of a kw × kh kernel cut into n ≤ kw·kh strata: the most rows
// with rows²·kw ≤ n·kh (about square strata), clamped to ⌈n / kw⌉ ..= min(n, kh) so every band
// is at least a texel tall and holds one to kw strata. `strata_rows` in trace.rs.
fn strata_rows(kw: u32, kh: u32, n: u32) -> u32 {
    var rows = 1u;
    while (rows + 1u) * (rows + 1u) * kw <= n * kh {
        rows += 1u;
    }
    return clamp(rows, (n + kw - 1u) / kw, min(n, kh));
}

// The step between the texels neighbouring pixels visit in a stratum `size` texels wide: the
// integer nearest size / φ prime to size, at least 1. `stratum_stride` in trace.rs.
fn stratum_stride(size: u32) -> u32 {
    var stride = max((size * 40503u + 32768u) >> 16u, 1u);
    loop {
        var a = stride;
        var b = size;
        while b != 0u {
            let r = a % b;
            a = b;
            b = r;
        }
        if a == 1u {
            break;
        }
        stride += 1u;
    }
    return stride;
}

// The texel pixel coordinate `pixel` visits along one axis of a stratum `size` texels wide.
fn stratum_step(pixel: u32, size: u32) -> u32 {
    return (pixel % size) * stratum_stride(size) % size;
}

// Part `i` of `parts` equal-as-can-be parts of `total`: [start, end).
fn split(i: u32, parts: u32, total: u32) -> vec2<u32> {
    return vec2<u32>(i * total / parts, (i + 1u) * total / parts);
}
#endif

// The part of a lit VPL's term that the blockers on the segment from `p0` (the receiver moved
// off its surface) to the VPL moved `offset` along its normal take away, per channel: the term
// times 1 − the product of the crossed triangles' transmittances — all of it behind an opaque
// one, zero where the segment is open.
fn walked_blocked(vpl: Vpl, p0: vec3<f32>, offset: f32) -> vec3<f32> {
    let kept = grid_segment_walk(p0, vpl.position + vpl.normal * offset).transmittance;
    if all(kept == vec3<f32>(1.0)) {
        return vec3<f32>(0.0);
    }
    return vpl.term * (1.0 - kept);
}

#if GATHER == local
// The VPL term of RSM texel `t` of light `layer` at the receiver (p, n) (`vpl_term`): rgb its
// blocked part (`walked_blocked`), a the term's luminance whether blocked or not; both zero
// for an unlit VPL, which traces no segment.
fn ray_term(
    layer: u32,
    t: vec2<i32>,
    p: vec3<f32>,
    n: vec3<f32>,
    p0: vec3<f32>,
    offset: f32,
    r2: f32,
) -> vec4<f32> {
    let vpl = vpl_term(layer, t, p, n, r2);
    if !vpl.lit {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(walked_blocked(vpl, p0, offset), dot(vpl.term, LUMINANCE));
}
#endif

#if GATHER == pyramid
#if RAYS == strata
// The cell pass pixel `dither` sends stratum `s`'s ray to: (dither · stride) mod size per axis
// from its origin, stratum_step's (dither mod size) · stride mod size (the pass's pixels times
// a stride of at most the map's cells stay far below 2³²).
fn stratum_cell(s: PyramidStratum, dither: vec2<u32>) -> vec2<i32> {
    return vec2<i32>(s.origin + dither * s.stride % s.size);
}
#endif

// A uniform draw in [0, 1) for ray `ray` of pass pixel `pixel` (a PCG hash, O'Neill 2014, as
// in Jarzynski & Olano, JCGT 2020): the strata rays' roulette, the importance rays' seed.
fn roulette_draw(pixel: vec2<u32>, ray: u32) -> f32 {
    var h = pixel.x * 747796405u + pixel.y * 2891336453u + ray * 277803737u + 1u;
    h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
    h = (h >> 22u) ^ h;
    return f32(h >> 8u) * (1.0 / 16777216.0);
}
#endif

#if GATHER == pyramid
#if RAYS == importance
#import gi/pyramid_taps.wgsl
#import gi/importance_rays.wgsl
#endif
#endif

// Where a receiver's rays start (its point moved off its surface along the normal) and how far
// both ends move: NORMAL_OFFSET (trace.rs) of the grid's diagonal.
struct RayEnds {
    p0: vec3<f32>,
    offset: f32,
}

fn ray_ends(p: vec3<f32>, n: vec3<f32>) -> RayEnds {
    let offset = params.guard.y * length(grid.cell.xyz) * f32(grid.res);
    return RayEnds(p + n * offset, offset);
}

// The blocked VPL sum (rgb) and the unshadowed luminance sum (a) of the rays of light `layer`
// at a receiver (p, n), before the 1/π.
fn blocked_light(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
    let r2 = params.guard.x * params.guard.x;
    let ends = ray_ends(p, n);
    let offset = ends.offset;
    let p0 = ends.p0;
    var sum = vec4<f32>(0.0);
#if GATHER == pyramid
#if RAYS == strata
    let side = pyramid.window;
    let first = (dither.x % side + side * (dither.y % side)) % pyramid.classes;
    let strata = arrayLength(&pyramid.strata);
    // First the unshadowed sum, which needs no walk; then each ray walks with probability
    // q = min(1, its share / (R × the mean share)) and its blocked light counts 1/q times
    // (Russian roulette: unbiased, and a ray that carries little light rarely walks; R =
    // params.guard.z, GiSettings::shadow_roulette, 0 walking every ray).
    var rays = 0u;
    for (var j = first; j < strata; j += pyramid.classes) {
        let s = pyramid.strata[j];
        let vpl = cell_vpl_term(layer, stratum_cell(s, dither), p, n, r2);
        if vpl.lit {
            sum.a += dot(vpl.term, LUMINANCE) * s.weight;
            rays += 1u;
        }
    }
    if rays == 0u {
        return sum;
    }
    let bar = params.guard.z * sum.a / f32(rays);
    for (var j = first; j < strata; j += pyramid.classes) {
        let s = pyramid.strata[j];
        let vpl = cell_vpl_term(layer, stratum_cell(s, dither), p, n, r2);
        let share = dot(vpl.term, LUMINANCE) * s.weight;
        if !vpl.lit || !(share > 0.0) {
            continue;
        }
        var q = 1.0;
        if bar > 0.0 {
            q = min(share / bar, 1.0);
        }
        if q < 1.0 && roulette_draw(dither, j + layer * strata) >= q {
            continue;
        }
        sum += vec4<f32>(walked_blocked(vpl, p0, offset) * (s.weight / q), 0.0);
    }
#endif
#endif
#if GATHER == local
    let kernel = kernel_centre(layer, p);
    if !kernel.inside {
        return vec4<f32>(0.0);
    }
    let size = i32(params.kernel.w);
    let centre = kernel.texel;
    let k = i32(params.kernel.y);
    let lo = max(centre - vec2<i32>(k / 2), vec2<i32>(0));
    let hi = min(centre + vec2<i32>(k - k / 2 - 1), vec2<i32>(size - 1));
    if any(hi < lo) {
        return vec4<f32>(0.0);
    }
    let extent = vec2<u32>(hi - lo) + vec2<u32>(1u);
    let texels = extent.x * extent.y;
    let count = min(params.kernel.z, texels);
    let rows = strata_rows(extent.x, extent.y, count);
    for (var i = 0u; i < rows; i++) {
        let band = split(i, rows, extent.y);
        let bounds = split(i, rows, count);
        let cols = bounds.y - bounds.x;
        let y = band.x + stratum_step(dither.y, band.y - band.x);
        for (var c = 0u; c < cols; c++) {
            let span = split(c, cols, extent.x);
            let t = lo + vec2<i32>(vec2<u32>(span.x + stratum_step(dither.x, span.y - span.x), y));
            let weight = f32((span.y - span.x) * (band.y - band.x));
            sum += ray_term(layer, t, p, n, p0, offset, r2) * weight;
        }
    }
#endif
    return sum;
}


// The sum of blocked_light over the lights' RSM layers.
fn per_light_blocked(p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
    var sum = vec4<f32>(0.0);
    for (var layer = 0u; layer < params.counts.x; layer++) {
        sum += blocked_light(layer, p, n, dither);
    }
    return sum;
}

// The blocked light (rgb) and the unshadowed luminance (a) of every light's rays at a
// receiver, before the 1/π: the importance rays' for all lights at once (their rays are
// dealt over all the lights' taps), else each light's own rays'.
fn rays_blocked(p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
#if GATHER == pyramid
#if RAYS == importance
    return importance_blocked(p, n, dither);
#endif
#if RAYS == strata
    return per_light_blocked(p, n, dither);
#endif
#endif
#if GATHER == local
    return per_light_blocked(p, n, dither);
#endif
}

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_trace(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.size.x || id.y >= params.size.y {
        return;
    }
    let r = receiver(id.xy);
    var sum = vec4<f32>(0.0);
    if r.surface && grid.triangles > 0u {
        sum = rays_blocked(r.position, r.normal, id.xy) / PI;
    }
    textureStore(blocked_out, id.xy, sum);
}
