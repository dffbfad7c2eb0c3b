//! `Renderer::set_gi`: changing the GI mode, settings or view in place (the viewer's panel)
//! gives exactly the frame a renderer built with those settings gives, and says when the scene
//! must be uploaded again (mode shadowed needs the blocker triangles).

use crate::common;

use common::{context, settings};
use lamina::{GpuScene, Renderer, Settings};
use lamina_core::gi::{GiMode, GiSettings, OutputView};
use lamina_core::scene::procedural::thin_wall;
use lamina_core::scene::Scene;

fn gi(mode: GiMode) -> GiSettings {
    GiSettings {
        mode,
        rsm_size: 32,
        kernel: 32,
        dither: 2,
        grid: 8,
        ..GiSettings::default()
    }
}

/// A renderer of `scene` with `gi` and `output`, the scene uploaded for it.
fn renderer_for(
    ctx: &lamina::gpu::Context,
    scene: &Scene,
    gi: GiSettings,
    output: OutputView,
) -> (Renderer, GpuScene) {
    let renderer = Renderer::new(
        ctx,
        Settings {
            gi,
            output,
            ..settings(48, 48)
        },
    )
    .expect("renderer");
    let gpu_scene = renderer.upload(ctx, scene).expect("upload");
    (renderer, gpu_scene)
}

/// The image of a fresh renderer with `gi` and `output`.
fn fresh(gi: GiSettings, output: OutputView) -> Vec<u8> {
    let ctx = context();
    let scene = thin_wall();
    let (mut renderer, gpu_scene) = renderer_for(&ctx, &scene, gi, output);
    renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render")
        .rgba8
}

#[test]
fn set_gi_matches_a_fresh_renderer_and_asks_for_blockers_when_needed() {
    let ctx = context();
    let scene = thin_wall();
    let (mut renderer, mut gpu_scene) =
        renderer_for(&ctx, &scene, gi(GiMode::Indirect), OutputView::Final);
    renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");

    let steps = [
        (gi(GiMode::Shadowed), OutputView::Final, true),
        (gi(GiMode::Shadowed), OutputView::Blocked, false),
        (
            GiSettings {
                rays: 4,
                ..gi(GiMode::Shadowed)
            },
            OutputView::Indirect,
            false,
        ),
        (gi(GiMode::Indirect), OutputView::Direct, false),
        (gi(GiMode::Off), OutputView::Final, false),
        (gi(GiMode::Shadowed), OutputView::Grid, true),
    ];
    for (settings, output, reupload) in steps {
        let must = renderer.set_gi(&ctx, settings, output).expect("set_gi");
        assert_eq!(must, reupload, "{} {output}", settings.mode);
        if must {
            gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
        }
        let frame = renderer
            .render(&ctx, &gpu_scene, &scene.camera)
            .expect("render");
        assert!(
            frame.rgba8 == fresh(settings, output),
            "{} {output} after set_gi differs from a fresh renderer",
            settings.mode
        );
    }
}

#[test]
fn a_refused_set_gi_changes_nothing() {
    let ctx = context();
    let scene = thin_wall();
    let (mut renderer, gpu_scene) =
        renderer_for(&ctx, &scene, gi(GiMode::Indirect), OutputView::Final);
    let before = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render")
        .rgba8;
    let bad = GiSettings {
        kernel: 0,
        ..gi(GiMode::Shadowed)
    };
    let err = renderer
        .set_gi(&ctx, bad, OutputView::Final)
        .expect_err("kernel 0 is refused");
    assert!(format!("{err}").contains("kernel"), "{err}");
    assert!(renderer
        .set_gi(&ctx, gi(GiMode::Off), OutputView::Indirect)
        .is_err());
    assert_eq!(renderer.settings().gi, gi(GiMode::Indirect));
    let after = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render")
        .rgba8;
    assert!(before == after);
}
