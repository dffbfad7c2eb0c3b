#program gi.rsm
#import shaders/common.wgsl
// Reflective shadow maps (Dachsbacher & Stamminger, I3D 2005), composed after common.wgsl: the
// vertex shader is common.wgsl's vs_main with the light's view_proj in frame.view_proj. Each
// texel stores the surface's world position, its normal flipped toward the light and its flux
// Φ = albedo × E × A⊥ (lamina_core::gi): E the light's radiance scale at the surface, A⊥ the
// texel's area seen from the light.

struct RsmParams {
    // x: 0 orthographic, 1 perspective; y: the orthographic A⊥, or tan(fov / 2); z: map size
    // in texels; w: the light's index in frame.lights.
    shape: vec4<f32>,
}

@group(2) @binding(0) var<uniform> rsm: RsmParams;

struct RsmOut {
    @location(0) position: vec4<f32>,
    @location(1) normal: vec4<f32>,
    @location(2) flux: vec4<f32>,
}

@fragment
fn fs_rsm(in: VertexOut) -> RsmOut {
    let c = base_color(in);
    if draw.flags.y > 0.0 && c.a < draw.flags.y {
        discard;
    }
    let l = frame.lights[u32(rsm.shape.w)];
    let light = sample_light(l, in.world);
    var dist2 = 1.0;
    if l.position_kind.w != LIGHT_DIRECTIONAL {
        let d = l.position_kind.xyz - in.world;
        dist2 = max(dot(d, d), 1e-8);
    }
    var area = rsm.shape.y;
    if rsm.shape.x > 0.5 {
        // A⊥ = d² Ω_texel, Ω_texel = (2 tan(fov/2) / size)² cos³ α at the texel centre.
        let size = rsm.shape.z;
        let ndc = vec2<f32>(in.clip.x / size * 2.0 - 1.0, 1.0 - in.clip.y / size * 2.0);
        let t = rsm.shape.y;
        let cos_alpha = inverseSqrt(1.0 + dot(ndc * t, ndc * t));
        let step = 2.0 * t / size;
        area = dist2 * step * step * cos_alpha * cos_alpha * cos_alpha;
    }
    var n = normalize(in.normal);
    if dot(n, light.to_light) < 0.0 {
        n = -n;
    }
    var out: RsmOut;
    out.position = vec4<f32>(in.world, 1.0);
    out.normal = vec4<f32>(n, 0.0);
    out.flux = vec4<f32>(c.rgb * light.radiance * area, 1.0);
    return out;
}
