#program gi.grid.probe
#import gi/grid_walk.wgsl
// A debugging kernel over grid_walk.wgsl: for each given segment, the cells the DDA visits in
// order and what the blocker walk finds (blocked, triangle tests, cells, the transmittance it
// keeps), so tests can check the
// WGSL walk against a CPU traversal and count mailboxed tests.

// Most cells recorded per segment (3 × the largest G).
const PROBE_CELLS: u32 = 384u;

struct ProbeOut {
    blocked: u32,
    tests: u32,
    cells: u32,
    visited: u32,
    // The fraction of light per channel the segment keeps (f32 bits), and padding.
    transmittance: vec4<u32>,
    cell: array<u32, PROBE_CELLS>,
}

// Segment i runs from segments[2 i].xyz to segments[2 i + 1].xyz.
@group(0) @binding(0) var<storage, read> segments: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> probes: array<ProbeOut>;

// Invocations per workgroup, read by the Rust side (`Program::constant`) to dispatch.
const WORKGROUP: u32 = 64u;

@compute @workgroup_size(WORKGROUP)
fn probe(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&probes) {
        return;
    }
    let p0 = segments[2u * i].xyz;
    let p1 = segments[2u * i + 1u].xyz;
    let r = grid_segment_walk(p0, p1);
    probes[i].blocked = u32(r.blocked);
    probes[i].tests = r.tests;
    probes[i].cells = r.cells;
    probes[i].transmittance = vec4<u32>(bitcast<vec3<u32>>(r.transmittance), 0u);
    var w = dda_begin(p0, p1);
    var n = 0u;
    if w.live {
        loop {
            if n < PROBE_CELLS {
                probes[i].cell[n] = grid_cell_index(w.cell);
            }
            n += 1u;
            if n >= 3u * grid.res + 3u || !dda_next(&w) {
                break;
            }
        }
    }
    probes[i].visited = n;
}
