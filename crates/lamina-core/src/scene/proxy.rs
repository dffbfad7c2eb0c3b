//! Blocker proxies: a simplified copy of each opaque mesh, under one triangle budget for the
//! whole scene, for the GI blocker grid to bin and the indirect shadow rays to test.
//!
//! The talk (Yang & McKee, SIGGRAPH 2010 Advances course, "indirect shadows") traced about
//! 6,000 blocker triangles a frame: the shadow rays only need a blocker's coarse shape, not the
//! detail the camera sees. A scene such as `mecha` has 838K triangles (516K of them opaque);
//! binning all of them into the grid every frame costs far more than the shadow they cast
//! needs. This module picks, per mesh, how many triangles it may keep ([`proxy_targets`]: the
//! budget split in proportion to triangle counts, each mesh at least [`MIN_PROXY_TRIANGLES`],
//! a mesh already under its share kept exact) and simplifies it with meshoptimizer's
//! edge-collapse simplifier (`meshopt::simplify`, Kapoulkine) on its positions alone.
//!
//! # Implementation details
//!
//! - Positions are welded (bit-identical positions become one vertex) before simplifying:
//!   a mesh split at its normal or UV seams would otherwise be a set of patches whose borders
//!   the simplifier keeps. The proxy's indices point into the mesh's own `positions` (the first
//!   vertex of each welded group), so a proxy is a subset of the mesh's vertices.
//! - The target error is the whole mesh's extent (1.0, relative), so the triangle target is
//!   what stops the simplifier. Where topology stops it first, the proxy keeps more triangles
//!   than its target; [`Proxies`] reports what it got.
//! - [`ProxyCache`] remembers each mesh's proxy by its place in the blocker list, a hash of its
//!   index list, its vertex count and its target. Positions are not in the key: a mesh that keeps
//!   its triangles and moves its vertices (the rigid parts of `mecha`, a skinned character) keeps
//!   its proxy's choice of vertices and takes their new positions, as a skinned proxy would,
//!   without being simplified again. A mesh whose index list changes is simplified again.

use crate::geometry::Triangle;
use crate::scene::mesh::Mesh;
use glam::Vec3;
use std::collections::HashMap;

/// The default blocker triangle budget of a scene (`blocker_budget`, `--blocker-budget`):
/// about the talk's 6,000 blocker triangles, rounded up to 8K.
pub const DEFAULT_BLOCKER_BUDGET: u32 = 8192;

/// The largest accepted blocker budget (50M triangles, 2.4 GB of blocker buffer): beyond it the
/// budget cannot mean anything but a typing error.
pub const MAX_BLOCKER_BUDGET: u32 = 50_000_000;

/// The fewest triangles a simplified mesh is asked to keep, whatever its share of the budget
/// (a mesh with fewer keeps them all). The budget can therefore be exceeded by at most this
/// much per mesh: see [`budget_bound`].
pub const MIN_PROXY_TRIANGLES: u32 = 12;

/// The most triangles the targets of `meshes` meshes under `budget` can sum to:
/// `budget + MIN_PROXY_TRIANGLES × meshes`.
pub fn budget_bound(budget: u32, meshes: usize) -> u64 {
    u64::from(budget) + u64::from(MIN_PROXY_TRIANGLES) * meshes as u64
}

/// The triangle target of each mesh, given each mesh's triangle count and the scene's budget.
///
/// A target equal to the mesh's count means "keep it exact". When the counts sum to at most
/// `budget` every mesh is exact. Otherwise the budget is shared in proportion to the counts,
/// water-filling: a mesh whose count is at most its share (or at most
/// [`MIN_PROXY_TRIANGLES`]) is kept exact and the rest of the budget is shared again among the
/// others, whose target is then `max(MIN_PROXY_TRIANGLES, ⌊rest × count / their total⌋)`. The
/// targets sum to at most [`budget_bound`]`(budget, counts.len())`.
pub fn proxy_targets(counts: &[u32], budget: u32) -> Vec<u32> {
    let total: u64 = counts.iter().map(|&c| u64::from(c)).sum();
    if total <= u64::from(budget) {
        return counts.to_vec();
    }
    let mut exact = vec![false; counts.len()];
    let mut rest = u64::from(budget);
    let share = |rest: u64, count: u32, open_total: u64| {
        // rest ≤ 50M and count < 2^32: the product fits in u128 comfortably, and in u64 too.
        (u128::from(rest) * u128::from(count) / u128::from(open_total.max(1))) as u64
    };
    loop {
        let open_total: u64 = counts
            .iter()
            .zip(&exact)
            .filter(|(_, &e)| !e)
            .map(|(&c, _)| u64::from(c))
            .sum();
        let mut changed = false;
        let mut spent = 0u64;
        for (i, &c) in counts.iter().enumerate() {
            if exact[i] {
                continue;
            }
            if u64::from(c) <= share(rest, c, open_total).max(u64::from(MIN_PROXY_TRIANGLES)) {
                exact[i] = true;
                spent += u64::from(c);
                changed = true;
            }
        }
        rest = rest.saturating_sub(spent);
        if !changed {
            return counts
                .iter()
                .zip(&exact)
                .map(|(&c, &e)| {
                    if e {
                        c
                    } else {
                        // Below c (else the mesh would be exact), so it fits in u32.
                        share(rest, c, open_total).max(u64::from(MIN_PROXY_TRIANGLES)) as u32
                    }
                })
                .collect();
        }
    }
}

