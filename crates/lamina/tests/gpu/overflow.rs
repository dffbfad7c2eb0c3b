//! Overflow without loss: a fragment that finds no room in the node pool is blended into the
//! overflow targets and composited behind the sorted fragments of its pixel, and the fragments
//! of a pixel past the 64 the resolve sorts are merged behind those 64
//! (`docs/linked-list-oit.md`, "When the pool is full" and "Beyond 64 fragments").

use crate::common;

use common::{assert_close, context, encode, lists, render, settings, uniform_image, Frames};
use lamina::{Alloc, DepthTest, MsaaResolve, Settings};
use lamina_core::metrics::compare_rgba8;
use lamina_core::reference::{composite, merge, quad_stack, resolve_lists, walk_list};
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::BlendMode;

/// True when a node's half-float colour is `layer`'s.
fn is_layer(color: [f32; 4], layer: &QuadLayer) -> bool {
    let want = [layer.color[0], layer.color[1], layer.color[2], layer.alpha];
    color.iter().zip(want).all(|(a, b)| (a - b).abs() < 2e-3)
}

/// The documented image of a frame whose pool overflowed, from its captured lists: each pixel's
/// stored fragments sorted, in front of its overflowed ones (the `layers` missing from its list)
/// merged into one weighted-average layer, over the opaque colour.
fn documented_image(capture: &lamina::ListCapture, layers: &[QuadLayer]) -> Vec<[f32; 3]> {
    (0..capture.heads.len())
        .map(|pixel| {
            let mut stored = walk_list(pixel, capture.heads[pixel], &capture.nodes).expect("list");
            stored.sort_by_key(|n| n.sort_key());
            let overflowed: Vec<[f32; 4]> = layers
                .iter()
                .filter(|l| !stored.iter().any(|n| is_layer(n.color(), l)))
                .map(lists::rgba)
                .collect();
            assert_eq!(
                stored.len() + overflowed.len(),
                layers.len(),
                "pixel {pixel}"
            );
            let behind = capture.opaque[pixel];
            let behind = merge(&overflowed).map_or(behind, |m| BlendMode::Over.blend(m, behind));
            let colors: Vec<[f32; 4]> = stored.iter().map(|n| n.color()).collect();
            composite(&colors, behind)
        })
        .collect()
}

#[test]
fn every_strategy_and_depth_test_blends_its_overflow_as_documented() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(8, 3);
    let (w, h) = (48, 32);
    let needed = u64::from(w * h) * 8;
    for &alloc in Alloc::ALL {
        for depth_test in [DepthTest::Auto, DepthTest::Explicit] {
            let frame = render(
                &ctx,
                &scene,
                Settings {
                    alloc,
                    depth_test,
                    pool_fragments: Some(needed / 10),
                    pool_growth: false,
                    capture_lists: true,
                    ..settings(w, h)
                },
            );
            let s = frame.stats;
            let name = format!("{alloc} {depth_test:?}");
            assert_eq!(s.fragments_requested, needed, "{name}");
            assert!(s.fragments_overflowed > 0, "{name}");
            assert_eq!(s.fragments_overflowed, s.fragments_dropped, "{name}");
            assert_eq!(s.fragments_lost(), 0, "{name}");
            let capture = frame.capture.as_ref().expect("capture");
            assert_close(
                &format!("overflow_documented_{alloc}_{depth_test:?}"),
                w,
                h,
                &frame.rgba8,
                &encode(&documented_image(capture, &layers)),
                1,
            );
        }
    }
}

#[test]
fn a_pool_at_one_percent_blends_its_overflow_behind_the_stored_fragments() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(10, 8);
    let (w, h) = (40, 30);
    let pixels = (w * h) as usize;
    let needed = u64::from(w * h) * 10;
    let mut frames = Frames::new(
        &ctx,
        &scene,
        Settings {
            pool_fragments: Some(needed / 100),
            capture_lists: true,
            ..settings(w, h)
        },
    );
    let first = frames.next("frame 1");
    let s = first.stats;
    assert_eq!(s.fragments_requested, needed);
    assert_eq!(s.fragments_stored, needed / 100);
    assert_eq!(s.fragments_overflowed, needed - needed / 100);
    assert_eq!(s.fragments_lost(), 0, "nothing is lost");
    let capture = first.capture.as_ref().expect("capture");

    // The documented image (docs/linked-list-oit.md, "When the pool is full").
    let documented = documented_image(capture, &layers);
    let err = assert_close(
        "overflow_documented",
        w,
        h,
        &first.rgba8,
        &encode(&documented),
        // docs/linked-list-oit.md: "within 1/255 (RMSE 0.55)".
        1,
    );
    eprintln!(
        "1% pool vs its documented composite: max {} rmse {:.4}",
        err.max_abs, err.rmse
    );

    // Against the exact image, blending the overflow is much better than dropping it, which
    // gave the composite of the stored fragments alone.
    let exact = uniform_image(quad_stack(&layers, scene.background, 64), pixels);
    let dropped = resolve_lists(&capture.heads, &capture.nodes, &capture.opaque, 64, 1)
        .expect("well-formed lists");
    let blended_err = compare_rgba8(&first.rgba8, &exact).expect("same size");
    let dropped_err = compare_rgba8(&encode(&dropped), &exact).expect("same size");
    eprintln!(
        "1% pool vs exact: blended max {} rmse {:.3}; dropped max {} rmse {:.3}",
        blended_err.max_abs, blended_err.rmse, dropped_err.max_abs, dropped_err.rmse
    );
    assert!(
        blended_err.rmse < dropped_err.rmse / 2.0 && blended_err.max_abs < dropped_err.max_abs,
        "blending the overflow must beat dropping it"
    );
    // The documented bound for this stack, with 99% of its fragments overflowed (measured on
    // lavapipe: max 53, RMSE 38.8 against 132 and 87.0 when dropped; docs/linked-list-oit.md,
    // "When the pool is full").
    assert!(
        blended_err.max_abs <= 60 && blended_err.rmse <= 45.0,
        "max error {}, rmse {:.1}",
        blended_err.max_abs,
        blended_err.rmse
    );

    // The pool grew to what the frame asked for: the next frame is exact.
    let grown = first
        .pool_grown_to
        .expect("the pool grows after an overflow");
    assert!(grown >= needed);
    let second = frames.next("frame 2");
    assert_eq!(second.stats.fragments_dropped, 0);
    assert_eq!(second.stats.fragments_overflowed, 0);
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("overflow_grown_exact", w, h, &second.rgba8, &exact, 2);
}

