// The indirect shadow (Yang & McKee, SIGGRAPH 2010 course; Gruen, GPU Pro 2), composed after
// lowres.wgsl, grid_types.wgsl, the list types, lists_read.wgsl and grid_walk.wgsl: each pixel
// of the pass traces `rays` segments from its receiver toward texels of its K×K RSM kernel per
// light through the blocker grid, and sums the VPL term of the blocked ones,
//   (kernel texels / rays / π) Σ_blocked Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²),
// without the receiver's albedo (the composite applies it).
//
// The rays: the kernel (clipped to the map) is split into `cols × rows` strata (about square
// in texels; see `strata`); ray j takes stratum (j mod cols, j / cols) and, within it, the
// texel at the pixel's position modulo the stratum's size (the dither). A kernel of fewer
// texels than `rays` gets one ray per texel.

struct TraceParams {
    // x, y: this pass's size; z, w: the frame's size.
    size: vec4<u32>,
    // x: divisor; y: kernel K; z: rays; w: RSM size.
    kernel: vec4<u32>,
    // x: light count.
    counts: vec4<u32>,
    // x: r_min; y: the receiver's and the VPL's offset along their normals, as a fraction of
    // the grid's diagonal.
    guard: vec4<f32>,
}

struct RsmLight {
    view_proj: mat4x4<f32>,
}

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> params: TraceParams;
@group(0) @binding(1) var g_position: texture_2d<f32>;
@group(0) @binding(2) var g_normal: texture_2d<f32>;
@group(0) @binding(3) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(4) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(5) var rsm_flux: texture_2d_array<f32>;
@group(0) @binding(6) var<storage, read> lights: array<RsmLight>;
@group(0) @binding(7) var blocked_out: texture_storage_2d<rgba16float, write>;

// Strata columns and rows for `rays` rays (at most kw·kh) over a kw × kh kernel: the most
// columns with cols²·kh ≤ rays·kw (square strata in texels), at most kw; then enough rows,
// at most kh (with more columns when rows run out).
fn strata(kw: u32, kh: u32, rays: u32) -> vec2<u32> {
    var cols = 1u;
    let most = min(kw, rays);
    while cols < most && (cols + 1u) * (cols + 1u) * kh <= rays * kw {
        cols += 1u;
    }
    var rows = (rays + cols - 1u) / cols;
    if rows > kh {
        rows = kh;
        cols = (rays + kh - 1u) / kh;
    }
    return vec2<u32>(cols, rows);
}

// The texel offset, from the kernel's first texel, of stratum `s` of `count` over `extent`
// texels, at dither position `dither` within it.
fn stratum_texel(s: u32, count: u32, extent: u32, dither: u32) -> u32 {
    let start = s * extent / count;
    let end = (s + 1u) * extent / count;
    return start + dither % (end - start);
}

// The blocked VPL sum of light `layer` at a receiver (p, n), before the 1/π.
fn blocked_light(layer: u32, p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec3<f32> {
    let clip = lights[layer].view_proj * vec4<f32>(p, 1.0);
    if !(clip.w > 0.0) {
        return vec3<f32>(0.0);
    }
    let ndc = clip.xy / clip.w;
    if any(abs(ndc) > vec2<f32>(1.0)) {
        return vec3<f32>(0.0);
    }
    let size = i32(params.kernel.w);
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let centre = min(vec2<i32>(floor(uv * f32(size))), vec2<i32>(size - 1));
    let k = i32(params.kernel.y);
    let lo = max(centre - vec2<i32>(k / 2), vec2<i32>(0));
    let hi = min(centre + vec2<i32>(k - k / 2 - 1), vec2<i32>(size - 1));
    if any(hi < lo) {
        return vec3<f32>(0.0);
    }
    let extent = vec2<u32>(hi - lo) + vec2<u32>(1u);
    let texels = extent.x * extent.y;
    let rays = min(params.kernel.z, texels);
    let grid_shape = strata(extent.x, extent.y, rays);
    let r2 = params.guard.x * params.guard.x;
    let offset = params.guard.y * length(grid.cell.xyz) * f32(grid.res);
    let p0 = p + n * offset;
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < rays; j++) {
        let t = lo + vec2<i32>(
            i32(stratum_texel(j % grid_shape.x, grid_shape.x, extent.x, dither.x)),
            i32(stratum_texel(j / grid_shape.x, grid_shape.y, extent.y, dither.y)),
        );
        let vpl = textureLoad(rsm_position, t, layer, 0);
        if vpl.w < 0.5 {
            continue;
        }
        let d = vpl.xyz - p;
        let d2 = dot(d, d);
        if !(d2 > 0.0) {
            continue;
        }
        let dir = d * inverseSqrt(d2);
        let vn = textureLoad(rsm_normal, t, layer, 0).xyz;
        let weight = max(dot(n, dir), 0.0) * max(dot(vn, -dir), 0.0);
        if !(weight > 0.0) {
            continue;
        }
        if grid_segment_blocked(p0, vpl.xyz + vn * offset).blocked {
            let flux = textureLoad(rsm_flux, t, layer, 0).rgb;
            sum += flux * (weight / max(d2, r2));
        }
    }
    return sum * (f32(texels) / f32(rays));
}

@compute @workgroup_size(8, 8)
fn cs_trace(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.size.x || id.y >= params.size.y {
        return;
    }
    let pixel = lowres_pixel(id.xy, params.kernel.x, params.size.zw);
    let position = textureLoad(g_position, pixel, 0);
    var sum = vec3<f32>(0.0);
    if position.w > 0.5 && grid.triangles > 0u {
        let n = textureLoad(g_normal, pixel, 0).xyz;
        for (var layer = 0u; layer < params.counts.x; layer++) {
            sum += blocked_light(layer, position.xyz, n, id.xy);
        }
        sum /= PI;
    }
    textureStore(blocked_out, id.xy, vec4<f32>(sum, 1.0));
}
