//! The stencil test confines transparent geometry: an invisible stencil-writer quad marks a
//! window (the middle third of the view in both axes), and a stack of screen-covering
//! transparent quads that test the stencil shows only inside it (`equal`) or only outside it
//! (`not-equal`). Inside, pixels equal the closed-form composite; outside, the background
//! exactly; the lists hold exactly window pixels × layers fragments, as an occlusion query
//! independently counts.

use crate::common;

use common::{assert_close, context, encode_one, lists, render, settings};
use lamina::{DepthTest, Error, Renderer, Settings, TechniqueKind};
use lamina_core::reference::quad_stack;
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::{Material, Scene, Stencil, StencilTest};

/// The view is `SIZE × SIZE`; the window covers pixels `SIZE/3 .. 2·SIZE/3` in x and y.
const SIZE: u32 = 60;
const WINDOW: std::ops::Range<u32> = SIZE / 3..2 * SIZE / 3;

fn layers() -> Vec<QuadLayer> {
    vec![
        lists::layer(-3.0, [0.9, 0.2, 0.1], 0.5),
        lists::layer(-5.0, [0.1, 0.8, 0.3], 0.4),
        lists::layer(-4.0, [0.2, 0.3, 0.9], 0.6),
    ]
}

/// The quad stack with every layer testing the stencil against 1, and an invisible writer of 1
/// over the window. The writer lies at z = −1 with half size tan(22.5°)/3, so its edges fall
/// on pixel boundaries (the camera's fov is 45° and the view is square).
fn windowed(test: StencilTest) -> Scene {
    let layers = layers();
    let mut scene = procedural::quad_stack(&layers);
    for mesh in &mut scene.meshes {
        mesh.material.stencil = Some(Stencil::Test { test, reference: 1 });
    }
    let half = 22.5f32.to_radians().tan() / 3.0;
    let mut writer = procedural::quad(
        [0.0, 0.0, -1.0],
        half,
        Material {
            stencil: Some(Stencil::Write {
                reference: 1,
                invisible: true,
            }),
            // Would be white and opaque, hiding everything, if it were not invisible.
            unlit: true,
            ..Material::with_alpha([1.0; 3], 1.0)
        },
    );
    writer.name = "stencil window".into();
    // Drawn last in the scene's order: the opaque pass must still draw it first.
    scene.meshes.push(writer);
    scene
}

fn in_window(pixel: u32) -> bool {
    WINDOW.contains(&(pixel % SIZE)) && WINDOW.contains(&(pixel / SIZE))
}

fn window_pixels() -> u64 {
    u64::from(WINDOW.len() as u32).pow(2)
}

/// Checks `frame` against the windowed closed form: the composite where `shown(pixel)`, the
/// background (exactly) elsewhere; and the stored fragment count when the technique keeps lists.
fn check(name: &str, scene: &Scene, frame: &lamina::FrameOutput, shown: impl Fn(u32) -> bool) {
    let inside = encode_one(quad_stack(&layers(), scene.background, 64));
    let outside = encode_one(scene.background);
    let expected: Vec<u8> = (0..SIZE * SIZE)
        .flat_map(|i| if shown(i) { inside } else { outside })
        .collect();
    // Bound: measured + 1/255 (measured 0 for every test that calls this on lavapipe, AMD EPYC host).
    assert_close(name, SIZE, SIZE, &frame.rgba8, &expected, 1);
    for (i, (actual, want)) in frame
        .rgba8
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .enumerate()
    {
        if !shown(i as u32) {
            assert_eq!(
                actual,
                want,
                "{name}: pixel ({}, {}) outside the mask is not the background",
                i as u32 % SIZE,
                i as u32 / SIZE
            );
        }
    }
    let shown_pixels = (0..SIZE * SIZE).filter(|&i| shown(i)).count() as u64;
    assert_eq!(
        frame.occluded_samples_passed,
        shown_pixels * layers().len() as u64,
        "{name}: the occlusion query counts fragments that passed depth and stencil"
    );
}

