#program gi.grid.clearance
#variant AXIS x y z
#import gi/grid_types.wgsl
#import ppll/lists_types.wgsl
// The grid's clearance: per cell, the Chebyshev (L∞) distance in cells to the nearest cell
// whose list is not empty, capped at REACH + 1 — a distance field over the cells, the "proximity
// clouds" of Cohen & Sheffer ("Proximity clouds — an acceleration technique for 3D grid
// traversal", The Visual Computer 1994). A cell of clearance k ≥ 1 is the centre of a cube of
// 2k − 1 cells per side that holds no blocker, which grid_walk.wgsl crosses in one step.
//
// The L∞ distance separates by axis: each pass takes, per cell, the min over offsets o along
// its axis of max(|o|, the value at the cell o away), where pass x's values are 0 at listed
// cells and unknown (REACH + 1) at empty ones, and passes y and z read the previous pass. Each pass looks REACH cells either way, so a value is the
// true distance where that is at most REACH and REACH + 1 (a lower bound) beyond: never more
// than the truth, which is all the walk needs. Cells outside the grid count as empty.

// How far each pass looks, in cells, read by the Rust side (`Program::constant`).
const REACH: u32 = 8u;

// Pass x: the cell lists' heads (LIST_END where empty); passes y and z: the previous pass.
@group(0) @binding(0) var<storage, read> source: array<u32>;
@group(0) @binding(1) var<storage, read_write> clearance: array<u32>;

// Invocations per workgroup, read by the Rust side (`Program::constant`) to dispatch.
const WORKGROUP: u32 = 64u;

@compute @workgroup_size(WORKGROUP)
fn clearance_pass(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let g = grid.res;
    let index = id.x + id.y * groups.x * WORKGROUP;
    if index >= g * g * g {
        return;
    }
    let cell = vec3<i32>(vec3<u32>(index % g, (index / g) % g, index / (g * g)));
#if AXIS == x
    let along = vec3<i32>(1, 0, 0);
#endif
#if AXIS == y
    let along = vec3<i32>(0, 1, 0);
#endif
#if AXIS == z
    let along = vec3<i32>(0, 0, 1);
#endif
    let reach = i32(REACH);
    var best = REACH + 1u;
    for (var o = -reach; o <= reach; o++) {
        let c = cell + along * o;
        if any(c < vec3<i32>(0)) || any(c >= vec3<i32>(i32(g))) {
            continue;
        }
        var value = source[grid_cell_index(c)];
#if AXIS == x
        // A listed cell is at distance 0 from itself; an empty one is as far as unknown.
        value = select(REACH + 1u, 0u, value != LIST_END);
#endif
        best = min(best, max(u32(abs(o)), value));
    }
    clearance[index] = best;
}
