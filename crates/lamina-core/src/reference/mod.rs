//! Exact CPU references that GPU output is tested against.
//!
//! [`composite_blended`] is the definition of transparency Lamina implements: fragments sorted by
//! depth, blended back to front in linear floating point, each with its own [`BlendMode`]
//! ([`BlendMode::blend`]): "over" `C = α·c + (1 − α)·C_behind`, "additive" `C = C_behind + α·c`,
//! "multiply" `C = C_behind · (1 − α + α·c)`. [`composite`] is the all-"over" case.
//!
//! The indirect light has two references: [`indirect`] (R1) is the renderer's RSM kernel sum
//! computed exactly; [`one_bounce`] (R2) is the one-bounce diffuse light itself, by Monte Carlo
//! integration over the surfaces with exact visibility, independent of the RSM shortcut.

pub mod filters;
pub mod indirect;
pub mod one_bounce;
#[cfg(test)]
mod test_support;

use crate::layout::{Node, END_OF_LIST};
use crate::scene::BlendMode;

/// Blends straight-alpha fragments, given nearest first, over `behind`, back to front with "over".
pub fn composite(nearest_first: &[[f32; 4]], behind: [f32; 3]) -> [f32; 3] {
    nearest_first
        .iter()
        .rev()
        .fold(behind, |c, &f| BlendMode::Over.blend(f, c))
}

/// Blends straight-alpha fragments, each with its blend mode, given nearest first, over
/// `behind`, back to front.
pub fn composite_blended(nearest_first: &[([f32; 4], BlendMode)], behind: [f32; 3]) -> [f32; 3] {
    nearest_first
        .iter()
        .rev()
        .fold(behind, |c, &(f, mode)| mode.blend(f, c))
}

/// Merges fragments order-independently into one straight-alpha "over" layer, as the GPU does
/// with the fragments of a pixel past its nearest `MAX_SORTED` and with the fragments that found
/// no room in the node pool (`docs/linked-list-oit.md`, "Beyond 64 fragments" and "When the pool
/// is full"): every fragment counts as "over", whatever its blend mode; the layer's alpha is
/// `1 − Π(1 − α)` and its colour the alpha-weighted mean `Σα·c / Σα` (McGuire & Bavoil's
/// weighted average with unit weights). `None` when there is nothing to merge (or all alphas
/// are 0, which leaves what is behind unchanged).
pub fn merge(fragments: &[[f32; 4]]) -> Option<[f32; 4]> {
    let mut premultiplied = [0.0f32; 3];
    let mut alpha = 0.0f32;
    let mut transmittance = 1.0f32;
    for f in fragments {
        for k in 0..3 {
            premultiplied[k] += f[3] * f[k];
        }
        alpha += f[3];
        transmittance *= 1.0 - f[3];
    }
    (alpha > 0.0).then(|| {
        let [r, g, b] = premultiplied.map(|p| p / alpha);
        [r, g, b, 1.0 - transmittance]
    })
}

/// Lamina's resolve of one pixel's (sample's) fragments, sorted nearest first: the nearest
/// `keep_nearest` composited exactly, each with its blend mode, and the rest [`merge`]d into one
/// layer right behind them, all over `behind`. Equal to [`composite_blended`] when there are at
/// most `keep_nearest` fragments.
pub fn composite_nearest_merged(
    nearest_first: &[([f32; 4], BlendMode)],
    keep_nearest: usize,
    behind: [f32; 3],
) -> [f32; 3] {
    let split = keep_nearest.min(nearest_first.len());
    let (kept, rest) = nearest_first.split_at(split);
    let rest: Vec<[f32; 4]> = rest.iter().map(|&(f, _)| f).collect();
    let behind = match merge(&rest) {
        Some(layer) => BlendMode::Over.blend(layer, behind),
        None => behind,
    };
    composite_blended(kept, behind)
}

