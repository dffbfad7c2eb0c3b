//! `lamina bench`: every technique on the same scenes in one run, against the exact result.
//!
//! For each scene the bench first renders one linked-list frame with its lists read back: that
//! sizes the node pool (a pool that overflowed is regrown to exactly the fragments the scene
//! requested, within the adapter's binding limit, so linked-list and precalc stay exact), counts
//! the fragments per pixel (depth complexity, for the mean list length and the heat map) and
//! gives the exact image every technique is compared with. Then each technique renders
//! `--warmup` untimed and `--frames` timed frames; a frame's time is the sum of its GPU
//! timestamp-timed passes, or the wall-clock time of `render()` where the adapter has no
//! timestamp queries. A technique the adapter (or this build) cannot run becomes an
//! `unsupported: <reason>` row and the run goes on.
//!
//! The results go to stdout as markdown tables, to `--json` (schema in `docs/bench.md`), to a
//! chart PNG (`--chart`) and to depth-complexity heat maps (`--heatmap`).

pub(crate) mod chart;
mod gi;
pub(crate) mod measure;
mod report;
mod soak;

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lamina::{SortMethod, TechniqueKind};
use lamina_core::scene::procedural::{quad_stack, random_quad_layers};
use lamina_core::scene::{AlphaMode, Scene};
use measure::{Outcome, RunConfig};
use report::{AdapterJson, BenchJson, ResultJson, Row, SceneJson, SceneRun};
use std::path::{Path, PathBuf};

/// Arguments of `lamina bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// A scene to measure; repeat for several. A built-in name (see `lamina render
    /// --list-scenes`), a .toml scene or a bare .obj/.gltf/.glb model. A scene with no
    /// transparent mesh is made transparent (alpha 0.5) [default: default].
    #[arg(long = "scene", value_name = "NAME|FILE", conflicts_with = "sweep")]
    scenes: Vec<String>,
    /// `all`, or a comma-separated list of linked-list, precalc, depth-peeling,
    /// dual-depth-peeling, bucket-depth-peeling, weighted-blended, unsorted.
    #[arg(long, default_value = "all", value_name = "all|A,B,...")]
    techniques: String,
    /// Frame width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Frame height in pixels.
    #[arg(long, default_value_t = 800)]
    height: u32,
    /// Timed frames per scene and technique.
    #[arg(long, default_value_t = 60)]
    frames: u32,
    /// Untimed frames before the timed ones.
    #[arg(long, default_value_t = 10)]
    warmup: u32,
    /// MSAA samples per pixel: 1, 2, 4 or 8, as the adapter supports. Techniques without MSAA
    /// (all but linked-list and unsorted, for now) become `unsupported` rows.
    #[arg(long, default_value_t = 1, value_name = "N")]
    msaa: u32,
    /// Most layers the peeling techniques peel.
    #[arg(long, default_value_t = 64, value_name = "N")]
    max_layers: u32,
    /// Node pool size in fragments for every technique that has one [default: sized to each
    /// scene by a first linked-list frame].
    #[arg(long, value_name = "N")]
    pool_fragments: Option<u64>,
    /// Write the results as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Draw a chart PNG: grouped bars of median ms per technique per scene, or with `--sweep`
    /// a line per technique against the layer count.
    #[arg(long, value_name = "FILE.png")]
    chart: Option<PathBuf>,
    /// Write each scene's depth-complexity heat map (fragments per pixel, from the linked-list
    /// lists): to this .png for one scene (`FILE-<scene>.png` for several), else into this
    /// directory as `heatmap-<scene>.png`.
    #[arg(long, value_name = "FILE.png|DIR")]
    heatmap: Option<PathBuf>,
    /// How linked-list and precalc sort each pixel: insertion, block-merge, or all (a row per
    /// sort, labelled `linked-list (insertion)` and so on, and a resolve-time table).
    #[arg(long, default_value = "insertion", value_name = "SORT|all")]
    sort: String,
    /// Linked-list's node allocation: atomic, subgroup, paged, a comma-separated list, or all.
    /// The `linked-list` rows always use atomic; each other allocation named adds a linked-list
    /// run and a row to the allocation table (store-pass time, fragments stored per second).
    #[arg(long, default_value = "atomic", value_name = "ALLOC|all")]
    alloc: String,
    /// Instead of --scene, measure stacks of N screen-covering transparent quads for
    /// N = 1, 2, 4, ... up to --sweep-max.
    #[arg(long, value_enum, value_name = "KIND")]
    sweep: Option<Sweep>,
    /// Largest layer count of the sweep.
    #[arg(long, default_value_t = 64, value_name = "N")]
    sweep_max: u32,
    /// Sweep N = 1, S, 2S, 3S, ... instead of powers of two (1 measures every N).
    #[arg(long, value_name = "S")]
    sweep_step: Option<u32>,
    /// Instead of timing: render N frames of the first --scene, changing size every 100 frames
    /// (--width×--height, ¾ of it, then ½ of the width) and cycling the techniques and MSAA
    /// (1, then --msaa or 4); prints host RSS and GPU allocations at each cycle and the end.
    #[arg(long, value_name = "N", conflicts_with = "sweep")]
    soak: Option<u64>,
    /// Instead of the transparency comparison: time each indirect illumination pass (gbuffer,
    /// rsm, grid, gather, shadow, upsample) against the rest of the frame, in this mode
    /// (indirect or shadowed), and measure the indirect light's RMSE against R1, the exact
    /// CPU reference, for the base GI settings or each value of --gi-sweep. Scenes are used
    /// as they are (not made transparent) [default scene: cornell]; --json and --chart
    /// (quality against cost) apply.
    #[arg(long, value_parser = lamina_core::gi::GiMode::from_name, value_name = "MODE", conflicts_with_all = ["sweep", "soak"])]
    gi: Option<lamina_core::gi::GiMode>,
    /// With --gi: one GI setting and its values, e.g. kernel=16,32,80 (rsm-size, kernel,
    /// dither, rays or grid); every other setting stays at its base value.
    #[arg(long, value_parser = gi::parse_sweep, value_name = "NAME=V1,V2,...", requires = "gi")]
    gi_sweep: Option<gi::GiSweep>,
    /// With --gi: the frame size of the quality runs, whose exact reference is computed on the
    /// CPU (every kernel texel, BVH visibility).
    #[arg(long, value_parser = gi::parse_size, default_value = "96x60", value_name = "WxH")]
    gi_quality_size: (u32, u32),
    #[command(flatten)]
    gi_flags: crate::gi_args::GiArgs,
}

