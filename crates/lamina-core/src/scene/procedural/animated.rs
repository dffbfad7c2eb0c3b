//! `moving`: an animated GI scene, so that the per-frame work of indirect light (the RSM, the
//! blocker grid fitted and rebuilt every frame) is exercised by a scene that moves. A spot
//! light circles above a floor with two coloured walls, and a white block slides back and forth
//! between them, casting direct and indirect shadows.
//!
//! Time is in seconds; the light goes round once every 8 s and the block slides with a period
//! of 5 s, so a frame at any time is a valid, deterministic scene.

use crate::gi::{GiMode, GiSettings};
use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::Material;
use crate::scene::procedural::shapes::{cube, quad};
use crate::scene::world::{Scene, DEFAULT_BACKGROUND};
use glam::Mat4;
use std::f32::consts::{FRAC_PI_2, TAU};

/// The `moving` scene at `time_seconds` (non-finite times are taken as 0).
pub fn moving(time_seconds: f32) -> Scene {
    let t = if time_seconds.is_finite() {
        time_seconds
    } else {
        0.0
    };
    let mut floor = quad([0.0; 3], 2.5, Material::with_alpha([0.75; 3], 1.0));
    floor.transform_by(&Mat4::from_rotation_x(-FRAC_PI_2));
    floor.name = "moving floor".into();
    let mut back = quad(
        [0.0, 1.25, -2.5],
        2.5,
        Material::with_alpha([0.2, 0.35, 0.9], 1.0),
    );
    back.transform([0.0; 3], [1.0, 0.5, 1.0], 0.0);
    back.transform_by(&Mat4::from_translation([0.0, 0.625, 0.0].into()));
    back.name = "moving back wall".into();
    let mut side = quad([0.0; 3], 1.25, Material::with_alpha([0.9, 0.3, 0.15], 1.0));
    side.transform_by(
        &(Mat4::from_translation([-2.5, 1.25, 0.0].into()) * Mat4::from_rotation_y(FRAC_PI_2)),
    );
    side.name = "moving side wall".into();
    let slide = (t * TAU / 5.0).sin() * 1.2;
    let mut block = cube([0.0; 3], 0.5, Material::with_alpha([0.9; 3], 1.0));
    block.transform([slide, 0.5, 0.0], [0.6, 1.0, 0.6], 30.0 * slide);
    block.name = "moving block".into();
    let angle = t * TAU / 8.0;
    let position = [1.5 * angle.cos(), 3.5, 1.5 * angle.sin()];
    Scene {
        camera: Camera {
            eye: [1.0, 3.0, 6.0],
            target: [-0.3, 0.6, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.5,
            far: 30.0,
        },
        meshes: vec![floor, back, side, block],
        lights: vec![Light::Spot {
            position,
            direction: [-position[0], -position[1], -position[2]],
            color: [1.0, 0.95, 0.85],
            intensity: 25.0,
            cone_degrees: 50.0,
        }],
        background: DEFAULT_BACKGROUND,
        gi: Some(GiSettings {
            mode: GiMode::Shadowed,
            ..GiSettings::default()
        }),
    }
}
