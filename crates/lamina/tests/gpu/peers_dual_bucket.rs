//! Dual depth peeling and bucket depth peeling against linked-list OIT, the exact answer: dual
//! peeling with enough layers equals it, and stops early when told to; bucket peeling equals it
//! where no two fragments share a bucket, and counts the collisions where some do.

use crate::common;

use common::{assert_close, context, lists, render, settings};
use lamina::{Settings, TechniqueKind};
use lamina_core::metrics::compare_rgba8;
use lamina_core::scene::procedural::{self, QuadLayer};

const W: u32 = 96;
const H: u32 = 64;

/// Linked-list settings whose pool holds `layers` fragments in every pixel.
fn exact(layers: u64) -> Settings {
    Settings {
        pool_fragments: Some(u64::from(W * H) * layers),
        ..settings(W, H)
    }
}

fn with(technique: TechniqueKind, max_layers: u32) -> Settings {
    Settings {
        technique,
        max_layers,
        ..settings(W, H)
    }
}

fn scene(name: &str) -> lamina_core::scene::Scene {
    match name {
        "quads16" => procedural::quad_stack(&procedural::random_quad_layers(16, 0xd0a1)),
        builtin => procedural::builtin(builtin).expect("builtin"),
    }
}

/// Dual depth peeling with layers to spare equals linked-list within 1/255 on `name`.
fn dual_matches_linked_list(name: &str) {
    let ctx = context();
    let scene = scene(name);
    let reference = render(&ctx, &scene, exact(32));
    assert_eq!(
        reference.stats.fragments_dropped, 0,
        "{name}: pool too small"
    );
    assert!(
        reference.stats.max_list_length >= 2,
        "{name}: the view must overlap itself"
    );
    let dual = render(&ctx, &scene, with(TechniqueKind::DualDepthPeeling, 64));
    let err = assert_close(
        &format!("dual_vs_linked_list_{name}"),
        W,
        H,
        &dual.rgba8,
        &reference.rgba8,
        1,
    );
    eprintln!(
        "dual depth peeling {name}: {} layers peeled (longest list {}), vs linked-list max {} rmse {:.4}",
        dual.stats.max_list_length, reference.stats.max_list_length, err.max_abs, err.rmse
    );
    assert_eq!(dual.stats.pixels_over_limit, 0, "{name}");
    assert!(dual.stats.max_list_length >= 2, "{name}");
    assert!(dual.stats.max_list_length <= reference.stats.max_list_length);
    // Both count the same visible transparent fragments in their first geometry pass.
    assert_eq!(
        dual.occluded_samples_passed, reference.occluded_samples_passed,
        "{name}"
    );
}

#[test]
fn dual_depth_peeling_equals_linked_list_on_the_teapot() {
    dual_matches_linked_list("teapot");
}

#[test]
fn dual_depth_peeling_equals_linked_list_on_spheres() {
    dual_matches_linked_list("spheres");
}

#[test]
fn dual_depth_peeling_equals_linked_list_on_the_default_scene() {
    dual_matches_linked_list("default");
}

#[test]
fn dual_depth_peeling_equals_linked_list_on_16_quads() {
    dual_matches_linked_list("quads16");
}

#[test]
fn dual_depth_peeling_peels_every_quad_layer() {
    let ctx = context();
    let scene = procedural::quad_stack(&procedural::random_quad_layers(16, 3));
    let dual = render(&ctx, &scene, with(TechniqueKind::DualDepthPeeling, 64));
    assert_eq!(dual.stats.max_list_length, 16);
    assert_eq!(dual.stats.pixels_over_limit, 0);
    // An odd layer count ends on a pass with a single layer left.
    let scene = procedural::quad_stack(&procedural::random_quad_layers(7, 4));
    let dual = render(&ctx, &scene, with(TechniqueKind::DualDepthPeeling, 64));
    let reference = render(&ctx, &scene, exact(8));
    assert_eq!(dual.stats.max_list_length, 7);
    assert_close("dual_quads7", W, H, &dual.rgba8, &reference.rgba8, 1);
}

