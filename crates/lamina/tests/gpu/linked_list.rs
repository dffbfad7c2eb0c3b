//! Linked-list OIT against independent truths: the exact CPU composite of the lists read back from
//! the GPU, closed-form composites of screen-covering quads, draw-order shuffles, and an occlusion
//! query's count of the fragments that pass the depth test.

use crate::common;

use common::{
    assert_close, context, deep, encode_one, lists, render, settings, uniform_image, Frames,
};
use lamina::{DepthTest, TechniqueKind};
use lamina_core::reference::{composite, quad_stack};
use lamina_core::scene::procedural::{self};
use lamina_core::scene::{Material, Scene};

#[test]
fn gpu_resolve_equals_cpu_composite_of_the_read_back_lists() {
    lists::assert_resolve_equals_cpu_composite(&context(), "", |s| s);
}

#[test]
fn analytic_quads_match_the_quad_stack() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(32, 0x1a3f);
    let (w, h) = (64, 48);
    let frame = render(&ctx, &scene, deep(w, h, 32));
    let expected = uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
    // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
    let err = assert_close("analytic_quads", w, h, &frame.rgba8, &expected, 1);
    eprintln!("32 quads: max error {} rmse {:.4}", err.max_abs, err.rmse);
    // Every layer covers every pixel: the lists hold exactly W·H·32 fragments.
    assert_eq!(frame.stats.fragments_stored, u64::from(w * h) * 32);
    assert_eq!(frame.stats.max_list_length, 32);
}

#[test]
fn shuffling_the_draw_order_leaves_the_image_unchanged() {
    lists::assert_shuffles_leave_the_image_unchanged(&context(), "", 7, |s| s);
}

#[test]
fn unsorted_blending_differs_measurably() {
    let ctx = context();
    let (w, h) = (96, 64);
    for (name, scene) in [
        (
            "quads",
            procedural::quad_stack(&procedural::random_quad_layers(16, 5)),
        ),
        ("teapot", procedural::builtin("teapot").expect("teapot")),
    ] {
        let exact = render(&ctx, &scene, deep(w, h, 16));
        let unsorted = render(
            &ctx,
            &scene,
            lamina::Settings {
                technique: TechniqueKind::Unsorted,
                ..settings(w, h)
            },
        );
        let err =
            lamina_core::metrics::compare_rgba8(&unsorted.rgba8, &exact.rgba8).expect("same size");
        eprintln!(
            "{name}: unsorted vs linked-list max {} rmse {:.2} off {:.1}%",
            err.max_abs, err.rmse, err.pct_pixels_off
        );
        assert!(
            err.max_abs >= 8,
            "{name}: unsorted should be visibly wrong, max error {}",
            err.max_abs
        );
        assert!(
            err.pct_pixels_off > 1.0,
            "{name}: only {:.2}% of pixels differ",
            err.pct_pixels_off
        );
    }
}

#[test]
fn stored_fragments_equal_an_occlusion_query_count() {
    let ctx = context();
    for name in ["teapot", "spheres", "default"] {
        let scene = procedural::builtin(name).expect("builtin");
        let frame = render(&ctx, &scene, settings(120, 90));
        assert!(frame.stats.fragments_stored > 0);
        lists::assert_requested_equals_occlusion_count(&frame, name);
    }
}

#[test]
fn hidden_fragments_never_allocate_with_either_depth_test() {
    let ctx = context();
    // Three transparent quads behind an opaque one covering the left half of the view.
    let layers = lists::PRIMARY_LAYERS;
    let scene = lists::behind_left_half_wall(&layers);
    let (w, h) = (64, 32);
    let early = render(
        &ctx,
        &scene,
        lamina::Settings {
            depth_test: DepthTest::Auto,
            ..settings(w, h)
        },
    );
    let explicit = render(
        &ctx,
        &scene,
        lamina::Settings {
            depth_test: DepthTest::Explicit,
            ..settings(w, h)
        },
    );
    let visible_pixels = u64::from(w / 2 * h);
    assert_eq!(early.stats.fragments_requested, 3 * visible_pixels);
    assert_eq!(explicit.stats.fragments_requested, 3 * visible_pixels);
    assert_close(
        "depth_test_early_vs_explicit",
        w,
        h,
        &explicit.rgba8,
        &early.rgba8,
        0,
    );
    let right = quad_stack(&layers, scene.background, 64);
    let expected: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            if i % w < w / 2 {
                [255, 255, 255, 255]
            } else {
                encode_one(right)
            }
        })
        .collect();
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("depth_test_occluded", w, h, &early.rgba8, &expected, 2);
}

