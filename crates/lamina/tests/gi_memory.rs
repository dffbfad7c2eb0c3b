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
//! Measured on lavapipe (llvmpipe, Mesa 22.3.6), cornell box, 128 × 96 frame, RSM 128², 30
//! frames after 3 warm-up frames: 89.6 MiB before the fix, 9.1–9.3 MiB after. What is left after
//! the fix (about 0.3 MiB and one compute shader build a frame) is outside the RSM pass. The
//! bound below, 1 MiB a frame, fails the RSM leak by a factor of three and leaves the rest
//! headroom; a GPU driver that does not leak shows about zero.

mod common;

use common::{context, settings};
use lamina::{Renderer, Settings};
use lamina_core::gi::{GiMode, GiSettings};

const FRAMES: u32 = 30;
const WARM_UP: u32 = 3;
/// The allowed resident-set growth over [`FRAMES`] frames.
const BOUND_MIB: f64 = FRAMES as f64;

/// Resident set of this process in MiB (`VmRSS` of `/proc/self/status`, in kB).
fn resident_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kib: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kib / 1024.0
}

#[test]
fn gi_frames_do_not_grow_the_resident_set() {
    let ctx = context();
    let scene = lamina_core::scene::procedural::builtin("cornell").expect("cornell");
    let settings = Settings {
        gi: GiSettings {
            mode: GiMode::Indirect,
            rsm_size: 128,
            ..GiSettings::default()
        },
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
    let growth = resident_mib() - before;
    eprintln!("resident set: +{growth:.1} MiB over {FRAMES} GI frames");
    assert!(
        growth < BOUND_MIB,
        "the resident set grew {growth:.1} MiB over {FRAMES} GI frames (bound {BOUND_MIB} MiB)"
    );
}
