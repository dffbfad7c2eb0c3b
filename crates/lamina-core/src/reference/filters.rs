//! Transparent triangles as filters on light, for R2 ([`super::one_bounce`]).
//!
//! Light that crosses a transparent layer keeps what the camera sees through it: the slope of
//! the layer's blend mode, [`crate::scene::BlendMode::transmittance`] (over `1 − α`, multiply `1 − α + α·c`
//! per channel, additive 1; `docs/linked-list-oit.md`). A segment through several layers keeps
//! the product of theirs, which does not depend on their order. [`Filters::along`] is that
//! product, exactly, over every transparent triangle the open segment meets (a [`Bvh`] of
//! them, [`Bvh::segment_hits`]).
//!
//! # Implementation details
//!
//! - The filters are the triangles of the meshes [`Mesh::is_transparent`] calls transparent,
//!   except additive ones (they pass all the light) and those whose transmittance is 1 in
//!   every channel. Each triangle carries its mesh's base colour and alpha (textures and vertex
//!   colours are ignored, as R2 ignores them for albedo).
//! - A segment that crosses a shared edge of two triangles within the edge tolerance of
//!   [`crate::geometry::ray_triangle`] counts both: a set of measure zero.

use super::indirect::triangles_of;
use crate::geometry::Bvh;
use crate::scene::{Mesh, Scene};
use glam::Vec3;

/// True when `mesh` filters light ([`Mesh::filter_transmittance`]).
fn filters_light(mesh: &Mesh) -> bool {
    mesh.filter_transmittance().is_some()
}

/// The transmittance of one layer of a filtering `mesh`.
fn transmittance(mesh: &Mesh) -> Vec3 {
    mesh.filter_transmittance().map_or(Vec3::ONE, Vec3::from)
}

/// The scene's light filters: its transparent triangles and their transmittances.
pub struct Filters {
    bvh: Bvh,
    transmittance: Vec<Vec3>,
}

impl Filters {
    /// The filters of `scene`'s transparent meshes (see the [module docs](self)).
    pub fn new(scene: &Scene) -> Self {
        let (triangles, owners) = triangles_of(scene, filters_light);
        let transmittance = owners
            .iter()
            .map(|&(m, _)| transmittance(&scene.meshes[m as usize]))
            .collect();
        Self {
            bvh: Bvh::new(triangles),
            transmittance,
        }
    }

    /// True when the scene has no filter: [`Self::along`] is 1 everywhere.
    pub fn is_empty(&self) -> bool {
        self.transmittance.is_empty()
    }

    /// The fraction of light, per channel, that the open segment from `a` to `b` keeps: the
    /// product of the transmittances of every filter triangle it meets.
    pub fn along(&self, a: Vec3, b: Vec3) -> Vec3 {
        let mut t = Vec3::ONE;
        if !self.is_empty() {
            self.bvh
                .segment_hits(a, b, |k| t *= self.transmittance[k as usize]);
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::parallelogram;
    use crate::scene::{AlphaMode, BlendMode, Material};

    fn pane(y: f32, blend: BlendMode, rgba: [f32; 4]) -> Mesh {
        let mut material = Material::with_alpha([rgba[0], rgba[1], rgba[2]], rgba[3]);
        material.alpha_mode = AlphaMode::Blend;
        material.blend = blend;
        parallelogram(
            "pane",
            [-1.0, y, -1.0],
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 2.0],
            material,
        )
    }

    #[test]
    fn the_transmittance_is_the_slope_of_the_blend() {
        // C = a + b·C_behind: b = blend(f, 1) − blend(f, 0), for every mode.
        let fragments = [
            [1.0, 0.2, 0.2, 0.9],
            [0.3, 0.6, 0.9, 0.5],
            [0.0, 0.0, 0.0, 1.0],
            [0.7, 0.1, 0.4, 0.0],
        ];
        for mode in BlendMode::ALL {
            for f in fragments {
                let (one, zero) = (mode.blend(f, [1.0; 3]), mode.blend(f, [0.0; 3]));
                let t = mode.transmittance(f);
                for k in 0..3 {
                    assert!((t[k] - (one[k] - zero[k])).abs() < 1e-6, "{mode} {f:?}");
                }
            }
        }
        assert_eq!(
            BlendMode::Over.transmittance([0.3, 0.3, 0.3, 0.5]),
            [0.5; 3]
        );
        let red = BlendMode::Multiply.transmittance([1.0, 0.2, 0.2, 0.9]);
        assert!((Vec3::from(red) - Vec3::new(1.0, 0.28, 0.28)).length() < 1e-6);
    }

    #[test]
    fn a_segment_keeps_the_product_of_the_panes_it_crosses() {
        let over = pane(1.0, BlendMode::Over, [0.3, 0.3, 0.3, 0.5]);
        let red = pane(2.0, BlendMode::Multiply, [1.0, 0.2, 0.2, 0.9]);
        let glow = pane(3.0, BlendMode::Additive, [1.0, 1.0, 1.0, 1.0]);
        let mut scene = crate::reference::test_support::scene_of(vec![over, red, glow], vec![]);
        let product = Vec3::new(0.5, 0.5 * 0.28, 0.5 * 0.28);
        let f = Filters::new(&scene);
        let (below, above) = (Vec3::new(0.1, 0.0, 0.2), Vec3::new(-0.2, 4.0, 0.1));
        assert!((f.along(below, above) - product).length() < 1e-6);
        assert!((f.along(above, below) - product).length() < 1e-6);
        // Between the panes: only the one crossed; beside them: nothing.
        let between = Vec3::new(0.0, 1.5, 0.0);
        assert!((f.along(below, between) - Vec3::splat(0.5)).length() < 1e-6);
        assert_eq!(
            f.along(Vec3::new(5.0, 0.0, 0.0), Vec3::new(5.0, 4.0, 0.0)),
            Vec3::ONE
        );
        // Either draw order: the same product.
        scene.meshes.reverse();
        let f = Filters::new(&scene);
        assert!((f.along(below, above) - product).length() < 1e-6);
        // Opaque and additive meshes filter nothing.
        scene
            .meshes
            .retain(|m| m.material.blend == BlendMode::Additive);
        assert!(Filters::new(&scene).is_empty());
    }
}
