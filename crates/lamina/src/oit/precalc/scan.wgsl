#program oit.precalc.scan
#import ppll/ppll.wgsl
#import ppll/node_full.wgsl
// PreCalc A-buffer, the prefix sum: offsets[i] = counts[0] + … + counts[i − 1], in three
// dispatches of 256-wide workgroups (block scans, a scan of the block sums, block offsets added).
// The total, the number of fragments the frame produced, goes to stats.requested.

const BLOCK: u32 = 256u;

struct ScanParams {
    pixels: u32,
    blocks: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<storage, read> counts: array<u32>;
@group(0) @binding(1) var<storage, read_write> offsets: array<u32>;
@group(0) @binding(2) var<storage, read_write> block_sums: array<u32>;
@group(0) @binding(3) var<storage, read_write> stats: Stats;
@group(0) @binding(4) var<uniform> params: ScanParams;

var<workgroup> scratch: array<u32, BLOCK>;

// Exclusive prefix sum of `value` across the workgroup (Hillis–Steele in shared memory).
fn workgroup_exclusive_scan(local: u32, value: u32) -> u32 {
    scratch[local] = value;
    workgroupBarrier();
    for (var offset = 1u; offset < BLOCK; offset *= 2u) {
        var add = 0u;
        if local >= offset {
            add = scratch[local - offset];
        }
        workgroupBarrier();
        scratch[local] += add;
        workgroupBarrier();
    }
    return scratch[local] - value;
}

@compute @workgroup_size(BLOCK)
fn scan_blocks(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) local: u32, @builtin(workgroup_id) group: vec3<u32>) {
    var value = 0u;
    if id.x < params.pixels {
        value = counts[id.x];
    }
    let before = workgroup_exclusive_scan(local, value);
    if id.x < params.pixels {
        offsets[id.x] = before;
    }
    if local == BLOCK - 1u {
        block_sums[group.x] = before + value;
    }
}

@compute @workgroup_size(BLOCK)
fn scan_block_sums(@builtin(local_invocation_index) local: u32) {
    let per_thread = (params.blocks + BLOCK - 1u) / BLOCK;
    let first = local * per_thread;
    let last = min(first + per_thread, params.blocks);
    var sum = 0u;
    for (var b = first; b < last; b++) {
        sum += block_sums[b];
    }
    var running = workgroup_exclusive_scan(local, sum);
    if local == BLOCK - 1u {
        atomicStore(&stats.requested, running + sum);
    }
    for (var b = first; b < last; b++) {
        let v = block_sums[b];
        block_sums[b] = running;
        running += v;
    }
}

@compute @workgroup_size(BLOCK)
fn add_block_offsets(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x < params.pixels {
        offsets[id.x] += block_sums[id.x / BLOCK];
    }
}
