//! Lit glass: transparent surfaces receive the one bounce too (`lamina::gi::glass_light`).
//! A white floor under a spot light, and a horizontal pane beside the cone that the spot does
//! not light: all the light the pane's underside receives is the floor's bounce. Checked against
//! R2 (one bounce with exact visibility, no RSM) at the probes and in the rendered image.

use crate::common;

use common::{context, linear, settings};
use glam::Vec3;
use lamina::Renderer;
use lamina_core::gi::{GiMode, GiSettings, OutputView, GLASS_PROBES};
use lamina_core::reference::indirect::Receiver;
use lamina_core::reference::one_bounce::{one_bounce, Estimator, OneBounceSettings};
use lamina_core::scene::procedural::parallelogram;
use lamina_core::scene::{AlphaMode, Camera, Light, Material, Scene};

/// The pane: y = PANE_Y, x in PANE_X, z in PANE_Z; outside the spot's 35° cone at that height
/// (its radius there is (3 − 0.8) tan 35° = 1.54 m).
const PANE_Y: f32 = 0.8;
const PANE_X: [f32; 2] = [1.7, 2.7];
const PANE_Z: [f32; 2] = [-0.5, 0.5];
const SIZE: u32 = 64;

fn scene() -> Scene {
    let floor = parallelogram(
        "floor",
        [-3.0, 0.0, 3.0],
        [6.0, 0.0, 0.0],
        [0.0, 0.0, -6.0],
        Material {
            base_color: [0.8, 0.8, 0.8, 1.0],
            ..Material::default()
        },
    );
    // α 1 `over`: the pane's pixels are its shading alone, with nothing behind it mixed in.
    let pane = parallelogram(
        "pane",
        [PANE_X[0], PANE_Y, PANE_Z[0]],
        [0.0, 0.0, PANE_Z[1] - PANE_Z[0]],
        [PANE_X[1] - PANE_X[0], 0.0, 0.0],
        Material {
            base_color: [1.0; 4],
            alpha_mode: AlphaMode::Blend,
            ..Material::default()
        },
    );
    Scene {
        // Below the pane, looking up at its underside.
        camera: Camera {
            eye: [2.2, 0.1, 0.0],
            target: [2.2, PANE_Y, 0.0],
            up: [0.0, 0.0, -1.0],
            fov_y_degrees: 60.0,
            ..Camera::default()
        },
        meshes: vec![floor, pane],
        lights: vec![Light::Spot {
            position: [0.0, 3.0, 0.0],
            direction: [0.0, -1.0, 0.0],
            color: [1.0, 1.0, 1.0],
            intensity: 20.0,
            cone_degrees: 35.0,
        }],
        background: [0.0, 0.0, 0.0],
        gi: None,
    }
}

fn gi() -> GiSettings {
    GiSettings {
        mode: GiMode::Indirect,
        rsm_size: 256,
        ..GiSettings::default()
    }
}

/// R2's `E/π` at `points` on the pane's underside (normal −y, albedo 1).
fn r2_below(scene: &Scene, points: &[Vec3]) -> Vec<[f32; 3]> {
    let receivers: Vec<Option<Receiver>> = points
        .iter()
        .map(|&position| {
            Some(Receiver {
                position,
                normal: Vec3::NEG_Y,
                albedo: Vec3::ONE,
                lit: true,
            })
        })
        .collect();
    let settings = OneBounceSettings {
        samples: 8192,
        estimator: Estimator::Hemisphere,
        seed: 3,
    };
    one_bounce(scene, &receivers, &settings)
        .iter()
        .map(|e| e.radiance)
        .collect()
}

/// `scene` with every mesh opaque.
fn opaque(scene: &Scene) -> Scene {
    let mut opaque = scene.clone();
    for mesh in &mut opaque.meshes {
        mesh.material.alpha_mode = AlphaMode::Opaque;
    }
    opaque
}

/// The pixels of a `SIZE²` frame of `scene` whose whole 3 × 3 neighbourhood shows a surface
/// that `keep` accepts (so no silhouette pixel counts), as R1's CPU G-buffer of `scene` with its
/// transparent meshes made opaque sees them: each pixel's index and its receiver (the front
/// surface, its normal facing the eye).
fn covered_pixels(scene: &Scene, keep: impl Fn(&Receiver) -> bool) -> Vec<(usize, Receiver)> {
    let opaque = opaque(scene);
    let receivers =
        lamina_core::reference::indirect::cpu_receivers(&opaque, &opaque.camera, SIZE, SIZE);
    let size = SIZE as i32;
    let kept = |x: i32, y: i32| {
        (0..size).contains(&x)
            && (0..size).contains(&y)
            && receivers[(y * size + x) as usize]
                .as_ref()
                .is_some_and(&keep)
    };
    (0..size * size)
        .filter(|i| (-1..=1).all(|dy| (-1..=1).all(|dx| kept(i % size + dx, i / size + dy))))
        .filter_map(|i| Some((i as usize, receivers[i as usize]?)))
        .collect()
}