fn check_lists(name: &str, frame: &lamina::FrameOutput, shown_pixels: u64) {
    let layers = layers().len() as u64;
    assert_eq!(
        frame.stats.fragments_stored,
        shown_pixels * layers,
        "{name}: fragments stored"
    );
    assert_eq!(
        frame.stats.fragments_requested,
        frame.stats.fragments_stored
    );
    assert_eq!(frame.stats.max_list_length, layers as u32, "{name}");
}

fn with(technique: TechniqueKind) -> Settings {
    Settings {
        technique,
        ..settings(SIZE, SIZE)
    }
}

#[test]
fn an_equal_test_confines_transparency_to_the_window() {
    let ctx = context();
    let scene = windowed(StencilTest::Equal);
    for technique in [TechniqueKind::LinkedList, TechniqueKind::Precalc] {
        let frame = render(&ctx, &scene, with(technique));
        let name = format!("stencil_equal_{technique}");
        check(&name, &scene, &frame, in_window);
        check_lists(&name, &frame, window_pixels());
    }
}

#[test]
fn a_not_equal_test_keeps_transparency_out_of_the_window() {
    let ctx = context();
    let scene = windowed(StencilTest::NotEqual);
    let outside = |i| !in_window(i);
    for technique in [TechniqueKind::LinkedList, TechniqueKind::Precalc] {
        let frame = render(&ctx, &scene, with(technique));
        let name = format!("stencil_not_equal_{technique}");
        check(&name, &scene, &frame, outside);
        check_lists(&name, &frame, u64::from(SIZE * SIZE) - window_pixels());
    }
}

#[test]
fn the_explicit_depth_test_path_confines_too() {
    let ctx = context();
    for (test, shown) in [
        (StencilTest::Equal, (|i| in_window(i)) as fn(u32) -> bool),
        (StencilTest::NotEqual, |i| !in_window(i)),
    ] {
        let scene = windowed(test);
        let frame = render(
            &ctx,
            &scene,
            Settings {
                depth_test: DepthTest::Explicit,
                ..with(TechniqueKind::LinkedList)
            },
        );
        let name = format!("stencil_explicit_{test}");
        check(&name, &scene, &frame, shown);
        let shown_pixels = (0..SIZE * SIZE).filter(|&i| shown(i)).count() as u64;
        check_lists(&name, &frame, shown_pixels);
    }
}

#[test]
fn msaa_4_confines_to_the_window() {
    let ctx = context();
    let scene = windowed(StencilTest::Equal);
    let frame = render(
        &ctx,
        &scene,
        Settings {
            msaa: 4,
            ..with(TechniqueKind::LinkedList)
        },
    );
    // The window's edges lie on pixel boundaries: every pixel is wholly in or out.
    let name = "stencil_msaa4";
    let inside = encode_one(quad_stack(&layers(), scene.background, 64));
    let outside = encode_one(scene.background);
    let expected: Vec<u8> = (0..SIZE * SIZE)
        .flat_map(|i| if in_window(i) { inside } else { outside })
        .collect();
    // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
    assert_close(name, SIZE, SIZE, &frame.rgba8, &expected, 1);
    // One node per layer per window pixel, except on the layer quads' diagonal (one pixel per
    // row of the window), where each layer's two triangles split the pixel's samples into two
    // fragments. Outside the window: none.
    let layers = layers().len() as u64;
    assert_eq!(
        frame.stats.fragments_stored,
        layers * (window_pixels() + u64::from(WINDOW.len() as u32)),
        "{name}: fragments stored"
    );
    assert_eq!(frame.stats.fragments_dropped, 0);
    assert_eq!(
        frame.occluded_samples_passed,
        4 * window_pixels() * layers,
        "the occlusion query counts samples"
    );
}

