//! The pyramid gather reaches every receiver: scenes where the talk's local kernel leaves light
//! out (receivers outside the light's view, far from the lit surface), against R2, the CPU
//! one-bounce reference with exact visibility (`lamina_core::reference::one_bounce`), which
//! shares none of the renderer's shortcuts (no RSM, no kernel).

use crate::common;

use common::{assert_close, context, encode};
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::reference::indirect::{cpu_receivers_at, every_texel, Receiver};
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

/// The GPU's `indirect` view (sRGB8) of `scene` at `size` with `gi`, on `ctx`.
fn indirect_view(
    ctx: &lamina::gpu::Context,
    scene: &Scene,
    gi: GiSettings,
    size: (u32, u32),
) -> Vec<u8> {
    common::gi_view(ctx, scene, gi, OutputView::Indirect, size)
        .0
        .rgba8
}

/// The GPU's `indirect` view (sRGB8) with `gather`, on a device of its own.
fn gpu_indirect(scene: &Scene, gather: GatherMode) -> Vec<u8> {
    indirect_view(&context(), scene, gi(gather), (WIDTH, HEIGHT))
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
            estimator: Estimator::Combined,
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

/// The three-level pyramid (RSM 256²: 32² cells of 8 texels, blocks of 2, K 40 so that 5 × 5
/// cells and 5 × 5 blocks are resolved) on the same frame against R2. Measured on lavapipe:
/// RMSE 4.67 over the 1560 surface pixels (3.33 over the whole frame, half of it background),
/// max 28; far floor red 44.4 against R2's 43.4 (R2's combined estimator, 256 samples; against
/// its area estimator, whose samples are unbounded at the wall's foot, it read 10.45 and 119).
/// Bounds about 1.25× those. The block ring carries little light in this frame (rows
/// 20–27, in front of the wall's foot, where both the texels and the blocks overshoot R2): a
/// gather that dropped it stays within these bounds, so the levels' own sums are checked in
/// `gi_vpl_map` and the bench's R2 column on `cornell` (RSM 512², blocks of 4).
#[test]
fn the_three_level_pyramid_matches_r2_on_the_wall_and_floor() {
    let scene = wall_and_floor();
    let expected = r2_indirect(&scene);
    let settings = GiSettings {
        rsm_size: 256,
        kernel: 40,
        ..gi(GatherMode::Pyramid)
    };
    assert_eq!(lamina_core::gi::vpl_block(256 / 32), 2, "a block level");
    let pyramid = indirect_view(&context(), &scene, settings, (WIDTH, HEIGHT));
    let err = compare(&pyramid, &expected);
    let (r2_far, far) = (mean_red(&expected, 40..46), mean_red(&pyramid, 40..46));
    eprintln!("three levels vs R2: {err:?}; far floor red {far:.1} against {r2_far:.1}");
    assert!(err.rmse <= 5.9, "RMSE {} > 5.9", err.rmse);
    assert!(err.max_abs <= 35, "max error {} > 35", err.max_abs);
    assert!(
        (far - r2_far).abs() <= 0.1 * r2_far,
        "far floor: {far:.1} against R2 {r2_far:.1}"
    );
}

/// Measured on lavapipe (64×48, RSM 64², K 16, N 2; R2 with 256 samples per pixel, combined
/// estimator): against R2 over the 1560 surface pixels the pyramid gather's RMSE is 4.91 sRGB8
/// steps, the local kernel's 44.5 (3.50 and 31.7 over the whole frame, half of it black
/// background); on the far floor (the bottom rows, 1.5–2.5 m from the wall, outside the spot's
/// cone) R2 has a mean red of 43.4, the pyramid 44.4 (2.3 % off) and the local kernel 0.0.
/// (Against R2's area estimator: 9.74, 45.0, 43.5.)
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
    // Max error measured on lavapipe: 36; bound about 1.25× that.
    assert_close("gi_reach_pyramid", WIDTH, HEIGHT, &pyramid, &expected, 45);
    let err_pyramid = compare(&pyramid, &expected);
    let err_local = compare(&local, &expected);
    eprintln!(
        "far floor red: R2 {r2_far:.1}, pyramid {pyramid_far:.1}, local {local_far:.1}\n\
         vs R2: pyramid {err_pyramid:?}\n       local   {err_local:?}"
    );
    // No pixel that R2 lights (red ≥ 10 sRGB8 steps) is left without indirect light.
    let dark_where_lit = |img: &[u8]| {
        img.chunks_exact(4)
            .zip(expected.chunks_exact(4))
            .filter(|(g, r)| r[0] >= 10 && g[0] == 0)
            .count()
    };
    let (pyramid_dark, local_dark) = (dark_where_lit(&pyramid), dark_where_lit(&local));
    eprintln!("pixels R2 lights but left black: pyramid {pyramid_dark}, local {local_dark}");
    assert_eq!(pyramid_dark, 0, "the pyramid gather left lit pixels black");
    assert!(
        local_dark > 100,
        "the local kernel was expected to leave the far floor black"
    );
    assert!(r2_far > 20.0, "R2 sees no light on the far floor");
    assert!(
        local_far < 1.0,
        "the local kernel reached the far floor: {local_far}"
    );
    assert!(
        (pyramid_far - r2_far).abs() <= 0.1 * r2_far,
        "far floor: pyramid {pyramid_far:.1} against R2 {r2_far:.1}"
    );
    assert!(
        err_pyramid.rmse <= 6.2,
        "pyramid RMSE {} > 6.2",
        err_pyramid.rmse
    );
    assert!(
        err_local.rmse >= 36.0,
        "the local kernel's RMSE {} was 45.0",
        err_local.rmse
    );
}

