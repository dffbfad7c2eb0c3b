//! The resolve's sorts against each other and against the closed form: block-merge gives the
//! same image as insertion, bit for bit, on meshes, on quad stacks shallower and deeper than
//! the 64 kept fragments (with ties and partial blocks), in the precalc resolve and in both MSAA
//! resolves; and a 200-layer pixel keeps exactly its nearest 64.

use crate::common;

use common::{assert_close, context, lists, render, settings, uniform_image};
use lamina::{MsaaNodes, MsaaResolve, Settings, SortMethod, TechniqueKind};
use lamina_core::reference::quad_stack;
use lamina_core::scene::procedural::{self, QuadLayer};
use lamina_core::scene::Scene;

/// Small-frame settings with `sort` and a pool of `layers` fragments per pixel.
fn with_sort(width: u32, height: u32, layers: u64, sort: SortMethod) -> Settings {
    Settings {
        sort,
        pool_fragments: Some(u64::from(width * height) * layers.max(8)),
        ..settings(width, height)
    }
}

/// Renders `scene` with every sort on top of `base`; asserts that every image equals
/// insertion's exactly and that the statistics agree. Returns the insertion frame.
fn assert_sorts_agree(
    ctx: &lamina::gpu::Context,
    name: &str,
    scene: &Scene,
    base: Settings,
) -> lamina::FrameOutput {
    let (w, h) = (base.width, base.height);
    let insertion = render(
        ctx,
        scene,
        Settings {
            sort: SortMethod::Insertion,
            ..base.clone()
        },
    );
    assert_eq!(
        insertion.stats.fragments_dropped, 0,
        "{name}: pool too small"
    );
    for &sort in SortMethod::ALL {
        if sort == SortMethod::Insertion {
            continue;
        }
        let other = render(
            ctx,
            scene,
            Settings {
                sort,
                ..base.clone()
            },
        );
        assert_close(
            &format!("sort_{name}_{sort}"),
            w,
            h,
            &other.rgba8,
            &insertion.rgba8,
            0,
        );
        assert_eq!(
            other.stats.max_list_length, insertion.stats.max_list_length,
            "{name}: {sort}"
        );
        assert_eq!(
            other.stats.pixels_over_limit, insertion.stats.pixels_over_limit,
            "{name}: {sort}"
        );
    }
    insertion
}

#[test]
fn block_merge_equals_insertion_on_the_builtin_meshes() {
    let ctx = context();
    for name in ["teapot", "spheres", "default"] {
        let scene = procedural::builtin(name).expect("builtin");
        let frame = assert_sorts_agree(
            &ctx,
            name,
            &scene,
            with_sort(128, 96, 16, SortMethod::Insertion),
        );
        assert!(
            frame.stats.max_list_length >= 2,
            "{name}: the view must overlap itself"
        );
    }
}

#[test]
fn block_merge_equals_insertion_on_quad_stacks_of_16_80_and_200() {
    let ctx = context();
    // 67 ends on a partial block; 16, 80 and 200 are whole blocks of 8.
    for (count, seed) in [(16usize, 1u64), (67, 2), (80, 3), (200, 4)] {
        let (_, scene) = lists::random_stack(count, seed);
        let (w, h) = (16, 16);
        let frame = assert_sorts_agree(
            &ctx,
            &format!("quads_{count}"),
            &scene,
            with_sort(w, h, count as u64, SortMethod::Insertion),
        );
        assert_eq!(frame.stats.max_list_length, count as u32);
        let over = if count > 64 { w * h } else { 0 };
        assert_eq!(frame.stats.pixels_over_limit, over, "{count} layers");
    }
}

#[test]
fn block_merge_orders_ties_as_insertion_does() {
    let ctx = context();
    // 40 quads on only 3 depths: the colours decide the order within each depth.
    let layers: Vec<QuadLayer> = procedural::random_quad_layers(40, 9)
        .into_iter()
        .enumerate()
        .map(|(i, l)| QuadLayer {
            z: [-2.0, -5.0, -9.0][i % 3],
            ..l
        })
        .collect();
    let scene = procedural::quad_stack(&layers);
    assert_sorts_agree(
        &ctx,
        "ties",
        &scene,
        with_sort(16, 16, 40, SortMethod::Insertion),
    );
}

#[test]
fn the_200_layer_pixel_keeps_its_nearest_64_with_every_sort() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(200, 11);
    let (w, h) = (16, 16);
    let kept = lamina::oit::linked_list::MAX_SORTED as usize;
    let expected = uniform_image(
        quad_stack(&layers, scene.background, kept),
        (w * h) as usize,
    );
    for (technique, sort) in common::sorted_resolves() {
        let frame = render(
            &ctx,
            &scene,
            Settings {
                technique,
                ..with_sort(w, h, 200, sort)
            },
        );
        assert_eq!(frame.stats.fragments_dropped, 0);
        assert_eq!(frame.stats.max_list_length, 200);
        assert_eq!(
            frame.stats.pixels_over_limit,
            w * h,
            "{technique} {sort}: every pixel is over the limit"
        );
        assert_close(
            &format!("nearest_64_of_200_{technique}_{sort}"),
            w,
            h,
            &frame.rgba8,
            &expected,
            // Bound: measured + 1/255 (measured 0 for every sort on lavapipe, AMD EPYC host).
            1,
        );
    }
}

#[test]
fn precalc_sorts_agree() {
    let ctx = context();
    for (name, scene, layers) in [
        ("teapot", procedural::builtin("teapot").expect("teapot"), 16),
        (
            "quads_80",
            procedural::quad_stack(&procedural::random_quad_layers(80, 5)),
            80,
        ),
    ] {
        assert_sorts_agree(
            &ctx,
            &format!("precalc_{name}"),
            &scene,
            Settings {
                technique: TechniqueKind::Precalc,
                ..with_sort(64, 48, layers, SortMethod::Insertion)
            },
        );
    }
}

#[test]
fn both_msaa_resolves_agree_at_4x() {
    let ctx = context();
    let teapot = procedural::builtin("teapot").expect("teapot");
    let quads = procedural::quad_stack(&procedural::random_quad_layers(80, 6));
    for (resolve, nodes) in [
        (MsaaResolve::PerSample, MsaaNodes::PerFragment),
        (MsaaResolve::PerPixel, MsaaNodes::PerFragment),
        (MsaaResolve::PerSample, MsaaNodes::PerSample),
    ] {
        for (name, scene, layers, size) in [
            ("teapot", &teapot, 16u64, (64, 48)),
            ("quads_80", &quads, 80, (16, 16)),
        ] {
            // Generous pools: this test is about the sorts, not the pool.
            let nodes_per_pixel = if nodes == MsaaNodes::PerSample {
                8 * layers
            } else {
                2 * layers
            };
            assert_sorts_agree(
                &ctx,
                &format!("msaa4_{resolve:?}_{nodes:?}_{name}"),
                scene,
                Settings {
                    msaa: 4,
                    msaa_resolve: resolve,
                    msaa_nodes: nodes,
                    ..with_sort(size.0, size.1, nodes_per_pixel, SortMethod::Insertion)
                },
            );
        }
    }
}
