#program gi.vpl_map
// The reduced VPL map of the pyramid gather: each cell of `cells`² per light stands for the
// `cell × cell` RSM texels it covers, as one VPL with their summed flux at their flux-weighted
// mean position, with their flux-weighted mean normal (Dachsbacher & Stamminger's VPLs,
// clustered). Cells without a lit texel are written unlit (position w = 0). The gather reads the
// cells far from a receiver's projection and the full-resolution texels near it, so every lit
// texel of every map reaches every receiver (gather.wgsl, `GATHER == pyramid`).

struct VplMapParams {
    rsm_size: u32,
    cells: u32,
    cell: u32,
    layers: u32,
}

@group(0) @binding(0) var<storage, read> params: VplMapParams;
@group(0) @binding(1) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(2) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(3) var rsm_flux: texture_2d_array<f32>;
@group(0) @binding(4) var out_position: texture_storage_2d_array<rgba32float, write>;
@group(0) @binding(5) var out_normal: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(6) var out_flux: texture_storage_2d_array<rgba16float, write>;

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.cells || id.y >= params.cells || id.z >= params.layers {
        return;
    }
    var flux = vec3<f32>(0.0);
    var position = vec3<f32>(0.0);
    var normal = vec3<f32>(0.0);
    var weight = 0.0;
    let first = id.xy * params.cell;
    let last = min(first + vec2<u32>(params.cell), vec2<u32>(params.rsm_size));
    for (var y = first.y; y < last.y; y++) {
        for (var x = first.x; x < last.x; x++) {
            let t = vec2<u32>(x, y);
            let p = textureLoad(rsm_position, t, id.z, 0);
            if p.w < 0.5 {
                continue;
            }
            let f = textureLoad(rsm_flux, t, id.z, 0).rgb;
            let w = f.r + f.g + f.b;
            flux += f;
            position += p.xyz * w;
            normal += textureLoad(rsm_normal, t, id.z, 0).xyz * w;
            weight += w;
        }
    }
    if !(weight > 0.0) || !(dot(normal, normal) > 0.0) {
        textureStore(out_position, id.xy, id.z, vec4<f32>(0.0));
        textureStore(out_normal, id.xy, id.z, vec4<f32>(0.0));
        textureStore(out_flux, id.xy, id.z, vec4<f32>(0.0));
        return;
    }
    textureStore(out_position, id.xy, id.z, vec4<f32>(position / weight, 1.0));
    textureStore(out_normal, id.xy, id.z, vec4<f32>(normalize(normal), 0.0));
    textureStore(out_flux, id.xy, id.z, vec4<f32>(flux, 0.0));
}
