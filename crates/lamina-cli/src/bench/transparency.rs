//! The transparency comparison: per scene, the linked-list reference, then every technique
//! (with each sort) and every extra node allocation timed and compared with it.

use super::args::{is_png, BenchArgs};
use super::chart;
use super::measure::{self, Outcome, Reference, RunConfig};
use super::output::{self, heatmap_path};
use super::report::{self, AdapterJson, Row, RowKey, SceneRun};
use super::scenes::{prepare_scenes, PreparedScene};
use super::selection::Selection;
use crate::progress::progress_bar;
use anyhow::{bail, Context as _, Result};
use indicatif::ProgressBar;
use lamina::gpu::Context;
use lamina::{Alloc, TechniqueKind};
use std::path::PathBuf;

/// What every scene's runs share: the device, the run's settings and the progress bar.
struct Bench<'a> {
    ctx: Context,
    args: &'a BenchArgs,
    selection: &'a Selection,
    config: RunConfig,
    progress: ProgressBar,
}

/// Runs the transparency comparison and writes its outputs.
pub fn run(args: &BenchArgs, selection: &Selection, adapter: Option<&str>) -> Result<()> {
    if args.chart.is_some() || args.heatmap.is_some() {
        chart::load_font()?;
    }
    let scenes = prepare_scenes(args)?;
    let ctx = open_device(args, adapter)?;
    let adapter_json = AdapterJson::new(&ctx);
    let config = RunConfig {
        width: args.width,
        height: args.height,
        frames: args.frames,
        warmup: args.warmup,
        max_layers: args.max_layers,
        pool_fragments: args.pool_fragments,
        msaa: args.msaa,
    };
    measure::check_msaa(&ctx, &config)?;
    eprintln!(
        "benchmarking {} scene(s) × {} technique(s) at {}×{} on {} ({:?})",
        scenes.len(),
        selection.techniques.len(),
        args.width,
        args.height,
        ctx.info.name,
        ctx.info.backend
    );
    let per_technique = u64::from(args.warmup + args.frames);
    let frames = scenes.len() as u64 * selection.runs_per_scene() as u64 * per_technique;
    let bench = Bench {
        ctx,
        args,
        selection,
        config,
        progress: progress_bar(frames, "frames"),
    };
    let mut runs: Vec<SceneRun> = Vec::new();
    let mut heatmaps: Vec<PathBuf> = Vec::new();
    for prepared in &scenes {
        let (run, heatmap) = bench.measure_scene(prepared, scenes.len())?;
        runs.push(run);
        heatmaps.extend(heatmap);
    }
    bench.progress.finish_and_clear();
    output::write(
        args,
        &adapter_json,
        &bench.config,
        selection.show_sort,
        &runs,
    )?;
    for path in heatmaps {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

/// Opens the device and checks what needs it: the frame size and the node pool; creates the
/// heat map directory.
fn open_device(args: &BenchArgs, adapter: Option<&str>) -> Result<Context> {
    let ctx = Context::new(adapter)?;
    ctx.check_size(args.width, args.height)?;
    if let Some(n) = args.pool_fragments {
        let max = lamina::ppll::max_capacity(&ctx.limits());
        if n > max {
            bail!(
                "--pool-fragments {n}: a node pool of {} bytes exceeds the adapter's limit of {} bytes ({max} fragments)",
                n.saturating_mul(lamina::ppll::NODE_BYTES),
                max * lamina::ppll::NODE_BYTES
            );
        }
    }
    if let Some(dir) = args.heatmap.as_ref().filter(|p| !is_png(p)) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating the heat map directory {}", dir.display()))?;
    }
    Ok(ctx)
}

impl Bench<'_> {
    /// Measures one scene: the reference (and its heat map, whose path it returns), every
    /// technique's rows and the allocation rows, with their ratios to linked-list.
    fn measure_scene(
        &self,
        prepared: &PreparedScene,
        scene_count: usize,
    ) -> Result<(SceneRun, Option<PathBuf>)> {
        let reference = self.reference(prepared);
        let mut heatmap = None;
        if let (Some(arg), Ok(r)) = (&self.args.heatmap, &reference) {
            let path = heatmap_path(arg, &prepared.label, scene_count);
            chart::heat_map(&path, self.args.width, self.args.height, &r.complexity)?;
            heatmap = Some(path);
        }
        let pool = match &reference {
            Ok(r) => r.pool_fragments,
            Err(_) => self.args.pool_fragments,
        };
        let mut rows = self.technique_rows(prepared, reference.as_ref().ok(), pool);
        let mut alloc_rows = self.alloc_rows(prepared, reference.as_ref().ok(), pool);
        set_ratios(&mut rows, &mut alloc_rows);
        let run = SceneRun {
            label: prepared.label.clone(),
            source: prepared.source.clone(),
            layers: prepared.layers,
            made_transparent: prepared.made_transparent,
            reference,
            rows,
            alloc_rows,
        };
        Ok((run, heatmap))
    }

    /// The linked-list reference of a scene, or why there is none; warns when it is capped or
    /// missing.
    fn reference(&self, prepared: &PreparedScene) -> Result<Reference, String> {
        self.progress
            .set_message(format!("{}: linked-list reference", prepared.label));
        let reference = measure::reference(&self.ctx, &self.config, &prepared.scene)
            .map_err(|e| format!("{e:#}"));
        match &reference {
            Ok(r) if r.pool_capped => self.warn(format_args!(
                "{} needs {} fragments, more than the adapter can bind; linked-list and precalc will drop fragments",
                prepared.label, r.fragments_requested
            )),
            Ok(_) => {}
            Err(why) => self.warn(format_args!(
                "{}: no linked-list reference, so no errors or ratios: {why}",
                prepared.label
            )),
        }
        reference
    }

    /// A row per technique and sort, in run order.
    fn technique_rows(
        &self,
        prepared: &PreparedScene,
        reference: Option<&Reference>,
        pool: Option<u64>,
    ) -> Vec<Row> {
        let show_sort = self.selection.show_sort;
        let mut rows = Vec::new();
        for (technique, sort) in self.selection.keys() {
            let label = report::key_label((technique, sort), show_sort);
            self.progress
                .set_message(format!("{}: {label}", prepared.label));
            let outcome = measure::time_technique(
                &self.ctx,
                &self.config,
                &prepared.scene,
                technique,
                sort,
                pool,
                &self.progress,
            );
            let what = format!("{} {label}", prepared.label);
            rows.push(self.row(&what, reference, outcome, (technique, sort), show_sort));
        }
        rows
    }

    /// A linked-list row per node allocation other than atomic.
    fn alloc_rows(
        &self,
        prepared: &PreparedScene,
        reference: Option<&Reference>,
        pool: Option<u64>,
    ) -> Vec<(Alloc, Row)> {
        let mut rows = Vec::new();
        for &alloc in &self.selection.allocs {
            let label = format!("linked-list ({alloc})");
            self.progress
                .set_message(format!("{}: {label}", prepared.label));
            let alloc_pool = measure::alloc_pool(&self.ctx, &self.config, reference, alloc, pool);
            let outcome = measure::time_alloc(
                &self.ctx,
                &self.config,
                &prepared.scene,
                alloc,
                alloc_pool,
                &self.progress,
            );
            let what = format!("{} {label}", prepared.label);
            let row = self.row(
                &what,
                reference,
                outcome,
                (TechniqueKind::LinkedList, None),
                false,
            );
            rows.push((alloc, row));
        }
        rows
    }

    /// The row of the run `what` (scene and label): warns when it failed, and measures its
    /// error against the reference when it ran.
    fn row(
        &self,
        what: &str,
        reference: Option<&Reference>,
        outcome: Outcome,
        (technique, sort): RowKey,
        show_sort: bool,
    ) -> Row {
        if let Outcome::Failed(why) = &outcome {
            self.warn(format_args!("{what} failed: {why}"));
        }
        let error = match &outcome {
            Outcome::Ran(t) => measure::error_against(reference, &t.rgba8),
            _ => None,
        };
        Row {
            technique,
            outcome,
            error,
            ratio: None,
            sort,
            show_sort,
        }
    }

    /// Prints `warning: …` above the progress bar.
    fn warn(&self, message: std::fmt::Arguments<'_>) {
        self.progress.suspend(|| eprintln!("warning: {message}"));
    }
}

/// Sets each row's ratio: its median over linked-list's median on the same scene.
fn set_ratios(rows: &mut [Row], alloc_rows: &mut [(Alloc, Row)]) {
    let ll_median = rows
        .iter()
        .find(|r| r.technique == TechniqueKind::LinkedList)
        .and_then(|r| r.timed())
        .map(|t| t.median_ms);
    for row in rows.iter_mut().chain(alloc_rows.iter_mut().map(|(_, r)| r)) {
        row.ratio = match (row.timed(), ll_median) {
            (Some(t), Some(ll)) if ll > 0.0 => Some(t.median_ms / ll),
            _ => None,
        };
    }
}
