#import gi/grid_types.wgsl
#import ppll/lists_types.wgsl
#import ppll/lists_read.wgsl
// Walking the blocker grid along a segment: a 3D DDA over the cells (Amanatides & Woo, "A Fast
// Voxel Traversal Algorithm for Ray Tracing", Eurographics 1987), Möller–Trumbore ray–triangle
// tests ("Fast, Minimum Storage Ray/Triangle Intersection", JGT 1997) on each cell's list, and a
// mailbox: a ring of the last eight triangles tested, so a triangle listed in several cells
// the segment crosses is tested once. Empty space is crossed in strides: a cell of clearance
// k ≥ 2 (grid_clearance.wgsl) is the centre of an empty cube 2k − 1 cells wide, and the walk
// moves straight to the cell where the segment leaves that cube (Cohen & Sheffer's proximity
// clouds, 1994). A blocker triangle passes the fraction of light its
// corners' w hold (0 for an opaque one): the walk multiplies the fractions of the triangles the
// segment crosses and stops once nothing is left. Composed after grid_types.wgsl, lists_types.wgsl and
// lists_read.wgsl.

// Per cell, the Chebyshev distance in cells to the nearest listed cell, capped (0 for a listed
// cell): grid_clearance.wgsl's output.
@group(3) @binding(2) var<storage, read> grid_clearance: array<u32>;

// The per-ray ring of the last eight triangles tested, newest first: two vectors rather than
// an indexed array, so that it stays in registers (lavapipe keeps a per-lane indexed array in
// memory and gathers from it at every test).
struct Mailbox {
    newest: vec4<u32>,
    oldest: vec4<u32>,
}

fn mailbox_holds(m: Mailbox, id: u32) -> bool {
    return any(m.newest == vec4<u32>(id)) || any(m.oldest == vec4<u32>(id));
}

// `m` with `id` in front and its oldest triangle forgotten.
fn mailbox_push(m: Mailbox, id: u32) -> Mailbox {
    return Mailbox(
        vec4<u32>(id, m.newest.xyz),
        vec4<u32>(m.newest.w, m.oldest.xyz),
    );
}
// Stands for "never" in the DDA's crossing distances.
const NEVER: f32 = 3.0e38;

// The state of a walk: the current cell, the step per axis, the segment parameter at which the
// next boundary of each axis is crossed, the parameter one cell spans per axis, and where the
// segment leaves the grid, and the parameter at which the walk entered the current cell
// (−NEVER for the first). `live` is false once the walk is over (or never entered the grid).
struct Dda {
    cell: vec3<i32>,
    step: vec3<i32>,
    t_max: vec3<f32>,
    t_delta: vec3<f32>,
    t_end: f32,
    t_enter: f32,
    live: bool,
}

