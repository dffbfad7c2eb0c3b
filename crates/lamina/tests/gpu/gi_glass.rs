//! Light through transparent surfaces (`gi/transmittance.rs`, `docs/indirect-illumination.md`,
//! "Light through transparent surfaces") against independent truths:
//!
//! - the transmittance map and the filtered flux of a spot light's RSM, read back, against a
//!   closed-form ray cast through the panes (the exact product of their transmittances);
//! - the direct light on a floor behind a pane, per pixel, against Lambert times the rule
//!   (over `1 − α`, multiply `1 − α + α·c`), with two techniques, and two stacked panes in
//!   either draw order;
//! - the light a floor lit through red glass bounces onto a wall, against R2
//!   (`lamina_core::reference::one_bounce`, which filters both legs; here only the first leg
//!   crosses glass, the one the GPU models).
//!
//! Measured on lavapipe (llvmpipe); the numbers are beside each test.

use crate::common;

use common::{context, encode, settings};
use glam::{Mat4, Vec3};
use lamina::gi::rsm::Rsm;
use lamina::gpu::profiler::PassTimer;
use lamina::gpu::readback::TextureCopy;
use lamina::{Renderer, TechniqueKind};
use lamina_core::color::{f16_to_f32, srgb_to_linear};
use lamina_core::gi::{light_radiance_at, GiMode, GiSettings, OutputView};
use lamina_core::reference::indirect::cpu_receivers;
use lamina_core::reference::one_bounce::{one_bounce_image, Estimator, OneBounceSettings};
use lamina_core::scene::procedural::{parallelogram, quad};
use lamina_core::scene::{BlendMode, Camera, Light, Material, Mesh, Scene};

const SIZE: u32 = 96;
const RSM: u32 = 64;
const LIGHT: [f32; 3] = [0.0, 2.0, 0.0];

/// A pane's blend mode, straight-alpha colour and the rule's transmittance.
type Pane = (BlendMode, [f32; 4], [f32; 3]);
/// `over` at α 0.5: passes 0.5.
const OVER: Pane = (BlendMode::Over, [0.3, 0.6, 0.9, 0.5], [0.5; 3]);
/// A red filter, `multiply` at α 0.9 with colour (1, 0.2, 0.2): passes 1 − 0.9 + 0.9 c.
const RED: Pane = (BlendMode::Multiply, [1.0, 0.2, 0.2, 0.9], [1.0, 0.28, 0.28]);

/// The pane's rectangle in x and z.
const PANE_X: [f32; 2] = [-0.9, -0.1];
/// Largest |GPU / Lambert − rule| allowed behind and beside a pane: 1.5× the worst measured,
/// 0.0084 (sRGB8 rounding of the open floor), on two hosts.
const GLASS_RULE_BOUND: f32 = 0.0125;
const PANE_Z: [f32; 2] = [-0.5, 0.5];

/// A horizontal transparent rectangle at height `y` over `PANE_X × PANE_Z` (or `half`-wide
/// around the origin when given).
fn pane(y: f32, (blend, rgba, _): Pane, half: Option<f32>) -> Mesh {
    let mut material = Material::with_alpha([rgba[0], rgba[1], rgba[2]], rgba[3]);
    material.blend = blend;
    let ([x0, x1], [z0, z1]) = match half {
        Some(h) => ([-h, h], [-h, h]),
        None => (PANE_X, PANE_Z),
    };
    parallelogram(
        "pane",
        [x0, y, z0],
        [0.0, 0.0, z1 - z0],
        [x1 - x0, 0.0, 0.0],
        material,
    )
}

/// A black opaque cap just above the light, which its map cannot see: it makes the opaque
/// meshes' bounds enclose the light, so that the map's depth range (fitted to those bounds)
/// reaches the panes between the light and the floor (`docs/indirect-illumination.md`, "Light through transparent surfaces").
fn lamp_cap() -> Mesh {
    let down = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    let mut cap = quad([0.0; 3], 0.05, Material::with_alpha([0.0; 3], 1.0));
    cap.transform_by(&(Mat4::from_translation(Vec3::new(0.0, 2.2, 0.0)) * down));
    cap
}