/// The mean and the worst relative error of `gpu` against `r2` (green; the light is grey).
fn relative_errors(gpu: &[[f32; 3]], r2: &[[f32; 3]]) -> (f32, f32) {
    let errors: Vec<f32> = gpu
        .iter()
        .zip(r2)
        .map(|(g, r)| (g[1] - r[1]).abs() / r[1])
        .collect();
    let mean = errors.iter().sum::<f32>() / errors.len() as f32;
    (mean, errors.iter().copied().fold(0.0, f32::max))
}

/// Measured on lavapipe (RSM 256², pyramid; R2 with 8192 cosine-weighted rays, whose own noise
/// is about 1 %): the 64 probes' −Y faces on the pane's plane, relative error mean 0.0121,
/// worst 0.0420; the 3844 pixels of the rendered underside (sRGB8, trilinear between probes
/// 14 cm apart), mean 0.0120, worst 0.0682. Bounds about 1.3× those. (With 16³ probes: 0.0124
/// / 0.0564 and 0.0119 / 0.0691, at eight times the pass's cost.) With GI off the underside shows the
/// ambient term instead (linear 0.12). Before the spot's map reached its smooth edge
/// (`lamina_core::gi::spot_reach_degrees`) the probes were 3–9 % under R2: the light of the
/// cone's rim, right under the pane, was in no map.
#[test]
fn the_panes_underside_receives_the_floors_bounce_as_r2_says() {
    let ctx = context();
    let scene = scene();
    let mut renderer = Renderer::new(
        &ctx,
        lamina::Settings {
            gi: gi(),
            ..settings(SIZE, SIZE)
        },
    )
    .expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let frame = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    let glass = &renderer.gi().expect("GI on").glass_light;
    assert!(glass.active(), "a scene with a pane lights its probes");

    // The probes: header, then six faces each; the first layer (y index 0) lies on the pane.
    let bytes = {
        use lamina::gpu::readback::{read_buffer, staging_buffer};
        let staging = staging_buffer(&ctx.device, "probes", glass.probes.buffer.size());
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(
            &glass.probes.buffer,
            0,
            &staging,
            0,
            glass.probes.buffer.size(),
        );
        ctx.queue.submit([encoder.finish()]);
        read_buffer(&ctx, &staging).expect("probes")
    };
    let floats: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
    let (origin, spacing) = (
        Vec3::new(floats[0], floats[1], floats[2]),
        Vec3::new(floats[4], floats[5], floats[6]),
    );
    assert_eq!((floats[3], floats[7]), (1.0, GLASS_PROBES as f32));
    let p = GLASS_PROBES as usize;
    let (mut points, mut gpu) = (Vec::new(), Vec::new());
    for z in 0..p {
        for x in 0..p {
            let face = 6 * (x + p * p * z) + 3; // −Y
            let at = 8 + 4 * face;
            points.push(origin + Vec3::new(x as f32, 0.0, z as f32) * spacing);
            gpu.push([floats[at], floats[at + 1], floats[at + 2]]);
        }
    }
    let r2 = r2_below(&scene, &points);
    let (mean, worst) = relative_errors(&gpu, &r2);
    eprintln!("probes on the pane: mean {mean:.4}, worst {worst:.4}");
    assert!(
        mean <= 0.016 && worst <= 0.055,
        "probes off by {mean} (mean), {worst} (worst)"
    );

    // The image: every pixel whose 3×3 neighbourhood shows the pane, against R2 at the point
    // of the pane it shows.
    let pixels = linear(&frame.rgba8);
    let covered = covered_pixels(&scene, |r| (r.position.y - PANE_Y).abs() < 1e-3);
    let points: Vec<Vec3> = covered.iter().map(|(_, r)| r.position).collect();
    let shown: Vec<[f32; 3]> = covered.iter().map(|&(i, _)| pixels[i]).collect();
    assert!(
        points.len() > 500,
        "the pane fills the view: {}",
        points.len()
    );
    let r2 = r2_below(&scene, &points);
    let (mean, worst) = relative_errors(&shown, &r2);
    eprintln!(
        "pixels: {} compared, mean {mean:.4}, worst {worst:.4}",
        points.len()
    );
    assert!(
        mean <= 0.016 && worst <= 0.085,
        "pixels off by {mean} (mean), {worst} (worst)"
    );

    // With GI off the same pixels show the ambient term (linear 0.12 in green) instead.
    let mut off = Renderer::new(&ctx, settings(SIZE, SIZE)).expect("renderer");
    let off_scene = off.upload(&ctx, &scene).expect("upload");
    let off_frame = off.render(&ctx, &off_scene, &scene.camera).expect("render");
    let ambient = linear(&off_frame.rgba8);
    let green: Vec<f32> = ambient.iter().map(|p| p[1]).collect();
    let (lo, hi) = green
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &g| (a.min(g), b.max(g)));
    assert!(
        lo >= 0.115 && hi <= 0.125,
        "GI off: the pane should show the ambient 0.12, found {lo}..{hi}"
    );
}

