// The pyramid's indirect shadow with importance-sampled rays (composed into trace.wgsl after
// its helpers, with RAYS == importance): the receiver visits the same taps as its gather
// (pyramid_taps.wgsl: the dithered 1-in-N² subset of cells, blocks and texels of every light's
// maps) and draws its rays from them in proportion to the light each brings, R = rays for all
// the lights together (a point light's six cube faces are six maps: rays per light would walk
// six times as many). The taps that bring light are dealt in turn to R groups; each group
// keeps one of its taps, drawn with probability (its luminance) / (the group's luminance
// total) by weighted reservoir sampling
// (Chao, "A general purpose unequal probability sampling plan", Biometrika 1982), and its
// ray walks to that tap's VPL. A blocked ray counts its VPL's term times total / (its
// luminance), an unbiased estimate of the group's blocked light; the unshadowed luminance is
// the taps' exact total. Unlike the strata rays, which aim at cells spread evenly over the map
// whatever light they carry, every ray here aims where the receiver's light comes from, so the
// blocked fraction carries far less noise — at the price of walking every ray.

// The most groups (rays) a receiver keeps.
const MAX_GROUPS: u32 = 16u;
const LANES: vec4<u32> = vec4<u32>(0u, 1u, 2u, 3u);

// Four groups' reservoirs, group base + i in lane i: their luminance totals, the luminance of
// the tap each keeps, and that tap's id (pack_tap).
struct Group4 {
    total: vec4<f32>,
    chosen: vec4<f32>,
    id: vec4<u32>,
}

// The accumulator of pyramid_taps.wgsl: MAX_GROUPS groups in four vectors rather than an
// indexed array (lavapipe keeps a per-lane indexed array in memory), the next tap's group, the
// group count and the pixel's random state.
struct Taps {
    g0: Group4,
    g1: Group4,
    g2: Group4,
    g3: Group4,
    next: u32,
    groups: u32,
    seed: u32,
}

// A tap's level, RSM layer and unit in one word: 2 bits, 6 bits (layers below
// lamina_core::layout::MAX_RSM_LAYERS = 48) and 12 bits per axis (maps are at most 4096²,
// lamina_core::gi::MAX_RSM_SIZE).
fn pack_tap(level: u32, layer: u32, unit: vec2<i32>) -> u32 {
    return (level << 30u) | (layer << 24u) | (u32(unit.y) << 12u) | u32(unit.x);
}

// The VPL of tap `id` seen from the receiver (p, n).
fn tap_vpl(id: u32, p: vec3<f32>, n: vec3<f32>, r2: f32) -> Vpl {
    let level = id >> 30u;
    let layer = (id >> 24u) & 0x3fu;
    let unit = vec2<i32>(i32(id & 0xfffu), i32((id >> 12u) & 0xfffu));
    if level == LEVEL_CELL {
        return vpl_term_in(vpl_position, vpl_normal, vpl_flux, layer, unit, p, n, r2);
    }
    if level == LEVEL_BLOCK {
        return vpl_term_in(block_position, block_normal, block_flux, layer, unit, p, n, r2);
    }
    return vpl_term_in(rsm_position, rsm_normal, rsm_flux, layer, unit, p, n, r2);
}

// `q` (groups base …= base + 3) offered a tap of luminance `w` and id `id` for group `g`:
// added to that group's total, and kept with probability w / total (`draw` uniform in [0, 1)).
fn offer(q: Group4, base: u32, g: u32, w: f32, id: u32, draw: f32) -> Group4 {
    let mine = LANES + vec4<u32>(base) == vec4<u32>(g);
    let total = q.total + select(vec4<f32>(0.0), vec4<f32>(w), mine);
    let keep = mine & (vec4<f32>(draw) * total < vec4<f32>(w));
    return Group4(total, select(q.chosen, vec4<f32>(w), keep), select(q.id, vec4<u32>(id), keep));
}

fn take_tap(t: Taps, vpl: Vpl, level: u32, layer: u32, unit: vec2<i32>) -> Taps {
    let w = dot(vpl.term, LUMINANCE);
    if !vpl.lit || !(w > 0.0) {
        return t;
    }
    var taps = t;
    let g = taps.next;
    taps.next = select(g + 1u, 0u, g + 1u == taps.groups);
    // A linear congruential step (Numerical Recipes' constants) per tap; its top 24 bits.
    taps.seed = taps.seed * 1664525u + 1013904223u;
    let draw = f32(taps.seed >> 8u) * (1.0 / 16777216.0);
    let id = pack_tap(level, layer, unit);
    taps.g0 = offer(taps.g0, 0u, g, w, id, draw);
    taps.g1 = offer(taps.g1, 4u, g, w, id, draw);
    taps.g2 = offer(taps.g2, 8u, g, w, id, draw);
    taps.g3 = offer(taps.g3, 12u, g, w, id, draw);
    return taps;
}

// Lane g % 4 of the four groups that hold group g.
fn group_lane(t: Taps, g: u32) -> Group4 {
    var q = t.g3;
    if g < 4u {
        q = t.g0;
    } else if g < 8u {
        q = t.g1;
    } else if g < 12u {
        q = t.g2;
    }
    let lane = vec4<u32>(g % 4u) == LANES;
    let one = vec4<f32>(1.0);
    return Group4(
        vec4<f32>(dot(select(vec4<f32>(0.0), q.total, lane), one)),
        vec4<f32>(dot(select(vec4<f32>(0.0), q.chosen, lane), one)),
        vec4<u32>(dot(select(vec4<u32>(0u), q.id, lane), vec4<u32>(1u))),
    );
}

// The blocked light (rgb) and the unshadowed luminance (a) of every light at a receiver (p, n),
// before the 1/π, from one ray per group.
fn importance_blocked(p: vec3<f32>, n: vec3<f32>, dither: vec2<u32>) -> vec4<f32> {
    let groups = min(params.kernel.z, MAX_GROUPS);
    let empty = Group4(vec4<f32>(0.0), vec4<f32>(0.0), vec4<u32>(0u));
    let seed = u32(roulette_draw(dither, 0u) * 16777216.0);
    var taps = Taps(empty, empty, empty, empty, 0u, groups, seed);
    for (var layer = 0u; layer < params.counts.x; layer++) {
        taps = pyramid_taps(layer, p, n, vec2<i32>(dither), taps);
    }
    let ends = ray_ends(p, n);
    let r2 = params.guard.x * params.guard.x;
    var sum = vec4<f32>(0.0);
    sum.a = dot(taps.g0.total + taps.g1.total + taps.g2.total + taps.g3.total, vec4<f32>(1.0));
    for (var g = 0u; g < groups; g++) {
        let q = group_lane(taps, g);
        if !(q.total.x > 0.0) {
            continue;
        }
        let vpl = tap_vpl(q.id.x, p, n, r2);
        sum += vec4<f32>(walked_blocked(vpl, ends.p0, ends.offset) * (q.total.x / q.chosen.x), 0.0);
    }
    return sum;
}