/// A white floor 2 × 2 at y = 0 under a spot light 2 above it, and `panes`; the camera stands
/// below the panes' height, so it never looks through them at the floor.
fn floor_scene(panes: Vec<Mesh>) -> Scene {
    let up = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    let mut floor = quad([0.0; 3], 1.0, Material::with_alpha([0.8; 3], 1.0));
    floor.transform_by(&up);
    let mut meshes = vec![floor, lamp_cap()];
    meshes.extend(panes);
    Scene {
        camera: Camera {
            eye: [0.0, 0.9, 2.6],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 50.0,
            near: 0.1,
            far: 20.0,
        },
        meshes,
        lights: vec![Light::Spot {
            position: LIGHT,
            direction: [0.0, -1.0, 0.0],
            color: [1.0; 3],
            intensity: 3.0,
            cone_degrees: 40.0,
        }],
        background: [0.0; 3],
        gi: None,
    }
}

/// Where the segment from `p` to the light crosses the plane `y`: inside the pane's rectangle
/// shrunk by `margin` (`Some(true)`), outside it grown by `margin` (`Some(false)`), or near
/// its edge (`None`).
fn behind_pane(p: Vec3, y: f32, margin: f32) -> Option<bool> {
    let l = Vec3::from(LIGHT);
    let t = (y - p.y) / (l.y - p.y);
    let q = p + (l - p) * t;
    let inside = |m: f32| {
        q.x > PANE_X[0] + m && q.x < PANE_X[1] - m && q.z > PANE_Z[0] + m && q.z < PANE_Z[1] - m
    };
    if inside(margin) {
        Some(true)
    } else if !inside(-margin) {
        Some(false)
    } else {
        None
    }
}

/// The `direct` view of `scene` with `technique`, linear RGB per pixel.
fn direct(scene: &Scene, technique: TechniqueKind) -> Vec<[f32; 3]> {
    direct_lit(scene, technique, true)
}

/// [`direct`] with [`GiSettings::transparent_light`] `transparent_light`.
fn direct_lit(scene: &Scene, technique: TechniqueKind, transparent_light: bool) -> Vec<[f32; 3]> {
    let ctx = context();
    let s = lamina::Settings {
        technique,
        gi: GiSettings {
            mode: GiMode::Indirect,
            rsm_size: RSM,
            kernel: 16,
            transparent_light,
            ..GiSettings::default()
        },
        output: OutputView::Direct,
        ..settings(SIZE, SIZE)
    };
    let mut renderer = Renderer::new(&ctx, s).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
    let out = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    common::linear(&out.rgba8)
}

/// Per channel, over the floor pixels behind the panes (the segment to the light crosses the
/// rectangle at `y`, 0.06 from its edges: a shadow-map texel there is 0.03), the largest
/// deviation of GPU / Lambert from `rule`, and the same over the open floor from 1. Returns
/// (behind, open, pixels behind, pixels open).
fn deviations(
    scene: &Scene,
    gpu: &[[f32; 3]],
    y: f32,
    rule: [f32; 3],
) -> ([f32; 3], [f32; 3], usize, usize) {
    let light = &scene.lights[0];
    let receivers = cpu_receivers(scene, &scene.camera, SIZE, SIZE);
    let (mut behind, mut open) = ([0.0f32; 3], [0.0f32; 3]);
    let (mut n_behind, mut n_open) = (0, 0);
    for (r, g) in receivers.iter().zip(gpu) {
        let Some(r) = r
            .as_ref()
            .filter(|r| r.lit && r.normal.y > 0.5 && r.position.y < 0.01)
        else {
            continue;
        };
        let to_light = (Vec3::from(LIGHT) - r.position).normalize();
        let lambert = r.normal.dot(to_light).max(0.0);
        let unshadowed =
            r.albedo * Vec3::from(light_radiance_at(light, r.position.into())) * lambert;
        // Dark pixels (the spot's edge) say little about a ratio.
        if unshadowed.min_element() < 0.1 {
            continue;
        }
        let (target, expected, count) = match behind_pane(r.position, y, 0.06) {
            Some(true) => (&mut behind, rule, &mut n_behind),
            Some(false) => (&mut open, [1.0; 3], &mut n_open),
            None => continue,
        };
        *count += 1;
        for k in 0..3 {
            target[k] = target[k].max((g[k] / unshadowed[k] - expected[k]).abs());
        }
    }
    (behind, open, n_behind, n_open)
}

