//! The unshadowed GPU GI passes (mode `indirect`) against R1, the CPU reference of
//! `lamina_core::reference::indirect`, and a scene that moves between frames. Mode `shadowed`,
//! the RSM texels, a closed-form flux and GI off are tested in `gi_shadow.rs`.

use crate::common;

use common::{assert_close, context, encode, settings};
use lamina::gi::reference::r1_indirect;
use lamina::Renderer;
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::scene::procedural::quad;
use lamina_core::scene::{Camera, Light, Material, Scene};

const SIZE: u32 = 64;
/// Bounds of `moving_the_wall_changes_the_indirect_light`, over the surface pixels: 1.5× the
/// RMSE measured on lavapipe after (3.35) and before (6.05) the move.
const MOVED_RMSE: f64 = 5.0;
const FIRST_RMSE: f64 = 9.0;
const RSM: u32 = 32;

fn colored(rgb: [f32; 3]) -> Material {
    Material {
        base_color: [rgb[0], rgb[1], rgb[2], 1.0],
        ..Material::default()
    }
}

/// A grey floor (y = 0) meeting a red back wall (z = −1), lit from the front and above.
fn corner() -> Scene {
    let mut floor = quad([0.0, 0.0, 0.0], 1.0, colored([0.8, 0.8, 0.8]));
    floor.transform_by(&glam::Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    floor.name = "floor".into();
    let mut wall = quad([0.0, 1.0, -1.0], 1.0, colored([0.9, 0.2, 0.2]));
    wall.name = "wall".into();
    Scene {
        camera: Camera {
            eye: [0.0, 1.2, 2.6],
            target: [0.0, 0.5, -0.5],
            ..Camera::default()
        },
        meshes: vec![floor, wall],
        lights: vec![Light::Directional {
            direction: [0.2, -1.0, -0.8],
            color: [1.0, 1.0, 1.0],
            intensity: 2.0,
        }],
        background: [0.1, 0.1, 0.1],
        gi: None,
    }
}

fn gi(mode: GiMode) -> GiSettings {
    GiSettings {
        // The talk's local kernel: what R1 sums.
        gather: GatherMode::Local,
        mode,
        rsm_size: RSM,
        kernel: 32,
        dither: 2,
        ..GiSettings::default()
    }
}

/// The GPU's `indirect` view (sRGB8) in mode `indirect` and R1's without visibility, encoded
/// alike.
fn indirect_views(scene: &Scene) -> (Vec<u8>, Vec<u8>) {
    let ctx = context();
    let s = lamina::Settings {
        gi: gi(GiMode::Indirect),
        output: OutputView::Indirect,
        ..settings(SIZE, SIZE)
    };
    let mut renderer = Renderer::new(&ctx, s.clone()).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
    let frame = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    let expected = r1_indirect(scene, &gpu_scene, &scene.camera, SIZE, SIZE, &s.gi, false);
    (frame.rgba8, encode(&expected))
}

/// Mean of the RGB channels of an RGBA8 image.
fn mean(rgba: &[u8]) -> f64 {
    let sum: u64 = rgba
        .chunks_exact(4)
        .map(|p| u64::from(p[0]) + u64::from(p[1]) + u64::from(p[2]))
        .sum();
    sum as f64 / (rgba.len() / 4 * 3) as f64
}

/// Measured on lavapipe: RMSE 6.05 sRGB8 steps over the 3116 surface pixels (5.28 over the
/// whole frame), max 78 (at the floor–wall edge, where the low-resolution gather and its
/// bilateral upsample mix the two surfaces). Bound: 7.5.
#[test]
fn indirect_view_matches_r1_unshadowed() {
    let scene = corner();
    let (actual, expected) = indirect_views(&scene);
    assert!(
        mean(&expected) > 10.0,
        "the reference has no indirect light"
    );
    let err = assert_close(
        "gi_indirect_unshadowed",
        SIZE,
        SIZE,
        &actual,
        &expected,
        // Max error measured on lavapipe: 78 (the doc above); bound about 1.25× that.
        100,
    );
    eprintln!("indirect vs R1 unshadowed: {err:?}");
    let err = common::surface_error(&scene, (SIZE, SIZE), &actual, &expected);
    assert!(
        err.rmse <= 7.5,
        "RMSE {} > 7.5 against R1: {err:?}",
        err.rmse
    );
}

/// Moving the wall between two frames of one renderer changes the indirect light on the floor
/// the way R1 says it does (no state left from the first frame): over the surface pixels the
/// frame after the move is within [`MOVED_RMSE`] of R1 of the moved scene (measured on lavapipe:
/// 3.35) and much farther from R1 of the scene before the move (25.7; R1 itself moved by 27.0).
#[test]
fn moving_the_wall_changes_the_indirect_light() {
    let ctx = context();
    let s = lamina::Settings {
        gi: gi(GiMode::Indirect),
        output: OutputView::Indirect,
        ..settings(SIZE, SIZE)
    };
    let mut renderer = Renderer::new(&ctx, s.clone()).expect("renderer");
    let near = corner();
    let mut far = corner();
    far.meshes[1].transform([0.0, 0.0, -0.6], [1.0, 1.0, 1.0], 0.0);
    let mut frame = |scene: &Scene| {
        let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
        let image = renderer
            .render(&ctx, &gpu_scene, &scene.camera)
            .expect("render")
            .rgba8;
        let r1 = encode(&r1_indirect(
            scene,
            &gpu_scene,
            &scene.camera,
            SIZE,
            SIZE,
            &s.gi,
            false,
        ));
        (image, r1)
    };
    let ((a, r1_near), (b, r1_far), (again, _)) = (frame(&near), frame(&far), frame(&near));
    // RMSE over the surface pixels of the scene the frame shows.
    let rmse =
        |scene: &Scene, x: &[u8], y: &[u8]| common::surface_error(scene, (SIZE, SIZE), x, y).rmse;
    let (to_far, to_near) = (rmse(&far, &b, &r1_far), rmse(&far, &b, &r1_near));
    let first = rmse(&near, &a, &r1_near);
    let moved = rmse(&far, &r1_far, &r1_near);
    eprintln!(
        "after the move: RMSE {to_far:.2} to R1 of the moved wall, {to_near:.2} to R1 before \
         (R1 moved by {moved:.2}); before the move {first:.2}"
    );
    assert!(
        to_far <= MOVED_RMSE,
        "RMSE {to_far} > {MOVED_RMSE} against R1 of the moved scene"
    );
    assert!(
        to_far < to_near && moved > 2.0,
        "the frame did not follow the move the way R1 does: {to_far} vs {to_near}"
    );
    assert!(
        first <= FIRST_RMSE,
        "RMSE {first} > {FIRST_RMSE} before the move"
    );
    assert_eq!(
        a, again,
        "the first scene rendered again differs: stale state"
    );
}
