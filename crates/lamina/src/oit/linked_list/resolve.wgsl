#program oit.linked_list.resolve
#variant RESOLVE pixel sample
#variant SORT insertion block_merge
#variant NODES full compact
#import shaders/fullscreen.wgsl
#import ppll/ppll.wgsl
#import ppll/node_{NODES}.wgsl
// Full-screen resolves of linked-list OIT. Each walks the pixel's list through sort.wgsl
// (nearest MAX_SORTED fragments, sorted, each with its blend mode) and writes the final colour
// without blending: the composite's per-channel transmittance (multiply) has no fixed-function
// blend without dual-source blending, so the opaque colour is read from a copy instead.
//   fs_resolve:        one invocation per pixel without MSAA, over `opaque` (a copy of the target).
//   fs_resolve_sample: (resolve_sample.wgsl) the per-sample MSAA resolve, over `opaque_samples`
//                      (a copy of the multisampled target).
//   fs_resolve_pixel:  per-pixel MSAA resolve; one invocation walks the list once, composites
//                      each sample's fragments over that sample's opaque colour (`opaque_samples`,
//                      the multisampled target itself) and writes the average.
// Every resolve puts the store pass's overflow (the fragments that found no room in the pool,
// accumulated in `overflow_accum` and `overflow_revealage`; ppll.wgsl, `OverflowOut`) behind the
// sorted fragments and over the opaque colour, as one weighted-average layer (`overflow_behind`).

struct ResolveUniforms {
    width: u32,
    samples: u32,
    // 1 when the lists are pages (lamina::ppll::Alloc::Paged, store_paged.wgsl), else 0.
    paged: u32,
    pad1: u32,
}

@group(0) @binding(0) var<storage, read> heads: array<u32>;
@group(0) @binding(1) var<storage, read> nodes: array<Node>;
@group(0) @binding(2) var<storage, read_write> stats: Stats;
@group(0) @binding(3) var<uniform> params: ResolveUniforms;
@group(0) @binding(4) var opaque_samples: texture_multisampled_2d<f32>;
@group(0) @binding(5) var opaque: texture_2d<f32>;
// The overflow targets: single-sample without MSAA (6, 7), multisampled under MSAA (8, 9).
@group(0) @binding(6) var overflow_accum: texture_2d<f32>;
@group(0) @binding(7) var overflow_revealage: texture_2d<f32>;
@group(0) @binding(8) var overflow_accum_samples: texture_multisampled_2d<f32>;
@group(0) @binding(9) var overflow_revealage_samples: texture_multisampled_2d<f32>;

// The pool's overflow at one pixel or sample: Σα·c and Σα (`accum`) and Π(1 − α) (`revealage`).
struct Overflow {
    accum: vec4<f32>,
    revealage: f32,
}

fn overflow_at(p: vec2<i32>) -> Overflow {
    return Overflow(textureLoad(overflow_accum, p, 0), textureLoad(overflow_revealage, p, 0).r);
}

fn overflow_at_sample(p: vec2<i32>, sample: u32) -> Overflow {
    return Overflow(
        textureLoad(overflow_accum_samples, p, i32(sample)),
        textureLoad(overflow_revealage_samples, p, i32(sample)).r,
    );
}

// True when any fragment overflowed here.
fn has_overflow(o: Overflow) -> bool {
    return o.accum.a > 0.0;
}

// The overflow put over `behind` as one layer: colour (Σα·c / Σα) · (1 − Π(1 − α)), transmittance
// Π(1 − α) (McGuire & Bavoil's weighted average with unit weights). `behind` itself, bit for bit,
// where nothing overflowed.
fn overflow_behind(o: Overflow, behind: vec3<f32>) -> vec3<f32> {
    if !has_overflow(o) {
        return behind;
    }
    let t = clamp(o.revealage, 0.0, 1.0);
    return o.accum.rgb / o.accum.a * (1.0 - t) + t * behind;
}

// Walks the list at `pixel`, inserting the nodes that cover any of `samples`; returns the length.
fn gather(pixel: u32, samples: u32, state: ptr<function, SortState>) -> u32 {
    if params.paged != 0u {
        return gather_pages(pixel, samples, state);
    }
    let pool = arrayLength(&nodes);
    var length = 0u;
    var pointer = heads[pixel];
    while pointer != END_OF_LIST && pointer <= pool && length <= pool {
        let n = nodes[pointer - 1u];
        if (node_coverage(n) & samples) != 0u {
            sort_insert(state, n);
        }
        length += 1u;
        pointer = node_next(n);
    }
    return length;
}

// `gather` over pages of 4 nodes (store_paged.wgsl): the head word packs the newest page and the
// nodes it uses, older pages are full and linked through their first node's `next`. The
// invocation that covers sample 0 also adds the length to the stored-fragment count (word 0 of
// the stats), which the paged store leaves to the resolve.
fn gather_pages(pixel: u32, samples: u32, state: ptr<function, SortState>) -> u32 {
    let pool_pages = arrayLength(&nodes) / 4u;
    let word = heads[pixel];
    var page = word >> 2u;
    var used = (word & 3u) + 1u;
    var length = 0u;
    var pages = 0u;
    while page != END_OF_LIST && page <= pool_pages && pages < pool_pages {
        let base = (page - 1u) * 4u;
        for (var slot = 0u; slot < used; slot++) {
            let n = nodes[base + slot];
            if (node_coverage(n) & samples) != 0u {
                sort_insert(state, n);
            }
        }
        length += used;
        pages += 1u;
        used = 4u;
        page = node_next(nodes[base]);
    }
    if (samples & 1u) != 0u {
        atomicAdd(&stats.requested, length);
    }
    return length;
}

fn pixel_of(frag_coord: vec4<f32>) -> u32 {
    return u32(frag_coord.y) * params.width + u32(frag_coord.x);
}

@fragment
fn fs_resolve(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = pixel_of(frag_coord);
    let p = vec2<i32>(frag_coord.xy);
    let overflow = overflow_at(p);
    if heads[pixel] == END_OF_LIST && !has_overflow(overflow) {
        discard;
    }
    var state: SortState;
    record_length(gather(pixel, 0xffu, &state));
    sort_finish(&state);
    let behind = textureLoad(opaque, p, 0);
    let under = overflow_behind(overflow, behind.rgb);
    return vec4<f32>(composite_over(sort_composite(&state, 0xffu), under), behind.a);
}

@fragment
fn fs_resolve_pixel(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = pixel_of(frag_coord);
    let p = vec2<i32>(frag_coord.xy);
    var overflowed = false;
    for (var s = 0u; s < params.samples; s++) {
        overflowed = overflowed || has_overflow(overflow_at_sample(p, s));
    }
    if heads[pixel] == END_OF_LIST && !overflowed {
        discard;
    }
    var state: SortState;
    record_length(gather(pixel, 0xffu, &state));
    sort_finish(&state);
    var sum = vec3<f32>(0.0);
    for (var s = 0u; s < params.samples; s++) {
        let under = overflow_behind(overflow_at_sample(p, s), textureLoad(opaque_samples, p, i32(s)).rgb);
        sum += composite_over(sort_composite(&state, 1u << s), under);
    }
    return vec4<f32>(sum / f32(params.samples), 1.0);
}
#if RESOLVE == sample
#import oit/linked_list/resolve_sample.wgsl
#endif
#import oit/sort_{SORT}.wgsl
