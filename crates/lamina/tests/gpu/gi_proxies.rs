//! Blocker proxies (`lamina_core::scene::proxy`) in the frame: the grid bins a simplified copy
//! of a dense blocker, and its indirect shadow stays close to the one the full mesh casts; both
//! are measured against R2 (`lamina_core::reference::one_bounce`: exact visibility on both legs,
//! full-detail geometry). Bounds are set just above what lavapipe measured (in the doc comments).

use crate::common;

use common::{assert_close, context, encode, settings};
use lamina::gpu::Context;
use lamina::Renderer;
use lamina_core::gi::{GiMode, GiSettings, OutputView};
use lamina_core::reference::one_bounce::{one_bounce_image, Estimator, OneBounceSettings};
use lamina_core::scene::procedural::{quad, teapot};
use lamina_core::scene::proxy::{budget_bound, MAX_BLOCKER_BUDGET};
use lamina_core::scene::{Material, Scene};

const SIZE: u32 = 64;
/// The proxy budget of the dense teapot: about 4 % of its triangles.
const BUDGET: u32 = 600;

/// A lit orange wall at x = −2 facing +X, a white floor, and a black teapot of 16 subdivisions
/// (16,256 triangles) standing on the floor in front of the wall, so that it hides part of the
/// wall from the floor behind it. The teapot is black: it blocks and reflects nothing, so what
/// the proxy changes is the indirect shadow alone.
fn teapot_scene() -> Scene {
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8; 3], 1.0));
    floor.transform_by(&glam::Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    let mut wall = quad([0.0; 3], 0.5, Material::with_alpha([1.0, 0.55, 0.1], 1.0));
    wall.transform_by(
        &(glam::Mat4::from_translation([-2.0, 0.6, 0.0].into())
            * glam::Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2)
            * glam::Mat4::from_scale([4.0, 1.2, 1.0].into())),
    );
    let mut pot = teapot(16, Material::with_alpha([0.0; 3], 1.0));
    pot.transform([-1.0, 0.0, 0.0], [0.45; 3], 90.0);
    // thin-wall's camera and light, with the teapot where its plate stands.
    let reference = lamina_core::scene::procedural::thin_wall();
    Scene {
        camera: reference.camera,
        meshes: vec![floor, wall, pot],
        lights: reference.lights,
        background: lamina_core::scene::DEFAULT_BACKGROUND,
        gi: None,
    }
}

/// Mode shadowed with a kernel over the whole map (so that R2, which has no kernel, is the
/// same light) and the given blocker budget.
fn gi(budget: u32) -> GiSettings {
    GiSettings {
        mode: GiMode::Shadowed,
        rsm_size: 64,
        kernel: 64,
        dither: 4,
        rays: 9,
        grid: 16,
        blocker_budget: budget,
        ..GiSettings::default()
    }
}

/// The `view` of `scene` with `gi`, and the blocker triangles the renderer uploaded.
fn frame(ctx: &Context, scene: &Scene, gi: GiSettings, view: OutputView) -> (Vec<u8>, Option<u32>) {
    let (frame, gpu_scene) = common::gi_view(ctx, scene, gi, view, (SIZE, SIZE));
    (frame.rgba8, gpu_scene.blockers.as_ref().map(|b| b.count))
}

