//! `#[repr(C)]` structs shared with WGSL. Each has a compile-time size assert; the `lamina` crate's
//! tests check the same sizes against naga's reflection of the shaders.

use crate::scene::BlendMode;
use bytemuck::{Pod, Zeroable};

/// One transparent fragment in the per-pixel linked list (Yang et al. 2010, "node buffer").
///
/// 16 bytes: colour and alpha as four IEEE half floats (`pack2x16float`, straight alpha, linear
/// HDR); the fragment's window-space depth quantised to 24 bits above its 8-bit sample coverage
/// mask (bit `s` set when MSAA sample `s` is covered and passed the depth test; bit 0 alone
/// without MSAA); and the index of the next node plus one (0 ends the list).
///
/// Colour and alpha are never negative, so the sign bits of the b and a halves are free: they
/// carry the fragment's [`BlendMode`] ([`BlendMode::bits`]): bit 0 of the mode in bit 15 of
/// `color_ba` (b's sign), bit 1 in bit 31 (a's sign). See [`Node::blend`], [`NODE_BLEND_MASK`].
/// The sort key includes these bits, so it stays a total order on a node's contents.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Node {
    /// `pack2x16float(r, g)`.
    pub color_rg: u32,
    /// `pack2x16float(b, a)`.
    pub color_ba: u32,
    /// `depth24 << 8 | coverage8`: see [`Node::pack_depth_coverage`].
    pub depth_coverage: u32,
    /// Index of the next node in the pool, plus one; 0 ends the list.
    pub next: u32,
}
const _: () = assert!(std::mem::size_of::<Node>() == 16);

/// The bits of [`Node::color_ba`] that hold the blend mode: the sign bits of the b and a halves.
pub const NODE_BLEND_MASK: u32 = 0x8000_8000;

/// The list terminator stored in `next` and in the head buffer.
pub const END_OF_LIST: u32 = 0;

/// Bits of depth kept in a node.
pub const DEPTH_BITS: u32 = 24;
/// Largest quantised depth, `2^24 − 1`.
pub const DEPTH_MAX: u32 = (1 << DEPTH_BITS) - 1;

impl Node {
    /// Packs a window-space depth in `0..1` and an 8-bit coverage mask as the shaders do:
    /// `round(depth · (2^24 − 1)) << 8 | coverage`.
    pub fn pack_depth_coverage(depth: f32, coverage: u32) -> u32 {
        let q = (depth.clamp(0.0, 1.0) * DEPTH_MAX as f32 + 0.5) as u32;
        (q.min(DEPTH_MAX) << 8) | (coverage & 0xff)
    }

    /// The window-space depth, dequantised.
    pub fn depth(&self) -> f32 {
        (self.depth_coverage >> 8) as f32 / DEPTH_MAX as f32
    }

    /// The sample coverage mask.
    pub fn coverage(&self) -> u32 {
        self.depth_coverage & 0xff
    }

    /// The fragment's straight-alpha linear colour `[r, g, b, a]` (the blend-mode bits masked off).
    pub fn color(&self) -> [f32; 4] {
        let [r, g] = crate::color::unpack2x16float(self.color_rg);
        let [b, a] = crate::color::unpack2x16float(self.color_ba & !NODE_BLEND_MASK);
        [r, g, b, a]
    }

    /// The fragment's blend mode, from the sign bits of the b and a halves.
    pub fn blend(&self) -> BlendMode {
        BlendMode::from_bits(((self.color_ba >> 15) & 1) | ((self.color_ba >> 30) & 2))
    }

    /// `color_ba` with its blend-mode bits replaced by `mode`'s, as the shaders' `pack_node`
    /// stores them.
    pub fn with_blend(color_ba: u32, mode: BlendMode) -> u32 {
        let bits = mode.bits();
        (color_ba & !NODE_BLEND_MASK) | ((bits & 1) << 15) | ((bits & 2) << 30)
    }

    /// The total order the resolve sorts by: quantised depth, then coverage, then the packed
    /// colour bits (blend-mode bits included). Fragments with equal depth are ordered by their contents, so the sorted list
    /// (and the image) depends only on the set of fragments, never on the order the rasterizer
    /// produced them in.
    pub fn sort_key(&self) -> (u32, u32, u32) {
        (self.depth_coverage, self.color_rg, self.color_ba)
    }
}

