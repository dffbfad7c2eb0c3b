//! A uniform `G × G × G` grid over a box, the binning of triangles into its cells, and the
//! traversal of a segment through it (Amanatides & Woo, "A Fast Voxel Traversal Algorithm for
//! Ray Tracing", Eurographics 1987).
//!
//! This is the CPU definition of the GPU blocker grid (Gruen, GPU Pro 2): [`grid_bounds`] fits
//! the grid to the frame's blocker triangles, [`bin_triangles`] puts each triangle into every
//! cell its closed box overlaps ([`triangle_box_overlap`]), and [`Grid::traverse`] visits the
//! cells a segment passes through.
//!
//! # Implementation details
//!
//! Cells are half open, `plane(i) ≤ x < plane(i + 1)` per axis, except the last, which is
//! closed at the grid's far face; so every point of the grid lies in exactly one cell, and the
//! cells a segment passes through are those holding at least one of its points. A segment that
//! runs along a cell face is in the cells above that face; one through an edge or a corner
//! visits only the cells its points lie in. Triangles are binned into closed cells, so a
//! triangle that meets a segment shares at least one cell with it: the traversal is
//! conservative for blocker tests.
//!
//! The traversal works in the segment's parameter `t`: the crossing of plane `j` on axis `k` is
//! `s_k(j) = (plane_k(j) − a_k) / d_k`, computed afresh (not accumulated), so
//! [`Grid::segment_in_cell`], the brute-force test of one cell, makes exactly the same
//! comparisons. When crossings of several axes coincide, the axes moving in +direction step
//! first (their new cell starts at the crossing), then those moving in −direction (theirs starts
//! just after it).

use crate::geometry::aabb::Aabb;
use crate::geometry::overlap::triangle_box_overlap;
use crate::geometry::triangle::Triangle;
use glam::Vec3;

/// A uniform grid of `resolution³` cells over the box `min..max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
    /// Cells per axis, `G`.
    pub resolution: u32,
}

/// The bounds `(min, max)` of the triangles with finite corners, padded on every side by 1e-3
/// of their diagonal (1e-3 world units when the triangles are all one point), or `None` when
/// there are none: the blocker grid's bounds for a frame.
pub fn grid_bounds(triangles: &[Triangle]) -> Option<(Vec3, Vec3)> {
    let b = triangles
        .iter()
        .filter(|t| t.iter().all(|p| p.is_finite()))
        .map(Aabb::of_triangle)
        .fold(Aabb::EMPTY, Aabb::union);
    if !b.min.cmple(b.max).all() {
        return None;
    }
    let diagonal = (b.max - b.min).length();
    let pad = if diagonal > 0.0 {
        diagonal * 1e-3
    } else {
        1e-3
    };
    Some((b.min - Vec3::splat(pad), b.max + Vec3::splat(pad)))
}

/// Every cell's triangles: entry `grid.cell_index(c)` lists, in increasing order, the indices
/// of the triangles whose closed box overlap cell `c` ([`triangle_box_overlap`]). Triangles
/// outside the grid, or with non-finite corners, are in no cell.
pub fn bin_triangles(triangles: &[Triangle], grid: &Grid) -> Vec<Vec<u32>> {
    let g = grid.resolution as usize;
    let mut cells = vec![Vec::new(); g * g * g];
    for (index, tri) in triangles.iter().enumerate() {
        if !tri.iter().all(|p| p.is_finite()) {
            continue;
        }
        let b = Aabb::of_triangle(tri);
        // One cell of slack on each side: the SAT decides, the range only has to cover.
        let last = grid.resolution as i64 - 1;
        let lo = grid.locate_point(b.min).map(|i| (i - 1).clamp(0, last));
        let hi = grid.locate_point(b.max).map(|i| (i + 1).clamp(0, last));
        if (0..3).any(|k| hi[k] < lo[k]) {
            continue;
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let cell = [x as u32, y as u32, z as u32];
                    if triangle_box_overlap(tri, &grid.cell_box(cell)) {
                        cells[grid.cell_index(cell)].push(index as u32);
                    }
                }
            }
        }
    }
    cells
}

impl Grid {
    /// A grid of `resolution³` cells over `min..max` (a resolution of 0 is taken as 1).
    pub fn new(min: Vec3, max: Vec3, resolution: u32) -> Self {
        Self {
            min,
            max,
            resolution: resolution.max(1),
        }
    }

    /// The position of plane `j` (0..=G) on `axis`: `min + j·(max − min)/G`, exactly `max` for
    /// `j = G`.
    pub fn plane(&self, axis: usize, j: i64) -> f32 {
        if j >= self.resolution as i64 {
            return self.max[axis];
        }
        let cell = (self.max[axis] - self.min[axis]) / self.resolution as f32;
        self.min[axis] + j as f32 * cell
    }