/// The error of `actual` against `expected` over the surfaces of [`wall_and_floor`].
fn compare(actual: &[u8], expected: &[u8]) -> lamina_core::metrics::ImageError {
    common::surface_error(&wall_and_floor(), (WIDTH, HEIGHT), actual, expected)
}

/// The mean red, green and blue (sRGB8) of `rgba` over the pixels `keep` selects.
fn mean_where(rgba: &[u8], keep: &[bool]) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    let mut n = 0.0f64;
    for (p, _) in rgba.chunks_exact(4).zip(keep).filter(|(_, &k)| k) {
        for c in 0..3 {
            sum[c] += f64::from(p[c]);
        }
        n += 1.0;
    }
    sum.map(|s| s / n.max(1.0))
}

/// The pixels of `scene` seen from its camera whose surface normal is within 25° of `normal`.
fn pixels_facing(scene: &Scene, size: (u32, u32), normal: glam::Vec3) -> Vec<bool> {
    lamina_core::reference::indirect::cpu_receivers(scene, &scene.camera, size.0, size.1)
        .iter()
        .map(|r| r.is_some_and(|r| r.normal.dot(normal) > 0.9))
        .collect()
}

/// Measured on lavapipe (48², RSM 128², K 16, N 2; R2 with 256 samples, combined estimator):
/// the Cornell ceiling, outside the spot's view, has a mean indirect sRGB8 of [128.8, 121.6,
/// 108.4] in R2, [133.6, 125.9, 112.3] with the pyramid gather (3.7 % off at most) and 0 with
/// the local kernel.
#[test]
fn the_pyramid_gather_lights_the_cornell_ceiling() {
    let mut scene = lamina_core::scene::procedural::cornell();
    scene.gi = None;
    let size = (48, 48);
    let ceiling = pixels_facing(&scene, size, glam::Vec3::NEG_Y);
    assert!(
        ceiling.iter().filter(|&&c| c).count() > 100,
        "the ceiling is out of view"
    );
    let render = |gather| {
        let gi = GiSettings {
            mode: GiMode::Indirect,
            gather,
            rsm_size: 128,
            kernel: 16,
            dither: 2,
            ..GiSettings::default()
        };
        mean_where(&indirect_view(&context(), &scene, gi, size), &ceiling)
    };
    let estimates = one_bounce_image(
        &scene,
        &scene.camera,
        size.0,
        size.1,
        &OneBounceSettings {
            samples: 256,
            estimator: Estimator::Combined,
            seed: 11,
        },
    );
    let r2 = mean_where(
        &encode(&estimates.iter().map(|e| e.radiance).collect::<Vec<_>>()),
        &ceiling,
    );
    let pyramid = render(GatherMode::Pyramid);
    let local = render(GatherMode::Local);
    eprintln!("ceiling mean sRGB8: R2 {r2:.1?}, pyramid {pyramid:.1?}, local {local:.1?}");
    for c in 0..3 {
        assert!(r2[c] > 10.0, "R2 gives the ceiling no light: {r2:?}");
        assert!(
            local[c] < 1.0,
            "the local kernel lit the ceiling: {local:?}"
        );
        assert!(
            (pyramid[c] - r2[c]).abs() <= 0.1 * r2[c],
            "ceiling channel {c}: pyramid {pyramid:?} against R2 {r2:?}"
        );
    }
}

