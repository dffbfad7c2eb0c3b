// Copies the renderer's sRGB output onto the window's surface, texel for texel.
// The texture is sampled as linear colour (its sRGB view decodes on load); an sRGB surface
// encodes on store, a linear one gets the encoding here (ENCODE_SRGB = 1).

override ENCODE_SRGB: u32 = 0u;

@group(0) @binding(0) var image: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle over the whole target.
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

fn encode(c: f32) -> f32 {
    if c <= 0.0031308 {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let p = min(vec2<i32>(position.xy), size - 1);
    let c = textureLoad(image, p, 0);
    if ENCODE_SRGB == 1u {
        return vec4<f32>(encode(c.r), encode(c.g), encode(c.b), 1.0);
    }
    return vec4<f32>(c.rgb, 1.0);
}