/// What `--sweep` varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Sweep {
    /// The number of screen-covering transparent quads.
    Layers,
}

/// The seed of the sweep's quad colours and alphas.
const SWEEP_SEED: u64 = 0x1a41_2a00_5eed_0001;

/// Colours given to meshes of a scene that had no transparent mesh (linear RGB).
const PALETTE: [[f32; 3]; 6] = [
    [0.90, 0.45, 0.20],
    [0.20, 0.55, 0.90],
    [0.30, 0.80, 0.40],
    [0.85, 0.30, 0.60],
    [0.95, 0.80, 0.25],
    [0.45, 0.35, 0.85],
];

/// A scene ready to measure.
struct PreparedScene {
    label: String,
    source: String,
    layers: Option<u32>,
    made_transparent: bool,
    scene: Scene,
}

/// Parses `--techniques`: `all` or a comma-separated list, duplicates dropped, linked-list
/// first (it is the reference the others are compared with).
fn parse_techniques(spec: &str) -> Result<Vec<TechniqueKind>> {
    let mut out: Vec<TechniqueKind> = Vec::new();
    if spec.trim() == "all" {
        out.extend_from_slice(TechniqueKind::ALL);
    } else {
        for name in spec.split(',').map(str::trim) {
            if name.is_empty() {
                continue;
            }
            let t = crate::parse_technique(name)
                .map_err(|e| anyhow::anyhow!("--techniques: {e} (or all)"))?;
            if !out.contains(&t) {
                out.push(t);
            }
        }
    }
    if out.is_empty() {
        bail!("--techniques names no technique (give all or a comma-separated list)");
    }
    if let Some(i) = out.iter().position(|&t| t == TechniqueKind::LinkedList) {
        let ll = out.remove(i);
        out.insert(0, ll);
    }
    Ok(out)
}