/// Bits of alpha kept in a [`CompactNode`] (unorm).
pub const COMPACT_ALPHA_MAX: u32 = 255;
/// Bits of the `next` pointer in a [`CompactNode`]: the pool holds at most
/// [`COMPACT_MAX_NODES`] nodes.
pub const COMPACT_NEXT_BITS: u32 = 24;
/// The most nodes a pool of [`CompactNode`]s can address, `2^24 − 1` (pointers are index + 1 in
/// 24 bits).
pub const COMPACT_MAX_NODES: u64 = (1 << COMPACT_NEXT_BITS) - 1;

/// The largest value rgb9e5 holds: `511/512 · 2^16`.
pub const RGB9E5_MAX: f32 = 65408.0;

/// Packs a linear HDR colour as rgb9e5 (a 5-bit exponent, bias 15, shared by three 9-bit
/// mantissas without an implicit one; bits 0–8 red, 9–17 green, 18–26 blue, 27–31 the
/// exponent), rounding each mantissa to nearest. Channels are clamped to `0 ..= RGB9E5_MAX`;
/// NaN becomes 0. The shaders' `pack_rgb9e5` (`node_compact.wgsl`) computes the same bits.
pub fn pack_rgb9e5(rgb: [f32; 3]) -> u32 {
    let c = rgb.map(|v| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(0.0, RGB9E5_MAX)
        }
    });
    let max = c[0].max(c[1]).max(c[2]);
    // floor(log2(max)) from the float's exponent bits (−127 for 0 and subnormals).
    let floor_log2 = ((max.to_bits() >> 23) & 0xff) as i32 - 127;
    let mut e = floor_log2.max(-16) + 16;
    let scale = |e: i32| 2f32.powi(24 - e);
    if (max * scale(e) + 0.5).floor() >= 512.0 {
        e += 1;
    }
    let m = c.map(|v| ((v * scale(e) + 0.5).floor() as u32).min(511));
    m[0] | (m[1] << 9) | (m[2] << 18) | ((e as u32) << 27)
}

/// Unpacks [`pack_rgb9e5`]'s bits: each channel is `mantissa · 2^(exponent − 24)`.
pub fn unpack_rgb9e5(bits: u32) -> [f32; 3] {
    let scale = 2f32.powi((bits >> 27) as i32 - 24);
    [0, 9, 18].map(|shift| ((bits >> shift) & 0x1ff) as f32 * scale)
}

/// One transparent fragment in the compact 12-byte node layout
/// (`lamina::ppll::NodeLayout::Compact12`).
///
/// - `color`: linear HDR colour as rgb9e5 ([`pack_rgb9e5`]), straight alpha;
/// - `depth_alpha`: window-space depth quantised to 24 bits above 8-bit unorm alpha;
/// - `next_coverage`: the index of the next node plus one (24 bits; 0 ends the list) above the
///   8-bit sample coverage mask.
///
/// There is no room for a blend mode: every fragment is `over`. The 24-bit pointer limits the
/// pool to [`COMPACT_MAX_NODES`] nodes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct CompactNode {
    /// rgb9e5 colour.
    pub color: u32,
    /// `depth24 << 8 | alpha8`.
    pub depth_alpha: u32,
    /// `next24 << 8 | coverage8`.
    pub next_coverage: u32,
}
const _: () = assert!(std::mem::size_of::<CompactNode>() == 12);

impl CompactNode {
    /// Packs a fragment as the shaders' `pack_node` (`node_compact.wgsl`) does. `next` must be
    /// below `2^24`; higher bits are dropped.
    pub fn pack(color: [f32; 4], depth: f32, coverage: u32, next: u32) -> Self {
        let a = if color[3].is_nan() {
            0.0
        } else {
            color[3].clamp(0.0, 1.0)
        };
        let alpha = (a * COMPACT_ALPHA_MAX as f32 + 0.5) as u32;
        let depth24 = Node::pack_depth_coverage(depth, 0) >> 8;
        Self {
            color: pack_rgb9e5([color[0], color[1], color[2]]),
            depth_alpha: (depth24 << 8) | alpha.min(COMPACT_ALPHA_MAX),
            next_coverage: ((next & 0xff_ffff) << 8) | (coverage & 0xff),
        }
    }

    /// The fragment's straight-alpha linear colour `[r, g, b, a]`.
    pub fn color(&self) -> [f32; 4] {
        let [r, g, b] = unpack_rgb9e5(self.color);
        [
            r,
            g,
            b,
            (self.depth_alpha & 0xff) as f32 / COMPACT_ALPHA_MAX as f32,
        ]
    }

    /// The window-space depth, dequantised.
    pub fn depth(&self) -> f32 {
        (self.depth_alpha >> 8) as f32 / DEPTH_MAX as f32
    }

