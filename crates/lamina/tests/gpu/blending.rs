//! Programmable blending (over, additive, multiply per material) against independent truths:
//! closed-form composites of screen-covering quad stacks, the exact CPU composite of the lists
//! read back from the GPU (each node with its blend mode), draw-order shuffles, and the PreCalc
//! A-buffer, which shares the sort but not the lists.

use crate::common;

use common::{assert_close, context, deep, encode, encode_one, lists, render, settings, Rng};
use lamina::{MsaaResolve, Settings, TechniqueKind};
use lamina_core::reference::composite_blended;
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::{BlendMode, Scene};

/// Background of the quad stacks: bright, so that multiply has something to filter.
const BACKGROUND: [f32; 3] = [0.9, 0.75, 0.6];
/// Background of the all-additive stack: dark, so that the sum stays below white.
const DARK: [f32; 3] = [0.06, 0.05, 0.04];

/// The closed-form colour of a stack of screen-covering quads with one blend mode each: sorted
/// nearest first (the largest z, since the camera looks down −Z), composited onto `background`.
fn closed_form(layers: &[(QuadLayer, BlendMode)], background: [f32; 3]) -> [f32; 3] {
    let mut sorted = layers.to_vec();
    sorted.sort_by(|a, b| b.0.z.total_cmp(&a.0.z));
    let fragments: Vec<([f32; 4], BlendMode)> = sorted
        .iter()
        .map(|(l, mode)| ([l.color[0], l.color[1], l.color[2], l.alpha], *mode))
        .collect();
    composite_blended(&fragments, background)
}

/// A quad stack with the given modes, drawn in the layers' (random) order, over `background`.
fn stack(layers: &[(QuadLayer, BlendMode)], background: [f32; 3]) -> Scene {
    let plain: Vec<QuadLayer> = layers.iter().map(|(l, _)| *l).collect();
    let mut scene = procedural::quad_stack(&plain);
    scene.background = background;
    for (mesh, (_, mode)) in scene.meshes.iter_mut().zip(layers) {
        mesh.material.blend = *mode;
    }
    scene
}

/// Quad layers, each with its blend mode.
type Layers = Vec<(QuadLayer, BlendMode)>;

/// Random layers; additive ones are dimmed so a stack of them stays below white.
fn layers_with(modes: impl Fn(usize, &mut Rng) -> BlendMode, count: usize, seed: u64) -> Layers {
    let mut rng = Rng(seed);
    procedural::random_quad_layers(count, seed)
        .into_iter()
        .enumerate()
        .map(|(i, mut layer)| {
            let mode = modes(i, &mut rng);
            if mode == BlendMode::Additive {
                layer.color = layer.color.map(|c| 0.25 * c);
            }
            (layer, mode)
        })
        .collect()
}

fn max_step(a: [u8; 4], b: [u8; 4]) -> u8 {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.abs_diff(y))
        .max()
        .unwrap_or(0)
}

#[test]
fn quad_stacks_match_the_closed_form_in_every_mode() {
    let ctx = context();
    let (w, h) = (48, 32);
    let count = 6;
    let mut cases: Vec<(String, Layers, [f32; 3])> = BlendMode::ALL
        .iter()
        .map(|&mode| {
            let background = if mode == BlendMode::Additive {
                DARK
            } else {
                BACKGROUND
            };
            let layers = layers_with(|_, _| mode, count, 0xb1e0 + u64::from(mode.bits()));
            (format!("all {mode}"), layers, background)
        })
        .collect();
    for seed in [3u64, 4, 5, 6] {
        let mut layers = layers_with(
            |_, rng| BlendMode::ALL[(rng.next() % 3) as usize],
            count,
            seed,
        );
        // The nearest layer is additive or multiply, so the mix differs visibly from all-over.
        let nearest = (0..layers.len())
            .max_by(|&a, &b| layers[a].0.z.total_cmp(&layers[b].0.z))
            .expect("layers");
        let (layer, mode) = &mut layers[nearest];
        if *mode != BlendMode::Additive {
            *mode = BlendMode::ALL[1 + (seed % 2) as usize];
            if *mode == BlendMode::Additive {
                layer.color = layer.color.map(|c| 0.25 * c);
            }
        }
        cases.push((format!("mixed seed {seed}"), layers, BACKGROUND));
    }
    for (name, layers, background) in &cases {
        let scene = stack(layers, *background);
        let frame = render(&ctx, &scene, deep(w, h, count as u64));
        let expected = encode_one(closed_form(layers, *background));
        // The closed form must tell the modes apart, or this test would prove nothing.
        let as_over: Vec<_> = layers.iter().map(|(l, _)| (*l, BlendMode::Over)).collect();
        let over = encode_one(closed_form(&as_over, *background));
        if layers.iter().any(|(_, m)| *m != BlendMode::Over) {
            assert!(
                max_step(expected, over) >= 8,
                "{name}: the closed form {expected:?} is too close to all-over {over:?}"
            );
        }
        let image: Vec<u8> = expected
            .iter()
            .copied()
            .cycle()
            .take(4 * (w * h) as usize)
            .collect();
        let err = assert_close(
            &format!("blend_quads_{}", name.replace(' ', "_")),
            w,
            h,
            &frame.rgba8,
            &image,
            // Bound: measured + 1/255 (measured 1 (all-multiply, mixed seed 3), 0 elsewhere on lavapipe, AMD EPYC host).
            2,
        );
        eprintln!(
            "{name}: {count} quads, expected {expected:?}, max error {} rmse {:.4}",
            err.max_abs, err.rmse
        );
        assert_eq!(
            frame.stats.fragments_stored,
            u64::from(w * h) * count as u64
        );
    }
}

