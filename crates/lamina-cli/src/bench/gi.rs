//! `lamina bench --gi MODE`: the cost of each indirect illumination pass and the quality it
//! buys, per setting (Yang & McKee 2010; Gruen, GPU Pro 2).
//!
//! For each scene and each setting of the sweep (`--gi-sweep NAME=V1,V2,...`, or just the
//! base settings), the bench renders `--warmup` untimed and `--frames` timed frames at
//! `--width × --height` and takes the median GPU time of every pass: the GI passes
//! ([`GI_PASSES`]: the G-buffer, the RSMs and their transmittance maps, the reduced VPL maps,
//! the glass probes, the blocker grid, the gather, the shadow and the upsamples) and the rest
//! of the frame (the
//! opaque composite, transparency, encode). Each setting's frames alternate, one by one, with
//! frames of the same scene with GI off, and its GI / GI off ratio is taken from those: the
//! host's speed drifts by tens of percent within minutes on a CPU adapter, and a GI-off frame
//! timed once per scene, minutes before a row, moved the ratio by more than the settings did.
//! Every setting runs with both gathers (the talk's local kernel and the pyramid
//! gather over the whole map), unless `--gather` picks one. Quality is the RMSE (sRGB8 steps) of
//! the frame's `indirect` view against R2, the CPU one-bounce reference with exact visibility on
//! both legs ([`lamina_core::reference::one_bounce`], `--gi-reference-samples` samples per
//! pixel, whose own noise the table gives), over the
//! timed frame at its size, at the `--gi-quality-size` lattice of its pixels only
//! ([`crate::reference_view::pixel_lattice`]) because R2 runs on the CPU: the quality is
//! that of the settings whose cost the row gives. Mode `indirect` is measured against the same
//! R2, so its error includes the missing indirect shadows.

use super::chart::{draw_error, draw_legend, title, write_rgb_png, CHART_SIZE, FAMILY};
use super::report::{ms, AdapterJson};
use crate::gi_args::GiArgs;
use anyhow::{anyhow, bail, Context as _, Result};
use lamina::gpu::Context;
use lamina::{Renderer, Settings};
use lamina_core::gi::{GatherMode, GiMode, GiSettings, OutputView};
use lamina_core::metrics::compare_rgba8;
use lamina_core::scene::Scene;
use plotters::prelude::*;
use serde::Serialize;
use std::path::Path;

/// The GI passes, in frame order, as the bench reports them.
pub const GI_PASSES: [&str; 9] = [
    "gi.gbuffer",
    "gi.rsm",
    "gi.rsm.filter",
    "gi.vpl_map",
    "gi.glass_light",
    "gi.grid",
    "gi.gather",
    "gi.shadow",
    "gi.upsample",
];

/// What `--gi-sweep` varies, and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct GiSweep {
    /// The flag name: rsm-size, kernel, dither, rays, grid, blocker-budget, gather-divisor,
    /// shadow-divisor, shadow-filter, or transparent-light, shared-rays or importance-rays
    /// (0 off, 1 on).
    pub name: String,
    /// The values, in order.
    pub values: Vec<u32>,
}

/// Parses `--gi-sweep NAME=V1,V2,...`.
pub fn parse_sweep(spec: &str) -> std::result::Result<GiSweep, String> {
    let (name, values) = spec
        .split_once('=')
        .ok_or_else(|| format!("`{spec}`: expected NAME=V1,V2,... (e.g. kernel=16,32,80)"))?;
    let name = name.trim();
    if ![
        "rsm-size",
        "kernel",
        "dither",
        "rays",
        "grid",
        "blocker-budget",
        "gather-divisor",
        "shadow-divisor",
        "transparent-light",
        "shared-rays",
        "importance-rays",
        "shadow-filter",
    ]
    .contains(&name)
    {
        return Err(format!(
            "`{name}` is not a GI setting to sweep (rsm-size, kernel, dither, rays, grid, \
             blocker-budget, gather-divisor, shadow-divisor, shadow-filter, transparent-light, \
             shared-rays or importance-rays)"
        ));
    }
    let values = values
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<u32>()
                .map_err(|e| format!("{name}: `{v}` is not a count: {e}"))
        })
        .collect::<std::result::Result<Vec<u32>, String>>()?;
    if values.is_empty() {
        return Err(format!("{name}: no values"));
    }
    Ok(GiSweep {
        name: name.to_owned(),
        values,
    })
}

