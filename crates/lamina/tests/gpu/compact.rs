//! The compact 12-byte node layout (`NodeLayout::Compact12`: rgb9e5 colour, 8-bit alpha, 24-bit
//! pointers) against the 16-byte one and against the CPU composite of its own read-back lists.

use crate::common;

use common::{assert_close, context, deep, lists, render, settings};
use lamina::{MsaaResolve, NodeLayout, Settings};
use lamina_core::layout::COMPACT_MAX_NODES;
use lamina_core::scene::procedural;
use lamina_core::scene::{BlendMode, Scene};

fn compact(base: Settings) -> Settings {
    Settings {
        node_layout: NodeLayout::Compact12,
        ..base
    }
}

fn scenes() -> Vec<(&'static str, Scene, u64)> {
    let mut out: Vec<(&'static str, Scene, u64)> = ["teapot", "spheres", "default"]
        .into_iter()
        .map(|name| (name, procedural::builtin(name).expect("builtin"), 8))
        .collect();
    out.push(("quads16", lists::random_stack(16, 0x5eed).1, 16));
    out
}

#[test]
fn compact_nodes_stay_within_one_step_of_full_nodes() {
    let ctx = context();
    let (w, h) = (128, 96);
    for (name, scene, layers) in scenes() {
        let full = render(&ctx, &scene, deep(w, h, layers));
        let small = render(&ctx, &scene, compact(deep(w, h, layers)));
        assert_eq!(small.stats.fragments_dropped, 0, "{name}");
        assert_eq!(
            small.stats.fragments_stored, full.stats.fragments_stored,
            "{name}: the layout must not change which fragments are stored"
        );
        let err = assert_close(
            &format!("compact_vs_full_{name}"),
            w,
            h,
            &small.rgba8,
            &full.rgba8,
            1,
        );
        eprintln!(
            "{name}: compact vs full (sRGB 8-bit) max {} rmse {:.4}, {:.2}% of pixels off; technique memory {} vs {} bytes",
            err.max_abs,
            err.rmse,
            err.pct_pixels_off,
            small.stats.memory_bytes,
            full.stats.memory_bytes
        );
        assert!(small.stats.memory_bytes < full.stats.memory_bytes, "{name}");
    }
}

#[test]
fn gpu_resolve_equals_cpu_composite_of_the_read_back_compact_lists() {
    lists::assert_resolve_equals_cpu_composite(&context(), "compact_", compact);
}

#[test]
fn shuffling_the_draw_order_leaves_the_compact_image_unchanged() {
    lists::assert_shuffles_leave_the_image_unchanged(&context(), "compact_", 11, compact);
}

#[test]
fn paged_compact_nodes_give_the_atomic_image() {
    let ctx = context();
    let (w, h) = (96, 64);
    let scene = procedural::builtin("teapot").expect("teapot");
    let atomic = render(&ctx, &scene, compact(deep(w, h, 8)));
    let paged = render(
        &ctx,
        &scene,
        compact(Settings {
            alloc: lamina::Alloc::Paged,
            // Pages may leave up to 3 nodes of a pixel's last page empty.
            pool_fragments: Some(u64::from(w * h) * 16),
            ..settings(w, h)
        }),
    );
    assert_eq!(paged.stats.fragments_dropped, 0);
    assert_eq!(paged.stats.fragments_stored, atomic.stats.fragments_stored);
    assert_close("compact_paged_teapot", w, h, &paged.rgba8, &atomic.rgba8, 0);
}

#[test]
fn compact_nodes_under_4x_msaa_stay_within_one_step_of_full_nodes() {
    let ctx = context();
    let (w, h) = (64, 48);
    for (name, scene, layers) in scenes() {
        let base = Settings {
            msaa: 4,
            msaa_resolve: MsaaResolve::PerSample,
            ..deep(w, h, layers)
        };
        let full = render(&ctx, &scene, base.clone());
        let small = render(&ctx, &scene, compact(base));
        let err = assert_close(
            &format!("compact_msaa4_{name}"),
            w,
            h,
            &small.rgba8,
            &full.rgba8,
            1,
        );
        eprintln!(
            "{name}: 4x MSAA compact vs full max {} rmse {:.4}",
            err.max_abs, err.rmse
        );
    }
}

#[test]
fn compact_pools_past_24_bit_pointers_are_clear_errors() {
    let ctx = context();
    match lamina::Renderer::new(
        &ctx,
        compact(Settings {
            pool_fragments: Some(COMPACT_MAX_NODES + 1),
            ..settings(8, 8)
        }),
    ) {
        Err(e @ lamina::Error::InvalidSetting { reason: _, .. }) => {
            assert!(e.to_string().contains("24-bit"), "{e}")
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("a pool past 2^24 - 1 compact nodes was accepted"),
    }
    // The default pool is clamped to what the pointers address.
    assert!(
        lamina::ppll::max_capacity_for(&ctx.limits(), NodeLayout::Compact12) <= COMPACT_MAX_NODES
    );
}

#[test]
fn compact_nodes_refuse_other_blend_modes_and_techniques() {
    let ctx = context();
    let mut scene = procedural::builtin("default").expect("default");
    let mesh = scene
        .meshes
        .iter_mut()
        .find(|m| m.is_transparent())
        .expect("a transparent mesh");
    mesh.material.blend = BlendMode::Additive;
    let mut renderer = lamina::Renderer::new(&ctx, compact(settings(16, 16))).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    match renderer.render(&ctx, &gpu_scene, &scene.camera) {
        Err(e @ lamina::Error::InvalidSetting { reason: _, .. }) => {
            assert!(e.to_string().contains("blend mode"), "{e}")
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("additive blending was accepted with compact nodes"),
    }
    match lamina::Renderer::new(
        &ctx,
        compact(Settings {
            technique: lamina::TechniqueKind::WeightedBlended,
            ..settings(16, 16)
        }),
    ) {
        Err(lamina::Error::InvalidSetting { reason: _, .. }) => {}
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("compact nodes were accepted for weighted-blended"),
    }
}
