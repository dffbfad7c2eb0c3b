//! Measuring one scene: the linked-list reference frame (pool size, depth complexity, the exact
//! image) and the timed frames of each technique.

use anyhow::{Context as _, Result};
use indicatif::ProgressBar;
use lamina::gpu::Context;
use lamina::{DepthTest, Renderer, Settings, TechniqueKind, TransparencyStats};
use lamina_core::metrics::ImageError;
use lamina_core::scene::Scene;
use std::time::Instant;

/// What every measurement of a run shares.
pub struct RunConfig {
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Timed frames per technique.
    pub frames: u32,
    /// Untimed frames before them.
    pub warmup: u32,
    /// Most layers the peeling techniques peel.
    pub max_layers: u32,
    /// Node pool size the user asked for; `None` sizes it to the scene.
    pub pool_fragments: Option<u64>,
    /// MSAA samples per pixel.
    pub msaa: u32,
}

impl RunConfig {
    fn settings(&self, technique: TechniqueKind, pool: Option<u64>, capture: bool) -> Settings {
        Settings {
            width: self.width,
            height: self.height,
            technique,
            pool_fragments: pool,
            depth_test: DepthTest::Auto,
            capture_lists: capture,
            max_layers: self.max_layers,
            msaa: self.msaa,
            // The MSAA resolve and node modes as the renderer's defaults.
            ..Settings::default()
        }
    }
}

/// Fails when the adapter cannot render `config.msaa` samples at all (as opposed to a technique
/// that has no MSAA, which only makes that technique's row `unsupported`).
pub fn check_msaa(ctx: &Context, config: &RunConfig) -> Result<()> {
    if config.msaa == 1 {
        return Ok(());
    }
    // Unsorted blending supports MSAA wherever the formats do: it is the cheapest probe.
    match Renderer::new(ctx, config.settings(TechniqueKind::Unsorted, None, false)) {
        Err(e @ lamina::Error::InvalidSetting { .. }) => Err(anyhow::anyhow!("{e}")),
        _ => Ok(()),
    }
}

/// Fragments per pixel of a scene, counted from the linked lists.
#[derive(Clone, Debug)]
pub struct DepthComplexity {
    /// Fragments per pixel, row-major, top row first.
    pub counts: Vec<u32>,
    /// Pixels with at least one fragment.
    pub covered_pixels: u64,
    /// Mean fragments over covered pixels (0 when none is covered).
    pub mean: f64,
    /// The largest count.
    pub max: u32,
}

impl DepthComplexity {
    /// Walks every pixel's list. `heads` holds node index + 1 per pixel (0: empty) and each node's
    /// `next` the same; a list longer than the pool (a corrupt cycle) stops at the pool size.
    pub fn from_lists(heads: &[u32], nodes: &[lamina_core::layout::Node]) -> Self {
        let counts: Vec<u32> = heads
            .iter()
            .map(|&head| {
                let mut count = 0u32;
                let mut p = head;
                while p != 0 && (count as usize) < nodes.len() {
                    count += 1;
                    p = nodes.get(p as usize - 1).map_or(0, |n| n.next);
                }
                count
            })
            .collect();
        let covered_pixels = counts.iter().filter(|&&c| c > 0).count() as u64;
        let total: u64 = counts.iter().map(|&c| u64::from(c)).sum();
        Self {
            mean: if covered_pixels == 0 {
                0.0
            } else {
                total as f64 / covered_pixels as f64
            },
            max: counts.iter().copied().max().unwrap_or(0),
            covered_pixels,
            counts,
        }
    }
}

/// The exact linked-list frame of a scene, made before the timed runs.
pub struct Reference {
    /// Node pool size the timed runs use (`None`: the renderer's default was enough).
    pub pool_fragments: Option<u64>,
    /// Fragments the scene asks to store.
    pub fragments_requested: u64,
    /// Fragments per pixel.
    pub complexity: DepthComplexity,
    /// The exact image (RGBA8, sRGB).
    pub rgba8: Vec<u8>,
    /// True when even the largest pool the adapter can bind drops fragments.
    pub pool_capped: bool,
}