/// [`wall_and_floor`] with a plate of `material` (2 m wide, 0.5 m tall) standing on the floor
/// 1.3 m in front of the wall, facing it: it hides the wall's lower part from the floor behind
/// it but stays out of the spot's cone, so it changes no direct light.
fn wall_floor_and_plate(material: Material) -> Scene {
    let mut scene = wall_and_floor();
    let mut plate = quad([0.0, 0.0, 0.0], 1.0, material);
    plate.transform_by(
        &(glam::Mat4::from_translation(glam::vec3(0.0, 0.25, 0.3))
            * glam::Mat4::from_scale(glam::vec3(1.0, 0.25, 1.0))),
    );
    plate.name = "plate".into();
    scene.meshes.push(plate);
    scene
}

/// The mean linear red over `keep` of an sRGB8 image.
fn linear_red(rgba: &[u8], keep: &[bool]) -> f64 {
    let reds: Vec<f64> = rgba
        .chunks_exact(4)
        .zip(keep)
        .filter(|(_, &k)| k)
        .map(|(p, _)| f64::from(lamina_core::color::srgb_to_linear(f32::from(p[0]) / 255.0)))
        .collect();
    reds.iter().sum::<f64>() / reds.len().max(1) as f64
}

/// Behind a plate of `material`, the fraction of the bounce light that the floor keeps: R2
/// with the plate over R2 without it (exact visibility; a transparent plate filters the
/// bounce's second leg by its transmittance), against the GPU's shadowed indirect light with
/// the plate over its unshadowed indirect light without it (64×48, RSM 64², K 16, N 2, 16
/// rays, grid 16³). Returns (R2, GPU).
fn kept_behind_plate(material: Material) -> (f64, f64) {
    kept_behind_plate_with(material, false)
}

/// [`kept_behind_plate`] with the shadow rays importance-sampled or not.
fn kept_behind_plate_with(material: Material, importance_rays: bool) -> (f64, f64) {
    kept_behind_plate_in(
        wall_floor_and_plate(material),
        wall_and_floor(),
        importance_rays,
    )
}

/// [`kept_behind_plate`] for the scene `with` the plate and the same scene `without` it.
fn kept_behind_plate_in(with: Scene, without: Scene, importance_rays: bool) -> (f64, f64) {
    // Floor pixels behind the plate: facing up, between the plate (z = 0.3) and z = 1.3 (the
    // camera sees them directly, not through the plate).
    let behind: Vec<bool> =
        lamina_core::reference::indirect::cpu_receivers(&with, &with.camera, WIDTH, HEIGHT)
            .iter()
            .map(|r| {
                r.is_some_and(|r| r.normal.y > 0.9 && r.position.z > 0.35 && r.position.z < 1.3)
            })
            .collect();
    assert!(
        behind.iter().filter(|&&b| b).count() > 50,
        "too few floor pixels behind the plate"
    );
    let r2_kept =
        linear_red(&r2_indirect(&with), &behind) / linear_red(&r2_indirect(&without), &behind);
    let render = |scene: &Scene, mode| {
        let gi = GiSettings {
            mode,
            rays: 16,
            grid: 16,
            importance_rays,
            ..gi(GatherMode::Pyramid)
        };
        indirect_view(&context(), scene, gi, (WIDTH, HEIGHT))
    };
    let gpu_kept = linear_red(&render(&with, GiMode::Shadowed), &behind)
        / linear_red(&render(&without, GiMode::Indirect), &behind);
    (r2_kept, gpu_kept)
}