/// Parses `--gi-quality-size WxH`.
pub fn parse_size(spec: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) = spec
        .split_once(['x', '×'])
        .ok_or_else(|| format!("`{spec}`: expected WIDTHxHEIGHT, e.g. 96x60"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("`{spec}`: sizes are positive integers"))
    };
    Ok((parse(w)?, parse(h)?))
}

impl GiSweep {
    /// `base` with the swept setting at `value`.
    fn apply(&self, base: GiSettings, value: u32) -> GiSettings {
        let mut s = base;
        match self.name.as_str() {
            "rsm-size" => s.rsm_size = value,
            "kernel" => s.kernel = value,
            "dither" => s.dither = value,
            "rays" => s.rays = value,
            "blocker-budget" => s.blocker_budget = value,
            "gather-divisor" => s.gather_divisor = lamina_core::gi::Divisor::Fixed(value),
            "shadow-divisor" => s.shadow_divisor = lamina_core::gi::Divisor::Fixed(value),
            "transparent-light" => s.transparent_light = value != 0,
            "shared-rays" => s.shared_rays = value != 0,
            "importance-rays" => s.importance_rays = value != 0,
            "shadow-filter" => s.shadow_filter = value,
            _ => s.grid = value,
        }
        s
    }
}

/// What the GI bench measures, from the command line.
pub struct GiBench<'a> {
    /// The mode every setting runs in (indirect or shadowed).
    pub mode: GiMode,
    /// Flags over the scene's GI settings.
    pub flags: &'a GiArgs,
    /// The sweep, if any.
    pub sweep: Option<&'a GiSweep>,
    /// Frame size of the timed runs.
    pub size: (u32, u32),
    /// The lattice of pixels, spread over the timed frame, at which the quality runs compare
    /// with R2 (computed on the CPU there only).
    pub quality_size: (u32, u32),
    /// R2's samples per pixel.
    pub reference_samples: u32,
    /// Untimed frames per setting.
    pub warmup: u32,
    /// Timed frames per setting.
    pub frames: u32,
}

/// One setting's measurements.
#[derive(Clone, Debug, Serialize)]
pub struct GiRow {
    /// `name=value` of the swept setting, or `base`.
    pub label: String,
    /// The gather: `local` or `pyramid`.
    pub gather: String,
    /// The settings as run.
    pub rsm_size: u32,
    /// Kernel width K.
    pub kernel: u32,
    /// Dither N.
    pub dither: u32,
    /// Shadow rays per receiver.
    pub rays: u32,
    /// The rays were shared out over the upsample window (`GiSettings::shared_rays` with the
    /// pyramid gather), not all traced at every low-resolution pixel.
    pub rays_shared: bool,
    /// The rays were importance-sampled from the receiver's gather taps
    /// (`GiSettings::importance_rays`).
    pub rays_importance: bool,
    /// Grid cells per axis.
    pub grid: u32,
    /// The blocker triangle budget.
    pub blocker_budget: u32,
    /// The direct-shadow filter width K (K×K taps).
    pub shadow_filter: u32,
    /// Blocker triangles the grid binned (the proxies; 0 where nothing was binned).
    pub blockers: u32,
    /// Triangles of the full blocker meshes they stand for.
    pub blocker_source: u64,
    /// Median ms per GI pass, in [`GI_PASSES`] order (NaN where the pass did not run).
    pub pass_ms: Vec<(String, f64)>,
    /// Sum of the GI passes' medians.
    pub gi_ms: f64,
    /// Sum of the other passes' medians.
    pub rest_ms: f64,
    /// Median wall-clock ms of a whole `render()` (passes, submit, image readback).
    pub wall_ms: f64,
    /// Median wall-clock ms of a `render()` with GI off, over the frames alternated with
    /// this row's.
    pub off_wall_ms: f64,
    /// What GI adds to a frame's wall-clock time, relative to the frame with GI off:
    /// `(wall_ms − off_wall_ms) / off_wall_ms`.
    pub wall_gi_over_off: f64,
    /// RMSE (sRGB8 steps) of the `indirect` view against R2.
    pub rmse_vs_r2: f64,
    /// Largest per-channel difference against R2.
    pub max_vs_r2: u8,
}