/// Measured on lavapipe with the pyramid gather (64², RSM 64², K 64, N 4, 9 rays, G 16; sRGB8
/// steps, over the 1578 surface pixels), the shadowed `indirect` view against R2 (combined
/// estimator, 1024 samples per pixel): full detail (16,260 blocker triangles) RMSE 10.14,
/// proxies (600 triangles, 3.7 %) 10.14; unshadowed (mode indirect) 19.42, so the teapot's
/// shadow is what brings the frame 9.3 closer to R2. Proxies against full detail: 1.08 (max
/// 12), and in the `blocked` view 1.50 (max 14). (Against R2's area estimator: 11.64, 11.72,
/// 20.53; with the local kernel, before the pyramid gather, over the whole frame: 8.060,
/// 8.066, 9.618, 0.672, 0.574.) Bounds: each against R2 within 12.7, the proxies at most 0.25
/// worse than full detail and at least 5.0 better than no shadow; proxies against full detail
/// within 1.5× the measured RMSE in both views.
#[test]
fn proxies_cast_nearly_the_full_meshs_indirect_shadow() {
    let ctx = context();
    let scene = teapot_scene();
    let (full, full_count) = frame(&ctx, &scene, gi(MAX_BLOCKER_BUDGET), OutputView::Indirect);
    let (proxy, proxy_count) = frame(&ctx, &scene, gi(BUDGET), OutputView::Indirect);
    let (unshadowed, _) = frame(
        &ctx,
        &scene,
        GiSettings {
            mode: GiMode::Indirect,
            ..gi(BUDGET)
        },
        OutputView::Indirect,
    );
    let (full_count, proxy_count) = (
        full_count.expect("blockers"),
        proxy_count.expect("blockers"),
    );
    let source = scene.triangle_count() as u32;
    assert_eq!(full_count, source, "the full budget bins every triangle");
    assert!(
        u64::from(proxy_count) <= budget_bound(BUDGET, 3),
        "{proxy_count} proxy triangles over the bound {}",
        budget_bound(BUDGET, 3)
    );
    let r2 = one_bounce_image(
        &scene,
        &scene.camera,
        SIZE,
        SIZE,
        &OneBounceSettings {
            samples: 1024,
            estimator: Estimator::Combined,
            ..OneBounceSettings::default()
        },
    );
    let r2 = encode(&r2.iter().map(|e| e.radiance).collect::<Vec<_>>());
    // Max errors measured on lavapipe (at silhouettes and the floor–wall edge, where the
    // low-resolution gather and its upsample mix surfaces): full 113, proxy 113, proxy vs
    // full 12, blocked view 14, unshadowed 142; bounds about 1.25× those.
    let e_full = assert_close("gi_proxies_full_vs_r2", SIZE, SIZE, &full, &r2, 141);
    let e_proxy = assert_close("gi_proxies_proxy_vs_r2", SIZE, SIZE, &proxy, &r2, 141);
    let e_pvf = assert_close("gi_proxies_proxy_vs_full", SIZE, SIZE, &proxy, &full, 16);
    let (blocked_full, _) = frame(&ctx, &scene, gi(MAX_BLOCKER_BUDGET), OutputView::Blocked);
    let (blocked_proxy, _) = frame(&ctx, &scene, gi(BUDGET), OutputView::Blocked);
    let e_blocked = assert_close(
        "gi_proxies_blocked_proxy_vs_full",
        SIZE,
        SIZE,
        &blocked_proxy,
        &blocked_full,
        18,
    );
    let e_unsh = assert_close(
        "gi_proxies_unshadowed_vs_r2",
        SIZE,
        SIZE,
        &unshadowed,
        &r2,
        178,
    );
    eprintln!(
        "blockers: full {full_count}, proxies {proxy_count}\n\
         vs R2: full {e_full:?}\n       proxy {e_proxy:?}\n       unshadowed {e_unsh:?}\n\
         proxy vs full: {e_pvf:?}\n\
         blocked view, proxy vs full: {e_blocked:?}"
    );
    // RMSE over the surface pixels, each comparison alike. Measured: full 10.14, proxies 10.14,
    // unshadowed 19.42, proxies vs full 1.08, blocked view proxies vs full 1.50.
    let e_full = common::surface_error(&scene, (SIZE, SIZE), &full, &r2);
    let e_proxy = common::surface_error(&scene, (SIZE, SIZE), &proxy, &r2);
    let e_unsh = common::surface_error(&scene, (SIZE, SIZE), &unshadowed, &r2);
    let e_pvf = common::surface_error(&scene, (SIZE, SIZE), &proxy, &full);
    let e_blocked = common::surface_error(&scene, (SIZE, SIZE), &blocked_proxy, &blocked_full);
    assert!(e_full.rmse <= 12.7, "full detail vs R2: {e_full:?}");
    assert!(e_proxy.rmse <= 12.7, "proxies vs R2: {e_proxy:?}");
    assert!(
        e_proxy.rmse <= e_full.rmse + 0.25,
        "proxies ({}) much worse than full detail ({})",
        e_proxy.rmse,
        e_full.rmse
    );
    assert!(
        e_proxy.rmse + 5.0 <= e_unsh.rmse,
        "the proxies' shadow does not bring the frame closer to R2: {} vs unshadowed {}",
        e_proxy.rmse,
        e_unsh.rmse
    );
    assert!(e_pvf.rmse <= 1.55, "proxies vs full detail: {e_pvf:?}");
    assert!(
        e_blocked.rmse <= 2.3,
        "blocked view, proxies vs full: {e_blocked:?}"
    );
}

/// The same scene uploaded again (each frame of an animated scene) simplifies nothing again;
/// a mesh that moves keeps its proxy (same triangles, new positions); a scene under the budget
/// is binned exactly. Measured: 1 simplification for the first upload, 0 after.
#[test]
fn uploading_again_does_not_simplify_again() {
    let ctx = context();
    let scene = teapot_scene();
    let s = lamina::Settings {
        gi: gi(BUDGET),
        output: OutputView::Final,
        ..settings(SIZE, SIZE)
    };
    let renderer = Renderer::new(&ctx, s).expect("renderer");
    let first = renderer.upload(&ctx, &scene).expect("upload");
    assert_eq!(renderer.proxy_simplifications(), 1, "the teapot only");
    let count = first.blockers.as_ref().expect("blockers").count;
    for _ in 0..3 {
        let again = renderer.upload(&ctx, &scene).expect("upload");
        assert_eq!(again.blockers.as_ref().expect("blockers").count, count);
    }
    let mut moved = scene.clone();
    moved.meshes[2].transform([0.0, 0.0, 0.5], [1.0; 3], 0.0);
    let after = renderer.upload(&ctx, &moved).expect("upload");
    assert_eq!(after.blockers.as_ref().expect("blockers").count, count);
    assert_eq!(
        renderer.proxy_simplifications(),
        1,
        "nothing simplified again"
    );
    // Under the budget: the exact blocker triangles.
    let exact = Renderer::new(
        &ctx,
        lamina::Settings {
            gi: gi(20_000),
            ..settings(SIZE, SIZE)
        },
    )
    .expect("renderer");
    let up = exact.upload(&ctx, &scene).expect("upload");
    assert_eq!(exact.proxy_simplifications(), 0);
    let b = up.blockers.as_ref().expect("blockers");
    let all = scene.triangle_count() as u64;
    assert_eq!((u64::from(b.count), b.source_count), (all, all));
}