#[test]
fn a_full_pool_drops_and_reports_without_crashing() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(8, 3);
    let (w, h) = (32, 32);
    let frame = render(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(1000),
            ..settings(w, h)
        },
    );
    let needed = u64::from(w * h) * 8;
    assert_eq!(frame.stats.fragments_requested, needed);
    assert_eq!(frame.stats.capacity, 1000);
    assert_eq!(frame.stats.fragments_stored, 1000);
    assert_eq!(frame.stats.fragments_dropped, needed - 1000);
    // They did not fit, but were blended into the overflow targets, not lost.
    assert_eq!(frame.stats.fragments_overflowed, needed - 1000);
    assert_eq!(frame.stats.fragments_lost(), 0);
    // With the capacity it asked for, the next frame is exact.
    let exact = render(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(needed),
            ..settings(w, h)
        },
    );
    assert_eq!(exact.stats.fragments_dropped, 0);
    let expected = uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("pool_grown_exact", w, h, &exact.rgba8, &expected, 2);
}

#[test]
fn deep_pixels_keep_their_nearest_64_exactly() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(80, 11);
    let (w, h) = (16, 16);
    let frame = render(&ctx, &scene, deep(w, h, 80));
    assert_eq!(frame.stats.max_list_length, 80);
    assert_eq!(frame.stats.pixels_over_limit, w * h);
    let kept = lamina::oit::linked_list::MAX_SORTED as usize;
    let expected = uniform_image(
        quad_stack(&layers, scene.background, kept),
        (w * h) as usize,
    );
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("nearest_64_of_80", w, h, &frame.rgba8, &expected, 2);
}

#[test]
fn a_toml_scene_of_unlit_quads_renders_its_closed_form_colours() {
    let ctx = context();
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("quads.toml");
    let layers = [
        lists::layer(-2.0, [0.9, 0.1, 0.1], 0.4),
        lists::layer(-6.0, [0.1, 0.2, 0.9], 0.7),
        lists::layer(-4.0, [0.1, 0.8, 0.2], 0.5),
    ];
    let mut toml = String::from(
        "[camera]\neye = [0.0, 0.0, 0.0]\ntarget = [0.0, 0.0, -1.0]\nfov_y_degrees = 45.0\nbackground = [0.2, 0.2, 0.2]\n",
    );
    for l in &layers {
        toml += &format!(
            "\n[[mesh]]\nbuiltin = \"quad\"\ntranslate = [0.0, 0.0, {}]\nscale = 200.0\ncolor = [{:?}, {:?}, {:?}]\nalpha = {:?}\nunlit = true\n",
            l.z, l.color[0], l.color[1], l.color[2], l.alpha
        );
    }
    std::fs::write(&path, toml).expect("write scene");
    let scene: Scene = lamina_core::scene::load(&path).expect("load scene");
    let (w, h) = (40, 30);
    let frame = render(&ctx, &scene, settings(w, h));
    let expected = uniform_image(quad_stack(&layers, [0.2, 0.2, 0.2], 64), (w * h) as usize);
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("toml_quads", w, h, &frame.rgba8, &expected, 2);
}

#[test]
fn bad_sizes_and_pools_are_clear_errors() {
    let ctx = context();
    let max = ctx.limits().max_texture_dimension_2d;
    for (w, h) in [(0, 10), (10, 0), (max + 1, 4)] {
        match lamina::Renderer::new(&ctx, settings(w, h)) {
            Err(lamina::Error::InvalidSize { .. }) => {}
            Err(e) => panic!("{w}×{h}: wrong error {e}"),
            Ok(_) => panic!("{w}×{h} was accepted"),
        }
    }
    let too_many = lamina::ppll::max_capacity(&ctx.limits()) + 1;
    match lamina::Renderer::new(
        &ctx,
        lamina::Settings {
            pool_fragments: Some(too_many),
            ..settings(8, 8)
        },
    ) {
        Err(e @ lamina::Error::PoolTooLarge { .. }) => assert!(e.to_string().contains("limit")),
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("an oversized pool was accepted"),
    }
}