/// `scene` with blend modes cycling over, additive, multiply across its meshes, and a
/// brighter background for multiply to filter.
fn mixed(mut scene: Scene) -> Scene {
    for (i, mesh) in scene.meshes.iter_mut().enumerate() {
        mesh.material.blend = BlendMode::ALL[i % 3];
    }
    scene.background = [0.55, 0.6, 0.65];
    scene
}

/// The teapot scene with two more teapots, shifted so all three overlap: over, additive and
/// multiply.
fn three_teapots() -> Scene {
    let mut scene = procedural::builtin("teapot").expect("teapot");
    let teapot = scene.meshes[0].clone();
    for (k, shift) in [[0.35, 0.1, -0.3], [-0.35, -0.1, 0.3]]
        .into_iter()
        .enumerate()
    {
        let mut copy = teapot.clone();
        copy.name = format!("teapot {}", k + 2);
        copy.material.base_color = [0.2, 0.5 + 0.3 * k as f32, 0.9, 0.5];
        copy.transform(shift, [1.0; 3], 30.0 * (k as f32 + 1.0));
        scene.meshes.push(copy);
    }
    mixed(scene)
}

fn check_against_reference(ctx: &lamina::gpu::Context, name: &str, scene: &Scene, base: Settings) {
    let (w, h) = (base.width, base.height);
    let frame = render(
        ctx,
        scene,
        Settings {
            capture_lists: true,
            ..base
        },
    );
    let capture = frame.capture.expect("capture");
    let stored = &capture.nodes[..frame.stats.fragments_stored as usize];
    for mode in BlendMode::ALL {
        let n = stored.iter().filter(|n| n.blend() == mode).count();
        assert!(n > 500, "{name}: only {n} {mode} fragments");
    }
    assert_eq!(frame.stats.fragments_dropped, 0);
    let reference = lists::cpu_composite(&capture);
    let err = assert_close(
        &format!("blend_resolve_vs_cpu_{name}"),
        w,
        h,
        &frame.rgba8,
        &encode(&reference),
        1,
    );
    eprintln!(
        "{name}: {} fragments, GPU vs CPU max {} rmse {:.4}",
        frame.stats.fragments_stored, err.max_abs, err.rmse
    );
}

#[test]
fn gpu_resolve_equals_cpu_reference_with_mixed_modes() {
    let ctx = context();
    let spheres = mixed(procedural::builtin("spheres").expect("spheres"));
    check_against_reference(&ctx, "spheres", &spheres, settings(128, 80));
    check_against_reference(&ctx, "teapots", &three_teapots(), settings(128, 80));
}

#[test]
fn msaa_resolves_apply_the_modes_per_sample() {
    let ctx = context();
    let scene = three_teapots();
    // Per-sample: composites over a copy of the multisampled opaque image.
    check_against_reference(
        &ctx,
        "teapots_msaa4_per_sample",
        &scene,
        Settings {
            msaa: 4,
            msaa_resolve: MsaaResolve::PerSample,
            ..settings(96, 64)
        },
    );
    // Per-pixel: reads the multisampled target itself.
    check_against_reference(
        &ctx,
        "teapots_msaa4_per_pixel",
        &scene,
        Settings {
            msaa: 4,
            msaa_resolve: MsaaResolve::PerPixel,
            ..settings(96, 64)
        },
    );
}

#[test]
fn shuffling_the_draw_order_leaves_mixed_modes_unchanged() {
    let ctx = context();
    let mut rng = Rng(11);
    let (w, h) = (96, 64);
    let spheres = mixed(procedural::builtin("spheres").expect("spheres"));
    let shuffled = lists::shuffle_triangles(&lists::shuffle_meshes(&spheres, &mut rng), &mut rng);
    let a = render(&ctx, &spheres, settings(w, h));
    let b = render(&ctx, &shuffled, settings(w, h));
    assert!(a.stats.max_list_length >= 3, "the spheres must overlap");
    assert_close("blend_shuffle_spheres", w, h, &b.rgba8, &a.rgba8, 0);

    let layers = layers_with(|i, _| BlendMode::ALL[i % 3], 9, 21);
    let quads = stack(&layers, BACKGROUND);
    let reordered = lists::shuffle_meshes(&quads, &mut rng);
    let a = render(&ctx, &quads, deep(w, h, 9));
    let b = render(&ctx, &reordered, deep(w, h, 9));
    assert_close("blend_shuffle_quads", w, h, &b.rgba8, &a.rgba8, 0);
}

#[test]
fn precalc_applies_the_modes_like_linked_list() {
    let ctx = context();
    let (w, h) = (96, 64);
    let scene = three_teapots();
    let linked = render(&ctx, &scene, settings(w, h));
    let precalc = render(
        &ctx,
        &scene,
        Settings {
            technique: TechniqueKind::Precalc,
            ..settings(w, h)
        },
    );
    assert_close(
        "blend_precalc_vs_linked_list",
        w,
        h,
        &precalc.rgba8,
        &linked.rgba8,
        0,
    );
    // And the modes do change the image: the same scene all-over differs.
    let mut over = scene.clone();
    for mesh in &mut over.meshes {
        mesh.material.blend = BlendMode::Over;
    }
    let plain = render(&ctx, &over, settings(w, h));
    let err = lamina_core::metrics::compare_rgba8(&plain.rgba8, &linked.rgba8).expect("same size");
    assert!(
        err.max_abs >= 16 && err.pct_pixels_off > 5.0,
        "blend modes barely change the image: max {} off {:.1}%",
        err.max_abs,
        err.pct_pixels_off
    );
}
