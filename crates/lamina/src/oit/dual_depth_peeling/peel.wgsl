#program oit.dual_depth_peeling.peel
#import shaders/common.wgsl
// Geometry passes of dual depth peeling (Bavoil & Myers 2008). Depth targets are RG32Float with
// MAX blending and hold (−nearest, farthest) of the fragments still to peel; a target cleared to
// (−1, −1) and never written means "nothing left" (nearest 1 > farthest −1). These passes have
// no depth attachment, so each fragment compares itself with the opaque depth and discards when
// it is hidden.

@group(2) @binding(0) var previous_depth: texture_2d<f32>;
@group(2) @binding(1) var opaque_depth: texture_2d<f32>;

// What a fragment writes to a depth target when it takes no part in the min/max.
const NO_DEPTH: vec2<f32> = vec2<f32>(-1.0, -1.0);

fn hidden_by_opaque(in: VertexOut) -> bool {
    return in.clip.z >= textureLoad(opaque_depth, vec2<i32>(in.clip.xy), 0).r;
}

// Pass 0: the nearest and farthest visible transparent depth of every pixel.
@fragment
fn fs_init(in: VertexOut) -> @location(0) vec2<f32> {
    if hidden_by_opaque(in) {
        discard;
    }
    return vec2<f32>(-in.clip.z, in.clip.z);
}

struct PeelOut {
    // (−z, z) of a fragment strictly inside the previous range: the next pass's range.
    @location(0) depth: vec2<f32>,
    // The nearest layer, premultiplied colour and alpha, blended "under" front to back.
    @location(1) front: vec4<f32>,
    // The farthest layer, premultiplied colour and alpha, blended "under" into the pass's back
    // layer in draw order (the back-blending pass puts that layer over the ones behind it).
    @location(2) back: vec4<f32>,
}

// Pass k ≥ 1: peels the layer at the previous pass's nearest depth into the front target and the
// layer at its farthest depth into the back target; fragments strictly between them vote for the
// next range. A pixel with one layer left (nearest = farthest) peels it into the front only.
@fragment
fn fs_peel(in: VertexOut) -> PeelOut {
    if hidden_by_opaque(in) {
        discard;
    }
    let z = in.clip.z;
    let range = textureLoad(previous_depth, vec2<i32>(in.clip.xy), 0).xy;
    let nearest = -range.x;
    let farthest = range.y;
    if z < nearest || z > farthest {
        // Peeled by an earlier pass.
        discard;
    }
    let color = surface_color(in);
    let premultiplied = vec4<f32>(color.rgb * color.a, color.a);
    var out: PeelOut;
    out.depth = NO_DEPTH;
    out.front = vec4<f32>(0.0);
    out.back = vec4<f32>(0.0);
    if z == nearest {
        out.front = premultiplied;
    } else if z == farthest {
        out.back = premultiplied;
    } else {
        out.depth = vec2<f32>(-z, z);
    }
    return out;
}
