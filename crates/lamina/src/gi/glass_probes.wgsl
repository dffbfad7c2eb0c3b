// The light that transparent surfaces receive from the GI passes (lit glass): a P³ lattice of
// probes over the transparent meshes' bounds, each an ambient cube (McTaggart, "Half-Life 2 /
// Valve Source Shading", GDC 2004) of six irradiances, toward +X, −X, +Y, −Y, +Z, −Z, from
// every cell VPL of every light's reduced map (gi/glass_light.wgsl), divided by π as the
// gather's sum is. Shared by the pass that fills them and common.wgsl, which shades with them.

struct GlassProbes {
    // xyz: the lattice's min corner (probe 0); w: 1 when the probes hold this frame's light
    // (GI on and transparent meshes), 0 otherwise (then surfaces take the ambient term).
    origin: vec4<f32>,
    // xyz: the spacing between neighbouring probes; w: probes per axis P.
    spacing: vec4<f32>,
    // Six per probe, x fastest, then y, then z: rgb irradiance / π, w unused.
    light: array<vec4<f32>>,
}

// The first of the six faces of probe (x, y, z) in a lattice of p per axis.
fn glass_probe_face0(c: vec3<u32>, p: u32) -> u32 {
    return 6u * (c.x + p * (c.y + p * c.z));
}
