//! The pyramid gather reaches every receiver: scenes where the talk's local kernel leaves light
//! out (receivers outside the light's view, far from the lit surface), against R2, the CPU
//! one-bounce reference with exact visibility (`lamina_core::reference::one_bounce`), which
//! shares none of the renderer's shortcuts (no RSM, no kernel).

use crate::common;

use common::{assert_close, context, encode, settings};
use lamina::Renderer;
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::reference::one_bounce::{one_bounce_image, Estimator, OneBounceSettings};
use lamina_core::scene::procedural::quad;
use lamina_core::scene::{Camera, Light, Material, Scene};

const WIDTH: u32 = 64;
const HEIGHT: u32 = 48;

fn colored(rgb: [f32; 3]) -> Material {
    Material {
        base_color: [rgb[0], rgb[1], rgb[2], 1.0],
        ..Material::default()
    }
}

/// A red wall (z = −1, 2 m wide, 2 m tall) lit by a spot whose cone covers the wall only, and a
/// white floor (y = 0) 3.5 m deep in front of it: the floor is outside the light's view, so all
/// its light is the wall's bounce.
fn wall_and_floor() -> Scene {
    let mut floor = quad([0.0, 0.0, 0.0], 1.0, colored([0.8, 0.8, 0.8]));
    floor.transform_by(
        &(glam::Mat4::from_translation(glam::vec3(0.0, 0.0, 0.75))
            * glam::Mat4::from_scale(glam::vec3(1.0, 1.0, 1.75))
            * glam::Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    );
    floor.name = "floor".into();
    let mut wall = quad([0.0, 1.0, -1.0], 1.0, colored([0.9, 0.2, 0.2]));
    wall.name = "wall".into();
    Scene {
        camera: Camera {
            eye: [0.0, 1.6, 3.4],
            target: [0.0, 0.4, 0.0],
            ..Camera::default()
        },
        meshes: vec![floor, wall],
        lights: vec![Light::Spot {
            position: [0.0, 1.2, 1.0],
            direction: [0.0, -0.1, -1.0],
            color: [1.0, 1.0, 1.0],
            intensity: 6.0,
            cone_degrees: 38.0,
        }],
        background: [0.0, 0.0, 0.0],
        gi: None,
    }
}

fn gi(gather: GatherMode) -> GiSettings {
    GiSettings {
        mode: GiMode::Indirect,
        gather,
        rsm_size: 64,
        kernel: 16,
        dither: 2,
        ..GiSettings::default()
    }
}

/// The GPU's `indirect` view (sRGB8) with `gather`.
fn gpu_indirect(scene: &Scene, gather: GatherMode) -> Vec<u8> {
    let ctx = context();
    let s = lamina::Settings {
        gi: gi(gather),
        output: OutputView::Indirect,
        ..settings(WIDTH, HEIGHT)
    };
    let mut renderer = Renderer::new(&ctx, s).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
    renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render")
        .rgba8
}

/// R2's `indirect` view (sRGB8).
fn r2_indirect(scene: &Scene) -> Vec<u8> {
    let estimates = one_bounce_image(
        scene,
        &scene.camera,
        WIDTH,
        HEIGHT,
        &OneBounceSettings {
            samples: 256,
            estimator: Estimator::Area,
            seed: 7,
        },
    );
    let linear: Vec<[f32; 3]> = estimates.iter().map(|e| e.radiance).collect();
    encode(&linear)
}

/// Mean red channel (the wall's bounce is red) over the rows `rows` of an RGBA8 image.
fn mean_red(rgba: &[u8], rows: std::ops::Range<u32>) -> f64 {
    let row_bytes = (WIDTH * 4) as usize;
    let values: Vec<f64> = rows
        .flat_map(|y| {
            let row = &rgba[y as usize * row_bytes..(y as usize + 1) * row_bytes];
            row.chunks_exact(4)
                .map(|p| f64::from(p[0]))
                .collect::<Vec<_>>()
        })
        .collect();
    values.iter().sum::<f64>() / values.len() as f64
}

/// Measured on lavapipe (64×48, RSM 64², K 16, N 2; R2 with 256 area samples per pixel):
/// against R2 the pyramid gather's RMSE is 7.09 sRGB8 steps, the local kernel's 32.2; on the
/// far floor (the bottom rows, 1.5–2.5 m from the wall, outside the spot's cone) R2 has a mean
/// red of 43.5, the pyramid 44.2 (1.6 % off) and the local kernel 0.0.
#[test]
fn the_pyramid_gather_lights_the_floor_outside_the_lights_view_as_r2_does() {
    let scene = wall_and_floor();
    let expected = r2_indirect(&scene);
    let pyramid = gpu_indirect(&scene, GatherMode::Pyramid);
    let local = gpu_indirect(&scene, GatherMode::Local);
    let far = 40..46;
    let (r2_far, pyramid_far, local_far) = (
        mean_red(&expected, far.clone()),
        mean_red(&pyramid, far.clone()),
        mean_red(&local, far),
    );
    let err_pyramid = assert_close("gi_reach_pyramid", WIDTH, HEIGHT, &pyramid, &expected, 255);
    let err_local = compare(&local, &expected);
    eprintln!(
        "far floor red: R2 {r2_far:.1}, pyramid {pyramid_far:.1}, local {local_far:.1}\n\
         vs R2: pyramid {err_pyramid:?}\n       local   {err_local:?}"
    );
    assert!(r2_far > 20.0, "R2 sees no light on the far floor");
    assert!(local_far < 1.0, "the local kernel reached the far floor: {local_far}");
    assert!(
        (pyramid_far - r2_far).abs() <= 0.1 * r2_far,
        "far floor: pyramid {pyramid_far:.1} against R2 {r2_far:.1}"
    );
    assert!(err_pyramid.rmse <= 10.5, "pyramid RMSE {} > 10.5", err_pyramid.rmse);
    assert!(err_local.rmse >= 25.0, "the local kernel's RMSE {} was 32.2", err_local.rmse);
}

fn compare(actual: &[u8], expected: &[u8]) -> lamina_core::metrics::ImageError {
    lamina_core::metrics::compare_rgba8(actual, expected).expect("same size")
}
