//! Tessellation of Newell's teapot patches.
//!
//! # Implementation details
//!
//! Each bicubic Bézier patch `P(u, v) = Σᵢ Σⱼ Bᵢ(u) Bⱼ(v) Pᵢⱼ` (row `i` of the 4×4 control net
//! indexed by `u`, column `j` by `v`) is sampled on an `(n + 1) × (n + 1)` grid. Normals come from
//! the analytic partial derivatives, `∂P/∂v × ∂P/∂u`, which points out of the teapot for every
//! patch of the data set. Where that cross product vanishes (the lid knob and the bottom collapse a
//! whole boundary row of control points into one point) the normal is taken a small step inside
//! the patch, which is the limit of the normal at the pole. Triangles whose corners coincide are
//! dropped, so a collapsed row yields `n` fewer triangles (and at `n = 1` the two spout-tip
//! patches, whose four corners are collinear, vanish entirely).

use crate::scene::mesh::{smooth_normals, Material, Mesh};
use crate::scene::procedural::teapot_data::{CONTROL_POINTS, PATCHES};
use glam::Vec3;

/// Bernstein basis of degree 3 at `t`, and its derivative.
fn bernstein(t: f32) -> ([f32; 4], [f32; 4]) {
    let s = 1.0 - t;
    let b = [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t];
    let d = [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ];
    (b, d)
}

/// Control points of one patch, converted from the data's Z-up to Lamina's Y-up:
/// `(x, y, z) ↦ (x, z, −y)`, a proper rotation, so orientation is kept.
fn patch_points(patch: &[u16; 16]) -> [Vec3; 16] {
    let mut out = [Vec3::ZERO; 16];
    for (dst, &index) in out.iter_mut().zip(patch) {
        // The data is 1-based; `index - 1` is always in range for the fixed data set.
        let [x, y, z] = CONTROL_POINTS[usize::from(index) - 1];
        *dst = Vec3::new(x, z, -y);
    }
    out
}

/// Position and the two partial derivatives of a patch at `(u, v)`.
fn evaluate(points: &[Vec3; 16], u: f32, v: f32) -> (Vec3, Vec3, Vec3) {
    let (bu, du) = bernstein(u);
    let (bv, dv) = bernstein(v);
    let (mut p, mut pu, mut pv) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
    for i in 0..4 {
        for j in 0..4 {
            let c = points[i * 4 + j];
            p += c * (bu[i] * bv[j]);
            pu += c * (du[i] * bv[j]);
            pv += c * (bu[i] * dv[j]);
        }
    }
    (p, pu, pv)
}

/// The outward unit normal at `(u, v)`, or `None` where the patch is degenerate there. At a
/// pinched edge one derivative is rounding noise (about 1e-6), so the threshold is well above it.
fn normal_at(points: &[Vec3; 16], u: f32, v: f32) -> Option<Vec3> {
    let (_, pu, pv) = evaluate(points, u, v);
    let n = pv.cross(pu);
    (n.length_squared() > 1e-10).then(|| n.normalize())
}

/// Tessellates the teapot; see [`super::teapot`] for the contract.
pub(super) fn tessellate(subdivisions: u32, material: Material) -> Mesh {
    let n = subdivisions.clamp(1, 64) as usize;
    let per_patch = (n + 1) * (n + 1);
    let mut positions = Vec::with_capacity(PATCHES.len() * per_patch);
    let mut normals: Vec<Option<Vec3>> = Vec::with_capacity(PATCHES.len() * per_patch);
    let mut uvs = Vec::with_capacity(PATCHES.len() * per_patch);
    let mut indices = Vec::with_capacity(PATCHES.len() * n * n * 6);
    // A step inside the patch, used where the analytic normal vanishes.
    let eps = 1e-2;
    for patch in &PATCHES {
        let points = patch_points(patch);
        let base = positions.len() as u32;
        for a in 0..=n {
            let u = a as f32 / n as f32;
            for b in 0..=n {
                let v = b as f32 / n as f32;
                let (p, _, _) = evaluate(&points, u, v);
                let normal = normal_at(&points, u, v).or_else(|| {
                    normal_at(&points, u.clamp(eps, 1.0 - eps), v.clamp(eps, 1.0 - eps))
                });
                positions.push(p);
                normals.push(normal);
                uvs.push([v, u]);
            }
        }
        let at = |a: usize, b: usize| base + (a * (n + 1) + b) as u32;
        for a in 0..n {
            for b in 0..n {
                let quad = [at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)];
                // With the normal ∂P/∂v × ∂P/∂u, the order (a,b) → (a,b+1) → (a+1,b+1) is
                // counter-clockwise seen from outside.
                for tri in [[quad[0], quad[3], quad[2]], [quad[0], quad[2], quad[1]]] {
                    let [p0, p1, p2] = tri.map(|i| positions[i as usize]);
                    // A pinched edge evaluates to the same point up to rounding (~1e-7), while
                    // real edges are longer than 1e-4 even at 64 subdivisions.
                    let shortest = (p1 - p0)
                        .length()
                        .min((p2 - p1).length())
                        .min((p0 - p2).length());
                    let area2 = (p1 - p0).cross(p2 - p0).length();
                    if shortest > 1e-5 && area2 > 1e-9 {
                        indices.extend_from_slice(&tri);
                    }
                }
            }
        }
    }
    // Centre the bounding box on the vertical axis and stand the teapot on y = 0.
    let (min, max) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let shift = Vec3::new(-(min.x + max.x) * 0.5, -min.y, -(min.z + max.z) * 0.5);
    let positions: Vec<[f32; 3]> = positions.into_iter().map(|p| (p + shift).into()).collect();
    // Any normal still missing (none for the real data) comes from the neighbouring triangles.
    let fallback = if normals.iter().any(Option::is_none) {
        smooth_normals(&positions, &indices)
    } else {
        Vec::new()
    };
    let normals = normals
        .into_iter()
        .enumerate()
        .map(|(i, n)| match n {
            Some(n) => n.into(),
            None => fallback.get(i).copied().unwrap_or([0.0, 1.0, 0.0]),
        })
        .collect();
    Mesh {
        name: "teapot".to_owned(),
        positions,
        normals,
        uvs,
        indices,
        material,
        colors: Vec::new(),
    }
}
