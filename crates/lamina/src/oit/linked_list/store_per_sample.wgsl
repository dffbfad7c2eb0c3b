#program oit.linked_list.store_per_sample
#variant ALLOC atomic subgroup paged
#variant NODES full compact
#requires early_depth_test
#requires sample_rate_shading
#import shaders/common.wgsl
#import ppll/ppll.wgsl
#import ppll/node_{NODES}.wgsl
#import oit/linked_list/store_{ALLOC}.wgsl
// Per-sample nodes under MSAA: reading sample_index runs the shader once per covered sample that
// passed, with the depth interpolated at that sample, so surfaces that cross inside a pixel are
// ordered per sample (anti-aliased intersections) at the price of one node per sample.
@fragment
@early_depth_test(force)
fn fs_store_per_sample(in: VertexOut, @builtin(sample_index) sample: u32, @builtin(sample_mask) mask: u32) -> OverflowOut {
    // A helper invocation covers no sample: its mask is 0 and it stores nothing.
    return store_fragment(in, 1u << sample, mask != 0u);
}
