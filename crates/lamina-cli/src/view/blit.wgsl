// Copies the renderer's sRGB output onto the window's surface, texel for texel (composed after
// lamina's fullscreen.wgsl). The texture is sampled as linear colour (its sRGB view decodes on
// load); an sRGB surface encodes on store (fs_blit), a linear one gets the encoding here
// (fs_blit_encode).

@group(0) @binding(0) var image: texture_2d<f32>;

// The output texel under `position`.
fn texel(position: vec4<f32>) -> vec3<f32> {
    let size = vec2<i32>(textureDimensions(image));
    let p = min(vec2<i32>(position.xy), size - 1);
    return textureLoad(image, p, 0).rgb;
}

fn encode(c: f32) -> f32 {
    if c <= 0.0031308 {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

@fragment
fn fs_blit(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(texel(position), 1.0);
}

@fragment
fn fs_blit_encode(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let c = texel(position);
    return vec4<f32>(encode(c.r), encode(c.g), encode(c.b), 1.0);
}
