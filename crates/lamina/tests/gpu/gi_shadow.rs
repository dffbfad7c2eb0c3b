//! The indirect shadow in the frame (mode `shadowed`) against independent truths: R1 with
//! exact BVH visibility (`lamina_core::reference::indirect`), the thin-wall scene's leak
//! region, the CPU RSM texel by texel, a closed-form RSM flux, GI off unchanged, and an
//! occluder that moves between frames. Every bound is measured on lavapipe first and stated
//! beside its test.

use crate::common;
use common::Texels;

use common::{assert_close, context, encode, linear, settings};
use lamina::gi::reference::r1_indirect;
use lamina::gi::rsm::rsm_views;
use lamina::gpu::Context;
use lamina::{FrameOutput, Renderer};
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::reference::indirect::{cpu_receivers, cpu_rsm};
use lamina_core::scene::procedural::{quad, thin_wall, thin_wall_shadow_region};
use lamina_core::scene::{Camera, Light, Material, Scene};

const SIZE: u32 = 64;
const RSM: u32 = 64;

/// GI settings for small frames: the kernel covers the whole RSM, so that every receiver's
/// kernel holds the thin wall's lit wall (whose texels form a column about five texels wide:
/// the light grazes it), and the talk's 9 rays. The composite takes away the blocked
/// *fraction* of the rays (blocked luminance over the same rays' unshadowed luminance, both
/// upsampled alike) rather than subtracting the blocked light clamped at zero, and the rays'
/// texels spread over their strata from pixel to pixel (`trace::stratum_step`). Measured on
/// lavapipe (leak %, shadowed RMSE vs R1 exact in sRGB steps): 9 rays 2.36, 7.79; 16: 1.89,
/// 7.26; 25: 4.42, 7.30; 81: 2.14; 196: 1.61, 7.00. Before, subtracting with the texel at
/// `pixel mod stratum size`: 9 rays 55.8, 13.29; 16: 51.3, 12.67; 25: 19.6, 9.46; 196: 4.27,
/// 7.40. Either change alone at 9 rays: the fraction with `pixel mod size` 51.8, 17.35 (34.3,
/// 13.61 over a 2N × 2N upsample); the spread texels subtracted 11.7, 8.55.
fn gi(mode: GiMode) -> GiSettings {
    GiSettings {
        // The talk's local kernel: what R1 sums.
        gather: GatherMode::Local,
        mode,
        rsm_size: RSM,
        kernel: RSM,
        dither: 4,
        rays: 9,
        grid: 16,
        ..GiSettings::default()
    }
}

/// One frame of `scene` from its camera in `view`.
fn frame(ctx: &Context, scene: &Scene, gi: GiSettings, view: OutputView) -> FrameOutput {
    common::gi_view(ctx, scene, gi, view, (SIZE, SIZE)).0
}

/// R1's `indirect` view of `scene` with exact visibility (linear RGB per pixel).
fn r1_exact(ctx: &Context, scene: &Scene, gi: &GiSettings) -> Vec<[f32; 3]> {
    let renderer = Renderer::new(ctx, settings(SIZE, SIZE)).expect("renderer");
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    r1_indirect(scene, &gpu_scene, &scene.camera, SIZE, SIZE, gi, true)
}

/// The sum of the RGB channels of `image` over the pixels where `keep` is true.
fn sum_where(image: &[[f32; 3]], keep: &[bool]) -> f64 {
    image
        .iter()
        .zip(keep)
        .filter(|(_, &k)| k)
        .map(|(p, _)| f64::from(p[0] + p[1] + p[2]))
        .sum()
}

