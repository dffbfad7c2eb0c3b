//! Exact CPU geometry for the indirect shadows: ray–triangle intersection (Möller & Trumbore,
//! JGT 1997), triangle–box overlap by the separating axis theorem (Akenine-Möller, JGT 2001),
//! voxel traversal of a uniform grid (Amanatides & Woo, Eurographics 1987), the binning of
//! triangles into that grid, and a bounding volume hierarchy for exact visibility.
//!
//! The grid and its traversal are the CPU definition of what the GPU blocker grid does
//! (Gruen, GPU Pro 2: blocker triangles binned into per-cell linked lists, rays marched
//! through the cells); the BVH is the exact visibility the references in
//! [`crate::reference::indirect`] use. Triangles are two-sided: a blocker blocks from either side.

mod aabb;
mod bvh;
mod grid;
mod overlap;
#[cfg(test)]
mod test_rng;
mod triangle;

pub use aabb::Aabb;
pub use bvh::Bvh;
pub use grid::{bin_triangles, grid_bounds, Grid};
pub use overlap::{segment_box_overlap, triangle_box_overlap};
pub use triangle::{ray_triangle, Hit, Triangle, EDGE_TOLERANCE};
