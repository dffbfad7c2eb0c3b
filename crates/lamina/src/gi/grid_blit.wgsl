#program gi.grid.blit
#import shaders/fullscreen.wgsl
// The grid view's copy of the heat map (gi/grid_view.wgsl) into the frame's colour target,
// composed after fullscreen.wgsl: every pixel (and, under MSAA, every sample) takes the heat
// colour of its pixel.

@group(0) @binding(0) var heat: texture_2d<f32>;

@fragment
fn fs_grid_blit(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(textureLoad(heat, vec2<i32>(position.xy), 0).rgb, 1.0);
}
