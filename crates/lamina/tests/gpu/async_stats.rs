//! Asynchronous statistics (`Renderer::submit` + `Renderer::poll_stats`): frames are submitted
//! without any readback, their counters arrive frames later, the pool grows from them, and the
//! frames after the growth are exact — with nothing read back synchronously on the way.

use crate::common;

use common::{assert_close, context, lists, settings, uniform_image};
use lamina::{FrameReport, Settings, STATS_FRAMES_IN_FLIGHT};
use lamina_core::reference::quad_stack;
use lamina_core::scene::procedural;
use std::time::{Duration, Instant};

/// Polls until a report arrives (the GPU finishes the frames on its own time), for at most 30 s.
fn next_report(ctx: &lamina::gpu::Context, renderer: &mut lamina::Renderer) -> FrameReport {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Some(report) = renderer.poll_stats(ctx).expect("poll") {
            return report;
        }
        assert!(Instant::now() < deadline, "no statistics arrived in 30 s");
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn submitted_frames_report_late_and_grow_the_pool_without_a_stall() {
    let ctx = context();
    let (layers, scene) = lists::random_stack(10, 11);
    let (w, h) = (64, 64);
    let needed = u64::from(w * h) * layers.len() as u64;
    let mut renderer = lamina::Renderer::new(
        &ctx,
        Settings {
            pool_fragments: Some(needed / 100),
            ..settings(w, h)
        },
    )
    .expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");

    // The first frame overflows: its report says so, from the counters alone.
    let first = renderer
        .submit(&ctx, &gpu_scene, &scene.camera)
        .expect("submit");
    assert_eq!(first, 0);
    let report = next_report(&ctx, &mut renderer);
    assert_eq!(report.frame, 0);
    assert_eq!(report.stats.fragments_requested, needed);
    assert_eq!(report.stats.fragments_stored, needed / 100);
    assert_eq!(report.stats.fragments_lost(), 0, "overflow is blended");
    let grown = report
        .pool_grown_to
        .expect("the pool grows from the late report");
    assert!(grown >= needed, "grown to {grown}, needs {needed}");

    // Frames after the growth are complete, and exact.
    renderer
        .submit(&ctx, &gpu_scene, &scene.camera)
        .expect("submit");
    let report = next_report(&ctx, &mut renderer);
    assert_eq!(report.frame, 1);
    assert_eq!(report.stats.fragments_dropped, 0);
    assert_eq!(report.stats.fragments_stored, needed);
    assert_eq!(report.stats.max_list_length, layers.len() as u32);
    assert!(report.pool_grown_to.is_none());
    let exact = uniform_image(quad_stack(&layers, scene.background, 64), (w * h) as usize);
    let frame = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    // Bound: measured + 1/255 (measured 0 on lavapipe, AMD EPYC host).
    assert_close("async_grown_exact", w, h, &frame.rgba8, &exact, 1);
}

#[test]
fn submit_never_waits_for_a_readback() {
    let ctx = context();
    let scene = procedural::builtin("spheres").expect("scene");
    let mut renderer = lamina::Renderer::new(&ctx, settings(64, 64)).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    // Without polling, no readback is ever collected: were `submit` to wait for one, it would
    // free its slot; instead, once the ring is full, later frames' statistics are skipped.
    let frames = STATS_FRAMES_IN_FLIGHT as u64 + 6;
    for i in 0..frames {
        assert_eq!(
            renderer
                .submit(&ctx, &gpu_scene, &scene.camera)
                .expect("submit"),
            i
        );
    }
    assert_eq!(renderer.stats_frames_skipped(), 6);
    // The frames in flight all arrive; the newest of them is reported, as late as it is.
    ctx.wait_idle().expect("idle");
    let report = next_report(&ctx, &mut renderer);
    assert_eq!(report.frame, STATS_FRAMES_IN_FLIGHT as u64 - 1);
    assert_eq!(
        report.latency_frames,
        frames - STATS_FRAMES_IN_FLIGHT as u64
    );
    // It counts what a synchronous frame of the same scene counts.
    let frame = renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("render");
    assert_eq!(report.stats, frame.stats);
    assert!(frame.stats.fragments_stored > 0);
    assert_eq!(frame.stats.fragments_stored, frame.occluded_samples_passed);
}