#[test]
fn texture_alpha_and_alpha_masks_follow_gltf_rules() {
    let ctx = context();
    let (w, h) = (32, 16);
    // Left half of the texture: red at alpha 128/255; right half: fully transparent green.
    let texels: Vec<u8> = (0..8)
        .flat_map(|x| {
            if x < 4 {
                [255, 0, 0, 128]
            } else {
                [0, 255, 0, 0]
            }
        })
        .collect();
    let texture = lamina_core::scene::Texture {
        width: 8,
        height: 1,
        rgba8: texels,
    };
    let textured = Material {
        base_color: [1.0, 1.0, 1.0, 1.0],
        unlit: true,
        alpha_mode: lamina_core::scene::AlphaMode::Blend,
        base_color_texture: Some(texture.clone()),
        ..Material::default()
    };
    let background = [0.0, 0.0, 1.0];
    let mut scene = procedural::quad_stack(&[]);
    scene.background = background;
    // A quad exactly filling the view at z = −1: half-height tan(22.5°), aspect 2.
    let half = (22.5f32).to_radians().tan();
    let mut blend = procedural::quad([0.0, 0.0, -1.0], half, textured.clone());
    blend.transform_by(&glam::Mat4::from_scale(glam::Vec3::new(2.0, 1.0, 1.0)));
    scene.meshes.push(blend);
    let frame = render(&ctx, &scene, settings(w, h));
    let a = 128.0 / 255.0;
    let left = encode_one(composite(&[[1.0, 0.0, 0.0, a]], background));
    let right = encode_one(background);
    // Sample well inside each half, away from the bilinear seams.
    for (x, expected) in [(2, left), (29, right)] {
        let i = 4 * (8 * w + x) as usize;
        let got = &frame.rgba8[i..i + 4];
        assert!(
            got.iter().zip(expected).all(|(g, e)| g.abs_diff(e) <= 2),
            "x={x}: got {got:?}, want {expected:?}"
        );
    }
    // MASK with cutoff 0.5: alpha 128/255 ≈ 0.502 passes (opaque red), alpha 0 is cut away.
    let mut scene = procedural::quad_stack(&[]);
    scene.background = background;
    let masked = Material {
        alpha_mode: lamina_core::scene::AlphaMode::Mask { cutoff: 0.5 },
        ..textured
    };
    let mut quad = procedural::quad([0.0, 0.0, -1.0], half, masked);
    quad.transform_by(&glam::Mat4::from_scale(glam::Vec3::new(2.0, 1.0, 1.0)));
    scene.meshes.push(quad);
    let frame = render(&ctx, &scene, settings(w, h));
    assert_eq!(
        frame.stats.fragments_requested, 0,
        "masked surfaces are opaque, not listed"
    );
    for (x, expected) in [(2, [255, 0, 0, 255]), (29, right)] {
        let i = 4 * (8 * w + x) as usize;
        let got = &frame.rgba8[i..i + 4];
        assert!(
            got.iter().zip(expected).all(|(g, e)| g.abs_diff(e) <= 2),
            "mask x={x}: got {got:?}, want {expected:?}"
        );
    }
}

#[test]
fn a_pool_at_one_percent_degrades_then_grows_and_the_next_frame_is_exact() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(10, 8);
    let (w, h) = (40, 30);
    let needed = u64::from(w * h) * 10;
    let mut frames = Frames::new(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(needed / 100),
            ..settings(w, h)
        },
    );
    let first = frames.next("frame 1");
    assert_eq!(first.stats.fragments_dropped, needed - needed / 100);
    assert_eq!(first.stats.fragments_overflowed, needed - needed / 100);
    assert_eq!(
        first.stats.fragments_lost(),
        0,
        "overflow is blended, not lost"
    );
    let grown = first
        .pool_grown_to
        .expect("the pool grows after an overflow");
    assert!(
        grown >= needed && grown < 2 * needed + needed / 100,
        "geometric growth to {grown}"
    );
    let second = frames.next("frame 2");
    assert_eq!(second.stats.fragments_dropped, 0);
    assert_eq!(second.stats.capacity, grown);
    assert_eq!(second.pool_grown_to, None);
    let expected = uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
    // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
    assert_close("grown_pool_exact", w, h, &second.rgba8, &expected, 2);
}

