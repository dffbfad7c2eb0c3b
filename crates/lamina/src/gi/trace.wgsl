#program gi.shadow
#variant GATHER pyramid local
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
// With GATHER == pyramid the rays follow the pyramid gather's reach and the light: a receiver's
// `rays` rays go to cells of the reduced VPL maps of all the lights together (vpl_map.wgsl,
// counts.y cells per side), picked by flux. The unit square is cut into `rays` strata (as a
// kernel is, trace.rs); ray j takes the point u = origin + ξ · size of its stratum (ξ the
// pixel's jitter, a golden-ratio lattice), picks a row of cells of some light by u.x from the
// rows' flux (the lights one after the other) and a cell in that row by u.y from the cells'
// flux (marginal then conditional, by binary search in `vpl_cdf`), and is weighted by its
// stratum's share of the square times total / the cell's flux: stratified importance sampling
// of the cells by flux, so no ray goes to an unlit cell and receivers outside a light's map
// are shadowed too. The upsample's N × N pixels can share the rays out (`PyramidRays`,
// trace.rs).

// Rec. 709 luminance weights.
const LUMINANCE: vec3<f32> = vec3<f32>(0.2126, 0.7152, 0.0722);

@group(0) @binding(7) var blocked_out: texture_storage_2d<rgba16float, write>;

#if GATHER == pyramid
// One ray's stratum of the unit square and its weight factor: the stratum's share of the
// square times N² / (the window's pixels that trace it). `GpuShadowRay` in trace.rs.
struct ShadowRay {
    origin: vec2<f32>,
    size: vec2<f32>,
    factor: f32,
    pad: f32,
}

// How the rays are shared out over the upsample window's N × N pixels: the pixel of class
// c = (x mod N) + N·(y mod N) traces the rays j ≡ c (mod classes). `GpuRaySharing` and
// `shadow_rays` in trace.rs.
struct PyramidRays {
    window: u32,
    classes: u32,
    rays: array<ShadowRay>,
}

@group(1) @binding(0) var<storage, read> pyramid_rays: PyramidRays;
// Per light layer, the running sums of its cells' flux in row-major order (vpl_map.wgsl, cs_cdf).
@group(1) @binding(1) var<storage, read> vpl_cdf: array<f32>;

// The first i in 0..count whose running sum vpl_cdf[first + i·stride] is above u (the last
// where none is).
fn cdf_search(first: u32, stride: u32, count: u32, u: f32) -> u32 {
    var lo = 0u;
    var hi = count - 1u;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if vpl_cdf[first + mid * stride] > u {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

// The running sum before entry k of a layer's sums starting at `base`.
fn cdf_before(base: u32, k: u32) -> f32 {
    return select(0.0, vpl_cdf[base + k - 1u], k > 0u);
}

// The blocked VPL sum (rgb) and the unshadowed luminance sum (a) of a receiver's rays to the
// cells of every light's reduced map, before the 1/π.
fn blocked_light_pyramid(p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
    let cells = params.counts.y;
    let count = cells * cells;
    let layers = params.counts.x;
    var total = 0.0;
    for (var layer = 0u; layer < layers; layer++) {
        total += vpl_cdf[layer * count + count - 1u];
    }
    var sum = vec4<f32>(0.0);
    if !(total > 0.0) {
        return sum;
    }
    let r2 = params.guard.x * params.guard.x;
    let offset = params.guard.y * length(grid.cell.xyz) * f32(grid.res);
    let p0 = p + n * offset;
    let side = pyramid_rays.window;
    let first = (dither.x % side + side * (dither.y % side)) % pyramid_rays.classes;
    let d = vec2<f32>(dither);
    let jitter = fract(vec2<f32>(0.5) + d.x * vec2<f32>(0.7548776662, 0.5698402910) + d.y * vec2<f32>(0.5698402910, 0.7548776662));
    for (var j = first; j < arrayLength(&pyramid_rays.rays); j += pyramid_rays.classes) {
        let ray = pyramid_rays.rays[j];
        let u = ray.origin + jitter * ray.size;
        // The light, then the row by the rows' flux, then the cell by the row's.
        var aim = u.x * total;
        var layer = 0u;
        loop {
            let light_total = vpl_cdf[layer * count + count - 1u];
            if aim < light_total || layer + 1u >= layers {
                break;
            }
            aim -= light_total;
            layer += 1u;
        }
        let base = layer * count;
        let row = cdf_search(base + cells - 1u, cells, cells, aim);
        let row_start = cdf_before(base, row * cells);
        let row_flux = vpl_cdf[base + row * cells + cells - 1u] - row_start;
        let column = cdf_search(base + row * cells, 1u, cells, row_start + u.y * row_flux);
        let k = row * cells + column;
        let flux = vpl_cdf[base + k] - cdf_before(base, k);
        if !(flux > 0.0) {
            continue;
        }
        let t = vec2<i32>(vec2<u32>(column, row));
        sum += ray_term(layer, t, p, n, p0, offset, r2) * (ray.factor * total / flux);
    }
    return sum;
}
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

// The VPL term of RSM texel `t` of light `layer` at the receiver (p, n) (`vpl_term`): rgb the
// part of it that the blockers on the segment from `p0` (the receiver moved off its surface) to
// the VPL moved `offset` along its normal take away, per channel — the term times 1 − the
// product of the crossed triangles' transmittances: all of it behind an opaque one, zero where
// the segment is open — a the term's
// luminance whether blocked or not; both zero for an unlit VPL, which traces no segment.
fn ray_term(
    layer: u32,
    t: vec2<i32>,
    p: vec3<f32>,
    n: vec3<f32>,
    p0: vec3<f32>,
    offset: f32,
    r2: f32,
) -> vec4<f32> {
#if GATHER == local
    let vpl = vpl_term(layer, t, p, n, r2);
#endif
#if GATHER == pyramid
    let vpl = cell_vpl_term(layer, t, p, n, r2);
#endif
    if !vpl.lit {
        return vec4<f32>(0.0);
    }
    let lum = dot(vpl.term, LUMINANCE);
    let kept = grid_segment_walk(p0, vpl.position + vpl.normal * offset).transmittance;
    if all(kept == vec3<f32>(1.0)) {
        return vec4<f32>(0.0, 0.0, 0.0, lum);
    }
    return vec4<f32>(vpl.term * (1.0 - kept), lum);
}

#if GATHER == local
// The blocked VPL sum (rgb) and the unshadowed luminance sum (a) of the rays of light `layer`
// at a receiver (p, n), before the 1/π.
fn blocked_light(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
    let r2 = params.guard.x * params.guard.x;
    let offset = params.guard.y * length(grid.cell.xyz) * f32(grid.res);
    let p0 = p + n * offset;
    var sum = vec4<f32>(0.0);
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
    return sum;
}
#endif

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_trace(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.size.x || id.y >= params.size.y {
        return;
    }
    let r = receiver(id.xy);
    var sum = vec4<f32>(0.0);
    if r.surface && grid.triangles > 0u {
#if GATHER == local
        for (var layer = 0u; layer < params.counts.x; layer++) {
            sum += blocked_light(layer, r.position, r.normal, id.xy);
        }
#endif
#if GATHER == pyramid
        sum = blocked_light_pyramid(r.position, r.normal, id.xy);
#endif
        sum /= PI;
    }
    textureStore(blocked_out, id.xy, sum);
}
