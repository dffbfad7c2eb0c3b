//! `thin-wall`: the light-leak test of indirect shadows. A bright orange wall stands at the
//! floor's −X edge; a thin black plate (5 mm thick) stands parallel to it one unit away and
//! divides the floor in two. A directional light from high above on the +X side lights the
//! wall over the plate's top and the floor directly.
//!
//! Geometry (world units, +Y up):
//! - floor `x, z ∈ [−2, 2]`, `y = 0`, white;
//! - wall `x = −2`, `y ∈ [0, 1.2]`, `z ∈ [−2, 2]`, facing +X, orange;
//! - plate `x ∈ [−1.0025, −0.9975]`, `y ∈ [0, 1.5]`, `z ∈ [−2, 2]`, black (albedo 0, so it
//!   reflects nothing);
//! - light travelling `(−0.3, −1, 0)`: it passes over the plate to the whole wall.
//!
//! **Behind the plate** is the floor with `x > −1` ([`THIN_WALL_SHADOW_BOX`]): every segment
//! from a point there to a point of the wall crosses the plane `x = −1` at a height below 1.2
//! and at a `z` within the plate's, so the plate hides the whole wall from it. The floor cannot
//! light itself (its VPLs lie in its plane) and the plate is black, so the exact one-bounce
//! light there is zero: whatever indirect light an estimator puts there is leak.

use crate::gi::{GiMode, GiSettings};
use crate::reference::indirect::cpu_receivers;
use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::{Material, Mesh};
use crate::scene::procedural::shapes::{cube, quad};
use crate::scene::world::{Scene, DEFAULT_BACKGROUND};
use glam::Mat4;

/// The world-space box `(min, max)` of the floor behind the plate, 2 cm clear of it: see the
/// module docs (`thin_wall.rs`).
pub const THIN_WALL_SHADOW_BOX: ([f32; 3], [f32; 3]) = ([-0.98, -1e-3, -2.0], [2.0, 1e-3, 2.0]);

/// The `thin-wall` scene (see the module docs (`thin_wall.rs`)), with GI on (mode shadowed).
pub fn thin_wall() -> Scene {
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8; 3], 1.0));
    floor.transform_by(&Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    floor.name = "thin-wall floor".into();
    // A quad facing +Z, turned to face +X, scaled to 1.2 × 4 and moved to x = −2.
    let mut wall = quad([0.0; 3], 0.5, Material::with_alpha([1.0, 0.55, 0.1], 1.0));
    wall.transform_by(
        &(Mat4::from_translation([-2.0, 0.6, 0.0].into())
            * Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2)
            * Mat4::from_scale([4.0, 1.2, 1.0].into())),
    );
    wall.name = "thin-wall wall".into();
    let mut plate: Mesh = cube([0.0; 3], 0.5, Material::with_alpha([0.0; 3], 1.0));
    plate.transform([-1.0, 0.75, 0.0], [0.005, 1.5, 4.0], 0.0);
    plate.name = "thin-wall plate".into();
    Scene {
        camera: Camera {
            eye: [0.8, 5.5, 5.0],
            target: [-0.4, 0.2, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.5,
            far: 30.0,
        },
        meshes: vec![floor, wall, plate],
        lights: vec![Light::Directional {
            direction: [-0.3, -1.0, 0.0],
            color: [1.0, 1.0, 1.0],
            intensity: 3.0,
        }],
        background: DEFAULT_BACKGROUND,
        // The gather only reaches VPLs within its kernel of the receiver's RSM texel: for the
        // wall to light the floor beyond the plate at all (and so for indirect shadows to
        // matter), the kernel spans the whole map here. 256² / 8² = 1024 samples per pixel.
        gi: Some(GiSettings {
            mode: GiMode::Shadowed,
            rsm_size: 256,
            kernel: 256,
            dither: 8,
            ..GiSettings::default()
        }),
    }
}

/// Which pixels of a `width × height` frame of `thin-wall` through `camera` see the floor
/// behind the plate ([`THIN_WALL_SHADOW_BOX`]), row-major, top row first (by ray casting the
/// pixel centres, as [`cpu_receivers`] does).
pub fn thin_wall_shadow_region(camera: &Camera, width: u32, height: u32) -> Vec<bool> {
    let (min, max) = THIN_WALL_SHADOW_BOX;
    cpu_receivers(&thin_wall(), camera, width, height)
        .into_iter()
        .map(|r| {
            r.is_some_and(|r| {
                let p = r.position.to_array();
                (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k])
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gi::LightProjection;
    use crate::reference::indirect::{blocker_bvh, cpu_rsm, indirect, Visibility};

    /// Behind the plate the exact light is zero while the unshadowed light is not: a leak there
    /// is measurable. Between the wall and the plate the exact light is there.
    #[test]
    fn the_floor_behind_the_plate_gets_no_exact_light_but_would_without_shadows() {
        let scene = thin_wall();
        scene.validate().unwrap();
        let (w, h) = (64, 64);
        let region = thin_wall_shadow_region(&scene.camera, w, h);
        let behind = region.iter().filter(|&&b| b).count();
        assert!(behind > 600, "{behind} pixels behind the plate");
        let (min, max) = scene.bounds().unwrap();
        let light = &scene.lights[0];
        let projection = LightProjection::for_light(light, min, max).unwrap();
        let rsm = cpu_rsm(&scene, &projection, light, 32);
        // The light reaches the wall: it holds VPLs of positive flux.
        assert!(rsm
            .texels
            .iter()
            .flatten()
            .any(|v| v.position.x < -1.99 && v.flux.x > 0.0));
        let receivers = cpu_receivers(&scene, &scene.camera, w, h);
        let settings = GiSettings {
            rsm_size: 32,
            kernel: 64,
            ..GiSettings::default()
        };
        let rsms = std::slice::from_ref(&rsm);
        let open = indirect(&receivers, rsms, &settings, Visibility::Unshadowed);
        let exact = indirect(
            &receivers,
            rsms,
            &settings,
            Visibility::Exact(&blocker_bvh(&scene)),
        );
        let mean = |img: &[[f32; 3]], keep: &dyn Fn(usize) -> bool| {
            let v: Vec<f32> = (0..img.len())
                .filter(|&i| keep(i))
                .map(|i| img[i][0])
                .collect();
            v.iter().sum::<f32>() / v.len().max(1) as f32
        };
        let in_region = |i: usize| region[i];
        let open_behind = mean(&open, &in_region);
        let exact_behind = mean(&exact, &in_region);
        let peak = exact.iter().map(|c| c[0]).fold(0.0, f32::max);
        eprintln!("thin-wall 64×64: mean unshadowed behind the plate {open_behind}, exact {exact_behind}, peak {peak}");
        assert!(open_behind > 0.01 * peak, "{open_behind} vs peak {peak}");
        assert!(exact_behind <= 1e-4 * peak, "{exact_behind} vs peak {peak}");
        // The floor between the wall and the plate is lit indirectly.
        let between = |i: usize| {
            receivers[i].is_some_and(|r| r.position.y.abs() < 1e-4 && r.position.x < -1.05)
        };
        let lit_between = mean(&exact, &between);
        eprintln!("thin-wall: mean exact between the wall and the plate {lit_between}");
        assert!(lit_between > 0.1 * peak, "{lit_between} vs peak {peak}");
    }
}
