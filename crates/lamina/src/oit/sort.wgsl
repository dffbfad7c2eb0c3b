// Per-pixel sort and composite, shared by every resolve that gathers a pixel's fragments
// (linked-list, precalc). A pixel keeps exactly its nearest MAX_SORTED fragments, ordered by the
// node layout's `sort_key` (node_full.wgsl: depth24 · coverage, packed rg, packed ba with its
// blend-mode bits; node_compact.wgsl: depth24 · alpha8, rgb9e5, coverage), and merges the rest into
// one order-independent layer behind them (`Tail`). This part holds what every
// sort shares: the key order, the composite and the statistics. The sort itself is a second part
// that provides `SortState` (with `keys`, sorted nearest first, and `kept`), `sort_insert` and
// `sort_finish` (shader.rs composes one of them):
//   sort_insertion.wgsl: an insertion sort into `keys`, evicting the farthest once full;
//   sort_block.wgsl:     blocks of 8 keys sorted by a sorting network, merged into `keys`.
// Both keep the same nearest MAX_SORTED keys in the same order, so their images are identical.
// A resolve calls `sort_insert` for each fragment, then `sort_finish`, then `sort_composite`.
// The composite applies each fragment's blend mode (docs/linked-list-oit.md, "Programmable
// blending") and yields a per-channel transmittance, so multiply can tint what lies behind.
//
// The state is a function-local variable that a resolve declares only once it knows its pixel
// has fragments: WGSL zero-initialises every variable, and zeroing 768 bytes for each empty
// pixel is a large part of a resolve's cost on a CPU rasterizer.

const MAX_SORTED: u32 = 64u;

// The fragments of a pixel past its nearest MAX_SORTED (evicted or rejected by the sort), merged
// order-independently as one layer (docs/linked-list-oit.md, "Beyond 64 fragments"): every one is
// treated as "over", their premultiplied colours and alphas are summed and their transmittances
// multiplied, and the layer is composited right behind the sorted ones as colour
// (Σα·c / Σα) · (1 − Π(1 − α)) with transmittance Π(1 − α) (McGuire & Bavoil's weighted average
// with unit weights). Empty (count 0) for lists of at most MAX_SORTED, whose images it leaves
// bit-identical.
struct Tail {
    premultiplied: vec3<f32>,
    alpha: f32,
    transmittance: f32,
    // The union of the merged fragments' coverage, and how many were merged.
    coverage: u32,
    count: u32,
}

// Merges a fragment the sort does not keep into the pixel's tail.
fn sort_evict(state: ptr<function, SortState>, key: vec3<u32>) {
    let c = key_color(key);
    if (*state).tail.count == 0u {
        (*state).tail.transmittance = 1.0;
    }
    (*state).tail.premultiplied += c.a * c.rgb;
    (*state).tail.alpha += c.a;
    (*state).tail.transmittance *= 1.0 - c.a;
    (*state).tail.coverage |= key_coverage(key);
    (*state).tail.count += 1u;
}

// Lexicographic order on the node layout's keys (`sort_key`): depth first, then content, so
// equal depths sort the same way whatever order the fragments arrived in.
fn key_less(a: vec3<u32>, b: vec3<u32>) -> bool {
    if a.x != b.x {
        return a.x < b.x;
    }
    if a.y != b.y {
        return a.y < b.y;
    }
    return a.z < b.z;
}

// Inserts `key` into the sorted `keys` of a SortState (either sort's: both have `keys` and
// `kept`) by shifting the farther keys back; once MAX_SORTED are kept, a key no nearer than the
// farthest is merged into the tail (`sort_evict`), and a nearer one evicts the farthest into it.
fn sort_insert_key(state: ptr<function, SortState>, key: vec3<u32>) {
    let kept = (*state).kept;
    if kept == MAX_SORTED && !key_less(key, (*state).keys[MAX_SORTED - 1u]) {
        sort_evict(state, key);
        return;
    }
    if kept == MAX_SORTED {
        sort_evict(state, (*state).keys[MAX_SORTED - 1u]);
    }
    var i = min(kept, MAX_SORTED - 1u);
    // A loop with breaks, not `while i > 0u && key_less(..)`: on llvmpipe's GL (Mesa 22.3) naga's
    // GLSL for that condition never shifted a key, which left every list in arrival order.
    loop {
        if i == 0u {
            break;
        }
        let farther = (*state).keys[i - 1u];
        if !key_less(key, farther) {
            break;
        }
        (*state).keys[i] = farther;
        i -= 1u;
    }
    (*state).keys[i] = key;
    (*state).kept = min(kept + 1u, MAX_SORTED);
}

// What a pixel's fragments do to whatever lies behind them: final = color + transmittance · behind,
// per channel.
struct Composite {
    color: vec3<f32>,
    transmittance: vec3<f32>,
}

// Front-to-back composite of the kept fragments whose coverage meets `samples` (a sample bit,
// or 0xff for all). Each fragment maps the colour behind it to a + b · behind (per channel):
//   over:     a = α·c, b = 1 − α
//   additive: a = α·c, b = 1
//   multiply: a = 0,   b = 1 − α + α·c
// and front to back that accumulates as color += T · a, T *= b.
fn sort_composite(state: ptr<function, SortState>, samples: u32) -> Composite {
    var color = vec3<f32>(0.0);
    var transmittance = vec3<f32>(1.0);
    for (var i = 0u; i < (*state).kept; i++) {
        let key = (*state).keys[i];
        if (key_coverage(key) & samples) == 0u {
            continue;
        }
        let c = key_color(key);
        switch key_blend(key) {
            case 1u: {
                color += transmittance * c.a * c.rgb;
            }
            case 2u: {
                transmittance *= 1.0 - c.a + c.a * c.rgb;
            }
            default: {
                color += transmittance * c.a * c.rgb;
                transmittance *= 1.0 - c.a;
            }
        }
    }
    // The merged tail, one layer behind the sorted fragments (see `Tail`). Under the per-pixel
    // MSAA resolve it applies to every sample any merged fragment covers.
    let tail = (*state).tail;
    if tail.count > 0u && (tail.coverage & samples) != 0u && tail.alpha > 0.0 {
        color += transmittance * (tail.premultiplied / tail.alpha) * (1.0 - tail.transmittance);
        transmittance *= tail.transmittance;
    }
    return Composite(color, transmittance);
}

// The composite put over the colour behind it.
fn composite_over(c: Composite, behind: vec3<f32>) -> vec3<f32> {
    return c.color + c.transmittance * behind;
}

// Records a pixel's list length in the frame statistics.
fn record_length(length: u32) {
    atomicMax(&stats.max_list_length, length);
    if length > MAX_SORTED {
        atomicAdd(&stats.pixels_over_limit, 1u);
    }
}