/// Measured on lavapipe (thin-wall at 64², RSM 64², kernel 64, dither 4, 9 rays, grid 16³),
/// in sRGB8 steps against R1 with exact visibility over the 1603 surface pixels: `shadowed`
/// RMSE 12.46 (max 112), `indirect` RMSE 28.41 (its leak behind the plate; max 103, where the
/// low-resolution passes mix surfaces); over the whole frame 7.79 and 17.77. Bounds: `shadowed`
/// RMSE within 15.5, and at most two thirds of `indirect`'s.
#[test]
fn shadowed_matches_r1_exact_visibility_better_than_indirect() {
    let ctx = context();
    let scene = thin_wall();
    let s = gi(GiMode::Shadowed);
    let expected = encode(&r1_exact(&ctx, &scene, &s));
    let shadowed = frame(&ctx, &scene, s, OutputView::Indirect).rgba8;
    let unshadowed = frame(&ctx, &scene, gi(GiMode::Indirect), OutputView::Indirect).rgba8;
    assert_ne!(shadowed, unshadowed, "mode shadowed subtracted nothing");
    // Max errors measured on lavapipe (at the plate's and the wall's edges): shadowed 112,
    // indirect 103; bounds about 1.25× those.
    let err_s = assert_close(
        "gi_shadow_r1_shadowed",
        SIZE,
        SIZE,
        &shadowed,
        &expected,
        140,
    );
    let err_i = assert_close(
        "gi_shadow_r1_indirect",
        SIZE,
        SIZE,
        &unshadowed,
        &expected,
        130,
    );
    eprintln!("vs R1 exact: shadowed {err_s:?}\n             indirect {err_i:?}");
    let err_s = common::surface_error(&scene, (SIZE, SIZE), &shadowed, &expected);
    let err_i = common::surface_error(&scene, (SIZE, SIZE), &unshadowed, &expected);
    assert!(
        err_s.rmse <= 15.5,
        "shadowed RMSE {} > 15.5: {err_s:?}",
        err_s.rmse
    );
    assert!(
        err_s.rmse <= err_i.rmse * 2.0 / 3.0,
        "shadowed (RMSE {}) is not clearly closer to R1 exact than indirect (RMSE {})",
        err_s.rmse,
        err_i.rmse
    );
}

/// Behind the thin wall's plate the exact one-bounce light is zero (see the scene's docs);
/// unshadowed, the gather leaks the wall's light there. Measured on lavapipe (1039 pixels,
/// 9 rays): the shadowed light there is 2.36 % of the unshadowed (see [`gi`] for other ray
/// counts and for the plain subtraction's leak). Bound: 5 %.
#[test]
fn thin_wall_leaks_at_most_five_percent_behind_the_plate() {
    let ctx = context();
    let scene = thin_wall();
    let region = thin_wall_shadow_region(&scene.camera, SIZE, SIZE);
    let pixels = region.iter().filter(|&&r| r).count();
    assert!(pixels > 200, "only {pixels} pixels behind the plate");
    let shadowed = linear(&frame(&ctx, &scene, gi(GiMode::Shadowed), OutputView::Indirect).rgba8);
    let unshadowed = linear(&frame(&ctx, &scene, gi(GiMode::Indirect), OutputView::Indirect).rgba8);
    let (s, u) = (
        sum_where(&shadowed, &region),
        sum_where(&unshadowed, &region),
    );
    eprintln!(
        "behind the plate ({pixels} pixels): shadowed {s:.4}, unshadowed {u:.4} ({:.2} %)",
        100.0 * s / u
    );
    assert!(u > 0.01 * pixels as f64, "no leak to remove: {u}");
    assert!(s <= 0.05 * u, "shadowed {s} > 5 % of unshadowed {u}");
}

/// Every RSM layer of `scene` at `size²` (1 of them), read back.
fn gpu_rsm(ctx: &Context, scene: &Scene, size: u32) -> (Texels, Texels, Texels) {
    common::gpu_rsm(ctx, scene, size, 1)
}

