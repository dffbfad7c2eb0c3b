//! Checks of linked-list OIT that more than one test file runs, each against an independent
//! truth: the exact CPU composite of the lists read back from the GPU, draw-order shuffles, an
//! occlusion query's count, and the closed form of quad stacks.

use super::{assert_close, deep, encode, render, settings, Rng};
use lamina::gpu::Context;
use lamina::{FrameOutput, ListCapture, Settings};
use lamina_core::reference::resolve_lists;
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::{Material, Scene};

/// The exact CPU composite of a frame's read-back lists: the nearest 64 fragments of each pixel
/// (of each sample, under MSAA) sorted and blended over the captured opaque colour.
pub fn cpu_composite(capture: &ListCapture) -> Vec<[f32; 3]> {
    resolve_lists(
        &capture.heads,
        &capture.nodes,
        &capture.opaque,
        64,
        capture.samples,
    )
    .expect("well-formed lists")
}

/// `count` random layers (see [`procedural::random_quad_layers`]) and their quad stack.
pub fn random_stack(count: usize, seed: u64) -> (Vec<QuadLayer>, Scene) {
    let layers = procedural::random_quad_layers(count, seed);
    let scene = procedural::quad_stack(&layers);
    (layers, scene)
}

/// A layer of a quad stack.
pub const fn layer(z: f32, color: [f32; 3], alpha: f32) -> QuadLayer {
    QuadLayer { z, color, alpha }
}

/// A layer's colour and alpha, as the CPU references take them.
pub fn rgba(l: &QuadLayer) -> [f32; 4] {
    [l.color[0], l.color[1], l.color[2], l.alpha]
}

/// Three half-transparent quads at z = −3, −4 and −5: red, green and blue.
pub const PRIMARY_LAYERS: [QuadLayer; 3] = [
    layer(-3.0, [1.0, 0.0, 0.0], 0.5),
    layer(-4.0, [0.0, 1.0, 0.0], 0.5),
    layer(-5.0, [0.0, 0.0, 1.0], 0.5),
];

/// The quad stack of `layers` behind an opaque, unlit white wall at z = −2 that covers the left
/// half of the view; the wall's edge lies on the view's centre line, so on a pixel boundary when
/// the width is even, and no pixel is split.
pub fn behind_left_half_wall(layers: &[QuadLayer]) -> Scene {
    let mut scene = procedural::quad_stack(layers);
    let mut wall = procedural::quad(
        [-50.0, 0.0, -2.0],
        50.0,
        Material {
            unlit: true,
            ..Material::with_alpha([1.0; 3], 1.0)
        },
    );
    wall.name = "wall".into();
    scene.meshes.push(wall);
    scene
}

/// `scene` with the triangles of each mesh in an order drawn from `rng`.
pub fn shuffle_triangles(scene: &Scene, rng: &mut Rng) -> Scene {
    let mut shuffled = scene.clone();
    for mesh in &mut shuffled.meshes {
        let order = rng.permutation(mesh.indices.len() / 3);
        mesh.reorder_triangles(&order);
    }
    shuffled
}

/// `scene` with its meshes in an order drawn from `rng`.
pub fn shuffle_meshes(scene: &Scene, rng: &mut Rng) -> Scene {
    let mut reordered = scene.clone();
    let order = rng.permutation(scene.meshes.len());
    reordered.meshes = order.iter().map(|&i| scene.meshes[i].clone()).collect();
    reordered
}

/// Asserts that the fragments a frame asked to store equal the samples its occlusion query
/// counted past the depth test.
pub fn assert_requested_equals_occlusion_count(frame: &FrameOutput, what: &str) {
    assert_eq!(
        frame.stats.fragments_requested, frame.occluded_samples_passed,
        "{what}: the fragment count and the occlusion query disagree"
    );
}

/// For each built-in scene with overlap (default, spheres, teapot) at 128×80, renders with the
/// lists captured under `with(settings)` and asserts that the GPU resolve is within one step of
/// the exact CPU composite of those lists, that more than 1000 fragments were stored and none
/// dropped. Failing images are named `<prefix>resolve_vs_cpu_<scene>`.
pub fn assert_resolve_equals_cpu_composite(
    ctx: &Context,
    prefix: &str,
    with: impl Fn(Settings) -> Settings,
) {
    for name in ["default", "spheres", "teapot"] {
        let scene = procedural::builtin(name).expect("builtin");
        let (w, h) = (128, 80);
        let frame = render(
            ctx,
            &scene,
            with(Settings {
                capture_lists: true,
                ..settings(w, h)
            }),
        );
        let capture = frame.capture.as_ref().expect("capture");
        let reference = cpu_composite(capture);
        assert!(
            frame.stats.fragments_stored > 1000,
            "{prefix}{name}: too few fragments ({}) to test anything",
            frame.stats.fragments_stored
        );
        assert_eq!(frame.stats.fragments_dropped, 0, "{prefix}{name}");
        let err = assert_close(
            &format!("{prefix}resolve_vs_cpu_{name}"),
            w,
            h,
            &frame.rgba8,
            &encode(&reference),
            1,
        );
        eprintln!(
            "{prefix}{name}: {} fragments, GPU vs CPU composite max {} rmse {:.4}",
            frame.stats.fragments_stored, err.max_abs, err.rmse
        );
    }
}

/// At 128×96 under `with(settings)`, asserts that shuffling the teapot's triangles, and then the
/// meshes of a 16-layer quad stack, leaves the image bit-identical; the teapot view must overlap
/// itself. The shuffles are drawn from `Rng(seed)`; failing images are named
/// `<prefix>shuffle_teapot` and `<prefix>shuffle_quads`.
pub fn assert_shuffles_leave_the_image_unchanged(
    ctx: &Context,
    prefix: &str,
    seed: u64,
    with: impl Fn(Settings) -> Settings,
) {
    let mut rng = Rng(seed);
    let (w, h) = (128, 96);

    let teapot = procedural::builtin("teapot").expect("teapot");
    let shuffled = shuffle_triangles(&teapot, &mut rng);
    let a = render(ctx, &teapot, with(settings(w, h)));
    let b = render(ctx, &shuffled, with(settings(w, h)));
    assert!(
        a.stats.max_list_length >= 2,
        "the teapot view must overlap itself"
    );
    assert_close(
        &format!("{prefix}shuffle_teapot"),
        w,
        h,
        &b.rgba8,
        &a.rgba8,
        0,
    );

    let (_, quads) = random_stack(16, 99);
    let reordered = shuffle_meshes(&quads, &mut rng);
    let a = render(ctx, &quads, with(deep(w, h, 16)));
    let b = render(ctx, &reordered, with(deep(w, h, 16)));
    assert_close(
        &format!("{prefix}shuffle_quads"),
        w,
        h,
        &b.rgba8,
        &a.rgba8,
        0,
    );
}
