#import gi/lowres.wgsl
// What the passes that visit a receiver's K×K RSM kernel share (the gather and the indirect
// shadow; Yang & McKee, SIGGRAPH 2010; Dachsbacher & Stamminger, I3D 2005): their parameters,
// the G-buffer and RSM bindings, the receiver of a pass pixel, the receiver → kernel centre
// projection and the VPL term
//   Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²).
// Each pass binds its own output at binding 7.

struct KernelParams {
    // x, y: this pass's size; z, w: the frame's size.
    size: vec4<u32>,
    // x: divisor; y: kernel K; z: the gather's dither N or the trace's rays; w: RSM size.
    kernel: vec4<u32>,
    // x: light count; y, z, w (pyramid gather): cells per side of the reduced VPL map, RSM
    // texels per cell side and per block side (1: no block level).
    counts: vec4<u32>,
    // x: r_min; y (the trace): the receiver's and the VPL's offset along their normals, as a
    // fraction of the grid's diagonal; z (the pyramid trace): its Russian roulette's bar as a
    // fraction of the mean ray's share (0: every ray walks); w: the gather's dither N, the
    // step of the pyramid's taps (pyramid_taps.wgsl) in the gather and the importance rays.
    guard: vec4<f32>,
}

struct RsmLight {
    view_proj: mat4x4<f32>,
}

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<storage, read> params: KernelParams;
@group(0) @binding(1) var g_position: texture_2d<f32>;
@group(0) @binding(2) var g_normal: texture_2d<f32>;
@group(0) @binding(3) var rsm_position: texture_2d_array<f32>;
@group(0) @binding(4) var rsm_normal: texture_2d_array<f32>;
@group(0) @binding(5) var rsm_flux: texture_2d_array<f32>;
@group(0) @binding(6) var<storage, read> lights: array<RsmLight>;
// The reduced VPL map (vpl_map.wgsl): one flux-weighted VPL per cell, the same layout as the RSM.
@group(0) @binding(8) var vpl_position: texture_2d_array<f32>;
@group(0) @binding(9) var vpl_normal: texture_2d_array<f32>;
@group(0) @binding(10) var vpl_flux: texture_2d_array<f32>;
// Its block level (blocks of counts.w texels; the cells again where counts.w is 1).
@group(0) @binding(11) var block_position: texture_2d_array<f32>;
@group(0) @binding(12) var block_normal: texture_2d_array<f32>;
@group(0) @binding(13) var block_flux: texture_2d_array<f32>;

// The receiver of pass pixel `g` (the full-resolution pixel `lowres_pixel` picks): its
// G-buffer position and normal, `surface` false on the background.
struct Receiver {
    position: vec3<f32>,
    normal: vec3<f32>,
    surface: bool,
}

fn receiver(g: vec2<u32>) -> Receiver {
    let pixel = lowres_pixel(g, params.kernel.x, params.size.zw);
    let position = textureLoad(g_position, pixel, 0);
    let normal = textureLoad(g_normal, pixel, 0).xyz;
    return Receiver(position.xyz, normal, position.w > 0.5);
}

// The RSM texel of light `layer` a receiver at `p` projects to, the centre of its kernel.
struct KernelCentre {
    texel: vec2<i32>,
    // False where the receiver is behind the light or outside its map.
    inside: bool,
}

fn kernel_centre(layer: u32, p: vec3<f32>) -> KernelCentre {
    let clip = lights[layer].view_proj * vec4<f32>(p, 1.0);
    if !(clip.w > 0.0) {
        return KernelCentre(vec2<i32>(0), false);
    }
    let ndc = clip.xy / clip.w;
    if any(abs(ndc) > vec2<f32>(1.0)) {
        return KernelCentre(vec2<i32>(0), false);
    }
    let size = i32(params.kernel.w);
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    return KernelCentre(min(vec2<i32>(floor(uv * f32(size))), vec2<i32>(size - 1)), true);
}

// The VPL of RSM texel `t` of light `layer` seen from the receiver (p, n).
struct Vpl {
    position: vec3<f32>,
    normal: vec3<f32>,
    // Φ sat(N_p·D) sat(N_L·−D) / max(d², r_min²) (r2 = r_min²).
    term: vec3<f32>,
    // False for an empty texel, a VPL at the receiver or a zero cosine product: then the
    // term is zero and the other fields are unset.
    lit: bool,
}

fn vpl_term(layer: u32, t: vec2<i32>, p: vec3<f32>, n: vec3<f32>, r2: f32) -> Vpl {
    return vpl_term_in(rsm_position, rsm_normal, rsm_flux, layer, t, p, n, r2);
}

// The VPL of cell `t` of light `layer`'s reduced VPL map seen from the receiver (p, n).
fn cell_vpl_term(layer: u32, t: vec2<i32>, p: vec3<f32>, n: vec3<f32>, r2: f32) -> Vpl {
    return vpl_term_in(vpl_position, vpl_normal, vpl_flux, layer, t, p, n, r2);
}

// The VPL at texel `t` of layer `layer` of the maps `positions`, `normals`, `fluxes`.
fn vpl_term_in(
    positions: texture_2d_array<f32>,
    normals: texture_2d_array<f32>,
    fluxes: texture_2d_array<f32>,
    layer: u32,
    t: vec2<i32>,
    p: vec3<f32>,
    n: vec3<f32>,
    r2: f32,
) -> Vpl {
    var vpl = Vpl(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), false);
    let position = textureLoad(positions, t, layer, 0);
    if position.w < 0.5 {
        return vpl;
    }
    let d = position.xyz - p;
    let d2 = dot(d, d);
    if !(d2 > 0.0) {
        return vpl;
    }
    let dir = d * inverseSqrt(d2);
    let vn = textureLoad(normals, t, layer, 0).xyz;
    let weight = max(dot(n, dir), 0.0) * max(dot(vn, -dir), 0.0);
    if !(weight > 0.0) {
        return vpl;
    }
    vpl.position = position.xyz;
    vpl.normal = vn;
    vpl.term = textureLoad(fluxes, t, layer, 0).rgb * (weight / max(d2, r2));
    vpl.lit = true;
    return vpl;
}