#[test]
fn single_pass_peers_honour_the_stencil_test() {
    let ctx = context();
    // One layer: weighted blended is exact there, and unsorted blending is order-free.
    let layer = layers()[0];
    let mut scene = windowed(StencilTest::Equal);
    scene.meshes.drain(1..3);
    let background = scene.background;
    let inside = encode_one(quad_stack(&[layer], background, 64));
    let outside = encode_one(background);
    let expected: Vec<u8> = (0..SIZE * SIZE)
        .flat_map(|i| if in_window(i) { inside } else { outside })
        .collect();
    for technique in [TechniqueKind::WeightedBlended, TechniqueKind::Unsorted] {
        let frame = render(&ctx, &scene, with(technique));
        let name = format!("stencil_peer_{technique}");
        // Bound: measured + 1/255 (measured 1 (unsorted, weighted-blended) on lavapipe, AMD EPYC host).
        assert_close(&name, SIZE, SIZE, &frame.rgba8, &expected, 2);
        assert_eq!(frame.occluded_samples_passed, window_pixels(), "{name}");
    }
}

#[test]
fn techniques_without_a_stencil_test_reject_stencil_tested_transparency() {
    let ctx = context();
    let scene = windowed(StencilTest::Equal);
    for technique in [
        TechniqueKind::DepthPeeling,
        TechniqueKind::DualDepthPeeling,
        TechniqueKind::BucketDepthPeeling,
    ] {
        if !common::runs_or_says_why(&ctx, "stencil rejection", technique) {
            continue;
        }
        let mut renderer = Renderer::new(&ctx, with(technique)).expect("renderer");
        let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
        match renderer.render(&ctx, &gpu_scene, &scene.camera) {
            Err(Error::Unsupported {
                technique: t,
                missing,
                ..
            }) => {
                assert!(t.contains(technique.name()) && t.contains("stencil"), "{t}");
                assert!(
                    missing.iter().any(|m| m.capability.contains("stencil")),
                    "{missing:?}"
                );
            }
            Err(e) => panic!("{technique}: wrong error {e}"),
            Ok(_) => {
                panic!("{technique}: a stencil-tested scene must be rejected, not drawn unmasked")
            }
        }
        // Stencil writers alone are fine: they are opaque-pass geometry.
        let mut plain = scene.clone();
        for mesh in &mut plain.meshes {
            if mesh.is_transparent() {
                mesh.material.stencil = None;
            }
        }
        let gpu_plain = renderer.upload(&ctx, &plain).expect("upload");
        let frame = renderer
            .render(&ctx, &gpu_plain, &plain.camera)
            .expect("writers only");
        let expected = encode_one(quad_stack(&layers(), plain.background, 64));
        let centre = 4 * (SIZE * SIZE / 2 + SIZE / 2) as usize;
        let got = &frame.rgba8[centre..centre + 4];
        assert!(
            got.iter().zip(expected).all(|(&a, b)| a.abs_diff(b) <= 2),
            "{technique}: an invisible writer must not hide anything ({got:?} vs {expected:?})"
        );
    }
}

#[test]
fn a_visible_writer_draws_and_masks_opaque_testers() {
    let ctx = context();
    // A visible red writer over the window, and an opaque green screen-covering quad behind
    // it that tests not-equal: green outside the window, red inside.
    let red = [1.0, 0.0, 0.0];
    let green = [0.0, 1.0, 0.0];
    let mut scene = windowed(StencilTest::Equal);
    scene.meshes.retain(|m| !m.is_transparent());
    scene.meshes[0].material = Material {
        stencil: Some(Stencil::Write {
            reference: 7,
            invisible: false,
        }),
        unlit: true,
        ..Material::with_alpha(red, 1.0)
    };
    let mut back = procedural::quad(
        [0.0, 0.0, -10.0],
        100.0,
        Material {
            stencil: Some(Stencil::Test {
                test: StencilTest::NotEqual,
                reference: 7,
            }),
            unlit: true,
            ..Material::with_alpha(green, 1.0)
        },
    );
    back.name = "backdrop".into();
    // Drawn first in the scene's order, so only the writers-first order masks it.
    scene.meshes.insert(0, back);
    let frame = render(&ctx, &scene, with(TechniqueKind::LinkedList));
    let expected: Vec<u8> = (0..SIZE * SIZE)
        .flat_map(|i| encode_one(if in_window(i) { red } else { green }))
        .collect();
    assert_close(
        "stencil_visible_writer",
        SIZE,
        SIZE,
        &frame.rgba8,
        &expected,
        0,
    );
}