#[test]
fn dual_depth_peeling_stops_at_max_layers() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(12, 0x51);
    let reference = render(&ctx, &scene, exact(12));
    for max_layers in [4, 5] {
        let dual = render(
            &ctx,
            &scene,
            with(TechniqueKind::DualDepthPeeling, max_layers),
        );
        assert_eq!(dual.stats.max_list_length, max_layers);
        assert_eq!(
            dual.stats.pixels_over_limit,
            W * H,
            "every pixel lost layers"
        );
        let err = compare_rgba8(&dual.rgba8, &reference.rgba8).expect("same size");
        eprintln!(
            "dual depth peeling, 12 quads, max_layers {max_layers}: vs linked-list max {} rmse {:.2}",
            err.max_abs, err.rmse
        );
        assert!(err.max_abs > 2, "dropping the middle layers must show");
        // The kept layers are the nearest ⌈k/2⌉ and the farthest ⌊k/2⌋: composite them exactly.
        let mut sorted = layers.clone();
        sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
        let front = max_layers.div_ceil(2) as usize;
        let back = max_layers as usize / 2;
        let kept: Vec<QuadLayer> = sorted[..front]
            .iter()
            .chain(&sorted[sorted.len() - back..])
            .copied()
            .collect();
        let expected = render(&ctx, &procedural::quad_stack(&kept), exact(12));
        assert_close(
            &format!("dual_max_layers_{max_layers}"),
            W,
            H,
            &dual.rgba8,
            &expected.rgba8,
            1,
        );
    }
}

/// The view distance at which the quad-stack camera (near 0.1, far 100, depth in [0, 1]) puts
/// window depth `d`.
fn distance_at_depth(d: f32) -> f32 {
    let (near, far) = (0.1f32, 100.0f32);
    near / (1.0 - d * (far - near) / far)
}

fn window_depth(distance: f32) -> f32 {
    let (near, far) = (0.1f32, 100.0f32);
    far / (far - near) * (1.0 - near / distance)
}

/// `count` random layers respaced evenly in window depth between view distances 1 and 20, so
/// that with `count` uniform buckets each layer falls in its own bucket.
fn layers_one_per_bucket(count: usize, seed: u64) -> Vec<QuadLayer> {
    let (d0, d1) = (window_depth(1.0), window_depth(20.0));
    let mut layers = procedural::random_quad_layers(count, seed);
    let order = common::Rng(seed).permutation(count);
    for (layer, k) in layers.iter_mut().zip(order) {
        let d = d0 + (d1 - d0) * k as f32 / (count - 1) as f32;
        layer.z = -distance_at_depth(d);
    }
    layers
}

#[test]
fn bucket_depth_peeling_equals_linked_list_with_one_layer_per_bucket() {
    let ctx = context();
    for (buckets, seed) in [(8u32, 11u64), (4, 12)] {
        let scene = procedural::quad_stack(&layers_one_per_bucket(buckets as usize, seed));
        let reference = render(&ctx, &scene, exact(8));
        let bucket = render(
            &ctx,
            &scene,
            with(TechniqueKind::BucketDepthPeeling, buckets),
        );
        let err = assert_close(
            &format!("bucket_vs_linked_list_quads{buckets}"),
            W,
            H,
            &bucket.rgba8,
            &reference.rgba8,
            // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
            1,
        );
        eprintln!(
            "bucket depth peeling, {buckets} quads in {buckets} buckets: vs linked-list max {} rmse {:.4}",
            err.max_abs, err.rmse
        );
        let pixels = u64::from(W * H);
        assert_eq!(
            bucket.stats.fragments_requested,
            pixels * u64::from(buckets)
        );
        assert_eq!(bucket.stats.fragments_stored, pixels * u64::from(buckets));
        assert_eq!(bucket.stats.fragments_dropped, 0);
        assert_eq!(bucket.stats.pixels_over_limit, 0);
        assert_eq!(bucket.stats.max_list_length, buckets);
        assert_eq!(
            bucket.stats.memory_bytes,
            pixels * (8 + 16 * u64::from(buckets)) + 48
        );
    }
}