#[test]
fn the_transmittance_map_and_the_flux_hold_the_exact_product_of_the_panes() {
    // Two panes, over at y = 1 and the red filter at y = 1.4, in both draw orders; the RSM's
    // texels against a ray cast from the light through each texel's centre.
    let ctx = context();
    let read = |scene: &Scene| {
        let renderer = Renderer::new(&ctx, settings(64, 64)).expect("renderer");
        let gpu_scene = renderer.upload(&ctx, scene).expect("upload");
        let mut rsm = Rsm::new(&ctx, renderer.layouts(), RSM, 1).expect("rsm");
        rsm.prepare(&ctx, &gpu_scene);
        let timer = PassTimer::new(&ctx);
        let copies = ctx
            .scoped("transmittance", || {
                let mut encoder = ctx.device.create_command_encoder(&Default::default());
                rsm.encode(&mut encoder, &gpu_scene, &timer);
                let copies = [&rsm.transmittance.texture, &rsm.flux]
                    .map(|t| TextureCopy::record(&ctx.device, &mut encoder, t, 8));
                ctx.queue.submit([encoder.finish()]);
                copies
            })
            .expect("no GPU error");
        let projection = rsm.views[0].projection.expect("a spot light's map");
        let [t, flux] = copies.map(|c| {
            let halves = bytemuck::pod_collect_to_vec::<u8, u16>(&c.read(&ctx).expect("read"));
            halves
                .chunks_exact(4)
                .map(|c| Vec3::new(f16_to_f32(c[0]), f16_to_f32(c[1]), f16_to_f32(c[2])))
                .collect::<Vec<_>>()
        });
        (t, flux, projection)
    };
    let (_, open_flux, _) = read(&floor_scene(vec![]));
    let product = Vec3::from(OVER.2) * Vec3::from(RED.2);
    for (order, panes) in [
        (
            "over first",
            vec![pane(1.0, OVER, None), pane(1.4, RED, None)],
        ),
        (
            "red first",
            vec![pane(1.4, RED, None), pane(1.0, OVER, None)],
        ),
    ] {
        let (t, flux, projection) = read(&floor_scene(panes));
        let (mut worst_t, mut worst_flux, mut counted) = (0.0f32, 0.0f32, [0usize; 3]);
        for y in 0..RSM {
            for x in 0..RSM {
                let i = (y * RSM + x) as usize;
                let (origin, dir) = projection.texel_ray([x, y], RSM);
                // The floor (y = 0, |x|, |z| ≤ 1) and each pane the ray crosses before it.
                let at = |h: f32| origin + dir * ((h - origin.y) / dir.y);
                let floor = at(0.0);
                if floor.x.abs() > 1.0 || floor.z.abs() > 1.0 {
                    continue;
                }
                let inside = |p: Vec3, m: f32| {
                    p.x > PANE_X[0] + m
                        && p.x < PANE_X[1] - m
                        && p.z > PANE_Z[0] + m
                        && p.z < PANE_Z[1] - m
                };
                let (a, b) = (at(1.0), at(1.4));
                // Texels whose centre is within a texel (0.03 at the panes) of an edge are
                // left out: the rasterizer's coverage rule decides them.
                let clear = |p: Vec3| inside(p, 0.04) || !inside(p, -0.04);
                if !clear(a) || !clear(b) {
                    continue;
                }
                let mut expected = Vec3::ONE;
                if inside(a, 0.0) {
                    expected *= Vec3::from(OVER.2);
                }
                if inside(b, 0.0) {
                    expected *= Vec3::from(RED.2);
                }
                let class = usize::from(inside(a, 0.0)) + usize::from(inside(b, 0.0));
                counted[class] += 1;
                worst_t = worst_t.max((t[i] - expected).abs().max_element());
                let ratio = flux[i] / open_flux[i];
                worst_flux = worst_flux.max((ratio - expected).abs().max_element());
            }
        }
        eprintln!(
            "{order}: texels open / behind one / behind both {counted:?}; transmittance max error \
             {worst_t:.2e}, flux ratio max error {worst_flux:.2e} (product {product})"
        );
        // Measured on lavapipe: 360 texels behind both panes, 798 open, in either order:
        // transmittance max error 1.07e-4 (the f16 rounding of 0.14), flux ratio 1.03e-4.
        // Seen from the light the upper pane hides the lower one: no texel sees only one.
        assert!(counted[0] > 100 && counted[2] > 100, "{counted:?}");
        // Measured 1.07e-4 on two hosts; bound: measured + about one half-float step at 0.14.
        assert!(worst_t < 2.5e-4, "{order}: transmittance off by {worst_t}");
        assert!(
            worst_flux < 2.5e-4,
            "{order}: flux ratio off by {worst_flux}"
        );
    }
}

