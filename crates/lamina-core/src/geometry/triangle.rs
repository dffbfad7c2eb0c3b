//! Ray–triangle intersection (Möller & Trumbore, "Fast, Minimum Storage Ray/Triangle
//! Intersection", JGT 1997).

use glam::Vec3;

/// A triangle's three corners in world space.
pub type Triangle = [Vec3; 3];

/// How far outside a triangle, in barycentric units, a crossing still counts as a hit: the two
/// triangles of a quad compute the barycentrics of a point on their shared edge differently, and
/// rounding can put it outside both (a segment through the diagonal would then see neither). The
/// tolerance closes that seam and errs on the side of blocking; the GPU walk
/// (`lamina/src/gi/grid_walk.wgsl`) uses the same value, so the two still agree exactly.
pub const EDGE_TOLERANCE: f32 = 1e-5;

/// Where a ray meets a triangle: `origin + t·dir = (1 − u − v)·v0 + u·v1 + v·v2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter (in units of `dir`, which need not be unit length).
    pub t: f32,
    /// Barycentric weight of the triangle's second corner.
    pub u: f32,
    /// Barycentric weight of the triangle's third corner.
    pub v: f32,
}

/// Where the ray `origin + t·dir` meets the triangle, two-sided, for `t` strictly between
/// `t_min` and `t_max`; `None` when it misses, hits outside that range, or runs parallel to the
/// triangle's plane (a degenerate triangle is never hit). Points on the triangle's edges, and
/// within [`EDGE_TOLERANCE`] outside them (`u, v ≥ −ε`, `u + v ≤ 1 + ε`), count as hits, so that
/// triangles sharing an edge leave no seam.
pub fn ray_triangle(
    origin: Vec3,
    dir: Vec3,
    tri: &Triangle,
    t_min: f32,
    t_max: f32,
) -> Option<Hit> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    // Parallel (or degenerate): the determinant vanishes relative to the lengths involved.
    let scale = e1.length() * e2.length() * dir.length();
    if det.abs() <= 1e-9 * scale || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri[0];
    let u = s.dot(p) * inv;
    if !(-EDGE_TOLERANCE..=1.0 + EDGE_TOLERANCE).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < -EDGE_TOLERANCE || u + v > 1.0 + EDGE_TOLERANCE {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > t_min && t < t_max).then_some(Hit { t, u, v })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::test_rng::TestRng;

    #[test]
    fn rays_aimed_at_known_barycentrics_hit_there_and_rays_outside_miss() {
        let mut rng = TestRng(7);
        let mut hits = 0;
        for _ in 0..20_000 {
            let tri = [
                rng.point(-1.0, 1.0),
                rng.point(-1.0, 1.0),
                rng.point(-1.0, 1.0),
            ];
            let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
            if normal.length() < 0.05 {
                continue;
            }
            let (u, v) = (rng.range(-0.3, 1.1), rng.range(-0.3, 1.1));
            let target = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * v;
            let origin = rng.point(-3.0, 3.0);
            let dir = target - origin;
            // Skip grazing rays, whose answer is decided by rounding.
            if normal.normalize().dot(dir.normalize()).abs() < 0.05 {
                continue;
            }
            let inside = u >= 0.0 && v >= 0.0 && u + v <= 1.0;
            let margin = u.min(v).min(1.0 - u - v).abs();
            if margin < 1e-3 {
                continue;
            }
            match ray_triangle(origin, dir, &tri, 0.0, 2.0) {
                Some(hit) => {
                    assert!(inside, "hit outside: u {u} v {v}");
                    assert!((hit.t - 1.0).abs() < 1e-3, "{hit:?}");
                    assert!(
                        (hit.u - u).abs() < 1e-3 && (hit.v - v).abs() < 1e-3,
                        "{hit:?} {u} {v}"
                    );
                    hits += 1;
                }
                None => assert!(!inside, "missed inside: u {u} v {v}"),
            }
            // The open range excludes the hit itself when it is the end point.
            assert_eq!(ray_triangle(origin, dir, &tri, 0.0, 0.99), None);
        }
        assert!(hits > 3000, "{hits}");
    }

    /// Segments through random points of the diagonal two triangles share, from random origins
    /// on either side: each must be blocked by at least one of the two. Measured over the 18 593
    /// non-grazing segments: with no tolerance both triangles missed 1 367 (7.4 %), with 1e-6
    /// still 23, with [`EDGE_TOLERANCE`] = 1e-5 none.
    #[test]
    fn a_segment_through_a_shared_edge_is_blocked_by_one_of_its_triangles() {
        let mut rng = TestRng(11);
        let (mut both_missed, mut tested) = (0, 0);
        for _ in 0..20_000 {
            // A quad a, b, c, d split along its diagonal a–c.
            let (a, b, c) = (
                rng.point(-2.0, 2.0),
                rng.point(-2.0, 2.0),
                rng.point(-2.0, 2.0),
            );
            let d = a + c - b + rng.point(-0.2, 0.2);
            let (first, second) = ([a, b, c], [a, c, d]);
            let on_edge = a + (c - a) * rng.range(0.05, 0.95);
            let origin = rng.point(-4.0, 4.0);
            let end = origin + (on_edge - origin) * rng.range(1.1, 3.0);
            let dir = end - origin;
            // Skip grazing segments: rounding the point onto the edge is amplified by 1/cos.
            let grazing = |t: &Triangle| {
                let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                n.dot(dir.normalize()).abs() < 0.05
            };
            if grazing(&first) || grazing(&second) {
                continue;
            }
            tested += 1;
            let hit = |t: &Triangle| ray_triangle(origin, dir, t, 0.0, 1.0).is_some();
            if !hit(&first) && !hit(&second) {
                both_missed += 1;
            }
        }
        assert_eq!(
            both_missed, 0,
            "of {tested} segments through the shared edge"
        );
        eprintln!("{tested} segments through the shared edge, {both_missed} missed by both");
        assert!(tested > 15_000, "{tested}");
    }

    #[test]
    fn parallel_and_degenerate_never_hit() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        assert_eq!(
            ray_triangle(Vec3::new(0.2, 0.2, 0.0), Vec3::X, &tri, -1.0, 1.0),
            None
        );
        let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert_eq!(
            ray_triangle(Vec3::new(0.5, 0.0, 1.0), -Vec3::Z, &flat, 0.0, 9.0),
            None
        );
        // Both sides hit.
        let down = ray_triangle(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z, &tri, 0.0, 9.0).unwrap();
        let up = ray_triangle(Vec3::new(0.2, 0.2, -1.0), Vec3::Z, &tri, 0.0, 9.0).unwrap();
        assert!((down.t - 1.0).abs() < 1e-6 && (up.t - 1.0).abs() < 1e-6);
    }
}
