#program gi.glass_light
#import gi/glass_probes.wgsl
// Fills the glass probes (glass_probes.wgsl): each invocation one probe, summing over every
// lit cell of every light's reduced VPL map (vpl_map.wgsl) the VPL term of the gather
//   Φ sat(N_L·−D) / max(d², r_min²)
// times sat(±D) along each axis for the six faces, over π. No indirect shadow: every VPL is
// seen from every probe. The header (origin, spacing) is written by the CPU.

struct GlassLightParams {
    // x: probes per axis P; y: RSM layers; z: cells per side of the reduced map.
    counts: vec4<u32>,
    // xyz: the lattice's min corner; w: r_min.
    origin: vec4<f32>,
    // xyz: the probe spacing.
    spacing: vec4<f32>,
}

const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<storage, read> params: GlassLightParams;
@group(0) @binding(1) var vpl_position: texture_2d_array<f32>;
@group(0) @binding(2) var vpl_normal: texture_2d_array<f32>;
@group(0) @binding(3) var vpl_flux: texture_2d_array<f32>;
@group(0) @binding(4) var<storage, read_write> probes: GlassProbes;
// The same faces for filtered sampling: face f of probe (x, y, z) at texel (x, y, f·P + z).
@group(0) @binding(5) var probe_light: texture_storage_3d<rgba16float, write>;

@compute @workgroup_size(64)
fn cs_fill(@builtin(global_invocation_id) id: vec3<u32>) {
    let p = params.counts.x;
    if id.x >= p * p * p {
        return;
    }
    let c = vec3<u32>(id.x % p, (id.x / p) % p, id.x / (p * p));
    let at = params.origin.xyz + vec3<f32>(c) * params.spacing.xyz;
    let r2 = params.origin.w * params.origin.w;
    let cells = i32(params.counts.z);
    var faces: array<vec3<f32>, 6>;
    for (var i = 0u; i < 6u; i++) {
        faces[i] = vec3<f32>(0.0);
    }
    for (var layer = 0u; layer < params.counts.y; layer++) {
        for (var y = 0; y < cells; y++) {
            for (var x = 0; x < cells; x++) {
                let t = vec2<i32>(x, y);
                let position = textureLoad(vpl_position, t, layer, 0);
                if position.w < 0.5 {
                    continue;
                }
                let d = position.xyz - at;
                let d2 = dot(d, d);
                if !(d2 > 0.0) {
                    continue;
                }
                let dir = d * inverseSqrt(d2);
                let back = max(dot(textureLoad(vpl_normal, t, layer, 0).xyz, -dir), 0.0);
                let f = textureLoad(vpl_flux, t, layer, 0).rgb * (back / max(d2, r2));
                faces[0] += f * max(dir.x, 0.0);
                faces[1] += f * max(-dir.x, 0.0);
                faces[2] += f * max(dir.y, 0.0);
                faces[3] += f * max(-dir.y, 0.0);
                faces[4] += f * max(dir.z, 0.0);
                faces[5] += f * max(-dir.z, 0.0);
            }
        }
    }
    let first = glass_probe_face0(c, p);
    for (var i = 0u; i < 6u; i++) {
        let light = vec4<f32>(faces[i] / PI, 0.0);
        probes.light[first + i] = light;
        textureStore(probe_light, vec3<u32>(c.x, c.y, i * p + c.z), light);
    }
}
