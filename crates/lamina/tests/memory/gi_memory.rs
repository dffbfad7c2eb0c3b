//! Memory held by a renderer that keeps rendering with GI on: the process's resident set may
//! not grow with the number of frames.
//!
//! The regression this guards: on lavapipe (Mesa 22.3) a fragment shader with a branch on a
//! constant-offset uniform gets specialised on that uniform, and when the uniform lives in the
//! per-draw group it is rebuilt at every draw and the old build is never freed. The RSM
//! fragment shader branched on `draw.flags.z` through `common.wgsl`'s `base_color`, so every
//! RSM draw leaked one LLVM-compiled shader (7 draws a frame in the cornell box, about
//! 3 MiB a frame). See `lamina::gi::rsm`.
//!
//! The compute passes' parameters had the same trouble (loop bounds read from a uniform buffer:
//! one compute shader rebuilt and leaked a frame); they now live in read-only storage buffers,
//! which lavapipe never inlines (`lamina::gi::compute_layout_entry::params`).
//!
//! Measured on lavapipe (llvmpipe, Mesa 22.3.6), cornell box, 128 × 96 frame, RSM 128², 30
//! frames after 3 warm-up frames, mode indirect: 89.6 MiB with both leaks, 9.1–9.3 MiB with the
//! compute one alone, +0.0 to +0.1 MiB now, in modes indirect and shadowed and the grid view.
//! The bound, 0.1 MiB a frame, fails either leak by a factor of three or more.

use crate::common;

use common::{context, settings};
use lamina::{Renderer, Settings};
use lamina_core::gi::{GiMode, GiSettings, OutputView};

const FRAMES: u32 = 30;
const WARM_UP: u32 = 3;
/// The allowed resident-set growth over [`FRAMES`] frames.
const BOUND_MIB: f64 = 0.1 * FRAMES as f64;

/// Resident set of this process in MiB.
fn resident_mib() -> f64 {
    lamina::soak::host_rss_bytes().expect("VmRSS in /proc/self/status") as f64 / (1024.0 * 1024.0)
}

/// The resident-set growth over [`FRAMES`] frames of one renderer in `mode` with `output`.
fn growth_over_frames(mode: GiMode, output: OutputView) -> f64 {
    let ctx = context();
    let scene = lamina_core::scene::procedural::builtin("cornell").expect("cornell");
    let settings = Settings {
        gi: GiSettings {
            mode,
            rsm_size: 128,
            ..GiSettings::default()
        },
        output,
        ..settings(128, 96)
    };
    let mut renderer = Renderer::new(&ctx, settings).expect("renderer");
    let gpu_scene = renderer.upload(&ctx, &scene).expect("upload");
    for _ in 0..WARM_UP {
        renderer
            .render(&ctx, &gpu_scene, &scene.camera)
            .expect("render");
    }
    let before = resident_mib();
    for _ in 0..FRAMES {
        renderer
            .render(&ctx, &gpu_scene, &scene.camera)
            .expect("render");
    }
    resident_mib() - before
}

#[test]
fn gi_frames_do_not_grow_the_resident_set() {
    let _alone = crate::one_at_a_time();
    for (mode, output) in [
        (GiMode::Indirect, OutputView::Final),
        (GiMode::Shadowed, OutputView::Final),
        (GiMode::Shadowed, OutputView::Grid),
    ] {
        let growth = growth_over_frames(mode, output);
        eprintln!("{mode} {output}: resident set +{growth:.1} MiB over {FRAMES} frames");
        assert!(
            growth < BOUND_MIB,
            "{mode} {output}: the resident set grew {growth:.1} MiB over {FRAMES} frames \
             (bound {BOUND_MIB} MiB)"
        );
    }
}