/// Measured on lavapipe (thin-wall, 64²): of 4096 texels, 3584 away from silhouettes, all of
/// them covered on both; worst position error 1.3e-6 world units, normal 1 − cos 0, flux
/// 5.8e-4 relative. Bounds: 1e-5 world units, 1e-5, 1e-3 (the measured half-float flux error
/// plus a half step).
#[test]
fn rsm_texels_match_the_cpu_rsm() {
    let ctx = context();
    let scene = thin_wall();
    let size = 64;
    let (position, normal, flux) = gpu_rsm(&ctx, &scene, size);
    let renderer = Renderer::new(&ctx, settings(SIZE, SIZE)).expect("renderer");
    let projection = rsm_views(&renderer.upload(&ctx, &scene).expect("upload"), size)[0]
        .projection
        .expect("a projection");
    let cpu = cpu_rsm(&scene, &projection, &scene.lights[0], size);
    let at = |x: i64, y: i64| cpu.texels[(y * i64::from(size) + x) as usize];
    // A texel is on a silhouette when a neighbour's coverage or surface differs from its own.
    let silhouette = |x: i64, y: i64| {
        let me = at(x, y);
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= i64::from(size) || ny >= i64::from(size) {
                    return false;
                }
                match (me, at(nx, ny)) {
                    (Some(a), Some(b)) => a.normal.dot(b.normal) < 0.999,
                    (None, None) => false,
                    _ => true,
                }
            })
        })
    };
    let (mut compared, mut covered) = (0, 0);
    let (mut worst_p, mut worst_n, mut worst_f) = (0f32, 0f32, 0f32);
    for y in 0..i64::from(size) {
        for x in 0..i64::from(size) {
            if silhouette(x, y) {
                continue;
            }
            compared += 1;
            let i = (y * i64::from(size) + x) as usize;
            let gpu_covered = position[i][3] > 0.5;
            let Some(vpl) = at(x, y) else {
                assert!(!gpu_covered, "texel ({x}, {y}) covered on the GPU only");
                continue;
            };
            assert!(gpu_covered, "texel ({x}, {y}) covered on the CPU only");
            covered += 1;
            let p = glam::Vec3::from_slice(&position[i][..3]);
            let n = glam::Vec3::from_slice(&normal[i][..3]);
            let f = glam::Vec3::from_slice(&flux[i][..3]);
            worst_p = worst_p.max((p - vpl.position).length());
            worst_n = worst_n.max(1.0 - n.normalize().dot(vpl.normal));
            let scale = vpl.flux.max_element().max(1e-12);
            worst_f = worst_f.max((f - vpl.flux).abs().max_element() / scale);
        }
    }
    eprintln!(
        "{compared} texels compared ({covered} covered): position {worst_p:e}, normal {worst_n:e}, flux {worst_f:e}"
    );
    assert!(compared > 3000 && covered > 2000, "{compared} {covered}");
    assert!(worst_p <= 1e-5, "position error {worst_p}");
    assert!(worst_n <= 1e-5, "normal error {worst_n}");
    assert!(worst_f <= 1e-3, "flux error {worst_f}");
}

/// A square of side 2 and albedo ρ under a directional light of radiance scale E at angle θ
/// to its normal: the RSM's texels together carry Φ = ρ E A cos θ (the square's area as the
/// light sees it). Measured on lavapipe at 64²: 0.02 % off (texels on the square's edge are in
/// or out by their centres). Bound: 0.5 %.
#[test]
fn total_rsm_flux_of_a_lit_square_is_albedo_times_irradiance_times_area() {
    let ctx = context();
    let albedo = [0.8, 0.5, 0.25];
    let direction = glam::Vec3::new(0.4, -0.3, -1.0);
    let intensity = 2.5;
    let scene = Scene {
        camera: Camera::default(),
        meshes: vec![quad(
            [0.0, 0.0, 0.0],
            1.0,
            Material {
                base_color: [albedo[0], albedo[1], albedo[2], 1.0],
                ..Material::default()
            },
        )],
        lights: vec![Light::Directional {
            direction: direction.into(),
            color: [1.0, 1.0, 1.0],
            intensity,
        }],
        background: [0.0; 3],
        gi: None,
    };
    let (_, _, flux) = gpu_rsm(&ctx, &scene, 64);
    let cos = direction.normalize().dot(glam::Vec3::NEG_Z);
    for k in 0..3 {
        let total: f64 = flux.iter().map(|f| f64::from(f[k])).sum();
        let expected = f64::from(albedo[k] * intensity * 4.0 * cos);
        let rel = (total - expected).abs() / expected;
        eprintln!("channel {k}: total flux {total:.5}, closed form {expected:.5} ({rel:.4})");
        // Measured at most 0.02 %; bound 1.5× that.
        assert!(rel <= 3e-4, "channel {k}: {total} vs {expected}");
    }
}

