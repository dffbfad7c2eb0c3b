//! `lamina bench --gi MODE` from start to end: the scenes, the progress bar, and the table,
//! JSON and chart of [`super::gi`].

use super::args::BenchArgs;
use super::chart;
use super::gi::{self, GiBench, GiSceneRun};
use super::report::AdapterJson;
use super::scenes::{load_scene, scene_label, scene_specs};
use crate::progress::progress_bar;
use anyhow::{bail, Result};
use lamina::gpu::Context;
use lamina_core::gi::GiMode;

/// Runs `lamina bench --gi MODE` (see [`gi`]).
pub fn run(args: &BenchArgs, mode: GiMode, adapter: Option<&str>) -> Result<()> {
    if mode == GiMode::Off {
        bail!("--gi off has no GI passes to measure: give --gi indirect or --gi shadowed");
    }
    if args.chart.is_some() {
        chart::load_font()?;
    }
    let specs = scene_specs(args, "cornell");
    let ctx = Context::new(adapter)?;
    ctx.check_size(args.width, args.height)?;
    let adapter_json = AdapterJson::new(&ctx);
    let bench = GiBench {
        mode,
        flags: &args.gi_flags,
        sweep: args.gi_sweep.as_ref(),
        size: (args.width, args.height),
        quality_size: args.gi_quality_size,
        reference_samples: args.gi_reference_samples,
        warmup: args.warmup,
        frames: args.frames,
    };
    let runs = measure_scenes(args, &ctx, &bench, &specs)?;
    print_tables(&ctx, &adapter_json, &bench, &runs);
    if let Some(path) = &args.json {
        gi::write_json(path, &adapter_json, &bench, &runs)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.chart {
        gi::chart(path, &adapter_json, &runs)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// Measures every scene of `specs`, with a progress bar.
fn measure_scenes(
    args: &BenchArgs,
    ctx: &Context,
    bench: &GiBench<'_>,
    specs: &[String],
) -> Result<Vec<GiSceneRun>> {
    let gathers = if bench.flags.gather.is_some() { 1 } else { 2 };
    let settings_per_scene = args.gi_sweep.as_ref().map_or(1, |s| s.values.len()) as u64 * gathers;
    let per_run = u64::from(args.warmup + args.frames);
    let progress = progress_bar(
        specs.len() as u64 * (settings_per_scene + 1) * per_run,
        "frames",
    );
    eprintln!(
        "benchmarking GI ({}) on {} scene(s) at {}×{} on {} ({:?})",
        bench.mode,
        specs.len(),
        args.width,
        args.height,
        ctx.info.name,
        ctx.info.backend
    );
    let mut runs = Vec::new();
    for spec in specs {
        let scene = load_scene(spec)?;
        let label = scene_label(spec);
        let run = gi::measure_scene(ctx, bench, &label, &scene, |what| {
            progress.set_message(format!("{label}: {what}"));
            if what.ends_with("quality against R2") || what == "GI off" {
                progress.inc(per_run);
            }
        })?;
        runs.push(run);
    }
    progress.finish_and_clear();
    Ok(runs)
}

/// Prints the adapter line and a table per scene.
fn print_tables(ctx: &Context, adapter: &AdapterJson, bench: &GiBench<'_>, runs: &[GiSceneRun]) {
    println!(
        "GI benchmark on {} ({:?}, {}){}\n",
        adapter.name,
        ctx.info.backend,
        adapter.driver,
        if adapter.is_cpu() {
            " — a CPU implementation: compare ratios only"
        } else {
            ""
        }
    );
    for run in runs {
        println!("{}", gi::table(run, bench));
    }
}