    /// The closed box of a cell.
    pub fn cell_box(&self, cell: [u32; 3]) -> Aabb {
        let corner = |off: i64| {
            Vec3::from(std::array::from_fn::<f32, 3, _>(|k| {
                self.plane(k, cell[k] as i64 + off)
            }))
        };
        Aabb {
            min: corner(0),
            max: corner(1),
        }
    }

    /// The cell's index in [`bin_triangles`]' list: `x + G·(y + G·z)`.
    pub fn cell_index(&self, cell: [u32; 3]) -> usize {
        let g = self.resolution as usize;
        cell[0] as usize + g * (cell[1] as usize + g * cell[2] as usize)
    }

    /// Per axis, the largest `i` with `p ≥ plane(i)` (−1 below the grid, `G` at or past its far
    /// face).
    fn locate_point(&self, p: Vec3) -> [i64; 3] {
        std::array::from_fn(|k| self.largest(|i| p[k] >= self.plane(k, i), self.estimate(k, p[k])))
    }

    /// A first guess of the cell holding coordinate `x` on `axis`.
    fn estimate(&self, axis: usize, x: f32) -> i64 {
        let extent = self.max[axis] - self.min[axis];
        let f = (x - self.min[axis]) / extent * self.resolution as f32;
        if f.is_finite() {
            (f.floor() as i64).clamp(-1, self.resolution as i64)
        } else {
            0
        }
    }

    /// The largest `i` in −1..=G for which `holds(i)` is true, given that `holds` is true up to
    /// some index and false after it (and `holds(−1)` is taken as true), starting from a guess.
    fn largest(&self, holds: impl Fn(i64) -> bool, guess: i64) -> i64 {
        let g = self.resolution as i64;
        let mut i = guess.clamp(-1, g);
        while i >= 0 && !holds(i) {
            i -= 1;
        }
        while i < g && holds(i + 1) {
            i += 1;
        }
        i
    }

    /// True when the closed segment `a..b` has a point in the (half-open) cell: the brute-force
    /// reference for [`Grid::traverse`], one cell at a time.
    pub fn segment_in_cell(&self, a: Vec3, b: Vec3, cell: [u32; 3]) -> bool {
        let d = b - a;
        let last = self.resolution - 1;
        // The interval of t in the cell, with which ends are closed.
        let (mut lo, mut lo_closed, mut hi, mut hi_closed) = (0.0f32, true, 1.0f32, true);
        for k in 0..3 {
            let i = cell[k] as i64;
            let below = self.plane(k, i);
            let above = self.plane(k, i + 1);
            let closed_top = cell[k] == last;
            if d[k] == 0.0 {
                let inside = a[k] >= below && (a[k] < above || (closed_top && a[k] <= above));
                if !inside {
                    return false;
                }
                continue;
            }
            let s0 = (below - a[k]) / d[k];
            let s1 = (above - a[k]) / d[k];
            // x ≥ below is closed; x < above is open except on the last cell.
            let (l, l_closed, h, h_closed) = if d[k] > 0.0 {
                (s0, true, s1, closed_top)
            } else {
                (s1, closed_top, s0, true)
            };
            if l > lo || (l == lo && !l_closed) {
                lo = l;
                lo_closed = l_closed;
            }
            if h < hi || (h == hi && !h_closed) {
                hi = h;
                hi_closed = h_closed;
            }
        }
        lo < hi || (lo == hi && lo_closed && hi_closed)
    }