/// GI off leaves the frame exactly as it was: the default scene rendered with default
/// settings and with GI settings that carry other numbers but mode off are bit-identical.
#[test]
fn gi_off_is_bit_identical_whatever_the_other_gi_numbers() {
    let ctx = context();
    let scene = lamina_core::scene::resolve("default").expect("default scene");
    let plain = common::render(&ctx, &scene, settings(SIZE, SIZE)).rgba8;
    let odd = GiSettings {
        mode: GiMode::Off,
        gather: GatherMode::Local,
        rsm_size: 64,
        kernel: 12,
        dither: 3,
        rays: 5,
        shared_rays: false,
        importance_rays: false,
        shadow_roulette: 3.0,
        grid: 7,
        gather_divisor: lamina_core::gi::Divisor::Fixed(3),
        shadow_divisor: lamina_core::gi::Divisor::Fixed(1),
        distance_guard: 0.5,
        blocker_budget: 100,
        transparent_light: false,
        shadow_filter: 7,
    };
    let other = common::render(
        &ctx,
        &scene,
        lamina::Settings {
            gi: odd,
            ..settings(SIZE, SIZE)
        },
    )
    .rgba8;
    assert!(plain.iter().any(|&b| b != plain[0]), "a blank frame");
    assert!(
        plain == other,
        "GI off with other GI numbers changed the image"
    );
}

/// The thin wall with its plate moved along x to `x`.
fn plate_at(x: f32) -> Scene {
    let mut scene = thin_wall();
    let plate = scene
        .meshes
        .iter_mut()
        .find(|m| m.name.contains("plate"))
        .expect("a plate");
    plate.transform([x + 1.0, 0.0, 0.0], [1.0, 1.0, 1.0], 0.0);
    scene
}

/// Moving the plate from x = 0 to x = −1 between two frames of one renderer: the blocked light
/// appears on the floor strip −0.9 < x < −0.1 (behind the plate's new place, open to the wall
/// before), and moving it back makes it disappear again (the first image, bit for bit).
/// Measured on lavapipe (9 rays): mean linear blocked light on the strip 3e-5 before, 0.036
/// after.
/// Bounds: below 0.002 before, over 0.01 after.
#[test]
fn moving_the_plate_moves_the_blocked_light() {
    let ctx = context();
    let s = lamina::Settings {
        gi: gi(GiMode::Shadowed),
        output: OutputView::Blocked,
        ..settings(SIZE, SIZE)
    };
    let mut renderer = Renderer::new(&ctx, s).expect("renderer");
    let mut blocked = |scene: &Scene| {
        let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
        renderer
            .render(&ctx, &gpu_scene, &scene.camera)
            .expect("render")
            .rgba8
    };
    let (open, closed) = (plate_at(0.0), plate_at(-1.0));
    let (before, after, again) = (blocked(&open), blocked(&closed), blocked(&open));
    assert_eq!(
        before, again,
        "the first scene rendered again differs: stale state"
    );
    // The floor strips, from the receivers the camera sees (the camera does not move).
    let receivers = cpu_receivers(&open, &open.camera, SIZE, SIZE);
    let strip = |lo: f32, hi: f32| -> Vec<bool> {
        receivers
            .iter()
            .map(|r| {
                r.is_some_and(|r| {
                    r.position.y.abs() < 1e-3
                        && r.position.x > lo
                        && r.position.x < hi
                        && r.position.z.abs() < 1.8
                })
            })
            .collect()
    };
    let between = strip(-0.9, -0.1);
    assert!(
        between.iter().filter(|&&k| k).count() > 100,
        "a strip too small"
    );
    let mean = |image: &[u8], keep: &[bool]| {
        let n = keep.iter().filter(|&&k| k).count().max(1);
        sum_where(&linear(image), keep) / (3 * n) as f64
    };
    let (b0, b1) = (mean(&before, &between), mean(&after, &between));
    eprintln!("blocked light on the strip: {b0:.5} -> {b1:.5}");
    assert!(
        b0 < 0.002,
        "blocked light on the strip before the plate came: {b0}"
    );
    assert!(
        b1 > 0.01,
        "no blocked light behind the plate's new place: {b1}"
    );
}