/// Behind an opaque grey plate. Measured on lavapipe: R2 keeps 0.195, the pyramid gather's
/// shadow 0.146.
#[test]
fn behind_a_plate_the_floor_keeps_the_fraction_r2_gives() {
    let (r2_kept, gpu_kept) = kept_behind_plate(colored([0.5, 0.5, 0.5]));
    eprintln!("behind the plate the floor keeps: R2 {r2_kept:.3}, GPU {gpu_kept:.3}");
    assert!(r2_kept < 0.9, "the plate hides little in R2: {r2_kept:.3}");
    assert!(
        (gpu_kept - r2_kept).abs() <= 0.1,
        "kept fraction: GPU {gpu_kept:.3} against R2 {r2_kept:.3}"
    );
}

/// [`behind_a_plate_the_floor_keeps_the_fraction_r2_gives`] with importance-sampled shadow
/// rays. Measured on lavapipe: R2 keeps 0.195, the importance rays' shadow 0.166 (the strata rays'
/// 0.146); a blocked ray not weighted by its group's total over its own light keeps 0.805.
#[test]
fn importance_rays_behind_a_plate_keep_the_fraction_r2_gives() {
    let (r2_kept, gpu_kept) = kept_behind_plate_with(colored([0.5, 0.5, 0.5]), true);
    eprintln!(
        "importance rays: behind the plate the floor keeps: R2 {r2_kept:.3}, GPU {gpu_kept:.3}"
    );
    assert!(r2_kept < 0.9, "the plate hides little in R2: {r2_kept:.3}");
    assert!(
        (gpu_kept - r2_kept).abs() <= 0.1,
        "kept fraction: GPU {gpu_kept:.3} against R2 {r2_kept:.3}"
    );
}

/// [`importance_rays_behind_a_plate_keep_the_fraction_r2_gives`] lit by a point light where
/// the spot was: its cube map is six RSM layers, whose taps the importance rays pool (the
/// wall's VPLs on one face, the floor's on another), so a ray must walk to the kept tap's own
/// layer. The plate is black, so that the light it now receives bounces nowhere. Measured on
/// lavapipe: R2 keeps 0.195, the importance rays 0.174; rays that walked to layer 0's
/// texel whatever the tap's layer keep 0.976.
#[test]
fn importance_rays_pool_a_point_lights_six_maps() {
    let point = |mut scene: Scene| {
        scene.lights = vec![Light::Point {
            position: [0.0, 1.2, 1.0],
            color: [1.0, 1.0, 1.0],
            intensity: 6.0,
        }];
        scene
    };
    let (r2_kept, gpu_kept) = kept_behind_plate_in(
        point(wall_floor_and_plate(colored([0.0, 0.0, 0.0]))),
        point(wall_and_floor()),
        true,
    );
    eprintln!("importance rays, point light: behind the plate the floor keeps: R2 {r2_kept:.3}, GPU {gpu_kept:.3}");
    assert!(r2_kept < 0.9, "the plate hides little in R2: {r2_kept:.3}");
    assert!(
        (gpu_kept - r2_kept).abs() <= 0.1,
        "kept fraction: GPU {gpu_kept:.3} against R2 {r2_kept:.3}"
    );
}

