//! A short soak: frames at changing sizes, all seven techniques and MSAA leave memory flat.

use crate::common;

use lamina::soak::{soak, SoakPlan};
use lamina::TechniqueKind;
use lamina_core::scene::procedural;

/// Most the host's resident memory may grow over the least-growing cycle after the first: one
/// leak's size (below).
const HOST_GROWTH_BOUND: i64 = 1 << 20;

/// Cycles run: one to warm every path, then two measured. A leak grows both; allocator noise
/// (an arena grown once, seen in CI at 1.2 MB) grows one.
const CYCLES: usize = 3;

#[test]
fn a_short_soak_keeps_memory_flat() {
    let _alone = crate::one_at_a_time();
    let ctx = common::context();
    let scene = procedural::builtin("teapot").expect("teapot");
    // Every technique the adapter runs, the peelers too (bucket depth peeling is where a real
    // leak of 1.4 MiB a frame was).
    let techniques: Vec<TechniqueKind> = TechniqueKind::ALL
        .iter()
        .copied()
        .filter(|&t| common::runs_or_says_why(&ctx, "soak", t))
        .collect();
    let sizes = vec![(48, 32), (64, 40), (40, 40)];
    // CYCLES cycles of lcm(sizes, techniques, sample counts) segments: the first warms every
    // path, and a later one must leave memory where the one before left it.
    let change_every = 3;
    let mut plan = SoakPlan {
        frames: 0,
        change_every,
        sizes,
        techniques,
        msaa: vec![1, 4],
    };
    let cycle = plan.cycle_segments() as usize;
    assert_eq!(cycle % 6, 0, "3 sizes × 2 sample counts");
    let frames = CYCLES as u64 * cycle as u64 * change_every;
    plan.frames = frames;
    let mut last = 0;
    let report = soak(&ctx, &scene, &plan, |done| last = done).expect("soak");
    assert_eq!(
        (report.frames, last, report.segments),
        (frames, frames, (CYCLES * cycle) as u64)
    );
    // A sample per segment plus the end.
    assert_eq!(
        (report.cycle, report.samples.len()),
        (cycle as u64, CYCLES * cycle + 1)
    );
    let per_cycle = report.host_growth_per_cycle().expect("RSS on Linux");
    assert_eq!(per_cycle.len(), CYCLES - 1);
    let host = *per_cycle.iter().min().expect("two measured cycles");
    eprintln!(
        "soak: {:?}; host growth per cycle {per_cycle:?} B, GPU growth {:?}",
        report.samples,
        report.gpu_growth_bytes()
    );
    // One leak: a frame's smallest targets (40×40: HDR 8, depth-stencil 8, output 4 bytes a
    // pixel, 32 kB) left behind by every segment of a cycle is ≥ 42 × 32 kB = 1.3 MB a cycle
    // with all seven techniques. Measured on lavapipe: 0 B in most runs, 1.2 MB in one cycle of
    // one CI run; a renderer forgotten every segment grows every cycle by 17 MB.
    assert!(
        host < HOST_GROWTH_BOUND,
        "host memory grew by {host} bytes over one cycle (bound {HOST_GROWTH_BOUND})"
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