#[test]
fn direct_light_behind_a_pane_follows_the_blend_rule() {
    for technique in [TechniqueKind::LinkedList, TechniqueKind::WeightedBlended] {
        for p in [OVER, RED] {
            let scene = floor_scene(vec![pane(1.0, p, None)]);
            let gpu = direct(&scene, technique);
            let (behind, open, n_behind, n_open) = deviations(&scene, &gpu, 1.0, p.2);
            eprintln!(
                "{technique} {}: {n_behind} pixels behind, max |GPU/Lambert − rule| {behind:?}; \
                 {n_open} open, max |GPU/Lambert − 1| {open:?}",
                p.0
            );
            assert!(n_behind > 200 && n_open > 500, "{n_behind} {n_open}");
            // Measured on lavapipe, both techniques alike (the map does not depend on the
            // camera's technique): 632 pixels behind, over 0.0048, multiply 0.0082 / 0.0031 /
            // 0.0031; 1248 open, 0.0084 (sRGB8 rounding). Bound: 1.5× the worst, 0.0125 (the issue asked for 0.05).
            assert!(
                behind.iter().all(|&d| d < GLASS_RULE_BOUND),
                "{technique} {}: {behind:?}",
                p.0
            );
            assert!(
                open.iter().all(|&d| d < GLASS_RULE_BOUND),
                "{technique} {}: {open:?}",
                p.0
            );
        }
    }
}

/// With `transparent_light` off the panes stay out of the light, as in the talk: the floor
/// behind the red filter gets the open floor's light. Measured on lavapipe: max |GPU/Lambert −
/// 1| 0.0082 behind (632 px), 0.0084 open (1248 px), sRGB8 rounding; with it on, the same
/// pixels are 0.0082 / 0.0031 / 0.0031 from the rule (above).
#[test]
fn without_transparent_light_the_floor_behind_a_pane_is_lit_as_if_open() {
    let scene = floor_scene(vec![pane(1.0, RED, None)]);
    let gpu = direct_lit(&scene, TechniqueKind::LinkedList, false);
    let (behind, open, n_behind, n_open) = deviations(&scene, &gpu, 1.0, [1.0; 3]);
    eprintln!("transparent light off: {n_behind} behind {behind:?}, {n_open} open {open:?}");
    assert!(n_behind > 200 && n_open > 500, "{n_behind} {n_open}");
    assert!(
        behind.iter().chain(&open).all(|&d| d < GLASS_RULE_BOUND),
        "{behind:?} {open:?}"
    );
}