/// Parses `--sort`: `all` or a comma-separated list of sorts, duplicates dropped.
fn parse_sorts(spec: &str) -> Result<Vec<SortMethod>> {
    if spec.trim() == "all" {
        return Ok(SortMethod::ALL.to_vec());
    }
    let mut out: Vec<SortMethod> = Vec::new();
    for name in spec.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        let sort = crate::parse_sort(name).map_err(|e| anyhow::anyhow!("--sort: {e} (or all)"))?;
        if !out.contains(&sort) {
            out.push(sort);
        }
    }
    if out.is_empty() {
        bail!("--sort names no sort (give insertion, block-merge or all)");
    }
    Ok(out)
}

/// The sorts a technique runs with: every one of `sorts` for the techniques that sort, else
/// one run with none.
fn sorts_for(technique: TechniqueKind, sorts: &[SortMethod]) -> Vec<Option<SortMethod>> {
    if report::resolve_pass(technique).is_some() {
        sorts.iter().copied().map(Some).collect()
    } else {
        vec![None]
    }
}

/// Parses `--alloc`: `all` or a comma-separated list, duplicates dropped; returns the
/// allocations other than atomic (which the linked-list rows always measure).
fn parse_allocs(spec: &str) -> Result<Vec<lamina::Alloc>> {
    let named: Vec<lamina::Alloc> = if spec.trim() == "all" {
        lamina::Alloc::ALL.to_vec()
    } else {
        let mut out = Vec::new();
        for name in spec.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            let alloc = crate::render::parse_alloc(name)
                .map_err(|e| anyhow::anyhow!("--alloc: {e} (or all)"))?;
            if !out.contains(&alloc) {
                out.push(alloc);
            }
        }
        if out.is_empty() {
            bail!("--alloc names no allocation (give atomic, subgroup, paged or all)");
        }
        out
    };
    Ok(named
        .into_iter()
        .filter(|&a| a != lamina::Alloc::Atomic)
        .collect())
}

/// The layer counts of a sweep: powers of two up to `max` (and `max`), or 1, S, 2S, ... ≤ max.
fn sweep_layers(max: u32, step: Option<u32>) -> Vec<u32> {
    let mut out = vec![1];
    match step {
        Some(s) => out.extend(
            (1..)
                .map(|k| k * s)
                .take_while(|&n| n <= max)
                .filter(|&n| n > 1),
        ),
        None => out.extend((1..32).map(|k| 1u32 << k).take_while(|&n| n <= max)),
    }
    if out.last() != Some(&max) {
        out.push(max);
    }
    out
}

/// Makes every mesh of a scene without transparent meshes transparent: alpha 0.5, a colour
/// per mesh from [`PALETTE`]. Returns whether it changed anything.
fn make_transparent(scene: &mut Scene) -> bool {
    if scene.meshes.iter().any(|m| m.is_transparent()) {
        return false;
    }
    for (i, mesh) in scene.meshes.iter_mut().enumerate() {
        let [r, g, b] = PALETTE[i % PALETTE.len()];
        mesh.material.base_color = [r, g, b, 0.5];
        mesh.material.alpha_mode = AlphaMode::Blend;
    }
    !scene.meshes.is_empty()
}

/// A short scene name: a built-in name as is, a file by its stem.
fn scene_label(spec: &str) -> String {
    let path = Path::new(spec);
    if spec.contains('.') || spec.contains('/') || spec.contains('\\') {
        if let Some(stem) = path.file_stem().and_then(|s| s.to_str()) {
            return stem.to_owned();
        }
    }
    spec.to_owned()
}

