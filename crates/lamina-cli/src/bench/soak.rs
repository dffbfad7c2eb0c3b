//! `lamina bench --soak N`: a long run that watches memory (see `lamina::soak`).

use super::args::BenchArgs;
use super::scenes::load_scene;
use anyhow::{bail, Context as _, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lamina::soak::{soak, MemorySample, SoakPlan};
use lamina::TechniqueKind;

/// Frames between changes of size, technique and MSAA.
const CHANGE_EVERY: u64 = 100;

/// Runs the soak and prints its memory samples; writes them as JSON with `--json`.
pub fn run(
    args: &BenchArgs,
    frames: u64,
    techniques: &[TechniqueKind],
    adapter: Option<&str>,
) -> Result<()> {
    if frames == 0 {
        bail!("--soak needs at least one frame");
    }
    let spec = args.scenes.first().map_or("default", String::as_str);
    let scene = load_scene(spec)?;
    let ctx = lamina::gpu::Context::new(adapter)?;
    let (w, h) = (args.width, args.height);
    let sizes = vec![
        (w, h),
        ((w * 3 / 4).max(1), (h * 3 / 4).max(1)),
        ((w / 2).max(1), h),
    ];
    for &(sw, sh) in &sizes {
        ctx.check_size(sw, sh)?;
    }
    let msaa = vec![1, if args.msaa > 1 { args.msaa } else { 4 }];
    let plan = SoakPlan {
        frames,
        change_every: CHANGE_EVERY,
        sizes,
        techniques: techniques.to_vec(),
        msaa,
    };
    eprintln!(
        "soak: {frames} frames of {spec} on {} ({:?}), changing size, technique and MSAA every {CHANGE_EVERY} frames",
        ctx.info.name, ctx.info.backend
    );
    let bar = ProgressBar::with_draw_target(Some(frames), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
    {
        bar.set_style(style);
    }
    let report = soak(&ctx, &scene, &plan, |done| bar.set_position(done))?;
    bar.finish_and_clear();
    println!("| frame | host RSS MiB | GPU allocated MiB | GPU allocations |\n|--:|--:|--:|--:|");
    // Every full cycle and the end here; every segment in the JSON.
    let cycle = report.cycle.max(1) as usize;
    let last = report.samples.len().saturating_sub(1);
    for (i, s) in report.samples.iter().enumerate() {
        if i % cycle == 0 || i == last {
            println!("{}", row(s));
        }
    }
    let mib = |b: i64| b as f64 / (1024.0 * 1024.0);
    println!(
        "\n{} frames in {} renderers on {}; growth after the first cycle: host {}, GPU {}",
        report.frames,
        report.segments,
        ctx.info.name,
        report
            .host_growth_bytes()
            .map_or("n/a".into(), |b| format!("{:+.2} MiB", mib(b))),
        report
            .gpu_growth_bytes()
            .map_or("n/a".into(), |b| format!("{:+.2} MiB", mib(b))),
    );
    if let Some(path) = &args.json {
        let json = serde_json::json!({
            "adapter": { "name": ctx.info.name, "backend": format!("{:?}", ctx.info.backend), "driver": ctx.info.driver },
            "frames": report.frames,
            "segments": report.segments,
            "cycle_segments": report.cycle,
            "change_every": CHANGE_EVERY,
            "samples": report.samples.iter().map(|s| serde_json::json!({
                "frame": s.frame,
                "host_rss_bytes": s.host_rss_bytes,
                "gpu_allocated_bytes": s.gpu_allocated_bytes,
                "gpu_allocations": s.gpu_allocations,
            })).collect::<Vec<_>>(),
            "host_growth_bytes": report.host_growth_bytes(),
            "gpu_growth_bytes": report.gpu_growth_bytes(),
        });
        let text = serde_json::to_string_pretty(&json).context("encoding the soak report")?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn row(s: &MemorySample) -> String {
    let mib = |b: Option<u64>| {
        b.map_or("n/a".into(), |b| {
            format!("{:.2}", b as f64 / (1024.0 * 1024.0))
        })
    };
    let count = s.gpu_allocations.map_or("n/a".into(), |c| c.to_string());
    format!(
        "| {} | {} | {} | {count} |",
        s.frame,
        mib(s.host_rss_bytes),
        mib(s.gpu_allocated_bytes)
    )
}