/// Renders one captured linked-list frame; if the default pool overflowed (and the user named
/// no pool), renders again with a pool of exactly the fragments requested, capped at the
/// adapter's binding limit. `Err` when linked-list cannot run here.
pub fn reference(ctx: &Context, config: &RunConfig, scene: &Scene) -> Result<Reference> {
    let render = |pool: Option<u64>| -> Result<lamina::FrameOutput> {
        let mut renderer =
            Renderer::new(ctx, config.settings(TechniqueKind::LinkedList, pool, true))?;
        let gpu_scene = renderer.upload(ctx, scene)?;
        Ok(renderer.render(ctx, &gpu_scene, &scene.camera)?)
    };
    let mut pool = config.pool_fragments;
    let mut frame = render(pool).context("rendering the linked-list reference frame")?;
    let mut pool_capped = false;
    if frame.stats.fragments_dropped > 0 && config.pool_fragments.is_none() {
        let max = lamina::ppll::max_capacity(&ctx.limits());
        let needed = frame.stats.fragments_requested.max(1);
        pool_capped = needed > max;
        pool = Some(needed.min(max));
        frame = render(pool)
            .context("rendering the linked-list reference frame again with a larger node pool")?;
    }
    let capture = frame
        .capture
        .take()
        .context("the linked-list reference frame came back without its lists")?;
    Ok(Reference {
        pool_fragments: pool,
        fragments_requested: frame.stats.fragments_requested,
        complexity: DepthComplexity::from_lists(&capture.heads, &capture.nodes),
        rgba8: frame.rgba8,
        pool_capped,
    })
}

/// The node pool for a linked-list row with `alloc`: `pool` (the reference's sizing, or the
/// user's), except that paged allocation, whose pixels round their fragments up to whole pages,
/// gets exactly the nodes the reference's lists need in pages, when the user named no pool.
pub fn alloc_pool(
    ctx: &Context,
    config: &RunConfig,
    reference: Option<&Reference>,
    alloc: lamina::Alloc,
    pool: Option<u64>,
) -> Option<u64> {
    let (Some(r), lamina::Alloc::Paged, None) = (reference, alloc, config.pool_fragments) else {
        return pool;
    };
    let page = lamina::ppll::PAGE_NODES;
    let needed: u64 = r
        .complexity
        .counts
        .iter()
        .map(|&c| u64::from(c).div_ceil(page) * page)
        .sum();
    let default = u64::from(config.width)
        * u64::from(config.height)
        * lamina::ppll::DEFAULT_FRAGMENTS_PER_PIXEL;
    let max = lamina::ppll::max_capacity(&ctx.limits());
    match pool {
        Some(p) => Some(p.max(needed).min(max)),
        None if needed > default => Some(needed.min(max)),
        None => None,
    }
}

/// Whether a technique ran, and if not, why.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// It ran every frame.
    Ran(Box<Timed>),
    /// The adapter (or this build) cannot run it.
    Unsupported(String),
    /// It started but a frame failed.
    Failed(String),
}

/// The timed frames of one technique on one scene.
#[derive(Clone, Debug)]
pub struct Timed {
    /// Median frame time in ms (GPU timestamps, else wall clock).
    pub median_ms: f64,
    /// 95th percentile frame time in ms.
    pub p95_ms: f64,
    /// Median wall-clock time of `Renderer::render` (includes submission and readback).
    pub wall_median_ms: f64,
    /// True when the frame times are GPU timestamp sums.
    pub gpu_timestamps: bool,
    /// Median ms per pass label, in first-use order.
    pub passes: Vec<(String, f64)>,
    /// Statistics of the last frame.
    pub stats: TransparencyStats,
    /// The last frame's image.
    pub rgba8: Vec<u8>,
}

/// Renders `warmup + frames` frames of `technique` (with `sort`, or the default sort), timing
/// the last `frames`. Advances
/// `progress` by one per frame (all at once when the technique cannot run).
pub fn time_technique(
    ctx: &Context,
    config: &RunConfig,
    scene: &Scene,
    technique: TechniqueKind,
    sort: Option<lamina::SortMethod>,
    pool: Option<u64>,
    progress: &ProgressBar,
) -> Outcome {
    let settings = Settings {
        sort: sort.unwrap_or_default(),
        ..config.settings(technique, pool, false)
    };
    time_settings(ctx, config, scene, settings, progress)
}

/// [`time_technique`] for linked-list with the node allocation `alloc` (and the default sort).
pub fn time_alloc(
    ctx: &Context,
    config: &RunConfig,
    scene: &Scene,
    alloc: lamina::Alloc,
    pool: Option<u64>,
    progress: &ProgressBar,
) -> Outcome {
    let settings = Settings {
        alloc,
        ..config.settings(TechniqueKind::LinkedList, pool, false)
    };
    time_settings(ctx, config, scene, settings, progress)
}

