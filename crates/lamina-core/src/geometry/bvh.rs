//! A bounding volume hierarchy over triangles: exact visibility for the CPU references.
//!
//! Built top-down, splitting each node's triangles at the median of their centroids along the
//! longest axis of the centroids' bounds, down to a few triangles per leaf. Queries are an
//! any-hit test for open segments (is the light between two points blocked?) and a closest-hit
//! query for rays (what does a pixel or an RSM texel see?), both exact up to the rounding of
//! [`ray_triangle`].

use crate::geometry::aabb::Aabb;
use crate::geometry::triangle::{ray_triangle, Hit, Triangle};
use glam::Vec3;

/// Triangles per leaf, at most.
const LEAF_SIZE: usize = 4;

/// One node: a box and either two children or a range of [`Bvh::order`].
#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: first index into `order`; inner: index of the left child (the right is next to it).
    first: u32,
    /// Leaf: triangle count; inner: 0.
    count: u32,
}

/// A BVH over a fixed list of triangles; queries answer with indices into that list.
#[derive(Clone, Debug)]
pub struct Bvh {
    triangles: Vec<Triangle>,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy. Triangles with non-finite corners are left out of it.
    pub fn new(triangles: Vec<Triangle>) -> Self {
        let mut order: Vec<u32> = (0..triangles.len() as u32)
            .filter(|&i| triangles[i as usize].iter().all(|p| p.is_finite()))
            .collect();
        let mut nodes = Vec::with_capacity(2 * order.len() / LEAF_SIZE + 1);
        let centroids: Vec<Vec3> = triangles
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect();
        if !order.is_empty() {
            nodes.push(Node {
                bounds: Aabb::EMPTY,
                first: 0,
                count: 0,
            });
            let len = order.len();
            build(&triangles, &centroids, &mut order, 0, len, 0, &mut nodes);
        }
        Self {
            triangles,
            order,
            nodes,
        }
    }

    /// The triangles, in the order given to [`Bvh::new`].
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// True when some triangle meets the open segment from `a` to `b` (its end points excluded).
    pub fn segment_blocked(&self, a: Vec3, b: Vec3) -> bool {
        let dir = b - a;
        let mut found = false;
        self.walk(a, dir, 1.0, |_, tri, _| {
            found = ray_triangle(a, dir, tri, 0.0, 1.0).is_some();
            // A limit of 0 ends the walk.
            if found {
                0.0
            } else {
                1.0
            }
        });
        found
    }

    /// Calls `hit` once with the index of every triangle that meets the open segment from `a`
    /// to `b` (its end points excluded), in no particular order: the filters a segment crosses
    /// ([`crate::reference::filters`]), where [`Self::segment_blocked`] stops at the first.
    pub fn segment_hits(&self, a: Vec3, b: Vec3, mut hit: impl FnMut(u32)) {
        let dir = b - a;
        self.walk(a, dir, 1.0, |index, tri, limit| {
            if ray_triangle(a, dir, tri, 0.0, 1.0).is_some() {
                hit(index);
            }
            limit
        });
    }

    /// The nearest triangle the ray `origin + t·dir` meets for `0 < t < t_max`: its index and
    /// the hit. Equal `t` go to the lower index.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<(u32, Hit)> {
        let mut best: Option<(u32, Hit)> = None;
        self.walk(origin, dir, t_max, |index, tri, limit| {
            // Up to and including the current best, so that equal t resolve to the lower index.
            let upto = if best.is_some() {
                limit.next_up()
            } else {
                limit
            };
            if let Some(hit) = ray_triangle(origin, dir, tri, 0.0, upto) {
                let better = match best {
                    None => true,
                    Some((i, b)) => hit.t < b.t || (hit.t == b.t && index < i),
                };
                if better {
                    best = Some((index, hit));
                }
            }
            best.map_or(t_max, |(_, b)| b.t)
        });
        best
    }

    /// Visits the triangles whose node boxes the ray meets within `0..=limit`, near nodes
    /// first. `leaf` gets a triangle's index, the triangle and the current limit, and returns the
    /// new limit; a limit of 0 ends the walk.
    fn walk(
        &self,
        origin: Vec3,
        dir: Vec3,
        t_max: f32,
        mut leaf: impl FnMut(u32, &Triangle, f32) -> f32,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut limit = t_max;
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if slab(&node.bounds, origin, dir, limit).is_none() {
                continue;
            }
            if node.count > 0 {
                let range = node.first as usize..(node.first + node.count) as usize;
                for &t in &self.order[range] {
                    limit = leaf(t, &self.triangles[t as usize], limit);
                    if limit <= 0.0 {
                        return;
                    }
                }
                continue;
            }
            let (l, r) = (node.first, node.first + 1);
            let tl = slab(&self.nodes[l as usize].bounds, origin, dir, limit);
            let tr = slab(&self.nodes[r as usize].bounds, origin, dir, limit);
            // Push the far child first so the near one is visited first.
            match (tl, tr) {
                (Some(a), Some(b)) if a <= b => stack.extend([r, l]),
                (Some(_), Some(_)) => stack.extend([l, r]),
                (Some(_), None) => stack.push(l),
                (None, Some(_)) => stack.push(r),
                (None, None) => {}
            }
        }
    }
}

