//! Overlap tests against axis-aligned boxes: triangle–box by the separating axis theorem
//! (Akenine-Möller, "Fast 3D Triangle-Box Overlap Testing", JGT 2001) and the brute-force
//! segment–box slab test.

use crate::geometry::aabb::Aabb;
use crate::geometry::triangle::Triangle;
use glam::Vec3;

/// True when the triangle and the closed box share a point.
///
/// The separating axis theorem with the 13 axes of a box and a triangle: the box's three face
/// normals, the triangle's normal, and the nine cross products of a box edge direction with a
/// triangle edge. The two are disjoint exactly when their projections onto one of these axes
/// are disjoint; projections that only touch count as overlapping.
pub fn triangle_box_overlap(tri: &Triangle, aabb: &Aabb) -> bool {
    let c = aabb.center();
    let h = (aabb.max - aabb.min) * 0.5;
    let v = tri.map(|p| p - c);
    // Separated along `axis` when the triangle's interval lies beyond the box's radius.
    let separated = |axis: Vec3| {
        let p = v.map(|p| axis.dot(p));
        let r = h.dot(axis.abs());
        p[0].min(p[1]).min(p[2]) > r || p[0].max(p[1]).max(p[2]) < -r
    };
    // The box's face normals: the triangle's bounds against the box.
    for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
        if separated(axis) {
            return false;
        }
    }
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    // The triangle's normal: its plane against the box.
    if separated(edges[0].cross(edges[1])) {
        return false;
    }
    // The nine edge–edge axes (a zero axis, from parallel edges, never separates).
    for e in edges {
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            if separated(axis.cross(e)) {
                return false;
            }
        }
    }
    true
}