/// Simplifies one mesh, given as `positions` and three `indices` per triangle, to about
/// `target` triangles. Returns the proxy's indices into `positions` (three per triangle) and
/// the simplifier's error relative to the mesh's extent (0 when kept exact).
///
/// Triangles with an index out of range are dropped first. A mesh with at most `target`
/// triangles is returned as it is. The simplifier may stop above `target` where the mesh's
/// topology does not allow more collapses.
pub fn simplify_mesh(positions: &[[f32; 3]], indices: &[u32], target: u32) -> (Vec<u32>, f32) {
    let valid: Vec<u32> = indices
        .chunks_exact(3)
        .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
        .flatten()
        .copied()
        .collect();
    if valid.len() / 3 <= target as usize {
        return (valid, 0.0);
    }
    // Weld bit-identical positions (−0 and +0 alike) into one vertex each.
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    let mut welded_positions: Vec<[f32; 3]> = Vec::new();
    let mut first_of: Vec<u32> = Vec::new();
    let mut remap = vec![u32::MAX; positions.len()];
    let welded: Vec<u32> = valid
        .iter()
        .map(|&i| {
            let slot = &mut remap[i as usize];
            if *slot == u32::MAX {
                let p = positions[i as usize].map(|x| x + 0.0);
                *slot = *weld.entry(p.map(f32::to_bits)).or_insert_with(|| {
                    welded_positions.push(p);
                    first_of.push(i);
                    (welded_positions.len() - 1) as u32
                });
            }
            *slot
        })
        .collect();
    let mut error = 0.0f32;
    let simplified = meshopt::simplify_decoder(
        &welded,
        &welded_positions,
        target as usize * 3,
        1.0,
        meshopt::SimplifyOptions::None,
        Some(&mut error),
    );
    let proxy = simplified.iter().map(|&w| first_of[w as usize]).collect();
    (proxy, error)
}

/// What became of one blocker mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshProxy {
    /// The mesh's triangles.
    pub source: u32,
    /// Its target ([`proxy_targets`]); equal to `source` when it is kept exact.
    pub target: u32,
    /// The proxy's triangles (above `target` where the simplifier could not reach it).
    pub triangles: u32,
    /// The simplifier's error relative to the mesh's extent; 0 when exact.
    pub error: f32,
}

impl MeshProxy {
    /// True when the mesh is kept as it is.
    pub fn is_exact(&self) -> bool {
        self.target >= self.source
    }
}

/// The blocker proxies of a list of meshes: their triangles in world space, mesh after mesh,
/// and what became of each mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Proxies {
    /// Every proxy's triangles, mesh after mesh in the meshes' order.
    pub triangles: Vec<Triangle>,
    /// One entry per mesh, in order.
    pub meshes: Vec<MeshProxy>,
}

impl Proxies {
    /// Triangles of the full meshes.
    pub fn source_triangles(&self) -> u64 {
        self.meshes.iter().map(|m| u64::from(m.source)).sum()
    }

    /// Triangles of the proxies (the length of [`Self::triangles`]).
    pub fn triangle_count(&self) -> u64 {
        self.triangles.len() as u64
    }

    /// The proxies' targets summed: at most [`budget_bound`] of the budget they were built for.
    pub fn target_triangles(&self) -> u64 {
        self.meshes.iter().map(|m| u64::from(m.target)).sum()
    }

