#program oit.linked_list.store_explicit
#variant ALLOC atomic subgroup paged
#variant NODES full compact
#import shaders/common.wgsl
#import ppll/ppll.wgsl
#import ppll/node_{NODES}.wgsl
#import oit/linked_list/store_{ALLOC}.wgsl
// Entry point without SHADER_EARLY_DEPTH_TEST: storage writes force late depth and stencil
// testing, so the shader compares against the opaque depth and the stencil itself before it
// allocates.

@group(2) @binding(3) var opaque_depth: texture_2d<f32>;
@group(2) @binding(4) var opaque_stencil: texture_2d<u32>;

// The draw's stencil test (lamina::gpu_scene::DrawStencil): x = 0 none, 1 equal, 2 not-equal;
// y = the reference.
@group(1) @binding(3) var<uniform> draw_stencil: vec4<u32>;

fn stencil_passes(pixel: vec2<i32>) -> bool {
    let test = draw_stencil.x;
    if test == 0u {
        return true;
    }
    let equal = textureLoad(opaque_stencil, pixel, 0).r == draw_stencil.y;
    return select(!equal, equal, test == 1u);
}

// Every invocation reaches the store, which the subgroup allocation needs (its subgroup
// operations must be in uniform control flow); hidden ones and helper invocations (`helper`)
// request nothing, and hidden ones are discarded after it.
fn store_visible(in: VertexOut, helper: bool) -> OverflowOut {
    let pixel = vec2<i32>(in.clip.xy);
    let opaque = textureLoad(opaque_depth, pixel, 0).r;
    let visible = in.clip.z < opaque && stencil_passes(pixel);
    let out = store_fragment(in, 1u, visible && !helper);
    if !visible {
        discard;
    }
    return out;
}

@fragment
fn fs_store(in: VertexOut, @builtin(sample_mask) mask: u32) -> OverflowOut {
    // A helper invocation covers no sample: its mask is 0.
    return store_visible(in, mask == 0u);
}

// The same where the input sample mask cannot be read (store_early.wgsl, `fs_store_single`).
@fragment
fn fs_store_single(in: VertexOut) -> OverflowOut {
    return store_visible(in, false);
}