/// True when the closed segment `a..b` and the closed box share a point (the slab test).
pub fn segment_box_overlap(a: Vec3, b: Vec3, aabb: &Aabb) -> bool {
    let d = b - a;
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    for k in 0..3 {
        if d[k] == 0.0 {
            if a[k] < aabb.min[k] || a[k] > aabb.max[k] {
                return false;
            }
            continue;
        }
        let t0 = (aabb.min[k] - a[k]) / d[k];
        let t1 = (aabb.max[k] - a[k]) / d[k];
        lo = lo.max(t0.min(t1));
        hi = hi.min(t0.max(t1));
        if lo > hi {
            return false;
        }
    }
    true
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::geometry::test_rng::TestRng;

    /// The part of the triangle inside the box, by Sutherland–Hodgman clipping against its six
    /// planes: an exact (up to rounding) overlap test independent of the separating axes.
    pub(crate) fn clipped_inside(tri: &Triangle, aabb: &Aabb) -> Vec<Vec3> {
        let mut poly = tri.to_vec();
        for k in 0..3 {
            for (sign, bound) in [(1.0f32, aabb.max[k]), (-1.0, -aabb.min[k])] {
                // Keep sign·p[k] ≤ bound.
                let inside = |p: Vec3| sign * p[k] <= bound;
                let mut out = Vec::with_capacity(poly.len() + 2);
                for i in 0..poly.len() {
                    let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                    if inside(p) {
                        out.push(p);
                    }
                    if inside(p) != inside(q) {
                        let t = (bound - sign * p[k]) / (sign * (q[k] - p[k]));
                        out.push(p + (q - p) * t);
                    }
                }
                poly = out;
                if poly.is_empty() {
                    return poly;
                }
            }
        }
        poly
    }

    /// Random triangles against the unit box: every sample point of the triangle inside the box
    /// means the SAT must report overlap (no false negatives); an overlap no sample finds must be
    /// confirmed by exact clipping (the SAT's false positives are then only those of the
    /// sampling's resolution).
    #[test]
    fn triangle_box_agrees_with_dense_sampling_and_clipping() {
        let aabb = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let mut rng = TestRng(11);
        let (mut overlaps, mut sampled_positive, mut unsampled_positive) = (0, 0, 0);
        let trials = 4000;
        let n = 64;
        for trial in 0..trials {
            // Triangles of many sizes around the box, some much larger than it.
            let scale = [0.2, 0.6, 2.0, 6.0][trial % 4];
            let c = rng.point(-0.5, 1.5);
            let tri = [0; 3].map(|_| c + rng.point(-1.0, 1.0) * scale);
            let sat = triangle_box_overlap(&tri, &aabb);
            let mut sampled = false;
            'outer: for i in 0..=n {
                for j in 0..=n - i {
                    let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                    let p = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * v;
                    if aabb.contains(p) {
                        sampled = true;
                        break 'outer;
                    }
                }
            }
            assert!(!sampled || sat, "false negative: {tri:?}");
            let clipped = !clipped_inside(&tri, &aabb).is_empty();
            assert_eq!(sat, clipped, "SAT and clipping disagree: {tri:?}");
            if sat {
                overlaps += 1;
                if sampled {
                    sampled_positive += 1;
                } else {
                    unsampled_positive += 1;
                }
            }
        }
        // Measured (seed 11): 1053 of the 4000 triangles overlap; every SAT overlap is a true
        // overlap by clipping (false-positive rate 0); 16 (1.5 %) are missed by the 64-step
        // sampling: slivers of overlap thinner than its spacing.
        assert!(overlaps > 800, "{overlaps}");
        assert!(
            (unsampled_positive as f64) < 0.05 * overlaps as f64,
            "{unsampled_positive} of {overlaps} overlaps were not found by sampling"
        );
        eprintln!(
            "triangle–box: {overlaps} overlaps in {trials} triangles, {sampled_positive} found by sampling, \
             {unsampled_positive} only by the SAT (all confirmed by clipping)"
        );
    }

    #[test]
    fn touching_counts_and_near_misses_do_not() {
        let aabb = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        // A triangle whose corner touches the box's corner.
        let touch = [
            Vec3::ONE,
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(1.0, 2.0, 2.0),
        ];
        assert!(triangle_box_overlap(&touch, &aabb));
        // A triangle in the plane z = 0.5 (which cuts the box) whose bounds overlap the box, but
        // which stays beyond the box's edge x = y = 1: only an edge–edge axis, (1, 1, 0) = its
        // edge (−1, 1, 0) × Z, separates them.
        let near = [
            Vec3::new(2.05, 0.0, 0.5),
            Vec3::new(0.0, 2.05, 0.5),
            Vec3::new(3.0, 3.0, 0.5),
        ];
        assert!(!triangle_box_overlap(&near, &aabb));
        assert!(clipped_inside(&near, &aabb).is_empty());
        let through = near.map(|p| p - Vec3::new(0.1, 0.1, 0.0));
        assert!(triangle_box_overlap(&through, &aabb));
    }

    #[test]
    fn segment_box_agrees_with_sampling() {
        let aabb = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let mut rng = TestRng(5);
        for _ in 0..5000 {
            let (a, b) = (rng.point(-1.0, 2.0), rng.point(-1.0, 2.0));
            let sampled = (0..=512).any(|i| aabb.contains(a.lerp(b, i as f32 / 512.0)));
            let slab = segment_box_overlap(a, b, &aabb);
            assert!(!sampled || slab, "{a} {b}");
            if slab && !sampled {
                // A true overlap shorter than the sampling step: a box grown by one step is hit.
                let step = (b - a).length() / 512.0;
                let grown = Aabb {
                    min: aabb.min - Vec3::splat(step),
                    max: aabb.max + Vec3::splat(step),
                };
                assert!(
                    (0..=512).any(|i| grown.contains(a.lerp(b, i as f32 / 512.0))),
                    "{a} {b}"
                );
            }
        }
        assert!(segment_box_overlap(
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(0.5, 0.5, 0.5),
            &aabb
        ));
        assert!(segment_box_overlap(
            Vec3::new(1.0, -1.0, 0.5),
            Vec3::new(1.0, 2.0, 0.5),
            &aabb
        ));
        assert!(!segment_box_overlap(
            Vec3::new(1.01, -1.0, 0.5),
            Vec3::new(1.01, 2.0, 0.5),
            &aabb
        ));
    }
}