#[test]
fn overflow_is_blended_under_msaa_with_either_resolve() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(8, 21);
    let (w, h) = (32, 24);
    let pixels = (w * h) as usize;
    let exact = uniform_image(quad_stack(&layers, scene.background, 64), pixels);
    for resolve in [MsaaResolve::PerSample, MsaaResolve::PerPixel] {
        let frame = render(
            &ctx,
            &scene,
            Settings {
                msaa: 4,
                msaa_resolve: resolve,
                pool_fragments: Some(u64::from(w * h)),
                capture_lists: true,
                pool_growth: false,
                ..settings(w, h)
            },
        );
        assert!(frame.stats.fragments_overflowed > 0);
        assert_eq!(frame.stats.fragments_lost(), 0);
        let capture = frame.capture.as_ref().expect("capture");
        let dropped = lists::cpu_composite(capture);
        let blended_err = compare_rgba8(&frame.rgba8, &exact).expect("same size");
        let dropped_err = compare_rgba8(&encode(&dropped), &exact).expect("same size");
        eprintln!(
            "4x {resolve:?}, pool of 1 per pixel vs exact: blended max {} rmse {:.3}; dropped max {} rmse {:.3}",
            blended_err.max_abs, blended_err.rmse, dropped_err.max_abs, dropped_err.rmse
        );
        assert!(
            blended_err.rmse < dropped_err.rmse && blended_err.max_abs < dropped_err.max_abs,
            "{resolve:?}: blending the overflow must beat dropping it"
        );
        // docs/linked-list-oit.md: "both resolves are off by at most 36/255 (RMSE 29.1)".
        assert!(
            blended_err.max_abs <= 36 && blended_err.rmse <= 29.2,
            "{resolve:?}: max {} rmse {:.3} against the documented 36 and 29.1",
            blended_err.max_abs,
            blended_err.rmse
        );
    }
}

#[test]
fn a_200_layer_pixel_keeps_its_nearest_64_and_merges_the_rest() {
    let ctx = context();
    // Faint layers, so that the 136 behind the nearest 64 still show (0.97^64 ≈ 0.14 of them).
    let layers: Vec<QuadLayer> = procedural::random_quad_layers(200, 11)
        .into_iter()
        .map(|l| QuadLayer { alpha: 0.03, ..l })
        .collect();
    let scene = procedural::quad_stack(&layers);
    let (w, h) = (16, 16);
    let pixels = (w * h) as usize;
    let frame = render(
        &ctx,
        &scene,
        Settings {
            pool_fragments: Some(u64::from(w * h) * 200),
            ..settings(w, h)
        },
    );
    assert_eq!(frame.stats.fragments_dropped, 0);
    assert_eq!(frame.stats.max_list_length, 200);
    assert_eq!(frame.stats.pixels_over_limit, w * h);
    let kept = lamina::oit::linked_list::MAX_SORTED as usize;
    // The nearest 64 exactly, the other 136 merged behind them.
    let documented = uniform_image(quad_stack(&layers, scene.background, kept), pixels);
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("nearest_64_merged", w, h, &frame.rgba8, &documented, 2);
    // Merging beats dropping the 136 (the old behaviour) against the exact composite of all 200.
    let exact = uniform_image(quad_stack(&layers, scene.background, 200), pixels);
    let mut nearest = layers.clone();
    nearest.sort_by(|a, b| b.z.total_cmp(&a.z));
    nearest.truncate(kept);
    let colors: Vec<[f32; 4]> = nearest.iter().map(lists::rgba).collect();
    let truncated = uniform_image(composite(&colors, scene.background), pixels);
    let merged_err = compare_rgba8(&frame.rgba8, &exact).expect("same size");
    let truncated_err = compare_rgba8(&truncated, &exact).expect("same size");
    eprintln!(
        "200 layers vs exact: merged max {}, truncated to 64 max {}",
        merged_err.max_abs, truncated_err.max_abs
    );
    assert!(truncated_err.max_abs > 2, "the tail must show");
    // docs/linked-list-oit.md: the merged image is off by at most 1/255 (dropped: 10/255).
    assert!(merged_err.max_abs <= 1, "merged max {}", merged_err.max_abs);
    assert!(merged_err.max_abs < truncated_err.max_abs);
}
