// The full-resolution half of the joint bilateral upsample (Kopf et al. 2007, as in Yang &
// McKee, SIGGRAPH 2010), run by the composite at each fragment's pixel instead of in a pass of
// its own (composed into composite.wgsl after its bindings, lowres.wgsl and bilateral.wgsl):
// the fragment takes its own low-resolution pixel's window average (upsample.wgsl) where that
// pixel's receiver matches its surface well (OWN_MATCH), else blends the 3×3 window averages
// around it by how well their receivers match its surface; its own where none matches.

const OWN_MATCH: f32 = 0.5;

// Which window averages an upsample reads at the taps it picks: the gather's (gi_indirect),
// the indirect shadow's (gi_blocked), or both where they share a divisor.
const READ_INDIRECT: u32 = 1u;
const READ_BLOCKED: u32 = 2u;

// The upsampled values: `indirect` from gi_indirect, `blocked` from gi_blocked (each zero
// where not read).
struct Upsampled {
    indirect: vec4<f32>,
    blocked: vec4<f32>,
}

// How well the receiver of low-resolution pixel `g` matches `s`.
fn receiver_match(s: Surface, g: vec2<i32>, divisor: u32, frame_size: vec2<u32>) -> f32 {
    let q = lowres_pixel(vec2<u32>(g), divisor, frame_size);
    return bilateral_match(s, textureLoad(gi_g_position, q, 0), textureLoad(gi_g_normal, q, 0).xyz);
}

// `weight` times the window averages `read` names at low-resolution pixel `g`.
fn window_values(g: vec2<i32>, read: u32, weight: f32) -> Upsampled {
    var v = Upsampled(vec4<f32>(0.0), vec4<f32>(0.0));
    if (read & READ_INDIRECT) != 0u {
        v.indirect = weight * textureLoad(gi_indirect, g, 0);
    }
    if (read & READ_BLOCKED) != 0u {
        v.blocked = weight * textureLoad(gi_blocked, g, 0);
    }
    return v;
}

// The upsample at the fragment at `pixel` on surface `s` of the window averages `read` names,
// which are at `frame / divisor` (`low_size` pixels).
//
// The fallback is one loop over the 3×3 taps that a fragment matching its own pixel enters
// with nothing left to do: lavapipe runs both sides of a divergent branch for every fragment
// but leaves a loop once no fragment of the block is still in it.
fn upsample_at(s: Surface, pixel: vec2<u32>, divisor: u32, low_size: vec2<i32>, read: u32) -> Upsampled {
    let frame_size = vec2<u32>(frame.viewport.xy);
    let own = min(vec2<i32>(pixel / divisor), low_size - vec2<i32>(1));
    let own_value = window_values(own, read, 1.0);
    var first = 0;
    if receiver_match(s, own, divisor, frame_size) >= OWN_MATCH {
        first = 9;
    }
    var sum = Upsampled(vec4<f32>(0.0), vec4<f32>(0.0));
    var total = 0.0;
    for (var k = first; k < 9; k++) {
        let g = own + vec2<i32>(k % 3 - 1, k / 3 - 1);
        if any(g < vec2<i32>(0)) || any(g >= low_size) {
            continue;
        }
        let w = receiver_match(s, g, divisor, frame_size);
        if w > 0.0 {
            let v = window_values(g, read, w);
            sum.indirect += v.indirect;
            sum.blocked += v.blocked;
            total += w;
        }
    }
    if total > 1e-6 {
        return Upsampled(sum.indirect / total, sum.blocked / total);
    }
    return own_value;
}