/// One scene's results.
#[derive(Clone, Debug, Serialize)]
pub struct GiSceneRun {
    /// The scene's label.
    pub label: String,
    /// Triangles in the scene.
    pub triangles: usize,
    /// Median frame ms with GI off (every pass), over all the GI-off frames of its rows.
    pub off_ms: f64,
    /// Median wall-clock ms of a `render()` with GI off, over all the GI-off frames of its
    /// rows.
    pub off_wall_ms: f64,
    /// R2's own noise at the quality lattice, in sRGB8 steps RMS
    /// ([`crate::reference_view::R2Pixels::noise`]).
    pub r2_noise: f64,
    /// One row per setting.
    pub rows: Vec<GiRow>,
}

/// The JSON document of a GI run.
#[derive(Serialize)]
struct GiJson<'a> {
    kind: &'static str,
    adapter: &'a AdapterJson,
    width: u32,
    height: u32,
    quality_width: u32,
    quality_height: u32,
    mode: String,
    frames: u32,
    scenes: &'a [GiSceneRun],
}

/// The medians of one setting's timed frames.
struct Timed {
    /// Median GPU ms of each pass label, in first-seen order.
    passes: Vec<(String, f64)>,
    /// Median wall-clock ms of `render()`.
    wall_ms: f64,
    /// Blocker triangles uploaded (the proxies) and those of the full meshes; zeros without.
    blockers: (u32, u64),
    /// Every frame's total GPU ms (all passes) and wall-clock ms, in order.
    frames: Vec<(f64, f64)>,
}

/// One renderer's timed frames as they come: per pass label its samples, and the wall clock.
struct Samples {
    renderer: Renderer,
    scene: lamina::GpuScene,
    passes: Vec<(String, Vec<f64>)>,
    frames: Vec<(f64, f64)>,
}

impl Samples {
    fn new(ctx: &Context, settings: Settings, scene: &Scene) -> Result<Self> {
        let renderer = Renderer::new(ctx, settings)?;
        let gpu_scene = renderer.upload(ctx, scene)?;
        Ok(Self {
            renderer,
            scene: gpu_scene,
            passes: Vec::new(),
            frames: Vec::new(),
        })
    }

    /// Renders one frame; records its times unless it is a warm-up frame.
    fn frame(&mut self, ctx: &Context, scene: &Scene, timed: bool) -> Result<()> {
        let start = std::time::Instant::now();
        let frame = self.renderer.render(ctx, &self.scene, &scene.camera)?;
        let wall = start.elapsed().as_secs_f64() * 1e3;
        if !timed {
            return Ok(());
        }
        if frame.pass_ms.is_empty() {
            bail!("this adapter has no timestamp queries, so GI passes cannot be timed one by one");
        }
        self.frames
            .push((frame.pass_ms.iter().map(|(_, t)| t).sum(), wall));
        for (label, t) in frame.pass_ms {
            match self.passes.iter_mut().find(|(l, _)| *l == label) {
                Some((_, v)) => v.push(t),
                None => self.passes.push((label, vec![t])),
            }
        }
        Ok(())
    }

    fn medians(self) -> Timed {
        let blockers = self
            .scene
            .blockers
            .as_ref()
            .map_or((0, 0), |b| (b.count, b.source_count));
        Timed {
            passes: self
                .passes
                .into_iter()
                .map(|(label, v)| (label, median(v)))
                .collect(),
            wall_ms: median(self.frames.iter().map(|f| f.1).collect()),
            blockers,
            frames: self.frames,
        }
    }
}

