#program oit.embed.exact
#library OIT_GROUP
#variant NODES full compact
#variant DEPTH early explicit
#import ppll/ppll.wgsl
#import ppll/node_{NODES}.wgsl
// Exact OIT inside an app's own transparent pass (lamina::oit::embed::ExactOit): the app's
// fragment shader shades its surface as it likes and returns `oit_store(position, colour,
// coverage)`. The fragment goes into its pixel's linked list (ppll/store_node.wgsl), or, when
// the pool is full, into the overflow targets that the returned `OitOutput` writes. Fragments
// hidden by the app's opaque depth must take no node: with DEPTH early the entry point carries
// `@early_depth_test(force)`, so they never run; with DEPTH explicit (devices without
// SHADER_EARLY_DEPTH_TEST) the store compares their depth with the app's depth buffer itself.
// `OIT_GROUP` is the bind group index the app chose (`ExactOit::wgsl` defines it).

struct OitParams {
    width: u32,
    pad_x: u32,
    pad_y: u32,
    pad_z: u32,
}

@group(OIT_GROUP) @binding(0) var<storage, read_write> heads: array<atomic<u32>>;
@group(OIT_GROUP) @binding(1) var<storage, read_write> nodes: array<Node>;
@group(OIT_GROUP) @binding(2) var<storage, read_write> stats: Stats;
@group(OIT_GROUP) @binding(3) var<uniform> oit_params: OitParams;
#if DEPTH == explicit
// The app's opaque depth (single-sample), read as a float.
@group(OIT_GROUP) @binding(4) var oit_opaque_depth: texture_2d<f32>;
#endif

#import ppll/store_node.wgsl

// What the app's fragment shader returns: the overflow (ppll.wgsl, `OverflowOut`) for the
// component's store targets (`ExactOit::store_targets`).
struct OitOutput {
    @location(0) accum: vec4<f32>,
    @location(1) revealage: vec4<f32>,
}

// Stores a fragment of straight-alpha `color` (linear) at `frag_coord` (`@builtin(position)`)
// with blend mode `mode` (0 over, 1 additive, 2 multiply). `coverage`: `@builtin(sample_mask)`
// under MSAA, 1 without.
fn oit_store_blended(frag_coord: vec4<f32>, color: vec4<f32>, coverage: u32, mode: u32) -> OitOutput {
    let pixel = u32(frag_coord.y) * oit_params.width + u32(frag_coord.x);
    var visible = coverage != 0u;
#if DEPTH == explicit
    visible = visible && frag_coord.z < textureLoad(oit_opaque_depth, vec2<i32>(frag_coord.xy), 0).r;
#endif
    let out = store_node(pixel, color, mode, frag_coord.z, coverage, visible);
    return OitOutput(out.accum, out.revealage);
}

// `oit_store_blended` with the `over` blend mode.
fn oit_store(frag_coord: vec4<f32>, color: vec4<f32>, coverage: u32) -> OitOutput {
    return oit_store_blended(frag_coord, color, coverage, 0u);
}
