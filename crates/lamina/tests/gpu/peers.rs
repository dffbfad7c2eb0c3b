//! The peer techniques against linked-list and closed forms: depth peeling and precalc must be
//! exact; weighted blended OIT must be exact where its approximation is (one layer, or layers of
//! one colour), and its error elsewhere is measured.

use crate::common;

use common::{assert_close, context, lists, render, settings, uniform_image};
use lamina::{Settings, TechniqueKind};
use lamina_core::metrics::compare_rgba8;
use lamina_core::reference::composite;
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::Scene;

fn with(technique: TechniqueKind, base: Settings) -> Settings {
    Settings { technique, ..base }
}

/// Linked-list with a pool deep enough for `layers` fragments in every pixel.
fn exact(ctx: &lamina::gpu::Context, scene: &Scene, w: u32, h: u32, layers: u64) -> Vec<u8> {
    let s = Settings {
        pool_fragments: Some(u64::from(w * h) * layers),
        ..settings(w, h)
    };
    let frame = render(ctx, scene, s);
    assert_eq!(frame.stats.fragments_dropped, 0);
    frame.rgba8
}

fn builtin_scenes() -> Vec<(&'static str, Scene)> {
    let mut scenes: Vec<(&'static str, Scene)> = ["teapot", "spheres", "default"]
        .into_iter()
        .map(|n| (n, procedural::builtin(n).expect("builtin")))
        .collect();
    scenes.push((
        "quads16",
        procedural::quad_stack(&procedural::random_quad_layers(16, 21)),
    ));
    scenes
}

#[test]
fn weighted_blended_is_exact_where_its_approximation_is() {
    let ctx = context();
    let (w, h) = (32, 24);
    let one = [QuadLayer {
        z: -3.0,
        color: [0.9, 0.4, 0.1],
        alpha: 0.6,
    }];
    let same_colour: Vec<QuadLayer> = (0..5)
        .map(|i| QuadLayer {
            z: -2.0 - i as f32,
            color: [0.2, 0.5, 0.8],
            alpha: 0.1 + 0.15 * i as f32,
        })
        .collect();
    for (name, layers) in [("one_layer", &one[..]), ("same_colour", &same_colour[..])] {
        let scene = procedural::quad_stack(layers);
        let frame = render(
            &ctx,
            &scene,
            with(TechniqueKind::WeightedBlended, settings(w, h)),
        );
        let colors: Vec<[f32; 4]> = {
            let mut sorted = layers.to_vec();
            sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
            sorted.iter().map(lists::rgba).collect()
        };
        let expected = uniform_image(composite(&colors, scene.background), (w * h) as usize);
        // Bound: measured + 1/255 (measured 0 for both cases on lavapipe, AMD EPYC host).
        assert_close(&format!("wboit_{name}"), w, h, &frame.rgba8, &expected, 1);
    }
}

#[test]
fn weighted_blended_error_is_measured_and_bounded() {
    let ctx = context();
    let (w, h) = (96, 64);
    for (name, scene) in builtin_scenes() {
        let reference = exact(&ctx, &scene, w, h, 16);
        let frame = render(
            &ctx,
            &scene,
            with(TechniqueKind::WeightedBlended, settings(w, h)),
        );
        let err = compare_rgba8(&frame.rgba8, &reference).expect("same size");
        eprintln!(
            "weighted-blended vs linked-list on {name}: max {} rmse {:.2} off {:.1}%",
            err.max_abs, err.rmse, err.pct_pixels_off
        );
        // An approximation: its error stays at 1.5× the RMSE and 1.25× the max measured on
        // lavapipe (whole frame, 96×64).
        let measured: (f64, u8) = match name {
            "teapot" => (2.18, 47),
            "spheres" => (7.43, 61),
            "default" => (4.27, 49),
            "quads16" => (16.22, 20),
            other => panic!("no measured error for {other}"),
        };
        common::assert_error_near_measured(name, &err, measured);
    }
}

/// `technique` equals linked-list within 1/255 on every built-in scene and a 16-quad stack.
fn assert_exact(technique: TechniqueKind) {
    let ctx = context();
    let (w, h) = (96, 64);
    for (name, scene) in builtin_scenes() {
        let reference = exact(&ctx, &scene, w, h, 16);
        let deep = Settings {
            pool_fragments: Some(u64::from(w * h) * 16),
            ..settings(w, h)
        };
        let frame = render(&ctx, &scene, with(technique, deep));
        assert_eq!(frame.stats.fragments_dropped, 0);
        let err = assert_close(
            &format!("{technique}_vs_linked_list_{name}"),
            w,
            h,
            &frame.rgba8,
            &reference,
            1,
        );
        eprintln!(
            "{technique} vs linked-list on {name}: max {} rmse {:.3}",
            err.max_abs, err.rmse
        );
    }
}

#[test]
fn depth_peeling_with_enough_layers_equals_linked_list() {
    assert_exact(TechniqueKind::DepthPeeling);
}

#[test]
fn depth_peeling_stops_at_max_layers_and_when_nothing_is_left() {
    let ctx = context();
    let (w, h) = (32, 24);
    let (layers, scene) = lists::random_stack(6, 4);
    let full = render(
        &ctx,
        &scene,
        with(TechniqueKind::DepthPeeling, settings(w, h)),
    );
    // Six layers, then one empty peel that stops the loop.
    assert_eq!(full.stats.max_list_length, 7);
    let capped = render(
        &ctx,
        &scene,
        Settings {
            max_layers: 2,
            ..with(TechniqueKind::DepthPeeling, settings(w, h))
        },
    );
    assert_eq!(capped.stats.max_list_length, 2);
    let mut nearest = layers.clone();
    nearest.sort_by(|a, b| b.z.total_cmp(&a.z));
    let colors: Vec<[f32; 4]> = nearest[..2].iter().map(lists::rgba).collect();
    let expected = uniform_image(composite(&colors, scene.background), (w * h) as usize);
    assert_close(
        "depth_peeling_two_layers",
        w,
        h,
        &capped.rgba8,
        &expected,
        // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
        2,
    );
}

#[test]
fn precalc_equals_linked_list() {
    assert_exact(TechniqueKind::Precalc);
}

#[test]
fn precalc_counts_match_an_occlusion_query_and_overflow_is_reported() {
    let ctx = context();
    for name in ["teapot", "default"] {
        let scene = procedural::builtin(name).expect("builtin");
        let frame = render(
            &ctx,
            &scene,
            with(TechniqueKind::Precalc, settings(120, 90)),
        );
        assert!(frame.stats.fragments_stored > 0);
        lists::assert_requested_equals_occlusion_count(&frame, name);
    }
    let (_, scene) = lists::random_stack(8, 3);
    let (w, h) = (32, 32);
    let frame = render(
        &ctx,
        &scene,
        Settings {
            pool_fragments: Some(1000),
            ..with(TechniqueKind::Precalc, settings(w, h))
        },
    );
    assert_eq!(frame.stats.fragments_requested, u64::from(w * h) * 8);
    assert_eq!(frame.stats.fragments_dropped, u64::from(w * h) * 8 - 1000);
    assert_eq!(frame.stats.max_list_length, 8);
}
