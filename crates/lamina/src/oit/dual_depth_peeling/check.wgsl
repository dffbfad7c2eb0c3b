#program oit.dual_depth_peeling.check
// The stopping test of dual depth peeling: a full-screen triangle drawn twice over a depth target
// inside two occlusion queries. Instance 0 survives in pixels with at least one layer left to
// peel; instance 1 in pixels with at least two distinct depths left (so the next pass peels a
// front and a back layer there). No colour is written.

@group(0) @binding(0) var peel_depth: texture_2d<f32>;

struct CheckVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) which: u32,
}

@vertex
fn vs_check(@builtin(vertex_index) i: u32, @builtin(instance_index) which: u32) -> CheckVertex {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: CheckVertex;
    out.clip = vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
    out.which = which;
    return out;
}

@fragment
fn fs_check(in: CheckVertex) -> @location(0) vec4<f32> {
    let range = textureLoad(peel_depth, vec2<i32>(in.clip.xy), 0).xy;
    let nearest = -range.x;
    let farthest = range.y;
    if nearest > farthest || (in.which == 1u && nearest == farthest) {
        discard;
    }
    return vec4<f32>(0.0);
}
