//! Device faults come back as errors: a device destroyed mid-run fails the next frame with
//! `Error::DeviceLost("Destroyed")` (`docs/reliability.md`) instead of panicking or hanging.

use crate::common;

use lamina_core::scene::procedural;
use std::time::{Duration, Instant};

#[test]
fn a_device_destroyed_mid_run_fails_the_next_frame_cleanly() {
    let ctx = common::context();
    let scene = procedural::builtin("teapot").expect("teapot");
    let mut renderer = lamina::Renderer::new(&ctx, common::settings(64, 48)).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    renderer
        .render(&ctx, &gpu_scene, &scene.camera)
        .expect("a frame before the fault");
    ctx.device.destroy();
    let started = Instant::now();
    match renderer.render(&ctx, &gpu_scene, &scene.camera) {
        // wgpu reports the reason as `Destroyed` (lavapipe: measured, within a few ms).
        Err(lamina::Error::DeviceLost(reason)) => {
            assert!(
                reason.starts_with("Destroyed"),
                "lost for another reason: {reason}"
            );
        }
        Err(e) => panic!("not Error::DeviceLost: {e}"),
        Ok(_) => panic!("a frame rendered on a destroyed device"),
    }
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "the failing frame hung"
    );
    // Building new GPU objects fails the same way.
    assert!(lamina::Renderer::new(&ctx, common::settings(8, 8)).is_err());
}