/// The frame times the grid and the shadow trace in their own scopes (where the adapter has
/// timestamp queries, as lavapipe does).
#[test]
fn shadowed_frames_time_the_grid_and_the_trace() {
    let ctx = context();
    let scene = thin_wall();
    let out = frame(&ctx, &scene, gi(GiMode::Shadowed), OutputView::Final);
    let has_timestamps = ctx
        .adapter
        .features()
        .contains(wgpu::Features::TIMESTAMP_QUERY);
    let labels: Vec<&str> = out.pass_ms.iter().map(|(l, _)| l.as_str()).collect();
    eprintln!("passes: {labels:?}");
    assert!(has_timestamps, "lavapipe has timestamp queries");
    for scope in ["gi.grid", "gi.shadow", "gi.upsample", "gi.gather"] {
        assert!(labels.contains(&scope), "no {scope} in {labels:?}");
    }
}

/// The GI debug views under MSAA resolve like the final view does: the `indirect` view at 4
/// samples matches the single-sample one away from edges. Measured on lavapipe: 1.7 % of the
/// pixels differ by more than a step (all on edges, where the samples mix the black plate and
/// the lit floor), RMSE 8.2; 406 pixels have red above 4/255 (9 rays). Bounds: 4 %, RMSE 12,
/// 300 pixels (an unresolved frame is black).
#[test]
fn debug_views_resolve_under_msaa() {
    let ctx = context();
    let scene = thin_wall();
    let view = |msaa: u32| {
        let s = lamina::Settings {
            gi: gi(GiMode::Shadowed),
            output: OutputView::Indirect,
            msaa,
            ..settings(SIZE, SIZE)
        };
        common::render(&ctx, &scene, s).rgba8
    };
    let (one, four) = (view(1), view(4));
    // Measured: max 149 (a few edge pixels where samples see different surfaces); bound about 1.25x.
    let err = assert_close("gi_shadow_msaa_indirect", SIZE, SIZE, &four, &one, 186);
    eprintln!("indirect view, 4 samples vs 1: {err:?}");
    assert!(
        err.pct_pixels_off <= 4.0 && err.rmse <= 12.0,
        "4 samples vs 1: {err:?}"
    );
    let lit = one.chunks_exact(4).filter(|p| p[0] > 4).count();
    eprintln!("{lit} pixels lit");
    assert!(lit > 300, "a dark frame: {lit} pixels lit");
}

/// The grid view replaces the whole frame with the heat map, the same at 1 and 4 samples (each
/// sample takes its pixel's colour): every ray toward the thin wall's floor crosses cells that
/// list blockers, so no pixel over the floor is black.
#[test]
fn the_grid_view_shows_the_heat_map_over_the_whole_frame() {
    let ctx = context();
    let scene = thin_wall();
    let view = |msaa: u32| {
        let s = lamina::Settings {
            gi: gi(GiMode::Indirect),
            output: OutputView::Grid,
            msaa,
            ..settings(SIZE, SIZE)
        };
        common::render(&ctx, &scene, s).rgba8
    };
    let (one, four) = (view(1), view(4));
    assert!(one == four, "the grid view differs under MSAA");
    let floor = cpu_receivers(&scene, &scene.camera, SIZE, SIZE);
    let mut lit = 0;
    for (i, r) in floor.iter().enumerate() {
        if r.is_some() {
            let p = &one[4 * i..4 * i + 3];
            assert!(
                p.iter().any(|&c| c > 0),
                "pixel {i} over a surface is black"
            );
            lit += 1;
        }
    }
    assert!(lit > 1000, "{lit}");
}