/// The closed form of a stack of screen-covering "over" quads
/// ([`crate::scene::procedural::quad_stack`]) as Lamina resolves it: sorted nearest first (the
/// largest z, since the camera looks down −Z), the nearest `keep_nearest` composited exactly and
/// the rest merged behind them ([`composite_nearest_merged`]), over `background`.
pub fn quad_stack(
    layers: &[crate::scene::procedural::QuadLayer],
    background: [f32; 3],
    keep_nearest: usize,
) -> [f32; 3] {
    let mut sorted = layers.to_vec();
    sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
    let fragments: Vec<([f32; 4], BlendMode)> = sorted
        .iter()
        .map(|l| {
            (
                [l.color[0], l.color[1], l.color[2], l.alpha],
                BlendMode::Over,
            )
        })
        .collect();
    composite_nearest_merged(&fragments, keep_nearest, background)
}

/// Why a read-back list could not be walked.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ListError {
    /// A pointer leads outside the node pool.
    #[error("pixel {pixel}: pointer {pointer} is outside a pool of {pool} nodes")]
    OutOfRange {
        /// Pixel index.
        pixel: usize,
        /// The bad pointer (node index + 1).
        pointer: u32,
        /// Pool size in nodes.
        pool: usize,
    },
    /// A list is longer than the pool, so it must contain a cycle.
    #[error("pixel {pixel}: the list has a cycle")]
    Cycle {
        /// Pixel index.
        pixel: usize,
    },
}

/// Walks one pixel's list from its head pointer, returning the nodes in list order.
pub fn walk_list(pixel: usize, head: u32, nodes: &[Node]) -> Result<Vec<Node>, ListError> {
    let mut out = Vec::new();
    let mut pointer = head;
    while pointer != END_OF_LIST {
        let node = nodes
            .get(pointer as usize - 1)
            .ok_or(ListError::OutOfRange {
                pixel,
                pointer,
                pool: nodes.len(),
            })?;
        out.push(*node);
        if out.len() > nodes.len() {
            return Err(ListError::Cycle { pixel });
        }
        pointer = node.next;
    }
    Ok(out)
}