    /// Visits, in order along the segment, every cell that the closed segment `a..b` has a
    /// point in, until `visit` returns `false`. A 3D DDA (Amanatides & Woo); see the
    /// module docs (`grid.rs`) for how faces, edges and corners are decided.
    pub fn traverse(&self, a: Vec3, b: Vec3, mut visit: impl FnMut([u32; 3]) -> bool) {
        let g = self.resolution as i64;
        let d = b - a;
        if !(a.is_finite() && b.is_finite()) {
            return;
        }
        let s = |k: usize, j: i64| (self.plane(k, j) - a[k]) / d[k];
        // The part of the segment inside the grid.
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for k in 0..3 {
            if d[k] == 0.0 {
                if a[k] < self.min[k] || a[k] > self.max[k] {
                    return;
                }
            } else {
                let (s0, s1) = (s(k, 0), s(k, g));
                lo = lo.max(s0.min(s1));
                hi = hi.min(s0.max(s1));
            }
        }
        if lo > hi {
            return;
        }
        // The cell at t = lo, per axis: the largest i with x(lo) ≥ plane(i), in t.
        let mut cell = [0i64; 3];
        for k in 0..3 {
            let guess = self.estimate(k, a[k] + d[k] * lo);
            cell[k] = if d[k] == 0.0 {
                self.largest(|i| a[k] >= self.plane(k, i), guess)
            } else if d[k] > 0.0 {
                self.largest(|i| s(k, i) <= lo, guess)
            } else {
                self.largest(|i| lo <= s(k, i), guess)
            }
            .clamp(0, g - 1);
        }
        let as_cell = |c: [i64; 3]| c.map(|x| x as u32);
        if !visit(as_cell(cell)) {
            return;
        }
        loop {
            // Each axis's next crossing: +direction into cell i+1 at s(i+1) (up to hi);
            // −direction out of cell i just after s(i) (before hi).
            let next = |k: usize, c: i64| -> Option<f32> {
                if d[k] > 0.0 && c + 1 < g {
                    Some(s(k, c + 1)).filter(|&t| t <= hi)
                } else if d[k] < 0.0 && c >= 1 {
                    Some(s(k, c)).filter(|&t| t < hi)
                } else {
                    None
                }
            };
            let events: [Option<f32>; 3] = std::array::from_fn(|k| next(k, cell[k]));
            let Some(t) = events.iter().flatten().copied().reduce(f32::min) else {
                return;
            };
            let at_t = |k: usize| events[k] == Some(t);
            let forward = (0..3).any(|k| at_t(k) && d[k] > 0.0);
            for k in 0..3 {
                if !at_t(k) {
                    continue;
                }
                if forward && d[k] > 0.0 {
                    // The largest i with s(i) ≤ t (skips cells of zero extent in t).
                    cell[k] = self.largest(|i| s(k, i) <= t, cell[k] + 1).min(g - 1);
                } else if !forward && d[k] < 0.0 {
                    // The largest i with s(i) > t.
                    cell[k] = self.largest(|i| s(k, i) > t, cell[k] - 1).max(0);
                }
            }
            if !visit(as_cell(cell)) {
                return;
            }
        }
    }