/// The teapot scene with the teapot made of grey glass (`over`, α 0.6: it passes 0.4 of the
/// light), so that it filters the light from the spot into the floor and the wall.
fn glass_teapot_scene() -> Scene {
    let mut scene = teapot_scene();
    scene.meshes[2].material = Material::with_alpha([0.5; 3], 0.6);
    scene
}

/// A light filter over its share of the blocker budget is drawn into the transmittance maps as
/// its proxy (the same vertices, fewer triangles), in mode indirect too, where nothing is
/// binned; under the budget it is drawn exact. Without a light filter, mode indirect
/// simplifies nothing. Measured on lavapipe, the `direct` view at 64²
/// (the glass teapot's filtered shadow on the floor and the wall): proxy (600-triangle budget)
/// against full detail RMSE 2.08 (max 40 at the shadow's edge, 2.7 % of the pixels differ),
/// no teapot at all against full detail 19.98. Bounds: the proxy within 2.6 of full detail but
/// at least 1.0 from it (the maps do draw the proxy), and the teapot's shadow at least 16 from
/// none.
#[test]
fn light_filters_over_the_budget_draw_their_proxy_into_the_transmittance_maps() {
    let ctx = context();
    let scene = glass_teapot_scene();
    for mode in [GiMode::Indirect, GiMode::Shadowed] {
        let settings_with = |budget| lamina::Settings {
            gi: GiSettings { mode, ..gi(budget) },
            ..settings(SIZE, SIZE)
        };
        let proxied = Renderer::new(&ctx, settings_with(BUDGET))
            .expect("renderer")
            .upload(&ctx, &scene)
            .expect("upload");
        let (_, count) = proxied.meshes[2]
            .light_proxy
            .as_ref()
            .expect("the teapot's proxy");
        let triangles = u64::from(*count / 3);
        assert!(
            triangles <= budget_bound(BUDGET, 3)
                && triangles * 10 < scene.meshes[2].indices.len() as u64 / 3,
            "{mode:?}: {triangles} proxy triangles for the filter"
        );
        let exact = Renderer::new(&ctx, settings_with(MAX_BLOCKER_BUDGET))
            .expect("renderer")
            .upload(&ctx, &scene)
            .expect("upload");
        assert!(
            exact.meshes[2].light_proxy.is_none(),
            "{mode:?}: under the budget, exact"
        );
        assert!(
            proxied.meshes[..2].iter().all(|m| m.light_proxy.is_none()),
            "{mode:?}: opaque meshes have no light proxy"
        );
    }
    // Mode indirect bins no blockers: with no light filter either, nothing is simplified.
    let opaque_only = Renderer::new(
        &ctx,
        lamina::Settings {
            gi: GiSettings {
                mode: GiMode::Indirect,
                ..gi(BUDGET)
            },
            ..settings(SIZE, SIZE)
        },
    )
    .expect("renderer");
    opaque_only.upload(&ctx, &teapot_scene()).expect("upload");
    assert_eq!(opaque_only.proxy_simplifications(), 0);
    let (full, _) = frame(&ctx, &scene, gi(MAX_BLOCKER_BUDGET), OutputView::Direct);
    let (proxy, _) = frame(&ctx, &scene, gi(BUDGET), OutputView::Direct);
    let mut without = scene.clone();
    without.meshes.truncate(2);
    let (none, _) = frame(&ctx, &without, gi(BUDGET), OutputView::Direct);
    let e_pvf = assert_close(
        "gi_proxies_filter_proxy_vs_full",
        SIZE,
        SIZE,
        &proxy,
        &full,
        255,
    );
    let e_none = assert_close(
        "gi_proxies_filter_none_vs_full",
        SIZE,
        SIZE,
        &none,
        &full,
        255,
    );
    eprintln!("direct view: proxy vs full {e_pvf:?}, no teapot vs full {e_none:?}");
    assert!(e_pvf.rmse <= 2.6, "proxy vs full detail: {e_pvf:?}");
    assert!(
        e_pvf.rmse >= 1.0,
        "the transmittance maps drew the full teapot, not its proxy: {e_pvf:?}"
    );
    assert!(e_none.rmse >= 16.0, "the glass teapot's shadow: {e_none:?}");
}
