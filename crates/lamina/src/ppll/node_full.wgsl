#import ppll/ppll.wgsl
// The 16-byte node layout (lamina::ppll::NodeLayout::Full16; mirrors lamina_core::layout::Node).

struct Node {
    color_rg: u32,
    // pack2x16float(b, a); the sign bits carry the blend mode: bit 0 of the mode in bit 15 (b's
    // sign), bit 1 in bit 31 (a's sign). Colours and alpha are clamped to be non-negative.
    color_ba: u32,
    // depth24 << 8 | coverage8 (see lamina_core::layout::Node).
    depth_coverage: u32,
    next: u32,
}

// The sign bits of the b and a halves, which hold the blend mode (lamina_core::layout::NODE_BLEND_MASK).
const NODE_BLEND_MASK: u32 = 0x80008000u;

// `mode`: 0 over, 1 additive, 2 multiply (lamina_core::scene::BlendMode::bits).
fn pack_node(color: vec4<f32>, mode: u32, depth: f32, coverage: u32, next: u32) -> Node {
    let depth24 = u32(clamp(depth, 0.0, 1.0) * DEPTH_MAX + 0.5);
    let depth_coverage = (min(depth24, 16777215u) << 8u) | (coverage & 0xffu);
    let c = max(color, vec4<f32>(0.0));
    // Masking also clears the sign of a -0.0.
    let ba = (pack2x16float(c.ba) & ~NODE_BLEND_MASK) | ((mode & 1u) << 15u) | ((mode & 2u) << 30u);
    return Node(pack2x16float(c.rg) & 0x7fff7fffu, ba, depth_coverage, next);
}

// The packed colour's straight-alpha RGBA, blend-mode bits masked off.
fn unpack_color(rg: u32, ba: u32) -> vec4<f32> {
    return vec4<f32>(unpack2x16float(rg), unpack2x16float(ba & ~NODE_BLEND_MASK));
}

// The blend mode of a packed `color_ba`.
fn unpack_blend(ba: u32) -> u32 {
    return ((ba >> 15u) & 1u) | ((ba >> 30u) & 2u);
}

fn node_color(n: Node) -> vec4<f32> {
    return unpack_color(n.color_rg, n.color_ba);
}

// The next node's index plus one (0 ends the list).
fn node_next(n: Node) -> u32 {
    return n.next;
}

// `n` linked to `next` instead.
fn node_with_next(n: Node, next: u32) -> Node {
    var m = n;
    m.next = next;
    return m;
}

// The node's sample coverage mask.
fn node_coverage(n: Node) -> u32 {
    return n.depth_coverage & 0xffu;
}

// A node's sort key: (depth · coverage, colour rg, colour ba), a total order on its contents.
fn sort_key(n: Node) -> vec3<u32> {
    return vec3<u32>(n.depth_coverage, n.color_rg, n.color_ba);
}

// The coverage mask held in a sort key.
fn key_coverage(key: vec3<u32>) -> u32 {
    return key.x & 0xffu;
}

// The straight-alpha colour held in a sort key.
fn key_color(key: vec3<u32>) -> vec4<f32> {
    return unpack_color(key.y, key.z);
}

// The blend mode held in a sort key: 0 over, 1 additive, 2 multiply.
fn key_blend(key: vec3<u32>) -> u32 {
    return unpack_blend(key.z);
}
