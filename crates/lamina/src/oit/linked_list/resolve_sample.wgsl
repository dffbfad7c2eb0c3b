#requires sample_rate_shading
// Per-sample MSAA resolve of linked-list OIT: runs at every sample (reading sample_index forces
// it), keeps the fragments covering that sample, composites them over that sample of the copied
// opaque image and writes the multisampled target, which the hardware then resolves. Needs
// sample-rate shading.

@fragment
fn fs_resolve_sample(@builtin(position) frag_coord: vec4<f32>, @builtin(sample_index) sample: u32) -> @location(0) vec4<f32> {
    let pixel = pixel_of(frag_coord);
    let p = vec2<i32>(frag_coord.xy);
    let overflow = overflow_at_sample(p, sample);
    if heads[pixel] == END_OF_LIST && !has_overflow(overflow) {
        discard;
    }
    let bit = 1u << sample;
    var state: SortState;
    let length = gather(pixel, bit, &state);
    sort_finish(&state);
    if sample == 0u {
        record_length(length);
    }
    let behind = textureLoad(opaque_samples, p, i32(sample));
    let under = overflow_behind(overflow, behind.rgb);
    return vec4<f32>(composite_over(sort_composite(&state, bit), under), behind.a);
}