/// The exact resolve of per-pixel linked lists, as read back from the GPU.
///
/// For each pixel and each of its `samples` samples: walk the list, keep the fragments covering
/// the sample, sort them by [`Node::sort_key`], keep the nearest `keep_nearest` (the GPU
/// resolve's documented limit), merge the rest into one layer behind them and composite them,
/// each kept one with its node's [`Node::blend`] mode ([`composite_nearest_merged`]), over the
/// pixel's opaque colour; the pixel
/// is the mean of its samples in linear light, as a hardware MSAA resolve computes it. With one
/// sample this is the plain per-pixel composite.
pub fn resolve_lists(
    heads: &[u32],
    nodes: &[Node],
    opaque: &[[f32; 3]],
    keep_nearest: usize,
    samples: u32,
) -> Result<Vec<[f32; 3]>, ListError> {
    heads
        .iter()
        .zip(opaque)
        .enumerate()
        .map(|(pixel, (&head, &behind))| {
            let mut list = walk_list(pixel, head, nodes)?;
            list.sort_by_key(Node::sort_key);
            let mut sum = [0.0f32; 3];
            for sample in 0..samples.max(1) {
                let fragments: Vec<([f32; 4], BlendMode)> = list
                    .iter()
                    .filter(|n| n.coverage() & (1 << sample) != 0)
                    .map(|n| (n.color(), n.blend()))
                    .collect();
                let c = composite_nearest_merged(&fragments, keep_nearest, behind);
                for k in 0..3 {
                    sum[k] += c[k];
                }
            }
            Ok(sum.map(|s| s / samples.max(1) as f32))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(rgba: [u16; 4], depth: f32, next: u32) -> Node {
        node_covering(rgba, depth, 1, next)
    }

    fn node_covering(rgba: [u16; 4], depth: f32, coverage: u32, next: u32) -> Node {
        Node {
            color_rg: u32::from(rgba[0]) | u32::from(rgba[1]) << 16,
            color_ba: u32::from(rgba[2]) | u32::from(rgba[3]) << 16,
            depth_coverage: Node::pack_depth_coverage(depth, coverage),
            next,
        }
    }

    const ONE: u16 = 0x3c00;
    const HALF: u16 = 0x3800;

    #[test]
    fn the_merged_tail_is_the_weighted_average_behind_the_kept_fragments() {
        let red = [1.0, 0.0, 0.0, 0.5];
        let green = [0.0, 1.0, 0.0, 0.5];
        // Two layers of alpha 0.5 merge into alpha 0.75 of their mean colour.
        assert_eq!(merge(&[red, green]), Some([0.5, 0.5, 0.0, 0.75]));
        assert_eq!(merge(&[]), None);
        let over = |f| (f, BlendMode::Over);
        let all = [over(red), over(green), over(red)];
        // Keeping everything is the exact composite; keeping 1 merges the other two behind it.
        assert_eq!(
            composite_nearest_merged(&all, 3, [0.0; 3]),
            composite(&[red, green, red], [0.0; 3])
        );
        let merged = merge(&[green, red]).expect("layer");
        assert_eq!(
            composite_nearest_merged(&all, 1, [0.0; 3]),
            composite(&[red, merged], [0.0; 3])
        );
    }

    /// Quads given in draw order, not depth order: nearest is the largest z (the camera looks
    /// down −Z). Green at −2 in front of blue at −5 in front of red at −8, all α = ½, over
    /// white, by hand: red over white (1, ½, ½), blue over that (½, ¼, ¾), green over that
    /// (¼, ⅝, ⅜). Keeping only the nearest merges blue and red into α ¾ of (½, 0, ½): over
    /// white (⅝, ¼, ⅝), green over that (5/16, ⅝, 5/16).
    #[test]
    fn a_quad_stack_is_composited_nearest_first_with_its_tail_merged() {
        use crate::scene::procedural::QuadLayer;
        let layer = |z, color| QuadLayer {
            z,
            color,
            alpha: 0.5,
        };
        let layers = [
            layer(-8.0, [1.0, 0.0, 0.0]),
            layer(-2.0, [0.0, 1.0, 0.0]),
            layer(-5.0, [0.0, 0.0, 1.0]),
        ];
        assert_eq!(quad_stack(&layers, [1.0; 3], 64), [0.25, 0.625, 0.375]);
        assert_eq!(quad_stack(&layers, [1.0; 3], 1), [0.3125, 0.625, 0.3125]);
    }

    #[test]
    fn over_matches_hand_computation() {
        // Red at 50% in front of green at 50% over black:
        // green over black = (0, 0.5, 0); red over that = (0.5, 0.25, 0).
        let c = composite(&[[1.0, 0.0, 0.0, 0.5], [0.0, 1.0, 0.0, 0.5]], [0.0; 3]);
        assert_eq!(c, [0.5, 0.25, 0.0]);
        assert_eq!(composite(&[], [0.2, 0.3, 0.4]), [0.2, 0.3, 0.4]);
        assert_eq!(
            composite(&[[0.1, 0.2, 0.3, 1.0]], [0.9; 3]),
            [0.1, 0.2, 0.3]
        );
    }

    #[test]
    fn lists_are_sorted_before_compositing() {
        // List order: far green (node 1) first, then near red (node 2): head → 2 → 1.
        let nodes = [
            node([0, ONE, 0, HALF], 0.8, 0),
            node([ONE, 0, 0, HALF], 0.2, 1),
        ];
        let out = resolve_lists(&[2, 0], &nodes, &[[0.0; 3], [0.3; 3]], 64, 1).unwrap();
        assert_eq!(out, vec![[0.5, 0.25, 0.0], [0.3; 3]]);
        // Keeping only the nearest fragment merges the green one behind it: a merged layer of
        // one fragment is that fragment, so the result is the same.
        let out = resolve_lists(&[2], &nodes, &[[0.0; 3]], 1, 1).unwrap();
        assert_eq!(out, vec![[0.5, 0.25, 0.0]]);
    }

    #[test]
    fn samples_see_only_the_fragments_covering_them() {
        // Red at 50% covers samples 0 and 1 of 4 over black: two samples (0.5, 0, 0), two black.
        let nodes = [node_covering([ONE, 0, 0, HALF], 0.5, 0b0011, 0)];
        let out = resolve_lists(&[1], &nodes, &[[0.0; 3]], 64, 4).unwrap();
        assert_eq!(out, vec![[0.25, 0.0, 0.0]]);
    }

    #[test]
    fn blend_modes_match_hand_computation() {
        let behind = [0.2, 0.4, 0.8];
        let f = [1.0, 0.5, 0.0, 0.5];
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        assert!(close(BlendMode::Over.blend(f, behind), [0.6, 0.45, 0.4]));
        assert!(close(
            BlendMode::Additive.blend(f, behind),
            [0.7, 0.65, 0.8]
        ));
        // Multiply: behind · (1 − α + α·c) = behind · (1, 0.75, 0.5).
        assert!(close(BlendMode::Multiply.blend(f, behind), [0.2, 0.3, 0.4]));
        // Nearest first: additive red in front of a multiply filter passing only green.
        let c = composite_blended(
            &[
                ([1.0, 0.0, 0.0, 0.5], BlendMode::Additive),
                ([0.0, 1.0, 0.0, 1.0], BlendMode::Multiply),
            ],
            [1.0; 3],
        );
        assert!(close(c, [0.5, 1.0, 0.0]), "{c:?}");
        // All-over equals the plain composite.
        let over = [[0.3, 0.6, 0.9, 0.25], [0.9, 0.1, 0.4, 0.75]];
        let tagged: Vec<_> = over.iter().map(|&f| (f, BlendMode::Over)).collect();
        assert_eq!(composite_blended(&tagged, behind), composite(&over, behind));
    }

    #[test]
    fn blend_modes_travel_in_the_sign_bits() {
        for mode in BlendMode::ALL {
            let base = node([0x3555, 0x2e66, 0x3c00, HALF], 0.5, 0);
            let n = Node {
                color_ba: Node::with_blend(base.color_ba, mode),
                ..base
            };
            assert_eq!(n.blend(), mode);
            assert_eq!(n.color(), base.color(), "{mode}: colour unchanged");
            assert_eq!(BlendMode::from_bits(mode.bits()), mode);
        }
        // A multiply node in front of a green node over black: green filtered to 0.25.
        let nodes = [
            node([0, ONE, 0, HALF], 0.8, 0),
            Node {
                color_ba: Node::with_blend(u32::from(HALF) << 16, BlendMode::Multiply),
                ..node([ONE, 0, 0, HALF], 0.2, 1)
            },
        ];
        let out = resolve_lists(&[2], &nodes, &[[0.0; 3]], 64, 1).unwrap();
        assert_eq!(out, vec![[0.0, 0.25, 0.0]]);
    }

    #[test]
    fn depth_and_coverage_pack_into_one_word() {
        let w = Node::pack_depth_coverage(0.5, 0b1010);
        let n = Node {
            depth_coverage: w,
            ..Node::default()
        };
        assert_eq!(n.coverage(), 0b1010);
        assert!((n.depth() - 0.5).abs() < 1.0 / crate::layout::DEPTH_MAX as f32);
        assert!(Node::pack_depth_coverage(0.25, 0xff) < Node::pack_depth_coverage(0.75, 0));
        assert_eq!(
            Node::pack_depth_coverage(2.0, 0) >> 8,
            crate::layout::DEPTH_MAX
        );
    }

    #[test]
    fn broken_lists_are_reported() {
        let looped = [node([0; 4], 0.5, 1)];
        assert_eq!(
            resolve_lists(&[1], &looped, &[[0.0; 3]], 64, 1),
            Err(ListError::Cycle { pixel: 0 })
        );
        let dangling = [node([0; 4], 0.5, 7)];
        assert!(matches!(
            resolve_lists(&[1], &dangling, &[[0.0; 3]], 64, 1),
            Err(ListError::OutOfRange { pointer: 7, .. })
        ));
    }
}