/// Behind a half-transparent plate (`over`, α 0.5: it passes half the light that crosses it),
/// the indirect shadow rays multiply the transmittance of the plate instead of stopping at it.
/// R2 keeps `f + 0.5 (1 − f)` of the open case, `f` the opaque plate's kept fraction (0.195
/// measured: 0.598 expected). Measured on lavapipe: R2 0.596, GPU 0.632 (bound: within 0.1).
#[test]
fn behind_a_half_transparent_plate_the_floor_keeps_the_fraction_r2_gives() {
    let (r2_kept, gpu_kept) = kept_behind_plate(Material::with_alpha([0.5, 0.5, 0.5], 0.5));
    eprintln!("behind the over-0.5 plate the floor keeps: R2 {r2_kept:.3}, GPU {gpu_kept:.3}");
    // R2's own check: half of what the opaque plate hides comes back (R2's kept fraction
    // behind the opaque plate, measured: 0.195; its Monte Carlo noise, 256 samples per pixel
    // over the region, is far below this margin).
    let r2_opaque = 0.195;
    assert!(
        (r2_kept - (r2_opaque + 0.5 * (1.0 - r2_opaque))).abs() < 0.05,
        "R2 keeps {r2_kept:.3} behind the over-0.5 plate"
    );
    assert!(
        (gpu_kept - r2_kept).abs() <= 0.1,
        "kept fraction: GPU {gpu_kept:.3} against R2 {r2_kept:.3}"
    );
}

/// Both gathers on one device: each renderer gets its own variant's pipelines (the cache keys
/// them by program variant), so the pyramid frame after a local one equals a pyramid frame on
/// a fresh device bit for bit. Before the cache was keyed by variant, the second renderer
/// reused the first one's gather pipeline.
#[test]
fn the_two_gathers_share_no_pipeline_on_one_device() {
    let scene = wall_and_floor();
    let ctx = context();
    let view = |ctx: &lamina::gpu::Context, gather| {
        indirect_view(ctx, &scene, gi(gather), (WIDTH, HEIGHT))
    };
    let local = view(&ctx, GatherMode::Local);
    let pyramid_after_local = view(&ctx, GatherMode::Pyramid);
    let pyramid_fresh = view(&context(), GatherMode::Pyramid);
    assert_ne!(
        local, pyramid_after_local,
        "the second renderer drew the local gather"
    );
    assert_eq!(pyramid_after_local, pyramid_fresh);
}

/// The low-resolution output `texture` of a GI pass (`Rgba16Float`), read back as linear RGBA.
fn read_light(ctx: &lamina::gpu::Context, texture: &wgpu::Texture) -> Vec<[f32; 4]> {
    use lamina::gpu::readback::TextureCopy;
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    let copy = TextureCopy::record(&ctx.device, &mut encoder, texture, 8);
    ctx.queue.submit([encoder.finish()]);
    bytemuck::pod_collect_to_vec::<u8, u16>(&copy.read(ctx).expect("read back"))
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]].map(lamina_core::color::f16_to_f32))
        .collect()
}

/// The shadow rays' unshadowed sum estimates the light the gather sums: both are one-bounce
/// VPL sums over every lit cell of the lights' maps, the shadow's by one ray per stratum of
/// the reduced map weighted by the stratum's cell count, the gather's over the whole pyramid
/// (texels and blocks near the receiver's projection). Over `cornell` at 64², the frame's mean
/// of the rays' unshadowed luminance against the mean luminance of the gather (both at low
/// resolution, without the albedo). Measured on lavapipe: ratio 0.936 (rays picked by flux, a
/// build not kept, read 0.994; the rays' texels on a golden-ratio lattice instead of the
/// strided step, 0.945); bound ± 0.1. Rays weighted 1 instead of their strata's cell counts
/// read 0.0080.
/// `cornell` at 64² in mode shadowed with `roulette`: the gather's and the shadow pass's
/// low-resolution outputs.
/// The GI settings of the low-resolution `cornell` runs: [`cornell_low_res_with`] takes its
/// mode, map size, kernel and dither from them.
fn low_res_gi() -> GiSettings {
    GiSettings {
        mode: GiMode::Shadowed,
        rsm_size: 128,
        kernel: 16,
        dither: 2,
        ..GiSettings::default()
    }
}

fn cornell_low_res(ctx: &lamina::gpu::Context, roulette: f32) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    cornell_low_res_with(
        ctx,
        GiSettings {
            shadow_roulette: roulette,
            ..GiSettings::default()
        },
    )
}

