// One fragment into the per-pixel lists (Yang, Hensley, Grün, Thibieroz, EGSR 2010): it takes one
// node from the pool with an atomicAdd on the counter, swaps itself in as its pixel's head with
// an atomicExchange and links to the previous head. A fragment that finds the pool full is not
// lost: it returns its colour for the overflow targets (ppll.wgsl, `overflow_out`); stored ones
// write no colour. The including file declares `heads`, `nodes` and `stats` (the list buffers)
// at its own bind group: Lamina's store (oit/linked_list/store_atomic.wgsl) and the embeddable
// component's library (oit/embed/exact/exact.wgsl).

// `pixel`: the row-major pixel index. `coverage`: the samples the fragment covers and that
// passed the depth test (bit 0 without MSAA). `request`: false for a fragment that stores
// nothing (hidden, or a helper invocation).
fn store_node(pixel: u32, color: vec4<f32>, mode: u32, depth: f32, coverage: u32, request: bool) -> OverflowOut {
    if !request {
        return overflow_out(color, false);
    }
    // The counter keeps counting past the pool, so the host learns how many nodes were needed.
    let index = atomicAdd(&stats.requested, 1u);
    if index >= arrayLength(&nodes) {
        return overflow_out(color, true);
    }
    let previous = atomicExchange(&heads[pixel], index + 1u);
    nodes[index] = pack_node(color, mode, depth, coverage, previous);
    return overflow_out(color, false);
}
