#program gi.grid.view
#import gi/grid_walk.wgsl
// The `grid` output view: a heat map of the blocker grid along each pixel's view ray, composed
// after grid_types.wgsl, the list types, lists_read.wgsl and grid_walk.wgsl. Each pixel walks
// the grid (3D DDA) from the eye to its G-buffer surface — or, on the background, through the
// whole grid — and sums the lengths of the cell lists it passes: the triangle tests a ray along
// it would make without a mailbox.
//
// Colour scale (linear RGB): s = log2(1 + count) / log2(1 + 256), then black (0 triangles) →
// blue (1.5) → cyan (5.4) → green (15) → yellow (39) → red (101) → white (256 or more): six
// equal steps of s, blended linearly between. Alpha holds the count itself.

struct GridViewParams {
    // World → clip of the camera, inverted.
    inv_view_proj: mat4x4<f32>,
    // xyz: the eye.
    eye: vec4<f32>,
    // x, y: the frame's size.
    size: vec4<u32>,
}

@group(0) @binding(0) var<storage, read> params: GridViewParams;
@group(0) @binding(1) var g_position: texture_2d<f32>;
@group(0) @binding(2) var heat_out: texture_storage_2d<rgba16float, write>;

// Triangles for full scale (white).
const HEAT_FULL: f32 = 256.0;

// The colour of a count on the documented scale.
fn heat_colour(count: f32) -> vec3<f32> {
    let s = clamp(log2(1.0 + count) / log2(1.0 + HEAT_FULL), 0.0, 1.0) * 6.0;
    var stops = array<vec3<f32>, 7>(
        vec3<f32>(0.0, 0.0, 0.0),
        vec3<f32>(0.0, 0.0, 1.0),
        vec3<f32>(0.0, 1.0, 1.0),
        vec3<f32>(0.0, 1.0, 0.0),
        vec3<f32>(1.0, 1.0, 0.0),
        vec3<f32>(1.0, 0.0, 0.0),
        vec3<f32>(1.0, 1.0, 1.0),
    );
    let i = min(u32(floor(s)), 5u);
    return mix(stops[i], stops[i + 1u], s - f32(i));
}

// Triangles listed in the cells the segment p0 → p1 passes through.
fn triangles_along(p0: vec3<f32>, p1: vec3<f32>) -> u32 {
    var w = dda_begin(p0, p1);
    if !w.live {
        return 0u;
    }
    var count = 0u;
    var cells = 0u;
    loop {
        var pointer = list_first(grid_cell_index(w.cell));
        while pointer != LIST_END {
            count += 1u;
            pointer = list_node(pointer).next;
        }
        cells += 1u;
        if cells >= 3u * grid.res + 3u || !dda_next(&w) {
            break;
        }
    }
    return count;
}

#import gi/workgroup.wgsl

@compute @workgroup_size(WORKGROUP, WORKGROUP)
fn cs_grid_view(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.size.x || id.y >= params.size.y {
        return;
    }
    let eye = params.eye.xyz;
    let surface = textureLoad(g_position, id.xy, 0);
    var end = surface.xyz;
    if surface.w < 0.5 {
        // The background: along the pixel's view ray, past the far side of the grid.
        let size = vec2<f32>(params.size.xy);
        let ndc = vec2<f32>((f32(id.x) + 0.5) / size.x * 2.0 - 1.0, 1.0 - (f32(id.y) + 0.5) / size.y * 2.0);
        let far = params.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
        let dir = normalize(far.xyz / far.w - eye);
        let centre = grid.origin.xyz + 0.5 * grid.cell.xyz * f32(grid.res);
        let reach = length(centre - eye) + length(grid.cell.xyz) * f32(grid.res);
        end = eye + dir * reach;
    }
    let count = f32(triangles_along(eye, end));
    textureStore(heat_out, id.xy, vec4<f32>(heat_colour(count), count));
}
