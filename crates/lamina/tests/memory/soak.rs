//! A short soak: frames at changing sizes, techniques and MSAA leave memory flat.

use crate::common;

use lamina::soak::{soak, SoakPlan};
use lamina::TechniqueKind;
use lamina_core::scene::procedural;

#[test]
fn a_short_soak_keeps_memory_flat() {
    let _alone = crate::one_at_a_time();
    let ctx = common::context();
    let scene = procedural::builtin("teapot").expect("teapot");
    let plan = SoakPlan {
        frames: 240,
        change_every: 10,
        sizes: vec![(48, 32), (64, 40), (40, 40)],
        techniques: vec![
            TechniqueKind::LinkedList,
            TechniqueKind::Precalc,
            TechniqueKind::WeightedBlended,
            TechniqueKind::Unsorted,
        ],
        msaa: vec![1, 4],
    };
    let mut last = 0;
    let report = soak(&ctx, &scene, &plan, |done| last = done).expect("soak");
    assert_eq!((report.frames, last, report.segments), (240, 240, 24));
    // A cycle of lcm(3, 4, 2) = 12 segments; a sample per segment plus the end.
    assert_eq!((report.cycle, report.samples.len()), (12, 25));
    let host = report.host_growth_bytes().expect("RSS on Linux");
    eprintln!(
        "soak: {:?}; host growth {host} B, GPU growth {:?}",
        report.samples,
        report.gpu_growth_bytes()
    );
    // A leak of one frame's targets per segment would be ≥ 12 × 40 kB; allow allocator noise.
    assert!(
        host < 8 << 20,
        "host memory grew by {host} bytes over one cycle"
    );
    match report.gpu_growth_bytes() {
        Some(gpu) => assert!(
            gpu <= 0,
            "GPU allocations grew by {gpu} bytes over one cycle"
        ),
        None => eprintln!(
            "soak: skipping the GPU-memory check on '{}': its backend gives no allocator report",
            ctx.info.name
        ),
    }
}

#[test]
fn an_empty_plan_is_an_error() {
    let ctx = common::context();
    let scene = procedural::builtin("teapot").expect("teapot");
    let plan = SoakPlan {
        frames: 10,
        change_every: 0,
        sizes: vec![(8, 8)],
        techniques: vec![TechniqueKind::Unsorted],
        msaa: vec![1],
    };
    assert!(matches!(
        soak(&ctx, &scene, &plan, |_| {}),
        Err(lamina::Error::InvalidSetting {
            setting: lamina::Setting::Soak,
            ..
        })
    ));
}
