// The blocker grid (Yang & McKee, SIGGRAPH 2010 course; Gruen, GPU Pro 2): G³ cells over the
// bounds of the frame's opaque blocker triangles, each cell a linked list (ppll/lists_*.wgsl) of
// the triangles that overlap it. Compose: this part, then lists_types.wgsl, then lists_write.wgsl
// (grid_build.wgsl) or lists_read.wgsl (grid_walk.wgsl and its users).

// A list node's payload: the index of a triangle in `blockers`.
struct Payload {
    triangle: u32,
}

// `GridUniforms` in gi/grid.rs.
struct GridParams {
    // xyz: the grid's min corner.
    origin: vec4<f32>,
    // xyz: the size of one cell; w: how much the build enlarges each cell box, as a fraction of
    // the cell (float safety of the overlap test).
    cell: vec4<f32>,
    // xyz: 1 / the size of one cell.
    inv_cell: vec4<f32>,
    // G: cells per axis.
    res: u32,
    // Triangles in `blockers`.
    triangles: u32,
    pad0: u32,
    pad1: u32,
}

// `GpuTriangle` in raster/opaque_triangles.rs: three world-space corners; a.w, b.w, c.w the red,
// green and blue fractions of light the triangle passes (0 for an opaque one).
struct BlockerTriangle {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
}

@group(2) @binding(0) var<uniform> grid: GridParams;
@group(2) @binding(1) var<storage, read> blockers: array<BlockerTriangle>;

// The list slot of a cell: x fastest, then y, then z.
fn grid_cell_index(cell: vec3<i32>) -> u32 {
    let g = grid.res;
    return u32(cell.x) + g * (u32(cell.y) + g * u32(cell.z));
}

// The cell holding `p`, clamped into the grid.
fn grid_cell_of(p: vec3<f32>) -> vec3<i32> {
    let top = f32(grid.res - 1u);
    let c = clamp(floor((p - grid.origin.xyz) * grid.inv_cell.xyz), vec3<f32>(0.0), vec3<f32>(top));
    return vec3<i32>(c);
}
