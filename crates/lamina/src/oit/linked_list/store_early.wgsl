#program oit.linked_list.store
#variant ALLOC atomic subgroup paged
#variant NODES full compact
#requires early_depth_test
#import shaders/common.wgsl
#import ppll/ppll.wgsl
#import ppll/node_{NODES}.wgsl
#import oit/linked_list/store_{ALLOC}.wgsl
// Entry point where SHADER_EARLY_DEPTH_TEST exists: the hardware depth test runs before the
// shader, per sample under MSAA, so a fragment hidden at every sample never allocates, and the
// input sample mask holds exactly the covered samples that passed.

@fragment
@early_depth_test(force)
fn fs_store(in: VertexOut, @builtin(sample_mask) mask: u32) -> OverflowOut {
    // A helper invocation covers no sample: its mask is 0 and it stores nothing.
    return store_fragment(in, mask, mask != 0u);
}

// The same without MSAA where the input sample mask cannot be read (naga's GLSL output;
// lamina::gpu::requirements::SAMPLE_MASK_INPUT): the fragment covers its pixel's one sample, and
// a helper invocation's stores and atomics have no effect.
@fragment
@early_depth_test(force)
fn fs_store_single(in: VertexOut) -> OverflowOut {
    return store_fragment(in, 1u, true);
}
