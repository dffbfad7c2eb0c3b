//! Exact CPU geometry for the indirect shadows: ray–triangle intersection (Möller & Trumbore,
//! JGT 1997), triangle–box overlap by the separating axis theorem (Akenine-Möller, JGT 2001),
//! voxel traversal of a uniform grid (Amanatides & Woo, Eurographics 1987), the binning of
//! triangles into that grid, and a bounding volume hierarchy for exact visibility.
//!
//! The grid and its traversal are the CPU definition of what the GPU blocker grid does
//! (Gruen, GPU Pro 2: blocker triangles binned into per-cell linked lists, rays marched
//! through the cells); the BVH is the exact visibility the references in
//! [`crate::reference::indirect`] use. Triangles are two-sided: a blocker blocks from either side.

mod bvh;
mod grid;
mod overlap;
mod triangle;

pub use bvh::Bvh;
pub use grid::{bin_triangles, grid_bounds, Grid};
pub use overlap::{segment_box_overlap, triangle_box_overlap};
pub use triangle::{ray_triangle, Hit, Triangle, EDGE_TOLERANCE};

use glam::Vec3;

/// An axis-aligned box, closed: it holds the points `min ≤ p ≤ max` per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box: `min = +∞`, `max = −∞`; growing it by a point gives that point.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The smallest box holding the triangle.
    pub fn of_triangle(t: &Triangle) -> Self {
        Aabb {
            min: t[0].min(t[1]).min(t[2]),
            max: t[0].max(t[1]).max(t[2]),
        }
    }

    /// The smallest box holding both.
    pub fn union(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The centre.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// True when `p` lies in the (closed) box.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// SplitMix64 (Steele, Lea & Flood): a small deterministic generator for the tests.
#[cfg(test)]
pub(crate) struct TestRng(pub u64);

#[cfg(test)]
impl TestRng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }

    /// A point uniform in the box `lo..hi` (per axis).
    pub fn point(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}