#[test]
fn pool_growth_stops_at_the_adapters_limit() {
    let ctx = context();
    let max = lamina::ppll::max_capacity(&ctx.limits());
    // Enough layers that the frame needs more nodes than the adapter can bind.
    let (w, h) = (256, 128);
    let count = (max / u64::from(w * h) + 2) as usize;
    let scene = procedural::quad_stack(&procedural::random_quad_layers(count, 5));
    let mut frames = Frames::new(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(max / 2),
            ..settings(w, h)
        },
    );
    let first = frames.next("frame 1");
    assert!(first.stats.fragments_requested > max);
    assert_eq!(
        first.pool_grown_to,
        Some(max),
        "growth is clamped to the binding limit"
    );
    let second = frames.next("frame 2");
    assert_eq!(second.stats.capacity, max);
    assert!(second.stats.fragments_dropped > 0);
    assert_eq!(
        second.stats.fragments_lost(),
        0,
        "past the limit, overflow is blended"
    );
    assert_eq!(second.pool_grown_to, None, "no growth past the limit");
}

#[test]
fn tiles_split_the_work_and_give_the_same_image() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(8, 12);
    let (w, h) = (48, 40);
    let needed = u64::from(w * h) * 8;
    let whole = render(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(needed),
            ..settings(w, h)
        },
    );
    for (msaa, resolve) in [
        (1, lamina::MsaaResolve::PerSample),
        (4, lamina::MsaaResolve::PerSample),
        (4, lamina::MsaaResolve::PerPixel),
    ] {
        let base = lamina::Settings {
            msaa,
            msaa_resolve: resolve,
            ..settings(w, h)
        };
        let reference = render(
            &ctx,
            &scene,
            lamina::Settings {
                pool_fragments: Some(needed * 2),
                ..base.clone()
            },
        );
        // Four strips of 10 rows, each with a pool for one strip's fragments.
        let tiled = render(
            &ctx,
            &scene,
            lamina::Settings {
                tiles: 4,
                pool_fragments: Some(needed / 2),
                ..base
            },
        );
        assert_eq!(tiled.stats.fragments_dropped, 0, "{msaa}× {resolve:?}");
        if msaa == 1 {
            assert_eq!(
                tiled.stats.fragments_requested,
                reference.stats.fragments_requested
            );
        } else {
            // Under MSAA lavapipe also rasterizes the row just above a tile's scissor rectangle;
            // those fragments are stored but never resolved by that tile (its resolve is
            // scissored too), so only the counts, not the image, see them.
            assert!(tiled.stats.fragments_requested >= reference.stats.fragments_requested);
        }
        assert_close(
            &format!("tiles_{msaa}x_{resolve:?}"),
            w,
            h,
            &tiled.rgba8,
            &reference.rgba8,
            0,
        );
    }
    let expected = uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
    // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
    assert_close("tiles_closed_form", w, h, &whole.rgba8, &expected, 1);
}

#[test]
fn past_the_pool_limit_the_renderer_tiles_and_the_frame_becomes_exact() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(8, 13);
    let (w, h) = (64, 64);
    let needed = u64::from(w * h) * 8;
    // A pool that may never hold more than a fifth of the frame.
    let limit = needed / 5;
    let mut frames = Frames::new(
        &ctx,
        &scene,
        lamina::Settings {
            pool_fragments: Some(limit),
            pool_limit: Some(limit),
            ..settings(w, h)
        },
    );
    let mut tiles = 1;
    let mut exact_after = None;
    for frame in 0..6 {
        let out = frames.next("frame");
        assert_eq!(out.stats.fragments_requested, needed, "frame {frame}");
        assert_eq!(
            out.stats.fragments_lost(),
            0,
            "overflow is blended, never lost"
        );
        assert!(
            out.stats.capacity <= limit && out.pool_grown_to.is_none(),
            "the pool stays at its limit"
        );
        if let Some(t) = out.tiles_grown_to {
            assert!(t > tiles, "tiles only grow");
            tiles = t;
        }
        if out.stats.fragments_dropped == 0 {
            let expected =
                uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
            // Bound: measured + 1/255 (measured 1 on lavapipe, AMD EPYC host).
            assert_close("tiled_exact", w, h, &out.rgba8, &expected, 2);
            exact_after = Some(frame);
            break;
        }
    }
    let frame = exact_after.expect("tiling made the frame exact");
    assert!(
        tiles > 1 && frame <= 3,
        "exact after {frame} frames with {tiles} tiles"
    );
    eprintln!("pool limit {limit} of {needed}: exact at frame {frame} with {tiles} tiles");
}
