#import ppll/ppll.wgsl
// The 12-byte node layout (lamina::ppll::NodeLayout::Compact12; mirrors
// lamina_core::layout::CompactNode): rgb9e5 colour, depth24 << 8 | alpha8 (unorm), and
// next24 << 8 | coverage8. There is no blend mode (every fragment is "over"; the host rejects
// other modes), and the 24-bit pointer limits the pool to 2^24 − 1 nodes (the host enforces it).

struct Node {
    // rgb9e5: 9-bit mantissas in bits 0-8 (r), 9-17 (g), 18-26 (b), shared exponent in 27-31.
    color: u32,
    depth_alpha: u32,
    next_coverage: u32,
}

// The largest rgb9e5 value, 511/512 · 2^16.
const RGB9E5_MAX: f32 = 65408.0;

// rgb9e5 of a linear colour, each mantissa rounded to nearest; lamina_core::layout::pack_rgb9e5
// computes the same bits.
fn pack_rgb9e5(rgb: vec3<f32>) -> u32 {
    let c = clamp(rgb, vec3<f32>(0.0), vec3<f32>(RGB9E5_MAX));
    let m = max(c.r, max(c.g, c.b));
    // floor(log2(m)) from the exponent bits (−127 for 0 and subnormals).
    let floor_log2 = i32((bitcast<u32>(m) >> 23u) & 0xffu) - 127;
    var e = max(floor_log2, -16) + 16;
    if floor(ldexp(m, 24 - e) + 0.5) >= 512.0 {
        e += 1;
    }
    let q = min(vec3<u32>(floor(ldexp(c, vec3<i32>(24 - e)) + 0.5)), vec3<u32>(511u));
    return q.r | (q.g << 9u) | (q.b << 18u) | (u32(e) << 27u);
}

fn unpack_rgb9e5(bits: u32) -> vec3<f32> {
    let m = vec3<u32>(bits & 0x1ffu, (bits >> 9u) & 0x1ffu, (bits >> 18u) & 0x1ffu);
    return ldexp(vec3<f32>(m), vec3<i32>(i32(bits >> 27u) - 24));
}

// `mode` is ignored: the compact layout holds "over" only. `next` must be below 2^24.
fn pack_node(color: vec4<f32>, mode: u32, depth: f32, coverage: u32, next: u32) -> Node {
    let depth24 = min(u32(clamp(depth, 0.0, 1.0) * DEPTH_MAX + 0.5), 16777215u);
    let alpha8 = min(u32(clamp(color.a, 0.0, 1.0) * 255.0 + 0.5), 255u);
    return Node(pack_rgb9e5(color.rgb), (depth24 << 8u) | alpha8, (next << 8u) | (coverage & 0xffu));
}

fn node_color(n: Node) -> vec4<f32> {
    return vec4<f32>(unpack_rgb9e5(n.color), f32(n.depth_alpha & 0xffu) / 255.0);
}

// The next node's index plus one (0 ends the list).
fn node_next(n: Node) -> u32 {
    return n.next_coverage >> 8u;
}

// `n` linked to `next` instead.
fn node_with_next(n: Node, next: u32) -> Node {
    return Node(n.color, n.depth_alpha, (next << 8u) | (n.next_coverage & 0xffu));
}

// The node's sample coverage mask.
fn node_coverage(n: Node) -> u32 {
    return n.next_coverage & 0xffu;
}

// A node's sort key: (depth · alpha, rgb9e5, coverage), a total order on its contents (the
// pointer is left out).
fn sort_key(n: Node) -> vec3<u32> {
    return vec3<u32>(n.depth_alpha, n.color, n.next_coverage & 0xffu);
}

// The coverage mask held in a sort key.
fn key_coverage(key: vec3<u32>) -> u32 {
    return key.z;
}

// The straight-alpha colour held in a sort key.
fn key_color(key: vec3<u32>) -> vec4<f32> {
    return vec4<f32>(unpack_rgb9e5(key.y), f32(key.x & 0xffu) / 255.0);
}

// The blend mode held in a sort key: always 0 (over).
fn key_blend(key: vec3<u32>) -> u32 {
    return 0u;
}