/// A pane between the spot light and the floor with no opaque surface near the light (no
/// [`lamp_cap`]): the pane lies outside the opaque meshes' bounds, which are only the floor's,
/// nearer the light than all of them. The light's depth range takes in the filtering meshes'
/// bounds too, so the pane filters the direct light by the rule; fitted to the opaque bounds
/// alone its near plane clipped the pane and the floor behind it was lit as if open.
/// Measured on lavapipe (linked list): 632 pixels behind, over 0.0048, multiply 0.0082 / 0.0031 /
/// 0.0031; 1248 open, 0.0084 — the capped scene's numbers.
#[test]
fn a_pane_outside_the_opaque_bounds_filters_the_direct_light() {
    for p in [OVER, RED] {
        let mut scene = floor_scene(vec![pane(1.0, p, None)]);
        // floor_scene's meshes: the floor, the lamp cap, then the panes.
        scene.meshes.remove(1);
        let opaque_top = scene
            .meshes
            .iter()
            .filter(|m| !m.is_transparent())
            .flat_map(|m| m.positions.iter().map(|q| q[1]))
            .fold(f32::MIN, f32::max);
        assert!(
            opaque_top < 0.5,
            "the pane at 1.0 is inside the opaque bounds"
        );
        let gpu = direct(&scene, TechniqueKind::LinkedList);
        let (behind, open, n_behind, n_open) = deviations(&scene, &gpu, 1.0, p.2);
        eprintln!(
            "no cap, {}: {n_behind} pixels behind, max |GPU/Lambert − rule| {behind:?}; \
             {n_open} open, max |GPU/Lambert − 1| {open:?}",
            p.0
        );
        assert!(n_behind > 200 && n_open > 500, "{n_behind} {n_open}");
        // The bound of the capped scene's test: 0.0125.
        assert!(
            behind.iter().all(|&d| d < GLASS_RULE_BOUND),
            "{}: {behind:?}",
            p.0
        );
        assert!(
            open.iter().all(|&d| d < GLASS_RULE_BOUND),
            "{}: {open:?}",
            p.0
        );
    }
}

#[test]
fn two_stacked_panes_cast_the_product_in_either_draw_order() {
    let product = [0, 1, 2].map(|k| OVER.2[k] * RED.2[k]);
    let mut images = Vec::new();
    for panes in [
        vec![pane(1.0, OVER, None), pane(1.0 + 1e-3, RED, None)],
        vec![pane(1.0 + 1e-3, RED, None), pane(1.0, OVER, None)],
    ] {
        let scene = floor_scene(panes);
        let gpu = direct(&scene, TechniqueKind::LinkedList);
        let (behind, open, n_behind, _) = deviations(&scene, &gpu, 1.0, product);
        eprintln!("stacked: {n_behind} pixels behind, max |GPU/Lambert − product| {behind:?}, open {open:?}");
        // Measured on lavapipe: max 0.0048 / 0.0025 / 0.0025 behind, 0.0084 open.
        assert!(n_behind > 200);
        assert!(behind.iter().all(|&d| d < GLASS_RULE_BOUND), "{behind:?}");
        assert!(open.iter().all(|&d| d < GLASS_RULE_BOUND), "{open:?}");
        images.push(gpu);
    }
    // Two factors commute exactly in floating point, whichever is stored first.
    assert!(images[0] == images[1], "the draw order changed the shadow");
}