/// The median of `v` (not empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Medians over `frames` frames (after `warmup`) of each pass and of the wall-clock frame,
/// for `settings` and for the same frame with GI off (`off`), their frames alternated one by
/// one so that both see the host at the same speed.
///
/// The wall-clock time catches work the timestamps miss: on lavapipe a compute pass's
/// timestamps do not always bracket its work (a 256-tap upsample reads 0.03 ms).
fn alternated_medians(
    ctx: &Context,
    settings: Settings,
    off: Settings,
    scene: &Scene,
    warmup: u32,
    frames: u32,
) -> Result<(Timed, Timed)> {
    let mut on = Samples::new(ctx, settings, scene)?;
    let mut without = Samples::new(ctx, off, scene)?;
    for i in 0..warmup + frames {
        let timed = i >= warmup;
        without.frame(ctx, scene, timed)?;
        on.frame(ctx, scene, timed)?;
    }
    Ok((on.medians(), without.medians()))
}

/// The RMSE and max error of the `indirect` view of a `width × height` frame at `pixels`
/// against `expected` (R2's there, one RGBA pixel each).
fn quality(
    ctx: &Context,
    scene: &Scene,
    gi: GiSettings,
    (width, height): (u32, u32),
    pixels: &[[u32; 2]],
    expected: &[u8],
) -> Result<(f64, u8)> {
    let settings = Settings {
        width,
        height,
        gi,
        output: OutputView::Indirect,
        ..Settings::default()
    };
    let mut renderer = Renderer::new(ctx, settings)?;
    let gpu_scene = renderer.upload(ctx, scene)?;
    let frame = renderer.render(ctx, &gpu_scene, &scene.camera)?;
    let picked: Vec<u8> = pixels
        .iter()
        .flat_map(|&[x, y]| {
            let at = 4 * (y as usize * width as usize + x as usize);
            frame.rgba8[at..at + 4].iter().copied()
        })
        .collect();
    let err = compare_rgba8(&picked, expected)
        .ok_or_else(|| anyhow!("the indirect view and R2 differ in size"))?;
    Ok((err.rmse, err.max_abs))
}

/// Measures one scene at every setting.
pub fn measure_scene(
    ctx: &Context,
    bench: &GiBench<'_>,
    label: &str,
    scene: &Scene,
    mut progress: impl FnMut(&str),
) -> Result<GiSceneRun> {
    let base = bench
        .flags
        .apply(crate::gi_args::scene_default(scene), Some(bench.mode))
        .map_err(|e| anyhow!("{label}: {e}"))?;
    let (width, height) = bench.size;
    let lattice =
        crate::reference_view::pixel_lattice(bench.size, bench.quality_size).ok_or_else(|| {
            anyhow!(
                "--gi-quality-size {}x{} is finer than the {width}x{height} frame: R2's pixels \
                 are a lattice over the frame, at most one per pixel",
                bench.quality_size.0,
                bench.quality_size.1
            )
        })?;
    let frame_settings = |gi| Settings {
        width,
        height,
        gi,
        ..Settings::default()
    };
    let off = frame_settings(GiSettings {
        mode: GiMode::Off,
        ..base
    });
    let swept: Vec<(String, GiSettings)> = match bench.sweep {
        Some(sweep) => sweep
            .values
            .iter()
            .map(|&v| (format!("{}={v}", sweep.name), sweep.apply(base, v)))
            .collect(),
        None => vec![("base".to_owned(), base)],
    };
    let gathers = match bench.flags.gather {
        Some(gather) => vec![gather],
        None => GatherMode::ALL.to_vec(),
    };
    let settings: Vec<(String, GiSettings)> = swept
        .iter()
        .flat_map(|(label, gi)| {
            gathers
                .iter()
                .map(move |&gather| (label.clone(), GiSettings { gather, ..*gi }))
        })
        .collect();
    progress("R2 (CPU reference)");
    let expected =
        crate::reference_view::r2_at(scene, bench.size, &lattice, bench.reference_samples);
    let mut rows = Vec::new();
    let mut off_frames = Vec::new();
    for (row_label, gi) in settings {
        gi.validate()
            .map_err(|e| anyhow!("{label} {row_label}: {e}"))?;
        progress(&format!("{row_label}: timing"));
        let (timed, off_timed) = alternated_medians(
            ctx,
            frame_settings(gi),
            off.clone(),
            scene,
            bench.warmup,
            bench.frames,
        )
        .with_context(|| format!("{label} {row_label}"))?;
        let off_wall_ms = off_timed.wall_ms;
        off_frames.extend(off_timed.frames);
        let passes = timed.passes;
        let is_gi = |l: &str| GI_PASSES.contains(&l);
        let pass_ms: Vec<(String, f64)> = GI_PASSES
            .iter()
            .map(|&p| {
                let t = passes
                    .iter()
                    .find(|(l, _)| l == p)
                    .map_or(f64::NAN, |x| x.1);
                (p.to_owned(), t)
            })
            .collect();
        let gi_ms = passes.iter().filter(|(l, _)| is_gi(l)).map(|x| x.1).sum();
        let rest_ms = passes.iter().filter(|(l, _)| !is_gi(l)).map(|x| x.1).sum();
        progress(&format!("{row_label} {}: quality against R2", gi.gather));
        let (rmse_vs_r2, max_vs_r2) =
            quality(ctx, scene, gi, bench.size, &lattice, &expected.rgba8)
                .with_context(|| format!("{label} {row_label}: quality"))?;
        rows.push(GiRow {
            label: row_label,
            gather: gi.gather.to_string(),
            rsm_size: gi.rsm_size,
            kernel: gi.kernel,
            dither: gi.dither,
            rays: gi.rays,
            rays_shared: gi.shared_rays && gi.gather == GatherMode::Pyramid,
            rays_importance: gi.importance_rays,
            grid: gi.grid,
            blocker_budget: gi.blocker_budget,
            shadow_filter: gi.shadow_filter,
            blockers: timed.blockers.0,
            blocker_source: timed.blockers.1,
            pass_ms,
            gi_ms,
            rest_ms,
            wall_ms: timed.wall_ms,
            off_wall_ms,
            wall_gi_over_off: (timed.wall_ms - off_wall_ms) / off_wall_ms,
            rmse_vs_r2,
            max_vs_r2,
        });
    }
    Ok(GiSceneRun {
        label: label.to_owned(),
        triangles: scene.triangle_count(),
        off_ms: median(off_frames.iter().map(|f| f.0).collect()),
        off_wall_ms: median(off_frames.iter().map(|f| f.1).collect()),
        r2_noise: expected.noise,
        rows,
    })
}