    /// The sample coverage mask.
    pub fn coverage(&self) -> u32 {
        self.next_coverage & 0xff
    }

    /// Index of the next node plus one; 0 ends the list.
    pub fn next(&self) -> u32 {
        self.next_coverage >> 8
    }

    /// The total order the resolve sorts by: quantised depth and alpha, then the rgb9e5 colour,
    /// then coverage (`node_compact.wgsl`, `sort_key`).
    pub fn sort_key(&self) -> (u32, u32, u32) {
        (self.depth_alpha, self.color, self.next_coverage & 0xff)
    }

    /// The same fragment as a 16-byte [`Node`] (blend mode `over`), so that every list reader
    /// works on read-back compact lists. rgb9e5 values are exact as halves; alpha rounds to the
    /// nearest half. Ties in depth may order differently from [`CompactNode::sort_key`].
    pub fn to_node(&self) -> Node {
        let [r, g, b, a] = self.color();
        Node {
            color_rg: crate::color::pack2x16float([r, g]),
            color_ba: crate::color::pack2x16float([b, a]),
            depth_coverage: (self.depth_alpha & !0xff) | self.coverage(),
            next: self.next(),
        }
    }
}

/// Per-frame counters written by the GPU (`oit.ppll.stats`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct ListStats {
    /// Fragments that asked for a node this frame (stored + dropped).
    pub requested: u32,
    /// Pixels whose list was longer than the resolve's sort limit.
    pub pixels_over_limit: u32,
    /// The longest list seen by the resolve.
    pub max_list_length: u32,
    /// Padding to 16 bytes.
    pub _pad: u32,
}
const _: () = assert!(std::mem::size_of::<ListStats>() == 16);

/// Up to this many lights are passed to the shaders.
pub const MAX_LIGHTS: usize = 8;

/// Up to this many RSM views (array layers) the GI passes hold: six per light, the faces of a
/// point light's cube map ([`crate::gi::light_views`]); a directional or spot light uses one.
pub const MAX_RSM_LAYERS: usize = 6 * MAX_LIGHTS;

/// One light as the shaders see it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    /// xyz: position (point, spot); w: kind (0 directional, 1 point, 2 spot).
    pub position_kind: [f32; 4],
    /// xyz: unit direction the light travels (directional, spot); w: cos of the spot half angle.
    pub direction_cos: [f32; 4],
    /// rgb: colour × intensity; w unused.
    pub radiance: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuLight>() == 48);

/// One RSM view's projection (a light's map, or one face of a point light's cube map) as the GI
/// shaders see it ([`crate::gi::LightProjection::view_proj`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRsmLight {
    /// World → the light's clip space (wgpu depth 0..1), column-major.
    pub view_proj: [[f32; 4]; 4],
}
const _: () = assert!(std::mem::size_of::<GpuRsmLight>() == 64);

/// Per-frame uniforms (`frame` in `common.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FrameUniforms {
    /// World → clip.
    pub view_proj: [[f32; 4]; 4],
    /// xyz: eye position; w unused.
    pub eye: [f32; 4],
    /// x, y: target size in pixels; z: light count; w: node pool capacity.
    pub viewport: [f32; 4],
    /// rgb: ambient light; w unused.
    pub ambient: [f32; 4],
    /// The scene's lights; the first `viewport.z` are used.
    pub lights: [GpuLight; MAX_LIGHTS],
}
const _: () = assert!(std::mem::size_of::<FrameUniforms>() == 64 + 16 * 3 + 48 * MAX_LIGHTS);

/// Per-draw uniforms (`draw` in `common.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DrawUniforms {
    /// Linear base colour, straight alpha.
    pub base_color: [f32; 4],
    /// x: 1 when unlit; y: alpha cutoff (0 = no cutoff); z: 1 when textured, plus 2 when the
    /// mesh has vertex colours; w: the blend mode
    /// ([`BlendMode::bits`] as a float: 0 over, 1 additive, 2 multiply).
    pub flags: [f32; 4],
    /// Linear RGB emission added to the shaded colour ([`Material::emissive`](crate::scene::Material::emissive)); w unused.
    pub emissive: [f32; 4],
    /// x: one plus the number of transparent triangles drawn before this mesh in the scene's
    /// draw order, so that `x + primitive_index` ranks every transparent fragment of a pixel
    /// by draw order, from 1 (depth peeling's tie-break); 0 for opaque meshes. yzw unused.
    pub first_triangle: [u32; 4],
}
const _: () = assert!(std::mem::size_of::<DrawUniforms>() == 64);

