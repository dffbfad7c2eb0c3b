#import gi/glass_probes.wgsl
// Shared by every scene-drawing shader: frame and draw uniforms, the vertex shader and lighting.
// Layouts mirror lamina_core::layout::{FrameUniforms, DrawUniforms, GpuLight, Vertex}; the
// glass probes are crate::gi::glass_light's.

const MAX_LIGHTS: u32 = 8u;
const LIGHT_DIRECTIONAL: f32 = 0.0;
const LIGHT_POINT: f32 = 1.0;

struct Light {
    position_kind: vec4<f32>,
    direction_cos: vec4<f32>,
    radiance: vec4<f32>,
}

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // x, y: target size in pixels; z: light count; w: node pool capacity.
    viewport: vec4<f32>,
    ambient: vec4<f32>,
    lights: array<Light, MAX_LIGHTS>,
}

struct DrawUniforms {
    base_color: vec4<f32>,
    // x: unlit; y: alpha cutoff (0 = none); z: bit 0 textured, bit 1 vertex colours; w: blend
    // mode (0 over, 1 additive, 2 multiply; lamina_core::scene::BlendMode::bits).
    flags: vec4<f32>,
    // Linear RGB emission added to the shaded colour (lamina_core::scene::Material::emissive).
    emissive: vec4<f32>,
    // x: one plus the transparent triangles drawn before this mesh (lamina_core::layout::
    // DrawUniforms::first_triangle): x + primitive_index ranks a pixel's fragments by draw order.
    first_triangle: vec4<u32>,
}

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(0) @binding(1) var<storage, read> glass_probes: GlassProbes;
// The probes' faces for filtered sampling (lamina::gi::glass_light::ProbeResources): face f of
// probe (x, y, z) at texel (x, y, f·P + z).
@group(0) @binding(2) var glass_light_texture: texture_3d<f32>;
@group(0) @binding(3) var glass_light_sampler: sampler;
@group(1) @binding(0) var<uniform> draw: DrawUniforms;
@group(1) @binding(1) var base_texture: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // Linear RGBA vertex colour (glTF COLOR_0; white without one), multiplying the base colour.
    @location(3) color: vec4<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

// Base colour × vertex colour × texture, straight alpha, linear. A mesh without a texture binds
// a white 1×1 one, so sampling it always and selecting is the same value as branching on
// draw.flags.z (bit 0: textured; bit 1: vertex colours, which are white otherwise but would not
// interpolate to exactly 1 everywhere) — and it has to be a select: lavapipe (Mesa 22.3) specialises a large shader on the uniforms
// its branches test and, for the per-draw group, rebuilds it at every draw without freeing the
// old build (lamina::gi::rsm; tests/gi_memory.rs).
fn base_color(in: VertexOut) -> vec4<f32> {
    let texel = textureSample(base_texture, base_sampler, in.uv);
    let bits = u32(draw.flags.z);
    let textured = select(vec4<f32>(1.0), texel, (bits & 1u) != 0u);
    return draw.base_color * select(vec4<f32>(1.0), in.color, (bits & 2u) != 0u) * textured;
}

// The radiance scale light `l` delivers at `world` (before the receiving surface's cos θ) and
// the unit direction toward it: colour × intensity, over d² for point and spot lights, and for
// spot lights times a short smooth edge outside the cone.
struct LightSample {
    to_light: vec3<f32>,
    radiance: vec3<f32>,
}

fn sample_light(l: Light, world: vec3<f32>) -> LightSample {
    var to_light = -l.direction_cos.xyz;
    var radiance = l.radiance.rgb;
    if l.position_kind.w != LIGHT_DIRECTIONAL {
        let d = l.position_kind.xyz - world;
        let dist2 = max(dot(d, d), 1e-8);
        to_light = d * inverseSqrt(dist2);
        radiance = radiance / dist2;
        if l.position_kind.w != LIGHT_POINT {
            // Spot: full inside the cone, a short smooth edge outside it
            // (lamina_core::gi::SPOT_EDGE_COSINE).
            let c = dot(-to_light, l.direction_cos.xyz);
            radiance = radiance * smoothstep(l.direction_cos.w - 0.02, l.direction_cos.w, c);
        }
    }
    return LightSample(to_light, radiance);
}

// The unit normal flipped to face the eye.
fn eye_facing(normal_in: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let n = normalize(normal_in);
    if dot(n, frame.eye.xyz - world) < 0.0 {
        return -n;
    }
    return n;
}

// The probes' indirect irradiance / π at `world` toward unit `n`: the ambient cubes (faces
// weighted by n's squared components) of the eight probes around it, trilinearly (clamped to
// the lattice). Each axis's face toward n is one filtered sample inside that face's slab of
// the light texture, whose texel centres are the probes, so the filter's weights are the
// trilinear ones and never reach a neighbouring face.
fn glass_irradiance(world: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let p = max(glass_probes.spacing.w, 1.0);
    let f = clamp(
        (world - glass_probes.origin.xyz) / max(glass_probes.spacing.xyz, vec3<f32>(1e-20)),
        vec3<f32>(0.0),
        vec3<f32>(p - 1.0),
    );
    let side = select(vec3<f32>(1.0), vec3<f32>(0.0), n >= vec3<f32>(0.0));
    let w = n * n;
    let uv = (f.xy + vec2<f32>(0.5)) / p;
    var sum = vec3<f32>(0.0);
    for (var axis = 0u; axis < 3u; axis++) {
        let face = 2.0 * f32(axis) + side[axis];
        let z = (face * p + f.z + 0.5) / (6.0 * p);
        let light = textureSampleLevel(glass_light_texture, glass_light_sampler, vec3<f32>(uv, z), 0.0);
        sum += w[axis] * light.rgb;
    }
    return sum;
}

// Lambertian shading from the frame's lights plus ambient — with GI on, in a scene with
// transparent meshes, the glass probes' indirect light instead of the ambient term (it is the
// one bounce, as on opaque surfaces) — two-sided, since transparent surfaces show their back
// faces. It branches on the probes' header, which lives in a storage buffer: lavapipe does not
// specialise shaders on those (unlike uniforms, see base_color), and a frame without lit
// glass then reads no probe.
fn shade(albedo: vec3<f32>, world: vec3<f32>, normal_in: vec3<f32>) -> vec3<f32> {
    if draw.flags.x > 0.5 {
        return albedo;
    }
    let n = eye_facing(normal_in, world);
    var light = frame.ambient.rgb;
    if glass_probes.origin.w > 0.5 {
        light = glass_irradiance(world, n);
    }
    let count = min(u32(frame.viewport.z), MAX_LIGHTS);
    for (var i = 0u; i < count; i++) {
        let s = sample_light(frame.lights[i], world);
        light += s.radiance * max(dot(n, s.to_light), 0.0);
    }
    return albedo * light;
}

// The shaded, straight-alpha colour of a surface fragment.
fn surface_color(in: VertexOut) -> vec4<f32> {
    let base = base_color(in);
    return vec4<f32>(shade(base.rgb, in.world, in.normal) + draw.emissive.rgb, base.a);
}

// The draw's blend mode: 0 over, 1 additive, 2 multiply (lamina_core::scene::BlendMode::bits).
fn blend_mode() -> u32 {
    return u32(draw.flags.w) & 3u;
}

// Index of the pixel that `frag_coord` lies in, row-major.
fn pixel_index(frag_coord: vec4<f32>) -> u32 {
    return u32(frag_coord.y) * u32(frame.viewport.x) + u32(frag_coord.x);
}