/// The markdown table of one scene.
pub fn table(run: &GiSceneRun, bench: &GiBench<'_>) -> String {
    let mut out = format!(
        "### {} — GI {} at {}×{} ({} triangles; GI off: {} ms per frame by the timestamps, {} ms wall-clock)\n\n",
        run.label,
        bench.mode,
        bench.size.0,
        bench.size.1,
        run.triangles,
        ms(run.off_ms),
        ms(run.off_wall_ms)
    );
    out.push_str("| setting | gather | RSM | K | N | rays | G | blockers (proxies / full) |");
    for p in GI_PASSES {
        out.push_str(&format!(" {} |", p.trim_start_matches("gi.")));
    }
    out.push_str(
        " GI total | rest of frame | GI / rest | frame wall-clock | GI / GI off (wall) | RMSE vs R2 | max vs R2 |\n",
    );
    out.push_str(&"|---".repeat(8 + GI_PASSES.len() + 7));
    out.push_str("|\n");
    for r in &run.rows {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {}{} | {} | {} / {} |",
            r.label,
            r.gather,
            r.rsm_size,
            r.kernel,
            r.dither,
            r.rays,
            if r.rays_shared {
                " shared"
            } else if r.rays_importance {
                " importance"
            } else {
                ""
            },
            r.grid,
            r.blockers,
            r.blocker_source
        ));
        for (_, t) in &r.pass_ms {
            out.push_str(&format!(" {} |", ms(*t)));
        }
        out.push_str(&format!(
            " {} | {} | {:.2} | {} | {:.2} | {:.2} | {} |\n",
            ms(r.gi_ms),
            ms(r.rest_ms),
            r.gi_ms / r.rest_ms,
            ms(r.wall_ms),
            r.wall_gi_over_off,
            r.rmse_vs_r2,
            r.max_vs_r2
        ));
    }
    out.push_str(&format!(
        "\nQuality at a {}×{} lattice of the frame's pixels (R2: one bounce with exact visibility on both legs, {} samples per pixel; \
         R2's own noise there: {:.2} sRGB8 steps RMS, so RMSEs closer than about that are not told apart). Times are medians of {} frames; \
         GI / GI off (wall) is what GI adds to the wall-clock frame, relative to the frame without it, \
         whose frames alternate with the row's (the header's GI-off times are the medians over all of them).\n",
        bench.quality_size.0, bench.quality_size.1, bench.reference_samples, run.r2_noise, bench.frames
    ));
    out
}