/// Renders `warmup + frames` frames with `settings`, timing the last `frames`.
fn time_settings(
    ctx: &Context,
    config: &RunConfig,
    scene: &Scene,
    settings: Settings,
    progress: &ProgressBar,
) -> Outcome {
    let total = u64::from(config.warmup + config.frames);
    let missing = settings.technique.missing_on(&ctx.adapter);
    if !missing.is_empty() {
        progress.inc(total);
        return Outcome::Unsupported(crate::errors::missing_text(&missing));
    }
    let mut renderer = match Renderer::new(ctx, settings) {
        Ok(r) => r,
        Err(lamina::Error::Unsupported { missing, .. }) => {
            progress.inc(total);
            return Outcome::Unsupported(crate::errors::missing_text(&missing));
        }
        Err(e) => {
            progress.inc(total);
            return Outcome::Unsupported(e.to_string());
        }
    };
    let gpu_scene = match renderer.upload(ctx, scene) {
        Ok(s) => s,
        Err(e) => {
            progress.inc(total);
            return Outcome::Failed(format!("uploading the scene: {e}"));
        }
    };
    let mut frame_ms = Vec::new();
    let mut wall_ms = Vec::new();
    let mut pass_samples: Vec<(String, Vec<f64>)> = Vec::new();
    let mut gpu_timestamps = true;
    let mut last = None;
    for i in 0..total {
        let start = Instant::now();
        let frame = match renderer.render(ctx, &gpu_scene, &scene.camera) {
            Ok(f) => f,
            Err(e) => {
                progress.inc(total - i);
                return Outcome::Failed(format!("frame {i}: {e}"));
            }
        };
        let wall = start.elapsed().as_secs_f64() * 1e3;
        progress.inc(1);
        if i >= u64::from(config.warmup) {
            wall_ms.push(wall);
            match frame.gpu_ms() {
                Some(ms) => frame_ms.push(ms),
                None => {
                    gpu_timestamps = false;
                    frame_ms.push(wall);
                }
            }
            for (label, ms) in &frame.pass_ms {
                match pass_samples.iter_mut().find(|(l, _)| l == label) {
                    Some((_, v)) => v.push(*ms),
                    None => pass_samples.push((label.clone(), vec![*ms])),
                }
            }
            last = Some(frame);
        }
    }
    let Some(last) = last else {
        return Outcome::Failed("no frame was timed".into());
    };
    if !gpu_timestamps {
        // A mix would compare timestamps with wall time: use wall time throughout.
        frame_ms.clone_from(&wall_ms);
    }
    Outcome::Ran(Box::new(Timed {
        median_ms: percentile(&frame_ms, 50.0),
        p95_ms: percentile(&frame_ms, 95.0),
        wall_median_ms: percentile(&wall_ms, 50.0),
        gpu_timestamps,
        passes: pass_samples
            .into_iter()
            .map(|(label, v)| {
                let m = percentile(&v, 50.0);
                (label, m)
            })
            .collect(),
        stats: last.stats,
        rgba8: last.rgba8,
    }))
}

/// The `p`th percentile of `samples`: the median (mean of the middle two for an even count)
/// at 50, else the nearest rank. NaN for no samples.
pub fn percentile(samples: &[f64], p: f64) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if p == 50.0 {
        return if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
    }
    let rank = ((p / 100.0) * n as f64).ceil() as usize;
    v[rank.clamp(1, n) - 1]
}

/// The error of `image` against the linked-list reference, `None` without one.
pub fn error_against(reference: Option<&Reference>, image: &[u8]) -> Option<ImageError> {
    reference.and_then(|r| lamina_core::metrics::compare_rgba8(&r.rgba8, image))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lamina_core::layout::Node;

    #[test]
    fn percentiles() {
        let v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&[1.0, 2.0, 3.0, 4.0], 50.0), 2.5);
        assert_eq!(percentile(&v, 95.0), 5.0);
        let many: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&many, 95.0), 95.0);
        assert!(percentile(&[], 50.0).is_nan());
    }

    #[test]
    fn depth_complexity_walks_the_lists() {
        let node = |next| Node {
            next,
            ..Node::default()
        };
        // Pixel 0: nodes 3 → 1 (two); pixel 1: empty; pixel 2: node 2 (one).
        let nodes = [node(0), node(0), node(1)];
        let c = DepthComplexity::from_lists(&[3, 0, 2], &nodes);
        assert_eq!(c.counts, vec![2, 0, 1]);
        assert_eq!(c.covered_pixels, 2);
        assert_eq!(c.max, 2);
        assert!((c.mean - 1.5).abs() < 1e-12);
        // A cycle stops at the pool size instead of looping forever.
        let cyclic = [node(2), node(1)];
        let c = DepthComplexity::from_lists(&[1], &cyclic);
        assert_eq!(c.counts, vec![2]);
    }
}
