//! Linked-list OIT's node allocation strategies (`lamina::Alloc`): atomic, subgroup and paged
//! store the same fragments, so they must draw bit-identical images (the resolve sorts every
//! list into one total order on the fragments' contents, so neither the order the nodes were
//! taken in nor where they lie in the pool can change a pixel); their fragment counts must equal
//! an occlusion query's; a pool that overflows must report its dropped fragments; paged lists
//! read back as plain lists that the CPU reference resolves to the GPU's image.

use crate::common;

use common::{assert_close, context, encode, lists, render, settings, Frames};
use lamina::gpu::Context;
use lamina::{Alloc, DepthTest, FrameOutput, MsaaNodes, Renderer, Settings};
use lamina_core::scene::procedural::{self, quad_stack, random_quad_layers};
use lamina_core::scene::Scene;

/// Renders with `alloc`; a strategy the adapter lacks fails the test with the renderer's reason
/// (lavapipe, the CI adapter, has subgroups).
fn render_with(ctx: &Context, scene: &Scene, alloc: Alloc, base: &Settings) -> FrameOutput {
    let s = Settings {
        alloc,
        ..base.clone()
    };
    let mut renderer =
        Renderer::new(ctx, s).unwrap_or_else(|e| panic!("--alloc {alloc} cannot run here: {e}"));
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    renderer
        .render(ctx, &gpu_scene, &scene.camera)
        .expect("render")
}