/// A transparent teapot (α 1 `over`, white) standing on the floor beyond the spot's reach, seen
/// from the lit side: all its light is the floor's bounce, through the probes, on a curved
/// surface whose normals the ambient cube only approximates. Every pixel the teapot covers
/// (its front surface: R1's CPU G-buffer of the same scene with the teapot opaque) against R2
/// at that point and normal. Measured on lavapipe (R2 with 4096 cosine-weighted rays): 818
/// pixels; R2 lights 599 of them above 0.05 and the GPU gives each at least half of R2's light
/// (bound: all); RMSE 25.98 sRGB8 steps (bound 32), max 158; the mean 1.32 × R2's (bound
/// ± 0.4). Brighter than R2 because the probes see every VPL — the teapot's own body does not
/// shadow its underside or the inside of its handle — and the ambient cube blurs the cosine
/// lobe on oblique normals; the flat pane above is within 1.2 %.
#[test]
fn a_transparent_teapot_receives_the_bounce_where_r2_says() {
    let mut scene = scene();
    let mut teapot = lamina_core::scene::procedural::builtin_mesh(
        "teapot",
        Material {
            base_color: [1.0; 4],
            alpha_mode: AlphaMode::Blend,
            ..Material::default()
        },
    )
    .expect("teapot");
    teapot.transform([2.9, 0.0, 0.0], [0.3; 3], 0.0);
    scene.meshes[1] = teapot;
    scene.camera = Camera {
        eye: [1.0, 1.1, 1.6],
        target: [2.9, 0.45, 0.0],
        ..Camera::default()
    };
    let frame = common::gi_view(&context(), &scene, gi(), OutputView::Final, (SIZE, SIZE)).0;
    let pixels = linear(&frame.rgba8);
    // The teapot's pixels: receivers above the floor.
    let covered = covered_pixels(&scene, |r| r.position.y > 0.01);
    let points: Vec<Option<Receiver>> = covered.iter().map(|&(_, r)| Some(r)).collect();
    let shown: Vec<[f32; 3]> = covered.iter().map(|&(i, _)| pixels[i]).collect();
    assert!(
        points.len() > 300,
        "the teapot covers {} pixels",
        points.len()
    );
    let settings = OneBounceSettings {
        samples: 4096,
        estimator: Estimator::Hemisphere,
        seed: 5,
    };
    // R2 of the scene with the teapot opaque: a surface that reflects and blocks.
    let r2: Vec<[f32; 3]> = one_bounce(&opaque(&scene), &points, &settings)
        .iter()
        .map(|e| e.radiance)
        .collect();
    let err = lamina_core::metrics::compare_rgba8(&common::encode(&shown), &common::encode(&r2))
        .expect("same size");
    let gpu_mean = shown.iter().map(|p| p[1]).sum::<f32>() / shown.len() as f32;
    let r2_mean = r2.iter().map(|p| p[1]).sum::<f32>() / r2.len() as f32;
    // Where R2 says light arrives (above 0.05), the GPU gives at least half of it.
    let lit: Vec<(f32, f32)> = shown
        .iter()
        .zip(&r2)
        .filter(|(_, r)| r[1] > 0.05)
        .map(|(g, r)| (g[1], r[1]))
        .collect();
    let dim = lit.iter().filter(|(g, r)| *g < 0.5 * r).count();
    eprintln!(
        "teapot: {} pixels, RMSE {:.2} sRGB8, max {}; mean GPU {gpu_mean:.4}, R2 {r2_mean:.4}; \
         {} that R2 lights, {dim} of them under half of R2",
        points.len(),
        err.rmse,
        err.max_abs,
        lit.len()
    );
    assert!(lit.len() > 300, "R2 lights {} teapot pixels", lit.len());
    assert_eq!(dim, 0, "pixels R2 lights that the GPU leaves dim");
    assert!(err.rmse <= 32.0, "RMSE {} > 32", err.rmse);
    let ratio = gpu_mean / r2_mean;
    assert!((ratio - 1.0).abs() <= 0.4, "mean GPU / R2 {ratio}");
}