/// Builds the node at `index` over `order[start..end]`, appending its descendants.
fn build(
    triangles: &[Triangle],
    centroids: &[Vec3],
    order: &mut [u32],
    start: usize,
    end: usize,
    index: usize,
    nodes: &mut Vec<Node>,
) {
    let bounds = order[start..end]
        .iter()
        .map(|&t| Aabb::of_triangle(&triangles[t as usize]))
        .fold(Aabb::EMPTY, Aabb::union);
    let spread = order[start..end]
        .iter()
        .map(|&t| {
            let c = centroids[t as usize];
            Aabb { min: c, max: c }
        })
        .fold(Aabb::EMPTY, Aabb::union);
    let extent = spread.max - spread.min;
    if end - start <= LEAF_SIZE || extent.max_element() <= 0.0 {
        nodes[index] = Node {
            bounds,
            first: start as u32,
            count: (end - start) as u32,
        };
        return;
    }
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = start + (end - start) / 2;
    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
    });
    let left = nodes.len();
    let placeholder = Node {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    };
    nodes.extend([placeholder, placeholder]);
    nodes[index] = Node {
        bounds,
        first: left as u32,
        count: 0,
    };
    build(triangles, centroids, order, start, mid, left, nodes);
    build(triangles, centroids, order, mid, end, left + 1, nodes);
}

/// The entry parameter of the ray `origin + t·dir` into the closed box within `0..=limit`,
/// or `None` when it misses. An axis the ray does not move along is inside or outside whole.
fn slab(b: &Aabb, origin: Vec3, dir: Vec3, limit: f32) -> Option<f32> {
    let (mut lo, mut hi) = (0.0f32, limit);
    for k in 0..3 {
        if dir[k] == 0.0 {
            if origin[k] < b.min[k] || origin[k] > b.max[k] {
                return None;
            }
            continue;
        }
        let t0 = (b.min[k] - origin[k]) / dir[k];
        let t1 = (b.max[k] - origin[k]) / dir[k];
        lo = lo.max(t0.min(t1));
        hi = hi.min(t0.max(t1));
    }
    (lo <= hi).then_some(lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_rng::TestRng;

    fn soup(rng: &mut TestRng, count: usize) -> Vec<Triangle> {
        (0..count)
            .map(|i| {
                let c = rng.point(-2.0, 2.0);
                let size = [0.05, 0.3, 1.0][i % 3];
                [0; 3].map(|_| c + rng.point(-1.0, 1.0) * size)
            })
            .collect()
    }

    #[test]
    fn any_hit_and_closest_hit_agree_with_brute_force() {
        let mut rng = TestRng(17);
        let mut triangles = soup(&mut rng, 400);
        // Axis-aligned triangles too, for boxes of zero thickness.
        triangles.push([
            Vec3::new(-1.0, 0.5, -1.0),
            Vec3::new(1.0, 0.5, -1.0),
            Vec3::new(0.0, 0.5, 1.0),
        ]);
        let bvh = Bvh::new(triangles.clone());
        let (mut blocked, mut hits) = (0, 0);
        for i in 0..4000 {
            let a = rng.point(-3.0, 3.0);
            let mut b = rng.point(-3.0, 3.0);
            if i % 5 == 0 {
                b = Vec3::new(a.x, b.y, a.z);
            }
            let brute_blocked = triangles
                .iter()
                .any(|t| ray_triangle(a, b - a, t, 0.0, 1.0).is_some());
            assert_eq!(bvh.segment_blocked(a, b), brute_blocked, "{a} {b}");
            let mut all = Vec::new();
            bvh.segment_hits(a, b, |k| all.push(k));
            all.sort_unstable();
            let brute_all: Vec<u32> = (0..triangles.len() as u32)
                .filter(|&k| ray_triangle(a, b - a, &triangles[k as usize], 0.0, 1.0).is_some())
                .collect();
            assert_eq!(all, brute_all, "{a} {b}");
            blocked += brute_blocked as usize;
            let dir = b - a;
            let brute_closest = triangles
                .iter()
                .enumerate()
                .filter_map(|(k, t)| ray_triangle(a, dir, t, 0.0, 10.0).map(|h| (k as u32, h)))
                .min_by(|x, y| x.1.t.total_cmp(&y.1.t).then(x.0.cmp(&y.0)));
            assert_eq!(bvh.closest_hit(a, dir, 10.0), brute_closest, "{a} {dir}");
            hits += brute_closest.is_some() as usize;
        }
        // Both answers occur often enough to mean something.
        assert!(blocked > 400 && blocked < 3600, "{blocked}");
        assert!(hits > 800, "{hits}");
    }

    #[test]
    fn empty_and_degenerate_inputs() {
        let bvh = Bvh::new(Vec::new());
        assert!(!bvh.segment_blocked(Vec3::ZERO, Vec3::ONE));
        assert_eq!(bvh.closest_hit(Vec3::ZERO, Vec3::ONE, 1.0), None);
        // Many triangles with the same centroid still build (one leaf).
        let same = vec![[Vec3::ZERO, Vec3::X, Vec3::Y]; 20];
        let bvh = Bvh::new(same);
        let hit = bvh
            .closest_hit(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 5.0)
            .unwrap();
        assert_eq!(hit.0, 0);
        // A non-finite triangle is ignored.
        let bvh = Bvh::new(vec![[Vec3::NAN; 3], [Vec3::ZERO, Vec3::X, Vec3::Y]]);
        assert_eq!(
            bvh.closest_hit(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, 5.0)
                .unwrap()
                .0,
            1
        );
    }
}