/// The built-in scenes and a 16-quad stack, with a pool that holds each without dropping under
/// every strategy: the default (8 per pixel) for the built-ins, whose mean depth is far lower;
/// 20 per pixel for the stack: 16 layers fill exactly four pages per pixel, but under MSAA the
/// pixels on each quad's diagonal hold a fragment of both its triangles, and paged needs a fifth
/// page for them.
fn scenes(width: u32, height: u32) -> Vec<(&'static str, Scene, Settings)> {
    let mut out: Vec<(&'static str, Scene, Settings)> = ["default", "spheres", "teapot"]
        .into_iter()
        .map(|name| {
            (
                name,
                procedural::builtin(name).expect("builtin"),
                settings(width, height),
            )
        })
        .collect();
    out.push((
        "quads16",
        quad_stack(&random_quad_layers(16, 0xa110c)),
        Settings {
            pool_fragments: Some(u64::from(width * height) * 20),
            ..settings(width, height)
        },
    ));
    out
}

fn strategies_agree(msaa: u32, nodes: MsaaNodes) {
    let ctx = context();
    let (w, h) = (96, 64);
    for (name, scene, base) in scenes(w, h) {
        let base = Settings {
            msaa,
            msaa_nodes: nodes,
            pool_growth: false,
            ..base
        };
        let atomic = render_with(&ctx, &scene, Alloc::Atomic, &base);
        assert_eq!(atomic.stats.fragments_dropped, 0, "{name} atomic");
        assert!(
            atomic.stats.fragments_stored > 1000,
            "{name}: too few fragments ({}) to test anything",
            atomic.stats.fragments_stored
        );
        for alloc in [Alloc::Subgroup, Alloc::Paged] {
            let frame = render_with(&ctx, &scene, alloc, &base);
            assert_eq!(
                frame.stats.fragments_dropped, 0,
                "{name} {alloc}: the pool must hold every fragment"
            );
            assert_eq!(
                frame.stats.fragments_stored, atomic.stats.fragments_stored,
                "{name} {alloc}: stored a different number of fragments than atomic"
            );
            assert_eq!(frame.stats.max_list_length, atomic.stats.max_list_length);
            assert_close(
                &format!("alloc_{alloc}_{name}_msaa{msaa}_{nodes:?}"),
                w,
                h,
                &frame.rgba8,
                &atomic.rgba8,
                0,
            );
        }
    }
}

#[test]
fn strategies_draw_identical_images() {
    strategies_agree(1, MsaaNodes::PerFragment);
}

#[test]
fn strategies_draw_identical_images_under_4x_msaa() {
    strategies_agree(4, MsaaNodes::PerFragment);
}

#[test]
fn strategies_draw_identical_images_with_per_sample_nodes() {
    let ctx = context();
    let (w, h) = (96, 64);
    let scene = procedural::builtin("teapot").expect("teapot");
    let base = Settings {
        msaa: 4,
        msaa_nodes: MsaaNodes::PerSample,
        msaa_resolve: lamina::MsaaResolve::PerPixel,
        ..settings(w, h)
    };
    let atomic = render_with(&ctx, &scene, Alloc::Atomic, &base);
    for alloc in [Alloc::Subgroup, Alloc::Paged] {
        let frame = render_with(&ctx, &scene, alloc, &base);
        assert_eq!(frame.stats.fragments_dropped, 0, "{alloc}");
        assert_eq!(frame.stats.fragments_stored, atomic.stats.fragments_stored);
        assert_close(
            &format!("alloc_{alloc}_teapot_per_sample_nodes"),
            w,
            h,
            &frame.rgba8,
            &atomic.rgba8,
            0,
        );
    }
}

#[test]
fn stored_fragments_equal_an_occlusion_query_count_for_every_strategy() {
    let ctx = context();
    let mut depth_tests = vec![DepthTest::Explicit];
    if common::has_or_says_why(
        &ctx,
        "occlusion count per strategy",
        wgpu::Features::SHADER_EARLY_DEPTH_TEST,
        "the early depth test",
    ) {
        depth_tests.push(DepthTest::Early);
    }
    for name in ["teapot", "spheres", "default"] {
        let scene = procedural::builtin(name).expect("builtin");
        for &depth_test in &depth_tests {
            let base = Settings {
                depth_test,
                ..settings(120, 90)
            };
            for &alloc in Alloc::ALL {
                let frame = render_with(&ctx, &scene, alloc, &base);
                assert!(frame.stats.fragments_stored > 0, "{name} {alloc}");
                assert_eq!(frame.stats.fragments_dropped, 0, "{name} {alloc}");
                lists::assert_requested_equals_occlusion_count(
                    &frame,
                    &format!("{name} {alloc} {depth_test:?}"),
                );
            }
        }
    }
}

#[test]
fn captured_lists_of_every_strategy_resolve_on_the_cpu_to_the_gpu_image() {
    let ctx = context();
    let (w, h) = (96, 64);
    for name in ["teapot", "default"] {
        let scene = procedural::builtin(name).expect("builtin");
        let base = Settings {
            capture_lists: true,
            ..settings(w, h)
        };
        for &alloc in Alloc::ALL {
            let frame = render_with(&ctx, &scene, alloc, &base);
            let capture = frame.capture.expect("capture");
            let stored: usize = capture
                .heads
                .iter()
                .map(|&head| {
                    let (mut n, mut p) = (0, head);
                    while p != 0 && n <= capture.nodes.len() {
                        n += 1;
                        p = capture.nodes[p as usize - 1].next;
                    }
                    n
                })
                .sum();
            assert_eq!(
                stored as u64, frame.stats.fragments_stored,
                "{name} {alloc}"
            );
            let reference = lists::cpu_composite(&capture);
            assert_close(
                &format!("alloc_{alloc}_capture_{name}"),
                w,
                h,
                &frame.rgba8,
                &encode(&reference),
                1,
            );
        }
    }
}

#[test]
fn an_overflowing_pool_reports_its_drops_for_every_strategy() {
    let ctx = context();
    let (w, h) = (96, 64);
    let scene = quad_stack(&random_quad_layers(8, 3));
    let needed = u64::from(w * h) * 8;
    for &alloc in Alloc::ALL {
        // A tenth of what the stack needs, kept at its size: most fragments are dropped.
        let small = Settings {
            pool_fragments: Some(needed / 10),
            pool_growth: false,
            ..settings(w, h)
        };
        let frame = render_with(&ctx, &scene, alloc, &small);
        let s = frame.stats;
        assert!(s.fragments_dropped > 0, "{alloc}: nothing dropped");
        assert!(
            s.fragments_stored <= s.capacity,
            "{alloc}: stored past the pool"
        );
        assert_eq!(
            s.fragments_requested,
            s.fragments_stored + s.fragments_dropped
        );
        assert_eq!(
            s.fragments_requested, frame.occluded_samples_passed,
            "{alloc}: requested must count every fragment, dropped or not"
        );
        assert_eq!(s.fragments_requested, needed, "{alloc}");
        // With growth on, the first frame grows the pool and the next one drops nothing.
        let growing = Settings {
            pool_growth: true,
            ..small
        };
        let mut frames = Frames::new(&ctx, &scene, Settings { alloc, ..growing });
        let first = frames.next("render");
        let grown = first.pool_grown_to.expect("the pool grows after dropping");
        assert!(grown >= needed, "{alloc}: grew only to {grown}");
        let second = frames.next("render");
        assert_eq!(second.stats.fragments_dropped, 0, "{alloc} after growth");
        assert_eq!(
            second.stats.fragments_stored, needed,
            "{alloc} after growth"
        );
    }
}

#[test]
fn other_techniques_refuse_a_non_default_allocation() {
    let ctx = context();
    let s = Settings {
        technique: lamina::TechniqueKind::Unsorted,
        alloc: Alloc::Paged,
        ..settings(32, 32)
    };
    assert!(matches!(
        Renderer::new(&ctx, s),
        Err(lamina::Error::InvalidSetting { reason: _, .. })
    ));
    // The default, as every other technique uses it, renders.
    let frame = render(
        &ctx,
        &procedural::builtin("teapot").expect("teapot"),
        Settings {
            technique: lamina::TechniqueKind::Unsorted,
            ..settings(32, 32)
        },
    );
    assert_eq!(frame.width, 32);
}