/// Sixty stacked squares, each across the whole grid, under a light: each of their 120
/// triangles overlaps some 150 of the 16³ cells, twice what the grid's first pool holds
/// ([`lamina::gi::grid::nodes_estimate`]: 8 per triangle and 2 per cell).
fn stacked_squares() -> Scene {
    let mut scene = thin_wall();
    scene.meshes = (0..60)
        .map(|i| {
            let mut m = quad(
                [0.0; 3],
                1.0,
                Material {
                    base_color: [0.5, 0.5, 0.5, 1.0],
                    ..Material::default()
                },
            );
            m.transform_by(
                &(glam::Mat4::from_translation([0.0, 0.05 * i as f32, 0.0].into())
                    * glam::Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
            );
            m
        })
        .collect();
    scene
}

/// A frame whose blocker grid overflows its pool reports the growth (in `render` and in the
/// asynchronous `submit`/`poll_stats` path), and the frames after it fit and agree.
#[test]
fn an_overflowing_blocker_grid_grows() {
    let ctx = context();
    let scene = stacked_squares();
    let s = lamina::Settings {
        gi: gi(GiMode::Shadowed),
        output: OutputView::Blocked,
        ..settings(SIZE, SIZE)
    };
    let mut renderer = Renderer::new(&ctx, s.clone()).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let first = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    let grown = first.gi_grid_grown_to.expect("the first frame overflows");
    let second = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    let third = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    eprintln!("grid pool grown to {grown}");
    assert_eq!(second.gi_grid_grown_to, None, "the grown pool overflows");
    assert!(second.rgba8 == third.rgba8, "frames after growth differ");

    let mut renderer = Renderer::new(&ctx, s).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    let mut reported = None;
    for _ in 0..50 {
        renderer
            .submit(&ctx, &gpu_scene, &scene.camera)
            .expect("submit");
        if let Some(report) = renderer.poll_stats(&ctx).expect("poll") {
            if report.gi_grid_grown_to.is_some() {
                reported = report.gi_grid_grown_to;
                break;
            }
        }
    }
    assert_eq!(
        reported,
        Some(grown),
        "submit's statistics grew the grid alike"
    );
}

/// The views split the indirect light exactly (`docs/indirect-illumination.md`, output views):
/// in mode `shadowed`, the `indirect` view (what is kept) plus the `blocked` view (what the
/// shadow takes away) is mode `indirect`'s unshadowed light, pixel by pixel. Each view is
/// encoded to sRGB8 on its own, so the sum in linear light holds within the encoding's half
/// steps (up to about 0.0045 linear each near white): measured on lavapipe (thin-wall, 64²):
/// max 0.0053 linear, mean 0.00007, with 99.9 of blocked light in total.
#[test]
fn shadowed_plus_blocked_is_the_unshadowed_indirect_light() {
    let ctx = context();
    let scene = thin_wall();
    let kept = linear(&frame(&ctx, &scene, gi(GiMode::Shadowed), OutputView::Indirect).rgba8);
    let blocked = linear(&frame(&ctx, &scene, gi(GiMode::Shadowed), OutputView::Blocked).rgba8);
    let whole = linear(&frame(&ctx, &scene, gi(GiMode::Indirect), OutputView::Indirect).rgba8);
    let (mut worst, mut sum, mut blocked_sum) = (0.0f32, 0.0f64, 0.0f64);
    for ((k, b), w) in kept.iter().zip(&blocked).zip(&whole) {
        for c in 0..3 {
            let e = (k[c] + b[c] - w[c]).abs();
            worst = worst.max(e);
            sum += f64::from(e);
            blocked_sum += f64::from(b[c]);
        }
    }
    let mean = sum / (3 * kept.len()) as f64;
    eprintln!("shadowed + blocked vs indirect: max {worst:.5}, mean {mean:.6}, blocked total {blocked_sum:.2}");
    assert!(
        blocked_sum > 1.0,
        "the plate blocks light: the split is not trivial"
    );
    assert!(worst <= 0.006 && mean <= 0.0002, "max {worst}, mean {mean}");
}