/// A file-name-safe form of a scene label.
fn slug(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

fn is_png(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// Where the heat map of scene `label` goes (see `--heatmap`).
fn heatmap_path(arg: &Path, label: &str, scene_count: usize) -> PathBuf {
    if is_png(arg) {
        if scene_count == 1 {
            return arg.to_owned();
        }
        let stem = arg
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("heatmap");
        return arg.with_file_name(format!("{stem}-{}.png", slug(label)));
    }
    arg.join(format!("heatmap-{}.png", slug(label)))
}

/// Fails when the directory a file would be written into does not exist.
fn check_parent(flag: &str, path: &Path) -> Result<()> {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(dir) = parent {
        if !dir.is_dir() {
            bail!(
                "{flag} {}: the directory {} does not exist",
                path.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// Checks the arguments that need no GPU.
fn validate(args: &BenchArgs) -> Result<()> {
    if args.msaa == 0 {
        bail!("--msaa must be at least 1 (1: no multisampling)");
    }
    if args.width == 0 || args.height == 0 {
        bail!(
            "--width and --height must be at least 1 (got {}×{})",
            args.width,
            args.height
        );
    }
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if args.max_layers == 0 {
        bail!("--max-layers must be at least 1");
    }
    if args.pool_fragments == Some(0) {
        bail!("--pool-fragments 0: the node pool needs at least one fragment");
    }
    if args.sweep.is_some() {
        if args.sweep_max == 0 {
            bail!("--sweep-max must be at least 1");
        }
        if args.sweep_step == Some(0) {
            bail!("--sweep-step must be at least 1");
        }
    } else if args.sweep_step.is_some() {
        bail!("--sweep-step needs --sweep layers");
    }
    if let Some(p) = &args.json {
        check_parent("--json", p)?;
    }
    if let Some(p) = &args.chart {
        if !is_png(p) {
            bail!(
                "--chart {}: the chart is a PNG; name a .png file",
                p.display()
            );
        }
        check_parent("--chart", p)?;
    }
    if let Some(p) = &args.heatmap {
        if is_png(p) {
            check_parent("--heatmap", p)?;
        } else if p.exists() && !p.is_dir() {
            bail!(
                "--heatmap {}: not a directory (name a .png file or a directory)",
                p.display()
            );
        }
    }
    Ok(())
}

/// Loads (or builds) the scenes to measure.
fn prepare_scenes(args: &BenchArgs) -> Result<Vec<PreparedScene>> {
    if args.sweep == Some(Sweep::Layers) {
        return Ok(sweep_layers(args.sweep_max, args.sweep_step)
            .into_iter()
            .map(|n| PreparedScene {
                label: format!("N={n}"),
                source: format!("sweep:layers={n}"),
                layers: Some(n),
                made_transparent: false,
                scene: quad_stack(&random_quad_layers(n as usize, SWEEP_SEED)),
            })
            .collect());
    }
    let specs: Vec<String> = if args.scenes.is_empty() {
        vec!["default".into()]
    } else {
        args.scenes.clone()
    };
    specs
        .iter()
        .map(|spec| {
            let mut scene = lamina_core::scene::resolve(spec)
                .with_context(|| format!("loading scene '{spec}'"))?;
            let made_transparent = make_transparent(&mut scene);
            if made_transparent {
                eprintln!(
                    "note: {spec} has no transparent mesh; benchmarking it with every mesh transparent (alpha 0.5, one colour per mesh)"
                );
            }
            Ok(PreparedScene {
                label: scene_label(spec),
                source: spec.clone(),
                layers: None,
                made_transparent,
                scene,
            })
        })
        .collect()
}

fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} frames  {msg}",
    ) {
        bar.set_style(style);
    }
    bar
}

/// Runs `lamina bench --gi MODE` (see [`gi`]).
fn run_gi(args: &BenchArgs, mode: lamina_core::gi::GiMode, adapter: Option<&str>) -> Result<()> {
    if mode == lamina_core::gi::GiMode::Off {
        bail!("--gi off has no GI passes to measure: give --gi indirect or --gi shadowed");
    }
    if args.chart.is_some() {
        chart::load_font()?;
    }
    let specs: Vec<String> = if args.scenes.is_empty() {
        vec!["cornell".into()]
    } else {
        args.scenes.clone()
    };
    let ctx = lamina::gpu::Context::new(adapter)?;
    ctx.check_size(args.width, args.height)?;
    let adapter_json = AdapterJson::new(&ctx);
    let bench = gi::GiBench {
        mode,
        flags: &args.gi_flags,
        sweep: args.gi_sweep.as_ref(),
        size: (args.width, args.height),
        quality_size: args.gi_quality_size,
        warmup: args.warmup,
        frames: args.frames,
    };
    let settings_per_scene = args.gi_sweep.as_ref().map_or(1, |s| s.values.len()) as u64;
    let per_run = u64::from(args.warmup + args.frames);
    let progress = progress_bar(specs.len() as u64 * (settings_per_scene + 1) * per_run);
    eprintln!(
        "benchmarking GI ({mode}) on {} scene(s) at {}×{} on {} ({:?})",
        specs.len(),
        args.width,
        args.height,
        ctx.info.name,
        ctx.info.backend
    );
    let mut runs = Vec::new();
    for spec in &specs {
        let scene =
            lamina_core::scene::resolve(spec).with_context(|| format!("loading scene '{spec}'"))?;
        let label = scene_label(spec);
        let run = gi::measure_scene(&ctx, &bench, &label, &scene, |what| {
            progress.set_message(format!("{label}: {what}"));
            if what.ends_with("quality against R1") || what == "GI off" {
                progress.inc(per_run);
            }
        })?;
        runs.push(run);
    }
    progress.finish_and_clear();
    println!(
        "GI benchmark on {} ({:?}, {}){}\n",
        adapter_json.name,
        ctx.info.backend,
        adapter_json.driver,
        if adapter_json.is_cpu() {
            " — a CPU implementation: compare ratios only"
        } else {
            ""
        }
    );
    for run in &runs {
        println!("{}", gi::table(run, &bench));
    }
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

/// Runs `lamina bench`.
pub fn run(args: &BenchArgs, adapter: Option<&str>) -> Result<()> {
    validate(args)?;
    let techniques = parse_techniques(&args.techniques)?;
    let sorts = parse_sorts(&args.sort)?;
    let show_sort = sorts.len() > 1;
    let allocs = parse_allocs(&args.alloc)?;
    if !allocs.is_empty() && !techniques.contains(&TechniqueKind::LinkedList) {
        bail!(
            "--alloc {} measures linked-list: add it to --techniques",
            args.alloc
        );
    }
    if let Some(frames) = args.soak {
        return soak::run(args, frames, &techniques, adapter);
    }
    if let Some(mode) = args.gi {
        return run_gi(args, mode, adapter);
    }
    if args.chart.is_some() || args.heatmap.is_some() {
        chart::load_font()?;
    }
    let scenes = prepare_scenes(args)?;
    let ctx = lamina::gpu::Context::new(adapter)?;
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
        techniques.len(),
        args.width,
        args.height,
        ctx.info.name,
        ctx.info.backend
    );
    let per_technique = u64::from(args.warmup + args.frames);
    let runs_per_scene: usize = techniques
        .iter()
        .map(|&t| sorts_for(t, &sorts).len())
        .sum::<usize>()
        + allocs.len();
    let progress = progress_bar(scenes.len() as u64 * runs_per_scene as u64 * per_technique);
    let mut runs: Vec<SceneRun> = Vec::new();
    let mut heatmaps: Vec<PathBuf> = Vec::new();
    for prepared in &scenes {
        progress.set_message(format!("{}: linked-list reference", prepared.label));
        let reference =
            measure::reference(&ctx, &config, &prepared.scene).map_err(|e| format!("{e:#}"));
        match &reference {
            Ok(r) if r.pool_capped => progress.suspend(|| {
                eprintln!(
                    "warning: {} needs {} fragments, more than the adapter can bind; linked-list and precalc will drop fragments",
                    prepared.label, r.fragments_requested
                )
            }),
            Ok(_) => {}
            Err(why) => progress.suspend(|| {
                eprintln!(
                    "warning: {}: no linked-list reference, so no errors or ratios: {why}",
                    prepared.label
                )
            }),
        }
        if let (Some(arg), Ok(r)) = (&args.heatmap, &reference) {
            let path = heatmap_path(arg, &prepared.label, scenes.len());
            chart::heat_map(&path, args.width, args.height, &r.complexity)?;
            heatmaps.push(path);
        }
        let pool = match &reference {
            Ok(r) => r.pool_fragments,
            Err(_) => args.pool_fragments,
        };
        let mut rows: Vec<Row> = Vec::new();
        for (technique, sort) in techniques
            .iter()
            .flat_map(|&t| sorts_for(t, &sorts).into_iter().map(move |s| (t, s)))
        {
            let label = report::key_label((technique, sort), show_sort);
            progress.set_message(format!("{}: {label}", prepared.label));
            let outcome = measure::time_technique(
                &ctx,
                &config,
                &prepared.scene,
                technique,
                sort,
                pool,
                &progress,
            );
            if let Some(why) = match &outcome {
                Outcome::Failed(why) => Some(why),
                _ => None,
            } {
                progress.suspend(|| eprintln!("warning: {} {label} failed: {why}", prepared.label));
            }
            let error = match &outcome {
                Outcome::Ran(t) => measure::error_against(reference.as_ref().ok(), &t.rgba8),
                _ => None,
            };
            rows.push(Row {
                technique,
                outcome,
                error,
                ratio: None,
                sort,
                show_sort,
            });
        }
        let ll_median = rows
            .iter()
            .find(|r| r.technique == TechniqueKind::LinkedList)
            .and_then(|r| r.timed())
            .map(|t| t.median_ms);
        let mut alloc_rows: Vec<(lamina::Alloc, Row)> = Vec::new();
        for &alloc in &allocs {
            progress.set_message(format!("{}: linked-list ({alloc})", prepared.label));
            let alloc_pool =
                measure::alloc_pool(&ctx, &config, reference.as_ref().ok(), alloc, pool);
            let outcome =
                measure::time_alloc(&ctx, &config, &prepared.scene, alloc, alloc_pool, &progress);
            if let Outcome::Failed(why) = &outcome {
                progress.suspend(|| {
                    eprintln!(
                        "warning: {} linked-list ({alloc}) failed: {why}",
                        prepared.label
                    )
                });
            }
            let error = match &outcome {
                Outcome::Ran(t) => measure::error_against(reference.as_ref().ok(), &t.rgba8),
                _ => None,
            };
            alloc_rows.push((
                alloc,
                Row {
                    technique: TechniqueKind::LinkedList,
                    outcome,
                    error,
                    ratio: None,
                    sort: None,
                    show_sort: false,
                },
            ));
        }
        for row in rows.iter_mut().chain(alloc_rows.iter_mut().map(|(_, r)| r)) {
            row.ratio = match (row.timed(), ll_median) {
                (Some(t), Some(ll)) if ll > 0.0 => Some(t.median_ms / ll),
                _ => None,
            };
        }
        runs.push(SceneRun {
            label: prepared.label.clone(),
            source: prepared.source.clone(),
            layers: prepared.layers,
            made_transparent: prepared.made_transparent,
            reference,
            rows,
            alloc_rows,
        });
    }
    progress.finish_and_clear();

    let mut timed = runs
        .iter()
        .flat_map(|s| &s.rows)
        .filter_map(Row::timed)
        .peekable();
    let gpu_timestamps = timed.peek().is_some() && timed.all(|t| t.gpu_timestamps);
    let timing = report::timing_name(gpu_timestamps);
    let mut out = report::header(&adapter_json, timing, &config);
    out.push('\n');
    if args.sweep.is_some() {
        out.push_str(&report::summary_table(
            &adapter_json,
            &runs,
            "Median frame time against screen-covering layers, ms (fps)",
        ));
        out.push('\n');
        out.push_str(&report::error_table(&adapter_json, &runs));
        if let Some(table) = report::resolve_table(
            &adapter_json,
            &runs,
            "Median resolve-pass time against screen-covering layers, ms",
        ) {
            out.push('\n');
            out.push_str(&table);
        }
    } else {
        out.push_str(&report::summary_table(
            &adapter_json,
            &runs,
            "Median frame time, ms (fps)",
        ));
        for scene in &runs {
            out.push('\n');
            out.push_str(&report::detail_table(&adapter_json, scene));
        }
        if show_sort {
            if let Some(table) =
                report::resolve_table(&adapter_json, &runs, "Median resolve-pass time, ms")
            {
                out.push('\n');
                out.push_str(&table);
            }
        }
    }
    if let Some(table) = report::alloc_table(&adapter_json, &runs) {
        out.push('\n');
        out.push_str(&table);
    }
    print!("{out}");

    if let Some(path) = &args.json {
        let json = BenchJson {
            lamina_version: env!("CARGO_PKG_VERSION"),
            adapter: adapter_json.clone(),
            width: args.width,
            height: args.height,
            frames: args.frames,
            warmup: args.warmup,
            max_layers: args.max_layers,
            msaa: args.msaa,
            timing,
            timing_note: format!(
                "timings from {}; on a CPU implementation such as lavapipe these are CPU times",
                adapter_json.name
            ),
            sweep: args.sweep.map(|_| "layers"),
            scenes: runs.iter().map(SceneJson::new).collect(),
            results: runs
                .iter()
                .flat_map(|s| {
                    s.rows.iter().map(move |r| ResultJson::new(s, r)).chain(
                        s.alloc_rows
                            .iter()
                            .map(move |(a, r)| ResultJson::with_alloc(s, *a, r)),
                    )
                })
                .collect(),
        };
        let text = serde_json::to_string_pretty(&json).context("serialising the results")?;
        std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.chart {
        if args.sweep.is_some() {
            chart::sweep_chart(path, &adapter_json, &runs)?;
        } else {
            chart::bar_chart(path, &adapter_json, &runs)?;
        }
        eprintln!("wrote {}", path.display());
    }
    for path in heatmaps {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn techniques_parse_with_linked_list_first() {
        assert_eq!(
            parse_techniques("all").ok().map(|v| v.len()),
            Some(TechniqueKind::ALL.len())
        );
        let v = parse_techniques("unsorted, linked-list,unsorted").ok();
        assert_eq!(
            v,
            Some(vec![TechniqueKind::LinkedList, TechniqueKind::Unsorted])
        );
        assert!(parse_techniques("magic").is_err());
        assert!(parse_techniques(",").is_err());
    }

    #[test]
    fn sorts_parse() {
        assert_eq!(parse_sorts("all").ok(), Some(SortMethod::ALL.to_vec()));
        assert_eq!(
            parse_sorts("block-merge, insertion,block-merge").ok(),
            Some(vec![SortMethod::BlockMerge, SortMethod::Insertion])
        );
        assert!(parse_sorts("bubble").is_err());
        assert!(parse_sorts(" ,").is_err());
        assert_eq!(
            sorts_for(TechniqueKind::Unsorted, SortMethod::ALL),
            vec![None]
        );
        assert_eq!(
            sorts_for(TechniqueKind::Precalc, SortMethod::ALL).len(),
            SortMethod::ALL.len()
        );
    }

    #[test]
    fn allocs_parse_without_atomic() {
        use lamina::Alloc;
        assert_eq!(parse_allocs("atomic").ok(), Some(vec![]));
        assert_eq!(
            parse_allocs("all").ok(),
            Some(vec![Alloc::Subgroup, Alloc::Paged])
        );
        assert_eq!(
            parse_allocs("paged, atomic,paged").ok(),
            Some(vec![Alloc::Paged])
        );
        assert!(parse_allocs("magic").is_err());
        assert!(parse_allocs(" ,").is_err());
    }

    #[test]
    fn sweep_counts() {
        assert_eq!(sweep_layers(64, None), vec![1, 2, 4, 8, 16, 32, 64]);
        assert_eq!(sweep_layers(5, None), vec![1, 2, 4, 5]);
        assert_eq!(sweep_layers(1, None), vec![1]);
        assert_eq!(sweep_layers(4, Some(1)), vec![1, 2, 3, 4]);
        assert_eq!(sweep_layers(20, Some(8)), vec![1, 8, 16, 20]);
    }

    #[test]
    fn heat_map_paths() {
        let p = heatmap_path(Path::new("out/h.png"), "teapot", 1);
        assert_eq!(p, PathBuf::from("out/h.png"));
        let p = heatmap_path(Path::new("out/h.png"), "N=4", 2);
        assert_eq!(p, PathBuf::from("out/h-N-4.png"));
        let p = heatmap_path(Path::new("maps"), "dragon", 2);
        assert_eq!(p, PathBuf::from("maps/heatmap-dragon.png"));
    }

    #[test]
    fn opaque_scenes_become_transparent_and_transparent_ones_stay() {
        let mut scene = lamina_core::scene::framed(vec![lamina_core::scene::procedural::quad(
            [0.0; 3],
            1.0,
            lamina_core::scene::Material::default(),
        )]);
        assert!(make_transparent(&mut scene));
        assert!(scene.meshes.iter().all(|m| m.is_transparent()));
        assert_eq!(scene.meshes[0].material.base_color[3], 0.5);
        assert!(!make_transparent(&mut scene));
    }

    #[test]
    fn labels() {
        assert_eq!(scene_label("teapot"), "teapot");
        assert_eq!(scene_label("/work/shared/assets/dragon.obj"), "dragon");
        assert_eq!(slug("a b/c"), "a-b-c");
    }
}
