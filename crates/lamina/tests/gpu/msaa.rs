//! Linked-list OIT under MSAA: the per-sample resolve equals the exact per-sample CPU composite
//! of the read-back lists, the per-pixel resolve stays close to it, coverage follows the
//! per-sample depth test, quad stacks keep their closed form, and bad sample counts are errors.

use crate::common;

use common::{assert_close, context, lists, render, settings};
use lamina::{MsaaResolve, Settings, TechniqueKind};
use lamina_core::reference::resolve_lists;
use lamina_core::scene::procedural::{self};
use lamina_core::scene::{Material, Mesh};

fn msaa(samples: u32, resolve: MsaaResolve, base: Settings) -> Settings {
    Settings {
        msaa: samples,
        msaa_resolve: resolve,
        ..base
    }
}

/// Sample counts other than 1 that this adapter supports for Lamina's formats.
fn sample_counts(ctx: &lamina::gpu::Context) -> Vec<u32> {
    let ok = |n: u32| {
        [lamina::frame::HDR_FORMAT, lamina::frame::DEPTH_FORMAT]
            .iter()
            .all(|&f| {
                ctx.adapter
                    .get_texture_format_features(f)
                    .flags
                    .sample_count_supported(n)
            })
    };
    let counts: Vec<u32> = [2, 4, 8].into_iter().filter(|&n| ok(n)).collect();
    assert!(counts.contains(&4), "every WebGPU adapter supports 4× MSAA");
    counts
}

#[test]
fn per_sample_resolve_equals_the_exact_per_sample_composite() {
    let ctx = context();
    let (w, h) = (96, 64);
    for samples in sample_counts(&ctx) {
        for name in ["teapot", "spheres"] {
            // No opaque geometry: every opaque sample is the background, so the captured
            // (sample-averaged) opaque image is exact per sample too.
            let scene = procedural::builtin(name).expect("builtin");
            assert!(scene.meshes.iter().all(Mesh::is_transparent));
            let s = Settings {
                capture_lists: true,
                ..msaa(samples, MsaaResolve::PerSample, settings(w, h))
            };
            let frame = render(&ctx, &scene, s);
            let capture = frame.capture.expect("capture");
            assert_eq!(capture.samples, samples);
            assert!(capture
                .nodes
                .iter()
                .take(frame.stats.fragments_stored as usize)
                .any(|n| n.coverage().count_ones() < samples));
            let reference =
                resolve_lists(&capture.heads, &capture.nodes, &capture.opaque, 64, samples)
                    .expect("lists");
            let err = assert_close(
                &format!("msaa{samples}_per_sample_{name}"),
                w,
                h,
                &frame.rgba8,
                &common::encode(&reference),
                1,
            );
            eprintln!(
                "{samples}× per-sample vs CPU on {name}: max {} rmse {:.3}",
                err.max_abs, err.rmse
            );
        }
    }
}

#[test]
fn per_pixel_resolve_stays_within_a_step_of_per_sample() {
    let ctx = context();
    let (w, h) = (96, 64);
    for name in ["default", "teapot", "spheres"] {
        let scene = procedural::builtin(name).expect("builtin");
        let a = render(
            &ctx,
            &scene,
            msaa(4, MsaaResolve::PerSample, settings(w, h)),
        );
        let b = render(&ctx, &scene, msaa(4, MsaaResolve::PerPixel, settings(w, h)));
        let err = assert_close(
            &format!("msaa4_per_pixel_{name}"),
            w,
            h,
            &b.rgba8,
            &a.rgba8,
            1,
        );
        eprintln!(
            "4× per-pixel vs per-sample on {name}: max {} rmse {:.3}",
            err.max_abs, err.rmse
        );
    }
}

#[test]
fn a_fragment_hidden_at_every_sample_is_never_stored() {
    let ctx = context();
    // The red and green quads behind an opaque wall over the left half, whose edge splits no pixel.
    let scene = lists::behind_left_half_wall(&lists::PRIMARY_LAYERS[..2]);
    let (w, h) = (64, 32);
    let frame = render(
        &ctx,
        &scene,
        Settings {
            capture_lists: true,
            ..msaa(4, MsaaResolve::PerSample, settings(w, h))
        },
    );
    let capture = frame.capture.expect("capture");
    for y in 0..h {
        for x in 0..w / 2 {
            assert_eq!(
                capture.heads[(y * w + x) as usize],
                0,
                "a fragment behind the wall was stored at ({x}, {y})"
            );
        }
    }
    // Every visible sample of both layers passed the depth test exactly once.
    assert_eq!(frame.occluded_samples_passed, 4 * 2 * u64::from(w / 2 * h));
    let coverage: u64 = capture.nodes[..frame.stats.fragments_stored as usize]
        .iter()
        .map(|n| u64::from(n.coverage().count_ones()))
        .sum();
    assert_eq!(
        coverage, frame.occluded_samples_passed,
        "the nodes' masks hold exactly the samples that passed"
    );
}