// Starts a walk along p0 + t (p1 − p0), t in [0, 1], at the first cell of the grid it enters.
fn dda_begin(p0: vec3<f32>, p1: vec3<f32>) -> Dda {
    let d = p1 - p0;
    let lo = grid.origin.xyz;
    let hi = lo + grid.cell.xyz * f32(grid.res);
    // Clip the segment to the grid's box (slabs).
    var t0 = 0.0;
    var t1 = 1.0;
    var inside = true;
    for (var k = 0; k < 3; k++) {
        if d[k] == 0.0 {
            inside = inside && p0[k] >= lo[k] && p0[k] <= hi[k];
        } else {
            let ta = (lo[k] - p0[k]) / d[k];
            let tb = (hi[k] - p0[k]) / d[k];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    var w: Dda;
    w.live = inside && t0 <= t1;
    let cell = grid_cell_of(p0 + d * t0);
    let positive = d > vec3<f32>(0.0);
    let negative = d < vec3<f32>(0.0);
    let still = d == vec3<f32>(0.0);
    w.cell = cell;
    w.step = select(select(vec3<i32>(0), vec3<i32>(-1), negative), vec3<i32>(1), positive);
    let boundary = lo + (vec3<f32>(cell) + select(vec3<f32>(0.0), vec3<f32>(1.0), positive)) * grid.cell.xyz;
    let safe = select(d, vec3<f32>(1.0), still);
    w.t_max = select((boundary - p0) / safe, vec3<f32>(NEVER), still);
    w.t_delta = select(grid.cell.xyz / abs(safe), vec3<f32>(NEVER), still);
    w.t_end = t1;
    w.t_enter = -NEVER;
    return w;
}

// The axis whose boundary the walk crosses next (x before y before z on ties).
fn dda_axis(t: vec3<f32>) -> i32 {
    var axis = 0;
    if t.y < t[axis] {
        axis = 1;
    }
    if t.z < t[axis] {
        axis = 2;
    }
    return axis;
}

// The parameter at which the walk leaves the current cell for the next one; NEVER in the last
// cell. The cells' [t_enter, exit) intervals partition the segment, so a crossing at t lies in
// exactly one of them.
fn dda_exit(w: Dda) -> f32 {
    let axis = dda_axis(w.t_max);
    let next = w.cell[axis] + w.step[axis];
    if w.t_max[axis] > w.t_end || next < 0 || next >= i32(grid.res) {
        return NEVER;
    }
    return w.t_max[axis];
}

// Moves to the next cell along the segment (the axis whose boundary comes first; x before y
// before z on ties); false, and the walk over, when the segment ends or leaves the grid first.
fn dda_next(w: ptr<function, Dda>) -> bool {
    let t = (*w).t_max;
    let axis = dda_axis(t);
    let g = i32(grid.res);
    let next = (*w).cell[axis] + (*w).step[axis];
    if t[axis] > (*w).t_end || next < 0 || next >= g {
        (*w).live = false;
        return false;
    }
    (*w).cell[axis] = next;
    (*w).t_enter = t[axis];
    (*w).t_max[axis] = t[axis] + (*w).t_delta[axis];
    return true;
}

// Moves past the empty cube of the cells within `reach` of the current one (every axis), to
// the cell where the segment leaves it; false, and the walk over, when the segment ends or
// leaves the grid first. The cube's face on an axis is crossed at that axis's t_max plus
// `reach` t_delta; the segment leaves through the face it reaches first (x before y before z
// on ties, as dda_next), and every other axis advances by the boundaries it crosses before
// then (at most `reach`: the cube holds them), those at the same t included for an axis that
// dda_next takes first. The cells' [t_enter, exit) intervals still partition the segment: the
// skipped ones hold no triangle. With `reach` 0 it is dda_next.
fn dda_skip(w: ptr<function, Dda>, reach: u32) -> bool {
    let r = f32(reach);
    let t_max = (*w).t_max;
    let t_delta = (*w).t_delta;
    let faces = min(t_max + r * t_delta, vec3<f32>(NEVER));
    let axis = dda_axis(faces);
    let t = faces[axis];
    if t > (*w).t_end {
        (*w).live = false;
        return false;
    }
    // Boundaries of each axis at or before t (up to x before y before z), capped by the cube.
    let k = vec3<i32>(0, 1, 2);
    let crossed = (t - t_max) / t_delta;
    let first = select(ceil(crossed), floor(crossed) + 1.0, k < vec3<i32>(axis));
    var n = clamp(first, vec3<f32>(0.0), vec3<f32>(r));
    n = select(n, vec3<f32>(r + 1.0), k == vec3<i32>(axis));
    n = select(n, vec3<f32>(0.0), t_delta >= vec3<f32>(NEVER));
    let cell = (*w).cell + (*w).step * vec3<i32>(n);
    if any(cell < vec3<i32>(0)) || any(cell >= vec3<i32>(i32(grid.res))) {
        (*w).live = false;
        return false;
    }
    (*w).cell = cell;
    (*w).t_enter = t;
    (*w).t_max = t_max + n * t_delta;
    return true;
}

// How far outside a triangle, in barycentric units, a crossing still counts: the two triangles
// of a quad round a point on their shared diagonal differently, and without it a segment through
// the diagonal could miss both. Errs on the side of blocking; the same value as
// lamina_core::geometry::EDGE_TOLERANCE.
const EDGE_TOLERANCE: f32 = 1e-5;

// Where the segment o + t d, 0 < t < 1, crosses triangle (a, b, c): its t, or −1 where it
// does not (Möller–Trumbore; both faces; edges, and EDGE_TOLERANCE beyond them, count; a
// triangle edge-on to the segment is never hit), as lamina_core::geometry::ray_triangle
// decides it.
fn segment_crossing(o: vec3<f32>, d: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let e1 = b - a;
    let e2 = c - a;
    let p = cross(d, e2);
    let det = dot(e1, p);
    // Parallel or degenerate: the determinant vanishes relative to the lengths involved.
    if abs(det) <= 1e-9 * length(e1) * length(e2) * length(d) {
        return -1.0;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = dot(s, p) * inv;
    if u < -EDGE_TOLERANCE || u > 1.0 + EDGE_TOLERANCE {
        return -1.0;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < -EDGE_TOLERANCE || u + v > 1.0 + EDGE_TOLERANCE {
        return -1.0;
    }
    let t = dot(e2, q) * inv;
    return select(-1.0, t, t > 0.0 && t < 1.0);
}

// What a walk found: the fraction of light per channel that the segment keeps (the product of
// the crossed triangles' fractions), whether it keeps none (blocked), how many ray–triangle
// tests it made and how many cells it visited (a stride over empty space counts as one).
struct SegmentResult {
    transmittance: vec3<f32>,
    blocked: bool,
    tests: u32,
    cells: u32,
}

// Walks the grid from p0 to p1, multiplying the fractions of light of the blocker triangles the
// segment crosses, and stops once none is left (at the first opaque triangle it crosses).
//
// An opaque triangle counts wherever the segment crosses it. A transparent one counts once:
// in the cell whose [t_enter, exit) holds the crossing (a triangle is listed in every cell it
// overlaps, and the mailbox ring can forget it), and it enters the mailbox only once it cannot
// count later (missed, counted, or crossed in a cell already left).
fn grid_segment_walk(p0: vec3<f32>, p1: vec3<f32>) -> SegmentResult {
    var r = SegmentResult(vec3<f32>(1.0), false, 0u, 0u);
    var w = dda_begin(p0, p1);
    if !w.live {
        return r;
    }
    let d = p1 - p0;
    var mailbox = Mailbox(vec4<u32>(0xffffffffu), vec4<u32>(0xffffffffu));
    // A walk crosses at most 3 G cells; the bound only guards against a broken state.
    let most = 3u * grid.res + 3u;
    loop {
        r.cells += 1u;
        let index = grid_cell_index(w.cell);
        let clearance = grid_clearance[index];
        var pointer = LIST_END;
        var exit = NEVER;
        if clearance == 0u {
            pointer = list_first(index);
            exit = dda_exit(w);
        }
        while pointer != LIST_END {
            let node = list_node(pointer);
            pointer = node.next;
            let id = node.payload.triangle;
            if mailbox_holds(mailbox, id) {
                continue;
            }
            r.tests += 1u;
            let t = blockers[id];
            let passes = vec3<f32>(t.a.w, t.b.w, t.c.w);
            let opaque = all(passes == vec3<f32>(0.0));
            let hit = segment_crossing(p0, d, t.a.xyz, t.b.xyz, t.c.xyz);
            let later = !opaque && hit > 0.0 && hit >= exit;
            if !later {
                mailbox = mailbox_push(mailbox, id);
            }
            if hit > 0.0 && (opaque || (!later && hit >= w.t_enter)) {
                r.transmittance *= passes;
                if all(r.transmittance == vec3<f32>(0.0)) {
                    r.blocked = true;
                    return r;
                }
            }
        }
        // One step, or one stride over the empty cube around the cell.
        if r.cells >= most || !dda_skip(&w, max(clearance, 1u) - 1u) {
            break;
        }
    }
    return r;
}