    /// Meshes whose proxy kept more triangles than its target.
    pub fn over_target(&self) -> usize {
        self.meshes
            .iter()
            .filter(|m| m.triangles > m.target)
            .count()
    }
}

/// One remembered proxy.
#[derive(Clone, Debug)]
struct Entry {
    topology: u64,
    vertices: usize,
    target: u32,
    indices: Vec<u32>,
    error: f32,
}

/// Remembers each mesh's simplified indices between uploads, so that a scene uploaded again
/// every frame (an animated one) is not simplified again unless a mesh's triangles change (see
/// the module docs for the key).
#[derive(Clone, Debug, Default)]
pub struct ProxyCache {
    slots: Vec<Option<Entry>>,
    simplified: u64,
}

impl ProxyCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Meshes simplified by this cache since it was made (cache misses on meshes over their
    /// share; exact meshes are never simplified).
    pub fn simplifications(&self) -> u64 {
        self.simplified
    }

    /// The index list, into the mesh's own vertices, of the simplified proxy of the mesh at
    /// place `i` of the last [`Self::build`]; `None` where that mesh was kept exact.
    pub fn simplified_indices(&self, i: usize) -> Option<&[u32]> {
        self.slots.get(i)?.as_ref().map(|e| e.indices.as_slice())
    }

    /// The proxies of `meshes` under `budget`, simplifying only the meshes whose proxy is not
    /// remembered.
    pub fn build(&mut self, meshes: &[&Mesh], budget: u32) -> Proxies {
        let counts: Vec<u32> = meshes
            .iter()
            .map(|m| u32::try_from(m.indices.len() / 3).unwrap_or(u32::MAX))
            .collect();
        let targets = proxy_targets(&counts, budget);
        self.slots.resize(meshes.len(), None);
        let mut out = Proxies {
            triangles: Vec::new(),
            meshes: Vec::with_capacity(meshes.len()),
        };
        for (i, (mesh, (&source, &target))) in
            meshes.iter().zip(counts.iter().zip(&targets)).enumerate()
        {
            let before = out.triangles.len();
            let mut error = 0.0;
            if target >= source {
                self.slots[i] = None;
                push_triangles(&mut out.triangles, &mesh.positions, &mesh.indices);
            } else {
                let topology = topology_hash(&mesh.indices);
                let vertices = mesh.positions.len();
                let hit = self.slots[i].as_ref().is_some_and(|e| {
                    e.topology == topology && e.vertices == vertices && e.target == target
                });
                if !hit {
                    let (indices, err) = simplify_mesh(&mesh.positions, &mesh.indices, target);
                    self.simplified += 1;
                    self.slots[i] = Some(Entry {
                        topology,
                        vertices,
                        target,
                        indices,
                        error: err,
                    });
                }
                let entry = self.slots[i].as_ref().expect("just filled");
                error = entry.error;
                push_triangles(&mut out.triangles, &mesh.positions, &entry.indices);
            }
            out.meshes.push(MeshProxy {
                source,
                target,
                triangles: (out.triangles.len() - before) as u32,
                error,
            });
        }
        out
    }
}

/// The proxies of `meshes` under `budget`, without a cache.
pub fn blocker_proxies(meshes: &[&Mesh], budget: u32) -> Proxies {
    ProxyCache::new().build(meshes, budget)
}

/// Appends the triangles of `indices` over `positions` (those with an index out of range are
/// skipped), in order.
fn push_triangles(out: &mut Vec<Triangle>, positions: &[[f32; 3]], indices: &[u32]) {
    out.extend(indices.chunks_exact(3).filter_map(|t| {
        let corner = |i: u32| positions.get(i as usize).map(|&p| Vec3::from(p));
        Some([corner(t[0])?, corner(t[1])?, corner(t[2])?])
    }));
}

/// A cheap 64-bit hash of an index list (its length and every index), for the cache key.
fn topology_hash(indices: &[u32]) -> u64 {
    const K: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut h = (indices.len() as u64).wrapping_mul(K);
    let mut pairs = indices.chunks_exact(2);
    for p in &mut pairs {
        let word = u64::from(p[0]) | (u64::from(p[1]) << 32);
        h = (h.rotate_left(5) ^ word).wrapping_mul(K);
    }
    for &i in pairs.remainder() {
        h = (h.rotate_left(5) ^ u64::from(i)).wrapping_mul(K);
    }
    h ^ (h >> 29)
}

#[cfg(test)]
mod tests;