#[test]
fn quad_stacks_match_the_closed_form_under_msaa() {
    // Each quad is two triangles: pixels on their shared diagonal get one fragment per triangle,
    // with complementary coverage, so wrong masks would show the diagonal.
    let ctx = context();
    let (layers, scene) = lists::random_stack(12, 77);
    let (w, h) = (48, 32);
    let mut sorted = layers.clone();
    sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
    let colors: Vec<[f32; 4]> = sorted.iter().map(lists::rgba).collect();
    let expected = common::uniform_image(
        lamina_core::reference::composite(&colors, scene.background),
        (w * h) as usize,
    );
    for samples in sample_counts(&ctx) {
        for resolve in [MsaaResolve::PerSample, MsaaResolve::PerPixel] {
            let s = Settings {
                pool_fragments: Some(u64::from(w * h) * 24),
                ..msaa(samples, resolve, settings(w, h))
            };
            let frame = render(&ctx, &scene, s);
            assert_eq!(frame.stats.fragments_dropped, 0);
            assert_close(
                &format!("msaa{samples}_{resolve:?}_quads"),
                w,
                h,
                &frame.rgba8,
                &expected,
                // Bound: measured + 1/255 (measured 0 for both resolves on lavapipe, AMD EPYC host).
                1,
            );
        }
    }
}

#[test]
fn unsorted_runs_under_msaa_and_peers_without_it_say_so() {
    let ctx = context();
    let scene = procedural::builtin("teapot").expect("teapot");
    let frame = render(
        &ctx,
        &scene,
        msaa(
            4,
            MsaaResolve::PerSample,
            Settings {
                technique: TechniqueKind::Unsorted,
                ..settings(48, 32)
            },
        ),
    );
    assert_eq!(frame.rgba8.len(), 48 * 32 * 4);
    match lamina::Renderer::new(
        &ctx,
        msaa(
            4,
            MsaaResolve::PerSample,
            Settings {
                technique: TechniqueKind::DepthPeeling,
                ..settings(8, 8)
            },
        ),
    ) {
        Err(lamina::Error::Unsupported {
            technique, missing, ..
        }) => {
            assert_eq!(technique, "depth-peeling with 4× MSAA");
            assert!(missing[0].capability.contains("MSAA"), "{missing:?}");
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("depth peeling accepted MSAA"),
    }
    for n in [0, 3, 64] {
        match lamina::Renderer::new(&ctx, msaa(n, MsaaResolve::PerSample, settings(8, 8))) {
            Err(e @ lamina::Error::InvalidSetting { reason: _, .. }) => {
                assert!(e.to_string().contains("supported sample counts"), "{e}")
            }
            Err(e) => panic!("--msaa {n}: wrong error {e}"),
            Ok(_) => panic!("--msaa {n} was accepted"),
        }
    }
}

/// Two unlit transparent quads crossing along a vertical line just right of the view's centre,
/// through the middle of a pixel column.
fn crossing_quads() -> lamina_core::scene::Scene {
    let mut scene = procedural::quad_stack(&[]);
    let quad = |color: [f32; 3], angle: f32| {
        let mut q = procedural::quad(
            [0.0; 3],
            20.0,
            Material {
                unlit: true,
                ..Material::with_alpha(color, 0.6)
            },
        );
        q.transform_by(
            &(glam::Mat4::from_translation(glam::Vec3::new(0.037, 0.0, -6.0))
                * glam::Mat4::from_rotation_y(angle)),
        );
        q
    };
    scene.meshes = vec![quad([1.0, 0.1, 0.1], 0.5), quad([0.1, 0.2, 1.0], -0.5)];
    scene
}

/// Pixels of row `y` whose colour is off both `left` and `right` by more than 2 in some channel.
fn mixed_pixels(rgba: &[u8], w: u32, y: u32, left: &[u8], right: &[u8]) -> usize {
    (0..w)
        .filter(|&x| {
            let p = &rgba[4 * (y * w + x) as usize..][..3];
            let far = |c: &[u8]| p.iter().zip(c).any(|(a, b)| a.abs_diff(*b) > 2);
            far(left) && far(right)
        })
        .count()
}

#[test]
fn per_sample_nodes_antialias_intersections() {
    let ctx = context();
    let (w, h) = (64, 32);
    let scene = crossing_quads();
    let y = h / 2;
    let one = render(&ctx, &scene, settings(w, h));
    let left = one.rgba8[4 * (y * w + 2) as usize..][..3].to_vec();
    let right = one.rgba8[4 * (y * w + w - 3) as usize..][..3].to_vec();
    assert!(
        left.iter().zip(&right).any(|(a, b)| a.abs_diff(*b) > 20),
        "the two orders must look different"
    );
    assert_eq!(
        mixed_pixels(&one.rgba8, w, y, &left, &right),
        0,
        "1× has a hard intersection"
    );
    let per_fragment = render(
        &ctx,
        &scene,
        msaa(4, MsaaResolve::PerSample, settings(w, h)),
    );
    assert_eq!(
        mixed_pixels(&per_fragment.rgba8, w, y, &left, &right),
        0,
        "per-fragment nodes order by the pixel centre"
    );
    for resolve in [MsaaResolve::PerSample, MsaaResolve::PerPixel] {
        let s = Settings {
            msaa_nodes: lamina::MsaaNodes::PerSample,
            capture_lists: true,
            ..msaa(4, resolve, settings(w, h))
        };
        let frame = render(&ctx, &scene, s);
        assert!(
            mixed_pixels(&frame.rgba8, w, y, &left, &right) >= 1,
            "{resolve:?}: per-sample nodes blend the intersection"
        );
        let capture = frame.capture.expect("capture");
        let reference =
            resolve_lists(&capture.heads, &capture.nodes, &capture.opaque, 64, 4).expect("lists");
        assert_close(
            &format!("msaa4_per_sample_nodes_{resolve:?}"),
            w,
            h,
            &frame.rgba8,
            &common::encode(&reference),
            1,
        );
    }
}