/// [`cornell_low_res`] with `gi`'s rays (its mode, map, kernel and dither those of [`low_res_gi`]).
fn cornell_low_res_with(
    ctx: &lamina::gpu::Context,
    gi: GiSettings,
) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let base = low_res_gi();
    let mut scene = lamina_core::scene::procedural::cornell();
    scene.gi = None;
    let mut renderer = lamina::Renderer::new(
        ctx,
        lamina::Settings {
            gi: GiSettings {
                mode: base.mode,
                rsm_size: base.rsm_size,
                kernel: base.kernel,
                dither: base.dither,
                ..gi
            },
            ..common::settings(64, 64)
        },
    )
    .expect("renderer");
    let gpu_scene = renderer.upload(ctx, &scene).expect("upload");
    renderer
        .render(ctx, &gpu_scene, &scene.camera)
        .expect("render");
    let frame = renderer.gi().expect("GI on");
    let gathered = read_light(ctx, frame.gather.pass.texture());
    let shadow = frame.shadow.as_ref().expect("mode shadowed");
    (gathered, read_light(ctx, shadow.pass.texture()))
}

fn luminance(c: &[f32; 4]) -> f64 {
    let [r, g, b] = lamina::gi::trace::LUMINANCE;
    f64::from(r * c[0] + g * c[1] + b * c[2])
}

/// The shadow pass's Russian roulette (`GiSettings::shadow_roulette`) leaves its sums
/// unbiased: on `cornell` at 64² the unshadowed sums are the same as with every ray walking
/// (they need no walk), and the frame's blocked light agrees with every ray walking. Measured
/// on lavapipe: unshadowed sums equal (0 difference), blocked light 0.9984 of the full walk's;
/// bound ± 0.015. Walked rays not weighted by 1 / their probability read 0.9715, rays walked
/// with twice their probability 1.0351.
#[test]
fn the_shadow_roulette_keeps_the_blocked_light() {
    let ctx = context();
    let (_, full) = cornell_low_res(&ctx, 0.0);
    let (_, played) = cornell_low_res(&ctx, lamina_core::gi::DEFAULT_SHADOW_ROULETTE);
    let unshadowed = |v: &[[f32; 4]]| v.iter().map(|c| f64::from(c[3])).sum::<f64>();
    let blocked = |v: &[[f32; 4]]| v.iter().map(luminance).sum::<f64>();
    let unshadowed_off = (unshadowed(&played) / unshadowed(&full) - 1.0).abs();
    let ratio = blocked(&played) / blocked(&full);
    eprintln!("roulette: unshadowed off by {unshadowed_off:.2e}, blocked light {ratio:.4} of the full walk's");
    assert!(blocked(&full) > 0.0, "the block shadows the bounce");
    assert!(
        unshadowed_off <= 1e-6,
        "unshadowed sums moved by {unshadowed_off}"
    );
    assert!(
        (ratio - 1.0).abs() <= 0.015,
        "blocked light {ratio} of the full walk's"
    );
}