#[test]
fn bucket_depth_peeling_counts_collisions() {
    let ctx = context();
    // The two far layers are 0.05 apart in view depth, far less than a bucket of the range.
    let mut layers = procedural::random_quad_layers(3, 21);
    for (layer, z) in layers.iter_mut().zip([-2.0, -10.0, -10.05]) {
        layer.z = z;
    }
    let scene = procedural::quad_stack(&layers);
    let bucket = render(&ctx, &scene, with(TechniqueKind::BucketDepthPeeling, 8));
    let reference = render(&ctx, &scene, exact(3));
    let err = compare_rgba8(&bucket.rgba8, &reference.rgba8).expect("same size");
    eprintln!(
        "bucket depth peeling, a colliding pair: {} pixels with collisions, {} fragments lost, vs linked-list max {} rmse {:.2}",
        bucket.stats.pixels_over_limit, bucket.stats.fragments_dropped, err.max_abs, err.rmse
    );
    let pixels = u64::from(W * H);
    assert!(bucket.stats.pixels_over_limit >= 1);
    assert_eq!(u64::from(bucket.stats.pixels_over_limit), pixels);
    assert_eq!(bucket.stats.fragments_dropped, pixels);
    assert_eq!(bucket.stats.fragments_requested, 3 * pixels);
    assert_eq!(bucket.stats.fragments_stored, 2 * pixels);
    assert_eq!(bucket.stats.max_list_length, 3);
}

/// Bucket depth peeling's error against linked-list on `names`, printed; its statistics checked
/// against independent counts.
fn bucket_error_is_measured(names: &[&str]) {
    let ctx = context();
    for &name in names {
        let scene = scene(name);
        let reference = render(&ctx, &scene, exact(32));
        let bucket = render(&ctx, &scene, with(TechniqueKind::BucketDepthPeeling, 8));
        let err = compare_rgba8(&bucket.rgba8, &reference.rgba8).expect("same size");
        let s = bucket.stats;
        eprintln!(
            "bucket depth peeling {name}: vs linked-list max {} rmse {:.3} off {:.1}%; {} fragments, {} lost to collisions in {} pixels",
            err.max_abs, err.rmse, err.pct_pixels_off, s.fragments_requested, s.fragments_dropped, s.pixels_over_limit
        );
        // Collisions lose fragments: the error stays at 1.5× the RMSE and 1.25× the max
        // measured on lavapipe (whole frame, 8 buckets).
        let measured: (f64, u8) = match name {
            "default" => (2.939, 95),
            "quads16" => (8.226, 13),
            "teapot" => (0.688, 34),
            "spheres" => (7.334, 120),
            other => panic!("no measured error for {other}"),
        };
        common::assert_error_near_measured(name, &err, measured);
        // The resolve's count of bucketed fragments equals the occlusion query's count of
        // visible transparent fragments, and every one was either kept or lost.
        assert_eq!(
            s.fragments_requested, bucket.occluded_samples_passed,
            "{name}"
        );
        assert_eq!(
            s.fragments_requested, reference.stats.fragments_stored,
            "{name}"
        );
        assert_eq!(
            s.fragments_stored + s.fragments_dropped,
            s.fragments_requested,
            "{name}"
        );
        assert_eq!(s.max_list_length, reference.stats.max_list_length, "{name}");
        if s.fragments_dropped == 0 {
            assert!(
                err.max_abs <= 2,
                "{name}: no collisions, yet max error {}",
                err.max_abs
            );
        }
    }
}

#[test]
fn bucket_depth_peeling_error_on_the_teapot_and_spheres_is_measured() {
    bucket_error_is_measured(&["teapot", "spheres"]);
}

#[test]
fn bucket_depth_peeling_error_on_the_default_scene_and_16_quads_is_measured() {
    bucket_error_is_measured(&["default", "quads16"]);
}