/// One vertex as the shaders read it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// World position.
    pub position: [f32; 3],
    /// World unit normal.
    pub normal: [f32; 3],
    /// Texture coordinate.
    pub uv: [f32; 2],
    /// Linear RGBA vertex colour as `unorm16` × 4 (white without `COLOR_0`), multiplying the
    /// base colour.
    pub color: [u16; 4],
}
const _: () = assert!(std::mem::size_of::<Vertex>() == 40);

impl Vertex {
    /// `color` (linear RGBA, clamped to 0..=1) as the vertex's `unorm16` × 4.
    pub fn pack_color(color: [f32; 4]) -> [u16; 4] {
        color.map(|c| (c.clamp(0.0, 1.0) * 65535.0).round() as u16)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb9e5_round_trips_representable_values_exactly() {
        // Every mantissa at a few exponents, in each channel; the shared exponent is canonical
        // (the largest mantissa has its top bit set, or the exponent is 0).
        for e in [0u32, 1, 7, 15, 16, 24, 31] {
            for m in 0..512u32 {
                let canonical_max = if e == 0 { m } else { 256 | (m & 0xff) };
                let bits = canonical_max | (m << 9) | ((m / 2) << 18) | (e << 27);
                assert_eq!(pack_rgb9e5(unpack_rgb9e5(bits)), bits, "bits {bits:#x}");
            }
        }
        assert_eq!(pack_rgb9e5([0.0; 3]), 0);
        assert_eq!(unpack_rgb9e5(0), [0.0; 3]);
        assert_eq!(
            unpack_rgb9e5(pack_rgb9e5([1.0, 0.5, 0.25])),
            [1.0, 0.5, 0.25]
        );
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([RGB9E5_MAX; 3])), [RGB9E5_MAX; 3]);
    }

    #[test]
    fn rgb9e5_error_is_bounded() {
        let mut x = 0x1234_5678u32;
        let mut rand = move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        for _ in 0..20_000 {
            let scale = 2f32.powf(rand() * 30.0 - 14.0);
            let c = [rand() * scale, rand() * scale, rand() * scale];
            let max = c[0].max(c[1]).max(c[2]);
            let back = unpack_rgb9e5(pack_rgb9e5(c));
            for k in 0..3 {
                // Rounding to nearest: half a step of the shared exponent, a step being at most
                // max / 256.
                let bound = (max.min(RGB9E5_MAX) / 512.0).max(2f32.powi(-25)) * 1.0001;
                let expected = c[k].min(RGB9E5_MAX);
                assert!((back[k] - expected).abs() <= bound, "{c:?} -> {back:?}");
            }
        }
        // Large HDR values clamp to the largest representable value; negatives and NaN to 0.
        assert_eq!(
            unpack_rgb9e5(pack_rgb9e5([1e9, 70000.0, 300.0]))[0],
            RGB9E5_MAX
        );
        assert_eq!(unpack_rgb9e5(pack_rgb9e5([-1.0, f32::NAN, 0.0])), [0.0; 3]);
        let hdr = unpack_rgb9e5(pack_rgb9e5([1000.0, 10.0, 0.0]));
        assert!(
            (hdr[0] - 1000.0).abs() <= 1000.0 / 512.0 && (hdr[1] - 10.0).abs() <= 1000.0 / 512.0
        );
    }

    #[test]
    fn compact_nodes_pack_and_convert() {
        let n = CompactNode::pack([0.5, 0.25, 1.0, 0.5], 0.5, 0b101, 42);
        assert_eq!(n.coverage(), 0b101);
        assert_eq!(n.next(), 42);
        assert!((n.depth() - 0.5).abs() < 1e-6);
        let c = n.color();
        assert_eq!(&c[..3], &[0.5, 0.25, 1.0]);
        assert!((c[3] - 128.0 / 255.0).abs() < 1e-6);
        let full = n.to_node();
        assert_eq!(full.next, 42);
        assert_eq!(full.coverage(), 0b101);
        assert_eq!(full.depth_coverage >> 8, n.depth_alpha >> 8);
        assert_eq!(&full.color()[..3], &c[..3]);
        assert!((full.color()[3] - c[3]).abs() < 1e-3);
        assert_eq!(
            crate::color::unpack2x16float(crate::color::pack2x16float([0.1, 3.0]))[1],
            3.0
        );
        assert!(CompactNode::pack([0.0; 4], 0.25, 0xff, 0).sort_key() < n.sort_key());
    }
}
