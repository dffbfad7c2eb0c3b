#program gi.grid.build
#import gi/grid_types.wgsl
#import ppll/lists_types.wgsl
#import ppll/lists_write.wgsl
// Bins the blocker triangles into the grid's cell lists: one invocation per triangle walks the
// cells of its bounding box and pushes the triangle into each cell it overlaps, by the
// separating-axis test of Akenine-Möller ("Fast 3D Triangle-Box Overlap Testing", JGT 2001):
// the three box normals, the triangle's normal and the nine cross products of box axes and
// triangle edges. Each cell box is enlarged by `grid.cell.w` of a cell so that rounding can add
// a cell but never lose one (conservative).

// True when the projections of the triangle (v0, v1, v2, relative to the box centre) onto
// `axis` miss the box of half extents `half`.
fn separated_on(axis: vec3<f32>, v0: vec3<f32>, v1: vec3<f32>, v2: vec3<f32>, half: vec3<f32>) -> bool {
    let p = vec3<f32>(dot(v0, axis), dot(v1, axis), dot(v2, axis));
    let r = dot(half, abs(axis));
    return min(min(p.x, p.y), p.z) > r || max(max(p.x, p.y), p.z) < -r;
}

// Akenine-Möller's triangle–box overlap: no separating axis among the thirteen.
fn triangle_overlaps_box(center: vec3<f32>, half: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> bool {
    let v0 = a - center;
    let v1 = b - center;
    let v2 = c - center;
    // The box's own axes: the triangle's bounding box against the box.
    if any(min(min(v0, v1), v2) > half) || any(max(max(v0, v1), v2) < -half) {
        return false;
    }
    let e0 = v1 - v0;
    let e1 = v2 - v1;
    let e2 = v0 - v2;
    // The triangle's plane.
    if separated_on(cross(e0, e1), v0, v1, v2, half) {
        return false;
    }
    // The nine edge × axis directions.
    let edges = array<vec3<f32>, 3>(e0, e1, e2);
    for (var i = 0u; i < 3u; i++) {
        let e = edges[i];
        if separated_on(vec3<f32>(0.0, -e.z, e.y), v0, v1, v2, half)
            || separated_on(vec3<f32>(e.z, 0.0, -e.x), v0, v1, v2, half)
            || separated_on(vec3<f32>(-e.y, e.x, 0.0), v0, v1, v2, half) {
            return false;
        }
    }
    return true;
}

// Invocations per workgroup, read by the Rust side (`Program::constant`) to dispatch.
const WORKGROUP: u32 = 64u;

@compute @workgroup_size(WORKGROUP)
fn build(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let index = id.x + id.y * groups.x * 64u;
    if index >= grid.triangles {
        return;
    }
    let t = blockers[index];
    let a = t.a.xyz;
    let b = t.b.xyz;
    let c = t.c.xyz;
    let pad = grid.cell.xyz * grid.cell.w;
    let half = 0.5 * grid.cell.xyz + pad;
    let lo = grid_cell_of(min(min(a, b), c) - pad);
    let hi = grid_cell_of(max(max(a, b), c) + pad);
    for (var z = lo.z; z <= hi.z; z++) {
        for (var y = lo.y; y <= hi.y; y++) {
            for (var x = lo.x; x <= hi.x; x++) {
                let cell = vec3<i32>(x, y, z);
                let center = grid.origin.xyz + (vec3<f32>(cell) + 0.5) * grid.cell.xyz;
                if triangle_overlaps_box(center, half, a, b, c) {
                    _ = list_push(grid_cell_index(cell), Payload(index));
                }
            }
        }
    }
}