/// Writes the JSON document.
pub fn write_json(
    path: &Path,
    adapter: &AdapterJson,
    bench: &GiBench<'_>,
    scenes: &[GiSceneRun],
) -> Result<()> {
    let doc = GiJson {
        kind: "gi",
        adapter,
        width: bench.size.0,
        height: bench.size.1,
        quality_width: bench.quality_size.0,
        quality_height: bench.quality_size.1,
        mode: bench.mode.to_string(),
        frames: bench.frames,
        scenes,
    };
    let text = serde_json::to_string_pretty(&doc)?;
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// Quality against cost: one point per setting (GI ms, RMSE against R2), one colour per scene
/// and gather, each point labelled with its setting.
pub fn chart(path: &Path, adapter: &AdapterJson, scenes: &[GiSceneRun]) -> Result<()> {
    let (w, h) = CHART_SIZE;
    let points = || scenes.iter().flat_map(|s| s.rows.iter());
    if points().next().is_none() {
        bail!("no GI setting ran, so there is nothing to chart");
    }
    let x_max = points().map(|r| r.gi_ms).fold(0.0f64, f64::max).max(1e-3) * 1.2;
    let y_max = points()
        .map(|r| r.rmse_vs_r2)
        .fold(0.0f64, f64::max)
        .max(0.1)
        * 1.2;
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
    ];
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                title(adapter, "lamina bench --gi: quality against cost"),
                (FAMILY, 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..x_max, 0.0..y_max)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc("GI passes, median ms per frame")
            .y_desc("RMSE of the indirect light against R2 (sRGB8 steps)")
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 14))
            .draw()
            .map_err(draw_error)?;
        let series = scenes.iter().flat_map(|scene| {
            GatherMode::ALL.into_iter().filter_map(move |gather| {
                let rows: Vec<&GiRow> = scene
                    .rows
                    .iter()
                    .filter(|r| r.gather == gather.name())
                    .collect();
                (!rows.is_empty()).then(|| (format!("{} ({gather})", scene.label), rows))
            })
        });
        for (i, (name, rows)) in series.enumerate() {
            let color = colors[i % colors.len()];
            let xy: Vec<(f64, f64)> = rows.iter().map(|r| (r.gi_ms, r.rmse_vs_r2)).collect();
            chart
                .draw_series(LineSeries::new(xy.clone(), color.stroke_width(2)))
                .map_err(draw_error)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                });
            chart
                .draw_series(rows.iter().map(|r| {
                    EmptyElement::at((r.gi_ms, r.rmse_vs_r2))
                        + Circle::new((0, 0), 4, color.filled())
                        + Text::new(r.label.clone(), (6, -14), (FAMILY, 13))
                }))
                .map_err(draw_error)?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(draw_error)?;
    }
    write_rgb_png(path, w, h, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_and_sizes_parse_or_say_why_not() {
        let s = parse_sweep("kernel=16, 32,80").expect("valid");
        assert_eq!(s.values, vec![16, 32, 80]);
        assert_eq!(s.apply(GiSettings::default(), 16).kernel, 16);
        let filter = parse_sweep("shadow-filter=1,3,5").expect("valid");
        assert_eq!(filter.apply(GiSettings::default(), 5).shadow_filter, 5);
        let shared = parse_sweep("shared-rays=0,1").expect("valid");
        assert!(!shared.apply(GiSettings::default(), 0).shared_rays);
        assert!(shared.apply(GiSettings::default(), 1).shared_rays);
        assert!(parse_sweep("colour=1")
            .unwrap_err()
            .contains("not a GI setting"));
        assert!(parse_sweep("rays").unwrap_err().contains("NAME=V1"));
        assert!(parse_sweep("rays=a").unwrap_err().contains("not a count"));
        assert_eq!(parse_size("96x60"), Ok((96, 60)));
        assert!(parse_size("0x60").is_err());
    }
}