/// A white floor lit through a red filter that covers the spot's whole cone, and a white wall
/// behind, out of the cone, that only the floor's bounce reaches (below the glass: that leg
/// crosses none). Seen from in front, below the glass.
fn red_glass_room(glass: bool) -> Scene {
    let white = Material::with_alpha([0.8; 3], 1.0);
    let floor = parallelogram(
        "floor",
        [-1.0, 0.0, -1.0],
        [0.0, 0.0, 2.0],
        [2.0, 0.0, 0.0],
        white.clone(),
    );
    let wall = parallelogram(
        "wall",
        [-1.0, 0.0, -1.0],
        [2.0, 0.0, 0.0],
        [0.0, 0.9, 0.0],
        white,
    );
    let mut meshes = vec![floor, wall, lamp_cap()];
    if glass {
        meshes.push(pane(1.0, RED, Some(0.8)));
    }
    Scene {
        camera: Camera {
            eye: [0.0, 0.45, 2.2],
            target: [0.0, 0.35, -1.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 20.0,
        },
        meshes,
        lights: vec![Light::Spot {
            position: LIGHT,
            direction: [0.0, -1.0, 0.0],
            color: [1.0; 3],
            intensity: 6.0,
            cone_degrees: 25.0,
        }],
        background: [0.0; 3],
        gi: None,
    }
}

#[test]
fn light_through_red_glass_bounces_red() {
    const S: u32 = 64;
    let ctx = context();
    let gi = GiSettings {
        mode: GiMode::Indirect,
        rsm_size: RSM,
        kernel: 16,
        dither: 2,
        ..GiSettings::default()
    };
    let r2 = OneBounceSettings {
        samples: 512,
        estimator: Estimator::Hemisphere,
        seed: 13,
    };
    // Per run: the wall's mean indirect light (linear), GPU and R2, and the RMSE (sRGB8).
    let mut means = Vec::new();
    for glass in [false, true] {
        let scene = red_glass_room(glass);
        let (frame, _) = common::gi_view(&ctx, &scene, gi, OutputView::Indirect, (S, S));
        let expected = encode(
            &one_bounce_image(&scene, &scene.camera, S, S, &r2)
                .iter()
                .map(|e| e.radiance)
                .collect::<Vec<_>>(),
        );
        let name = format!("gi_glass_bounce_{}", if glass { "red" } else { "clear" });
        // Max error measured on lavapipe: 39 (clear and red); bound about 1.25× that.
        let err = common::assert_close(&name, S, S, &frame.rgba8, &expected, 50);
        let receivers = cpu_receivers(&scene, &scene.camera, S, S);
        let (mut gpu, mut cpu, mut n) = (Vec3::ZERO, Vec3::ZERO, 0);
        for (i, r) in receivers.iter().enumerate() {
            // The wall, away from its floor edge (where the low-resolution gather mixes them).
            if !r.is_some_and(|r| r.normal.z > 0.5 && r.position.y > 0.15) {
                continue;
            }
            let lin = |b: &[u8]| {
                Vec3::from([0, 1, 2].map(|k| srgb_to_linear(f32::from(b[4 * i + k]) / 255.0)))
            };
            gpu += lin(&frame.rgba8);
            cpu += lin(&expected);
            n += 1;
        }
        let (gpu, cpu) = (gpu / n as f32, cpu / n as f32);
        eprintln!(
            "{name}: {n} wall pixels, GPU mean {gpu}, R2 mean {cpu}; image RMSE {:.2}, max {}",
            err.rmse, err.max_abs
        );
        assert!(n > 800, "{n}");
        // Measured on lavapipe (64², RSM 64², pyramid gather, 512 R2 samples), over the 2124
        // surface pixels: RMSE 5.04 clear and 3.72 red (3.63 and 2.68 over the whole frame; max
        // 39 each, at the floor–wall edge).
        let surface = common::surface_error(&scene, (S, S), &frame.rgba8, &expected);
        assert!(surface.rmse < 6.3, "{name}: RMSE {}", surface.rmse);
        means.push((gpu, cpu));
    }
    let (clear, red) = (means[0], means[1]);
    let (gpu_ratio, cpu_ratio) = (red.0 / clear.0, red.1 / clear.1);
    eprintln!(
        "red / clear on the wall: GPU {gpu_ratio}, R2 {cpu_ratio}, rule {:?}",
        RED.2
    );
    // The glass covers the whole cone, so the first leg is filtered uniformly: the wall's
    // bounce keeps the rule's transmittance, per channel. Measured on lavapipe: GPU (1, 0.2811,
    // 0.2811), R2 (1, 0.2800, 0.2800); the wall's mean light GPU / R2 0.971 red, 0.975 green.
    for k in 0..3 {
        assert!((gpu_ratio[k] - RED.2[k]).abs() < 0.02, "GPU {gpu_ratio}");
        assert!((cpu_ratio[k] - RED.2[k]).abs() < 0.02, "R2 {cpu_ratio}");
        assert!(
            (red.0[k] / red.1[k] - 1.0).abs() < 0.06,
            "GPU {} vs R2 {}",
            red.0,
            red.1
        );
    }
}