    /// The cells [`Grid::traverse`] visits, in order.
    pub fn cells_on_segment(&self, a: Vec3, b: Vec3) -> Vec<[u32; 3]> {
        let mut cells = Vec::new();
        self.traverse(a, b, |c| {
            cells.push(c);
            true
        });
        cells
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlap::segment_box_overlap;
    use crate::geometry::overlap::tests::clipped_inside;
    use crate::geometry::test_rng::TestRng;
    use std::collections::BTreeSet;

    fn brute(grid: &Grid, a: Vec3, b: Vec3) -> BTreeSet<[u32; 3]> {
        let g = grid.resolution;
        let mut set = BTreeSet::new();
        for z in 0..g {
            for y in 0..g {
                for x in 0..g {
                    if grid.segment_in_cell(a, b, [x, y, z]) {
                        set.insert([x, y, z]);
                    }
                }
            }
        }
        set
    }

    fn check(grid: &Grid, a: Vec3, b: Vec3) -> usize {
        let walked = grid.cells_on_segment(a, b);
        let set: BTreeSet<_> = walked.iter().copied().collect();
        assert_eq!(
            set.len(),
            walked.len(),
            "a cell visited twice: {a} {b} {walked:?}"
        );
        assert_eq!(set, brute(grid, a, b), "segment {a} → {b}");
        // Consecutive cells are neighbours (one step on one or more axes).
        for w in walked.windows(2) {
            let step: Vec<i64> = (0..3).map(|k| w[1][k] as i64 - w[0][k] as i64).collect();
            assert!(step.iter().all(|s| s.abs() <= 1), "{walked:?}");
        }
        // Independently: every cell visited touches the segment (closed slab test), and every
        // sample point of the segment inside the grid lies in a visited cell.
        for &c in &walked {
            assert!(segment_box_overlap(a, b, &grid.cell_box(c)), "{c:?}");
        }
        let whole = Aabb {
            min: grid.min,
            max: grid.max,
        };
        let near_plane = |p: Vec3| {
            (0..3).any(|k| {
                let cell = (grid.max[k] - grid.min[k]) / grid.resolution as f32;
                let f = (p[k] - grid.min[k]) / cell;
                (f - f.round()).abs() < 1e-3
            })
        };
        for i in 0..=200 {
            let p = a.lerp(b, i as f32 / 200.0);
            // Points within rounding of a plane may land on either side of it.
            if whole.contains(p) && !near_plane(p) {
                let c = grid
                    .locate_point(p)
                    .map(|x| x.clamp(0, grid.resolution as i64 - 1) as u32);
                assert!(set.contains(&c), "point {p} in {c:?} missed by {a} → {b}");
            }
        }
        walked.len()
    }

    #[test]
    fn traversal_visits_exactly_the_cells_of_the_brute_force_test() {
        let mut rng = TestRng(3);
        let grid = Grid::new(Vec3::new(-1.0, -0.5, 0.0), Vec3::new(2.0, 1.5, 1.0), 8);
        let mut visited = 0;
        for i in 0..3000 {
            let (mut a, mut b) = (rng.point(-1.5, 2.5), rng.point(-1.5, 2.5));
            match i % 6 {
                // Axis-aligned along one, two axes.
                1 => b = Vec3::new(b.x, a.y, a.z),
                2 => b = Vec3::new(a.x, b.y, a.z),
                3 => b = Vec3::new(a.x, a.y, b.z),
                // Short segments inside one or two cells.
                4 => b = a + (b - a) * 0.05,
                _ => {}
            }
            if i % 50 == 0 {
                a = b;
            }
            visited += check(&grid, a, b);
        }
        assert!(visited > 4000, "{visited}");
    }

    #[test]
    fn traversal_through_faces_edges_and_corners() {
        // Integer planes, so every crossing below is exact.
        let grid = Grid::new(Vec3::ZERO, Vec3::splat(4.0), 4);
        let mut rng = TestRng(9);
        let lattice = |rng: &mut TestRng| {
            // Coordinates on planes, on half-planes, and beyond the grid.
            Vec3::from(std::array::from_fn::<f32, 3, _>(|_| {
                (rng.next_u64() % 13) as f32 * 0.5 - 1.0
            }))
        };
        for _ in 0..4000 {
            let (a, b) = (lattice(&mut rng), lattice(&mut rng));
            check(&grid, a, b);
        }
        // A diagonal through the corners of cells: only the cells on the diagonal.
        let cells = grid.cells_on_segment(Vec3::ZERO, Vec3::splat(4.0));
        assert_eq!(cells, (0..4).map(|i| [i, i, i]).collect::<Vec<_>>());
        // The same diagonal backwards: the same cells, reversed.
        let back = grid.cells_on_segment(Vec3::splat(4.0), Vec3::ZERO);
        assert_eq!(back, (0..4).rev().map(|i| [i, i, i]).collect::<Vec<_>>());
        // Along a face: the cells above it.
        let face = grid.cells_on_segment(Vec3::new(0.5, 2.0, 1.5), Vec3::new(3.5, 2.0, 1.5));
        assert_eq!(face, (0..4).map(|i| [i, 2, 1]).collect::<Vec<_>>());
        // Outside: nothing.
        assert!(grid
            .cells_on_segment(Vec3::splat(-1.0), Vec3::new(5.0, -1.0, -1.0))
            .is_empty());
    }

    #[test]
    fn bins_hold_every_overlap_and_nothing_else() {
        let mut rng = TestRng(21);
        let triangles: Vec<Triangle> = (0..300)
            .map(|i| {
                let c = rng.point(-1.0, 1.0);
                let size = [0.02, 0.2, 1.0][i % 3];
                [0; 3].map(|_| c + rng.point(-1.0, 1.0) * size)
            })
            .collect();
        let (min, max) = grid_bounds(&triangles).unwrap();
        let grid = Grid::new(min, max, 6);
        let cells = bin_triangles(&triangles, &grid);
        let mut pairs = 0;
        for z in 0..6 {
            for y in 0..6 {
                for x in 0..6 {
                    let c = [x, y, z];
                    let cell_box = grid.cell_box(c);
                    let expected: Vec<u32> = (0..triangles.len() as u32)
                        .filter(|&t| !clipped_inside(&triangles[t as usize], &cell_box).is_empty())
                        .collect();
                    assert_eq!(cells[grid.cell_index(c)], expected, "cell {c:?}");
                    pairs += expected.len();
                }
            }
        }
        assert!(pairs > triangles.len(), "{pairs}");
        // Every triangle is in at least one cell: the padded bounds hold them all.
        for t in 0..triangles.len() as u32 {
            assert!(cells.iter().any(|c| c.contains(&t)), "triangle {t}");
        }
    }

    #[test]
    fn grid_bounds_pad_by_a_thousandth_of_the_diagonal() {
        let tri = [
            Vec3::ZERO,
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(0.0, 4.0, 0.0),
        ];
        let (min, max) = grid_bounds(&[tri]).unwrap();
        assert!((min - Vec3::splat(-5e-3)).length() < 1e-6, "{min}");
        assert!(
            (max - Vec3::new(3.005, 4.005, 0.005)).length() < 1e-6,
            "{max}"
        );
        assert_eq!(grid_bounds(&[]), None);
        assert_eq!(grid_bounds(&[[Vec3::NAN; 3]]), None);
    }
}