/// The strata rays' unshadowed sum estimates the light of every texel of the map (each ray
/// carries its cell's reduced VPL, weighted by its stratum's cell count): on `cornell` at 64²,
/// its frame mean against [`every_texel`] (R1's sum over all texels, wherever the receiver
/// projects, computed on the CPU from the CPU RSM) at the pass's receivers (low-resolution
/// pixel `g` stands for full-resolution pixel `min(2g + 1, 63)`; albedo 1, as the pass leaves
/// it out). Measured on lavapipe: the rays 0.969, the pyramid gather 1.035; bound ± 10 %.
#[test]
fn the_shadow_rays_unshadowed_sum_estimates_every_texels_light() {
    let ctx = context();
    let (gathered, rays) = cornell_low_res(&ctx, lamina_core::gi::DEFAULT_SHADOW_ROULETTE);
    assert_eq!(gathered.len(), rays.len(), "one divisor");
    let gi = low_res_gi();
    let scene = lamina_core::scene::procedural::cornell();
    let renderer = lamina::Renderer::new(&ctx, common::settings(64, 64)).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let rsms = lamina::gi::reference::cpu_rsms(&scene, &gpu_scene, gi.rsm_size);
    let side = (rays.len() as f64).sqrt() as u32;
    assert_eq!(side * side, rays.len() as u32, "a square pass");
    let pixels: Vec<[u32; 2]> = (0..side * side)
        .map(|i| [(2 * (i % side) + 1).min(63), (2 * (i / side) + 1).min(63)])
        .collect();
    let receivers: Vec<_> = cpu_receivers_at(&scene, &scene.camera, (64, 64), &pixels)
        .into_iter()
        .map(|r| {
            r.map(|r| Receiver {
                albedo: glam::Vec3::ONE,
                ..r
            })
        })
        .collect();
    let exact = every_texel(&receivers, &rsms, &gi);
    let exact_mean = exact
        .iter()
        .map(|c| luminance(&[c[0], c[1], c[2], 0.0]))
        .sum::<f64>()
        / exact.len() as f64;
    let rays_mean = rays.iter().map(|c| f64::from(c[3])).sum::<f64>() / rays.len() as f64;
    let gathered_mean = gathered.iter().map(luminance).sum::<f64>() / gathered.len() as f64;
    let ratio = rays_mean / exact_mean;
    eprintln!(
        "every texel's light {exact_mean:.5}: the rays' unshadowed mean {rays_mean:.5} \
         ({ratio:.4}), the pyramid gather's {gathered_mean:.5} ({:.4})",
        gathered_mean / exact_mean
    );
    assert!(exact_mean > 0.0, "the map sends light");
    assert!((ratio - 1.0).abs() <= 0.1, "ratio {ratio}");
}

/// Importance-sampled rays visit their receiver's gather taps: their unshadowed sum is the
/// taps' exact luminance total, which is the gather's sum (times N² / π against 1 / π) at
/// every low-resolution pixel of `cornell` at 64², up to the two outputs' f16 rounding
/// (bound: 0.4 % per pixel). Rays drawn from a tap set other than the gather's fail it.
#[test]
fn importance_rays_sum_the_gathers_taps() {
    let ctx = context();
    let (gathered, rays) = cornell_low_res_with(
        &ctx,
        GiSettings {
            importance_rays: true,
            ..GiSettings::default()
        },
    );
    assert_eq!(gathered.len(), rays.len(), "one divisor");
    let dither_squared = 4.0;
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for (g, r) in gathered.iter().zip(&rays) {
        let expected = luminance(g) / dither_squared;
        if expected > 1e-3 {
            compared += 1;
            worst = worst.max((f64::from(r[3]) / expected - 1.0).abs());
        }
    }
    eprintln!("importance rays: {compared} pixels, worst relative difference {worst:.2e}");
    assert!(compared > 500, "only {compared} lit low-resolution pixels");
    assert!(worst <= 4e-3, "unshadowed sum off the gather's by {worst}");
}

/// Importance-sampled rays estimate the blocked light without bias whatever their count:
/// `cornell` at 64² with 16 rays and with 2 per receiver, the frame's blocked light (the
/// luminance of the shadow pass's rgb, summed) agrees. Measured on lavapipe: 0.979; bound
/// ± 0.05. A blocked ray not weighted by its group's total over its own light reads 0.235.
#[test]
fn importance_rays_blocked_light_does_not_depend_on_their_count() {
    let ctx = context();
    let blocked = |rays| {
        let (_, shadow) = cornell_low_res_with(
            &ctx,
            GiSettings {
                importance_rays: true,
                rays,
                ..GiSettings::default()
            },
        );
        shadow.iter().map(luminance).sum::<f64>()
    };
    let many = blocked(16);
    let few = blocked(2);
    let ratio = few / many;
    eprintln!("importance rays: blocked light with 2 rays {ratio:.4} of 16 rays'");
    assert!(many > 0.0, "the blocks shadow the bounce");
    assert!((ratio - 1.0).abs() <= 0.05, "ratio {ratio}");
}
